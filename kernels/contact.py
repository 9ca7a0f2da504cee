"""Hand-object gaps per link and the contact patches the force-closure test and the hold stage use (the
approach and closing stages step on these gaps: ``kernels.approach``, ``kernels.closing``).

A link's *gap* is the smallest signed distance between it and the object [m], negative when they overlap,
from two sides that catch different misses:

* hand samples: the point-to-plane distance of each sample to its nearest object point, trusted only
  while the sample lies above that point (its offset along the surface below ``lateral_tol``);
* object points: the signed distance of each object point near a link shape to that shape (exact for URDF
  boxes, cylinders and spheres; a mesh element's convex hull, as MuJoCo collides it), so a box edge pressed
  between two hand samples is still seen.

Per link the smaller wins, with the object point it was measured against. The contacts of the
force-closure test are those of the samples alone (a link's sample nearest the surface and the object point
nearest it, whose normal is the contact normal), the convention of ``warpgrasp.metrics``; a touching link's
*patch* (``patch_kernel``) adds up to M - 1 more of its in-band samples, spread over the contact area (the
nearest first, then farthest-point), each an object point with its inward normal (M = 1: the single nearest
contact of ``warpgrasp.metrics``). Links are contiguous in the hand's sample and shape arrays (``link_point_start``
and ``link_shape_start`` are CSR offsets). None of this is differentiated.
"""

import warp as wp

from .collision import HandBoxes

NO_GAP = wp.constant(1.0e6)  # gap of a link with nothing near it [m]

@wp.struct
class HandLinks:
    """Per-link layout of a hand's samples and shapes, and which links each joint moves (read-only)."""

    link_point_start: wp.array[int]  # (L + 1,) CSR offsets of each link's samples
    link_shape_start: wp.array[int]  # (L + 1,) CSR offsets of each link's shapes
    joint_links: wp.array2d[int]  # (J, L) 1 where the link moves with the joint (descendant bodies)
    closes: wp.array[int]  # (J,) 1 for joints that close the hand
    sign: wp.array[float]  # (J,) +1 / -1: the direction that closes each joint


# states of the approach (per hypothesis) and of the closing stage (per joint)
CLOSE_MOVING = wp.constant(0)  # still moving
CLOSE_TOUCHING = wp.constant(1)  # stopped: touches the object
CLOSE_LIMIT = wp.constant(2)  # stopped: reached a joint limit (closing only)


@wp.func
def shape_signed_distance(kind: int, X_shape: wp.transform, half: wp.vec3, x: wp.vec3):
    """Signed distance [m] from ``x`` to a shape (kind 0 box, 1 z-axis cylinder of radius ``half[0]`` and
    half length ``half[2]``, 2 sphere of radius ``half[0]``), negative inside."""
    p = wp.transform_point(wp.transform_inverse(X_shape), x)
    if kind == 2:
        return wp.length(p) - half[0]
    if kind == 1:
        dr = wp.sqrt(p[0] * p[0] + p[1] * p[1]) - half[0]
        dz = wp.abs(p[2]) - half[2]
        outside = wp.sqrt(wp.max(dr, 0.0) * wp.max(dr, 0.0) + wp.max(dz, 0.0) * wp.max(dz, 0.0))
        return outside + wp.min(wp.max(dr, dz), 0.0)
    q = wp.vec3(wp.abs(p[0]) - half[0], wp.abs(p[1]) - half[1], wp.abs(p[2]) - half[2])
    outside = wp.length(wp.vec3(wp.max(q[0], 0.0), wp.max(q[1], 0.0), wp.max(q[2], 0.0)))
    return outside + wp.min(wp.max(q[0], wp.max(q[1], q[2])), 0.0)


@wp.func
def hull_signed_distance(boxes: HandBoxes, k: int, p: wp.vec3):
    """Signed distance [m] of ``p`` (shape frame) to the convex hull of shape ``k``: the largest plane
    offset, exact inside and wherever a face is nearest, a lower bound near edges and corners outside."""
    d = float(-1.0e30)
    for i in range(boxes.hull_start[k], boxes.hull_start[k + 1]):
        h = boxes.hull_planes[i]
        d = wp.max(d, h[0] * p[0] + h[1] * p[1] + h[2] * p[2] + h[3])
    return d


@wp.kernel(enable_backward=False)
def shape_gap_kernel(
    boxes: HandBoxes,
    body_X: wp.array2d[wp.transform],  # (B, NB)
    grid: wp.uint64,
    obj_points: wp.array[wp.vec3],  # (N,)
    reach: float,  # object points farther than this outside a shape are ignored [m]
    inside_tol: float,  # object points deeper than this inside a shape count as a collision [m]
    active: wp.array[int],  # (B,)
    shape_mask: wp.array2d[int],  # (1 or B, K) 0 = skip this shape (it kept its last values); one row: all b
    # outputs
    out_gap: wp.array2d[float],  # (B, K) smallest signed distance of an object point to the shape
    out_index: wp.array2d[int],  # (B, K) that object point, -1 when none is within ``reach``
    out_inside: wp.array2d[int],  # (B, K) object points deeper than ``inside_tol`` inside the shape
):
    b, k = wp.tid()
    if active[b] == 0 or shape_mask[wp.min(b, shape_mask.shape[0] - 1), k] == 0:
        return
    X = body_X[b, boxes.box_body[k]] * boxes.box_X[k]
    half = boxes.box_half[k]
    kind = boxes.box_kind[k]
    X_inv = wp.transform_inverse(X)
    query = wp.hash_grid_query(grid, wp.transform_get_translation(X), wp.length(half) + reach)
    index = int(0)
    best = float(NO_GAP)
    best_i = int(-1)
    count = int(0)
    # the shape's box in its frame (a hull lies inside its oriented box): points outside it by more than
    # ``reach`` can be neither the nearest within reach nor inside, and skip the distance
    bound = wp.vec3(half[0], wp.where(kind == 3 or kind == 0, half[1], half[0]), wp.where(kind == 2, half[0], half[2]))
    bound = bound + wp.vec3(reach)
    while wp.hash_grid_query_next(query, index):
        p = wp.transform_point(X_inv, obj_points[index])
        if wp.abs(p[0]) > bound[0] or wp.abs(p[1]) > bound[1] or wp.abs(p[2]) > bound[2]:
            continue
        d = float(0.0)
        if kind == 3:
            d = hull_signed_distance(boxes, k, p)
        else:
            d = shape_signed_distance(kind, X, half, obj_points[index])
        if d < best:
            best = d
            best_i = index
        if d < -inside_tol:
            count += 1
    if best > reach:
        best = NO_GAP
        best_i = -1
    out_gap[b, k] = best
    out_index[b, k] = best_i
    out_inside[b, k] = count


@wp.kernel(enable_backward=False)
def point_gap_kernel(
    hand_points: wp.array2d[wp.vec3],  # (B, P)
    obj_points: wp.array[wp.vec3],  # (N,)
    obj_normals: wp.array[wp.vec3],  # (N,)
    nn_index: wp.array2d[int],  # (B, P)
    lateral_tol: float,  # largest offset along the surface from the matched object point still trusted [m]
    penetration_tol: float,  # samples deeper than this below the surface make a collision [m]
    active: wp.array[int],  # (B,)
    point_mask: wp.array2d[int],  # (1 or B, P) 0 = skip this sample (it kept its last gap); one row: all b
    # outputs
    out_gap: wp.array2d[float],  # (B, P) signed distance of the sample to the surface, NO_GAP if untrusted
    out_penetrating: wp.array[int],  # (B,) accumulated number of samples deeper than penetration_tol
    out_depth: wp.array[float],  # (B,) deepest sample below the surface [m] (atomic max)
):
    b, p = wp.tid()
    if active[b] == 0 or point_mask[wp.min(b, point_mask.shape[0] - 1), p] == 0:
        return
    i = nn_index[b, p]
    out_gap[b, p] = NO_GAP
    if i < 0:
        return
    v = hand_points[b, p] - obj_points[i]
    s = wp.dot(v, obj_normals[i])
    lateral = wp.sqrt(wp.max(wp.dot(v, v) - s * s, 0.0))
    if lateral < lateral_tol or (s < 0.0 and lateral < 2.0 * lateral_tol):
        out_gap[b, p] = s  # below the surface a sample is trusted farther off to the side (a collision)
    if s < 0.0 and lateral < 2.0 * lateral_tol:
        wp.atomic_max(out_depth, b, -s)
        if -s > penetration_tol:
            wp.atomic_add(out_penetrating, b, 1)


@wp.kernel(enable_backward=False)
def link_gap_kernel(
    links: HandLinks,
    point_gap: wp.array2d[float],  # (B, P)
    nn_index: wp.array2d[int],  # (B, P)
    shape_gap: wp.array2d[float],  # (B, K)
    shape_index: wp.array2d[int],  # (B, K)
    active: wp.array[int],  # (B,)
    # outputs
    out_gap: wp.array2d[float],  # (B, L) the link's gap [m], NO_GAP when nothing is near
    out_index: wp.array2d[int],  # (B, L) object point it was measured against, -1 if none
    out_sample_gap: wp.array2d[float],  # (B, L) the gap from the link's samples alone [m]
    out_sample_index: wp.array2d[int],  # (B, L) the object point nearest that sample, -1 if none
):
    b, l = wp.tid()
    if active[b] == 0:
        return
    best = float(NO_GAP)
    best_i = int(-1)
    for p in range(links.link_point_start[l], links.link_point_start[l + 1]):
        g = point_gap[b, p]
        if g < best:
            best = g
            best_i = nn_index[b, p]
    out_sample_gap[b, l] = best
    out_sample_index[b, l] = best_i
    for k in range(links.link_shape_start[l], links.link_shape_start[l + 1]):
        g = shape_gap[b, k]
        if g < best:
            best = g
            best_i = shape_index[b, k]
    out_gap[b, l] = best
    out_index[b, l] = best_i


@wp.kernel(enable_backward=False)
def patch_kernel(
    links: HandLinks,
    point_gap: wp.array2d[float],  # (B, P) gap of each hand sample [m] (point_gap_kernel)
    nn_index: wp.array2d[int],  # (B, P) object point matched to each sample
    link_gap: wp.array2d[float],  # (B, L) each link's gap from its samples and shapes [m]
    link_index: wp.array2d[int],  # (B, L) the object point of that gap
    obj_points: wp.array[wp.vec3],  # (N,) [m]
    contact_tol: float,  # samples at most this far from the object are in contact [m]
    separation: float,  # least distance between two contact points of one link [m]
    active: wp.array[int],  # (B,)
    # outputs
    out_patch: wp.array2d[int],  # (B, L * M) object point of each link's contact points, -1 = none
):
    """Link l of grasp b: up to M contact points, the link's nearest object point first (its contact of
    ``link_gap_kernel``, from a sample or from an object point against its exact shape, so a link edge pressed
    between samples counts; ``warpgrasp.metrics.find_patches`` is the host rule), then each next the in-band
    sample whose object point lies farthest from those chosen, at least ``separation`` away."""
    b, l = wp.tid()
    M = out_patch.shape[1] // (links.link_point_start.shape[0] - 1)
    for m in range(M):
        out_patch[b, l * M + m] = -1
    if active[b] == 0:
        return
    p0 = links.link_point_start[l]
    p1 = links.link_point_start[l + 1]
    if link_gap[b, l] > contact_tol or link_index[b, l] < 0:
        return
    out_patch[b, l * M] = link_index[b, l]
    for m in range(1, M):
        far = float(separation)
        pick = int(-1)
        for p in range(p0, p1):
            if point_gap[b, p] > contact_tol or nn_index[b, p] < 0:
                continue
            x = obj_points[nn_index[b, p]]
            d = float(1.0e30)
            for k in range(m):
                d = wp.min(d, wp.length(x - obj_points[out_patch[b, l * M + k]]))
            if d >= far:
                far = d
                pick = p
        if pick < 0:
            return
        out_patch[b, l * M + m] = nn_index[b, pick]


@wp.kernel(enable_backward=False)
def contact_normal_kernel(
    links: HandLinks,
    patch: wp.array2d[int],  # (B, L * M) object point of each contact (patch_kernel), -1 = none
    hand_points: wp.array2d[wp.vec3],  # (B, P) [m]
    hand_normals: wp.array2d[wp.vec3],  # (B, P) outward unit normals
    grid: wp.uint64,  # hash grid over obj_points
    obj_points: wp.array[wp.vec3],  # (N,) [m]
    obj_normals: wp.array[wp.vec3],  # (N,) outward unit normals
    radius: float,  # neighbourhood of a contact that decides whether it is at an edge [m]; 0 = never
    edge_cos: float,  # an edge: some neighbour's normal is farther than this (cosine) from the contact's
    active: wp.array[int],  # (B,)
    # outputs
    out_normal: wp.array2d[wp.vec3],  # (B, L * M) inward unit normal of each contact, 0 where none
):
    """The inward normal of each contact: its object point's, except at an edge or a corner (the object's normals
    within ``radius`` spread by more than ``edge_cos``), where a link face pressed on the edge sets it: the
    touching link's outward normal (that of its sample nearest the contact) where it lies inside the spread
    (no neighbour farther from it than the contact's own normal is from the farthest), else the neighbour's
    normal that opposes the link's best. ``warpgrasp.metrics.find_patches`` is the host rule."""
    b, slot = wp.tid()
    out_normal[b, slot] = wp.vec3(0.0)
    if active[b] == 0:
        return
    i = patch[b, slot]
    if i < 0:
        return
    x = obj_points[i]
    ni = obj_normals[i]
    inward = -ni
    if radius > 0.0:
        M = patch.shape[1] // (links.link_point_start.shape[0] - 1)
        l = slot // M
        nl = wp.vec3(0.0)
        near = float(1.0e30)
        for p in range(links.link_point_start[l], links.link_point_start[l + 1]):
            d = wp.length(hand_points[b, p] - x)
            if d < near:
                near = d
                nl = hand_normals[b, p]
        if near < 1.0e29:
            nl = wp.normalize(nl)
            spread = float(1.0)
            cmin = float(1.0)
            best = float(1.0e30)
            best_n = ni
            query = wp.hash_grid_query(grid, x, radius)
            j = int(0)
            while wp.hash_grid_query_next(query, j):
                if wp.length(obj_points[j] - x) > radius:
                    continue
                nj = obj_normals[j]
                spread = wp.min(spread, wp.dot(nj, ni))
                cmin = wp.min(cmin, -wp.dot(nj, nl))
                if wp.dot(nj, nl) < best:
                    best = wp.dot(nj, nl)
                    best_n = nj
            if spread < edge_cos:
                if cmin >= spread and -wp.dot(nl, ni) > 0.0:
                    inward = nl
                else:
                    inward = -best_n
    out_normal[b, slot] = wp.normalize(inward)


@wp.func
def joint_gap(links: HandLinks, link_gap: wp.array2d[float], b: int, j: int):
    """Smallest gap of the links joint ``j`` moves."""
    g = float(NO_GAP)
    for l in range(link_gap.shape[1]):
        if links.joint_links[j, l] != 0:
            g = wp.min(g, link_gap[b, l])
    return g


@wp.kernel(enable_backward=False)
def min_gap_kernel(
    other: wp.array2d[float],  # (B, L) gaps of the same links to a second cloud (obstacles) [m]
    active: wp.array[int],  # (B,)
    # output, updated in place
    gap: wp.array2d[float],  # (B, L) gaps to the object, becomes the nearer of the two [m]
):
    """Per link, the gap to whichever cloud is nearer: the approach and closing stages stop at obstacles too."""
    b, l = wp.tid()
    if active[b] == 0:
        return
    gap[b, l] = wp.min(gap[b, l], other[b, l])
