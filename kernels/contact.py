"""Hand-object gaps per link, the closing stage (auto-grasp) and the contacts the force-closure test uses.

A link's *gap* is the smallest signed distance between it and the object [m], negative when they overlap,
from two sides that catch different misses:

* hand samples: the point-to-plane distance of each sample to its nearest object point, trusted only
  while the sample lies above that point (its offset along the surface below ``lateral_tol``);
* object points: the signed distance of each object point near a link shape to that shape (exact for URDF
  boxes, cylinders and spheres; a mesh element's convex hull, as MuJoCo collides it), so a box edge pressed
  between two hand samples is still seen.

Per link the smaller wins, with the object point it was measured against. The contacts of the
force-closure test are those of the samples alone (a link's sample nearest the surface and the object point
nearest it, whose normal is the contact normal), the convention of ``warpgrasp.metrics``. Links are contiguous in the hand's sample and shape arrays (``link_point_start``
and ``link_shape_start`` are CSR offsets). None of this is differentiated.
"""

import warp as wp

from .collision import HandBoxes
from .fk import MAX_DEPTH, HandData, joint_lever

NO_GAP = wp.constant(1.0e6)  # gap of a link with nothing near it [m]

@wp.struct
class HandLinks:
    """Per-link layout of a hand's samples and shapes, and which links each joint moves (read-only)."""

    link_point_start: wp.array(dtype=int)  # (L + 1,) CSR offsets of each link's samples
    link_shape_start: wp.array(dtype=int)  # (L + 1,) CSR offsets of each link's shapes
    joint_links: wp.array2d(dtype=int)  # (J, L) 1 where the link moves with the joint (descendant bodies)
    closes: wp.array(dtype=int)  # (J,) 1 for joints that close the hand
    sign: wp.array(dtype=float)  # (J,) +1 / -1: the direction that closes each joint


CLOSE_MOVING = wp.constant(0)
CLOSE_TOUCHING = wp.constant(1)
CLOSE_LIMIT = wp.constant(2)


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
    body_X: wp.array2d(dtype=wp.transform),  # (B, NB)
    grid: wp.uint64,
    obj_points: wp.array(dtype=wp.vec3),  # (N,)
    reach: float,  # object points farther than this outside a shape are ignored [m]
    inside_tol: float,  # object points deeper than this inside a shape count as a collision [m]
    active: wp.array(dtype=int),  # (B,)
    shape_mask: wp.array(dtype=int),  # (K,) 0 = skip this shape (it kept its last values)
    # outputs
    out_gap: wp.array2d(dtype=float),  # (B, K) smallest signed distance of an object point to the shape
    out_index: wp.array2d(dtype=int),  # (B, K) that object point, -1 when none is within ``reach``
    out_inside: wp.array2d(dtype=int),  # (B, K) object points deeper than ``inside_tol`` inside the shape
):
    b, k = wp.tid()
    if active[b] == 0 or shape_mask[k] == 0:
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
    hand_points: wp.array2d(dtype=wp.vec3),  # (B, P)
    obj_points: wp.array(dtype=wp.vec3),  # (N,)
    obj_normals: wp.array(dtype=wp.vec3),  # (N,)
    nn_index: wp.array2d(dtype=int),  # (B, P)
    lateral_tol: float,  # largest offset along the surface from the matched object point still trusted [m]
    penetration_tol: float,  # samples deeper than this below the surface make a collision [m]
    active: wp.array(dtype=int),  # (B,)
    point_mask: wp.array(dtype=int),  # (P,) 0 = skip this sample (it kept its last gap)
    # outputs
    out_gap: wp.array2d(dtype=float),  # (B, P) signed distance of the sample to the surface, NO_GAP if untrusted
    out_penetrating: wp.array(dtype=int),  # (B,) accumulated number of samples deeper than penetration_tol
    out_depth: wp.array(dtype=float),  # (B,) deepest sample below the surface [m] (atomic max)
):
    b, p = wp.tid()
    if active[b] == 0 or point_mask[p] == 0:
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
    point_gap: wp.array2d(dtype=float),  # (B, P)
    nn_index: wp.array2d(dtype=int),  # (B, P)
    shape_gap: wp.array2d(dtype=float),  # (B, K)
    shape_index: wp.array2d(dtype=int),  # (B, K)
    active: wp.array(dtype=int),  # (B,)
    # outputs
    out_gap: wp.array2d(dtype=float),  # (B, L) the link's gap [m], NO_GAP when nothing is near
    out_index: wp.array2d(dtype=int),  # (B, L) object point it was measured against, -1 if none
    out_sample_gap: wp.array2d(dtype=float),  # (B, L) the gap from the link's samples alone [m]
    out_sample_index: wp.array2d(dtype=int),  # (B, L) the object point nearest that sample, -1 if none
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


@wp.func
def _joint_gap(links: HandLinks, link_gap: wp.array2d(dtype=float), b: int, j: int):
    """Smallest gap of the links joint ``j`` moves."""
    g = float(NO_GAP)
    for l in range(link_gap.shape[1]):
        if links.joint_links[j, l] != 0:
            g = wp.min(g, link_gap[b, l])
    return g


@wp.kernel(enable_backward=False)
def closing_step_kernel(
    links: HandLinks,
    link_gap: wp.array2d(dtype=float),  # (B, L)
    lower: wp.array(dtype=float),  # (J,)
    upper: wp.array(dtype=float),  # (J,)
    contact_tol: float,  # a link this close to the object touches it [m]
    penetration_tol: float,  # a link this deep in the object overshot [m]
    active: wp.array(dtype=int),  # (B,)
    # state, updated in place
    q: wp.array2d(dtype=float),  # (B, J)
    step: wp.array2d(dtype=float),  # (B, J) current step of each joint [rad or m], halved on overshoot
    state: wp.array2d(dtype=int),  # (B, J) CLOSE_MOVING, CLOSE_TOUCHING or CLOSE_LIMIT
):
    """One step of the auto-grasp: every moving joint whose links are all clear of the object advances by
    its step; a joint whose links touch stops; one whose links overshot into the object backs off by half
    its last step and halves it. Proximal joints stop when any link below them touches, distal ones go on,
    so fingers wrap."""
    b, j = wp.tid()
    if active[b] == 0 or links.closes[j] == 0 or state[b, j] != CLOSE_MOVING:
        return
    g = _joint_gap(links, link_gap, b, j)
    s = step[b, j]
    v = q[b, j]
    if g < -penetration_tol:
        s = 0.5 * s
        v = v - links.sign[j] * s
        step[b, j] = s
    elif g <= contact_tol:
        state[b, j] = CLOSE_TOUCHING
        return
    else:
        v = v + links.sign[j] * s
    if v >= upper[j] or v <= lower[j]:
        state[b, j] = CLOSE_LIMIT
    q[b, j] = wp.clamp(v, lower[j], upper[j])


@wp.kernel(enable_backward=False)
def closing_restore_kernel(
    links: HandLinks,
    link_gap: wp.array2d(dtype=float),  # (B, L)
    contact_tol: float,  # [m]
    q_before: wp.array2d(dtype=float),  # (B, J) joints before the closing stage
    active: wp.array(dtype=int),  # (B,)
    # outputs
    q: wp.array2d(dtype=float),  # (B, J) closing joints none of whose links touch go back to q_before
):
    b, j = wp.tid()
    if active[b] == 0 or links.closes[j] == 0:
        return
    if _joint_gap(links, link_gap, b, j) > contact_tol:
        q[b, j] = q_before[b, j]


@wp.kernel(enable_backward=False)
def approach_step_kernel(
    link_gap: wp.array2d(dtype=float),  # (B, L)
    approach: wp.vec3,  # approach direction in the hand's root frame (unit)
    contact_tol: float,  # the hand touches when its nearest link is this close [m]
    penetration_tol: float,  # and overshot when a link is this deep [m]
    active: wp.array(dtype=int),  # (B,)
    hold: wp.array(dtype=int),  # (B,) 1: the fingers were just pre-shaped, skip this step
    # state, updated in place
    wrist_pos: wp.array(dtype=wp.vec3),  # (B,) [m]
    wrist_quat: wp.array(dtype=wp.quat),  # (B,)
    step: wp.array(dtype=float),  # (B,) current step along the approach [m], > 0
    state: wp.array(dtype=int),  # (B,) CLOSE_MOVING until the hand touches (CLOSE_TOUCHING)
    last: wp.array(dtype=int),  # (B,) last move: +1 forward, -1 back, 0 none yet
):
    """One step of the approach: the wrist moves along its approach axis until its nearest link touches the
    object. An overlap moves it back; each reversal of direction halves the step (a bracketing search), so
    a hand that starts overlapping backs out by whole steps first."""
    b = wp.tid()
    if active[b] == 0 or state[b] != CLOSE_MOVING or hold[b] != 0:
        return
    g = float(NO_GAP)
    for l in range(link_gap.shape[1]):
        g = wp.min(g, link_gap[b, l])
    s = step[b]
    d = wp.quat_rotate(wp.normalize(wrist_quat[b]), approach)
    if g < -penetration_tol:
        if last[b] == 1:
            s = 0.5 * s
        wrist_pos[b] = wrist_pos[b] - d * s
        last[b] = -1
    elif g <= contact_tol:
        state[b] = CLOSE_TOUCHING
    else:
        if last[b] == -1:
            s = 0.5 * s
        wrist_pos[b] = wrist_pos[b] + d * s
        last[b] = 1
    step[b] = s


@wp.kernel(enable_backward=False)
def approach_moving_kernel(
    live: wp.array(dtype=int),  # (B,)
    state: wp.array(dtype=int),  # (B,) approach state
    # output
    moving: wp.array(dtype=int),  # (B,) 1: live and still approaching
):
    """The approach's active mask: live starts that have not touched yet."""
    b = wp.tid()
    moving[b] = wp.where(live[b] != 0 and state[b] == CLOSE_MOVING, 1, 0)


@wp.kernel(enable_backward=False)
def closing_moving_kernel(
    links: HandLinks,
    live: wp.array(dtype=int),  # (B,)
    state: wp.array2d(dtype=int),  # (B, J) closing state per joint
    # output
    moving: wp.array(dtype=int),  # (B,) 1: live and some closing joint still moving
):
    """The closing stage's active mask: live starts with a closing joint still moving."""
    b = wp.tid()
    m = int(0)
    if live[b] != 0:
        for j in range(state.shape[1]):
            if links.closes[j] != 0 and state[b, j] == CLOSE_MOVING:
                m = 1
    moving[b] = m


@wp.kernel(enable_backward=False)
def min_gap_kernel(
    other: wp.array2d(dtype=float),  # (B, L) gaps of the same links to a second cloud (obstacles) [m]
    active: wp.array(dtype=int),  # (B,)
    # output, updated in place
    gap: wp.array2d(dtype=float),  # (B, L) gaps to the object, becomes the nearer of the two [m]
):
    """Per link, the gap to whichever cloud is nearer: the approach and closing stages stop at obstacles too."""
    b, l = wp.tid()
    if active[b] == 0:
        return
    gap[b, l] = wp.min(gap[b, l], other[b, l])


@wp.kernel(enable_backward=False)
def preshape_step_kernel(
    links: HandLinks,
    object_gap: wp.array2d(dtype=float),  # (B, L) gaps to the object [m]
    obstacle_gap: wp.array2d(dtype=float),  # (B, L) gaps to the obstacles [m]
    lower: wp.array(dtype=float),  # (J,)
    upper: wp.array(dtype=float),  # (J,)
    contact_tol: float,  # [m]
    step: wp.array(dtype=float),  # (J,) joint step of one pre-shaping move [rad or m]
    active: wp.array(dtype=int),  # (B,)
    # state, updated in place
    q: wp.array2d(dtype=float),  # (B, J)
    approach_state: wp.array(dtype=int),  # (B,) set back to CLOSE_MOVING when a joint curled
    curled: wp.array(dtype=int),  # (B,) 1 when this call curled a joint (the approach holds still this step)
):
    """Pre-shaping during the approach among obstacles: while the hand does not touch the object, every
    closing joint whose links touch an obstacle (a table under a small object) closes by one step, so the
    fingers curl over the obstacle instead of stopping the approach there."""
    b = wp.tid()
    curled[b] = 0
    if active[b] == 0:
        return
    g_obj = float(NO_GAP)
    for l in range(object_gap.shape[1]):
        g_obj = wp.min(g_obj, object_gap[b, l])
    if g_obj <= contact_tol:
        return
    moved = int(0)
    for j in range(q.shape[1]):
        if links.closes[j] == 0 or _joint_gap(links, obstacle_gap, b, j) > contact_tol:
            continue
        v = wp.clamp(q[b, j] + links.sign[j] * step[j], lower[j], upper[j])
        if v != q[b, j]:
            q[b, j] = v
            moved = 1
    if moved == 1:
        curled[b] = 1
        approach_state[b] = CLOSE_MOVING


@wp.kernel(enable_backward=False)
def center_step_kernel(
    hand: HandData,
    links: HandLinks,
    tip_body: wp.array(dtype=int),  # (T,) fingertip bodies
    tip_links: wp.array2d(dtype=int),  # (T, L) 1 for the links on the chain from the palm to fingertip t
    link_gap: wp.array2d(dtype=float),  # (B, L) [m]
    body_X: wp.array2d(dtype=wp.transform),  # (B, NB) body poses of the gaps
    contact_tol: float,  # [m]
    max_shift: float,  # largest wrist shift of one step [m]
    step0: wp.array(dtype=float),  # (J,) first closing step of each joint [rad or m]
    active: wp.array(dtype=int),  # (B,)
    # state, updated in place
    wrist_pos: wp.array(dtype=wp.vec3),  # (B,) [m]
    state: wp.array2d(dtype=int),  # (B, J) closing state; a centred joint moves again
    step: wp.array2d(dtype=float),  # (B, J) closing steps; a centred joint's starts over
):
    """Centring of coupled fingers: a closing joint that moves several fingertips whose closing motions oppose
    (a parallel jaw, a mimic-coupled gripper) stops as soon as one of them touches. Then the wrist shifts along
    the far finger's closing motion by half the difference of the two fingers' gaps, so both reach the object
    together, and the joint closes on."""
    b = wp.tid()
    if active[b] == 0:
        return
    for j in range(state.shape[1]):
        if links.closes[j] == 0 or state[b, j] != CLOSE_TOUCHING:
            continue
        near = float(NO_GAP)
        far = float(-1.0)
        v_near = wp.vec3(0.0)
        v_far = wp.vec3(0.0)
        for t in range(tip_body.shape[0]):
            k = tip_body[t]
            g = float(NO_GAP)
            moved = int(0)
            for l in range(link_gap.shape[1]):
                if tip_links[t, l] != 0 and links.joint_links[j, l] != 0:
                    g = wp.min(g, link_gap[b, l])
                    moved = 1
            if moved == 0:
                continue
            v = wp.vec3(0.0)  # closing velocity of the fingertip's origin per unit joint motion
            for d in range(wp.static(MAX_DEPTH)):
                jb = hand.body_chain[k, d]
                if jb > 0 and hand.body_dof[jb] == j:
                    v += links.sign[j] * joint_lever(hand, body_X, b, jb, wp.transform_get_translation(body_X[b, k]))
            if g < near:
                near = g
                v_near = v
            if g > far:
                far = g
                v_far = v
        if near <= contact_tol and far > contact_tol and wp.dot(v_near, v_far) < 0.0 and wp.length(v_far) > 0.0:
            shift = wp.min(0.5 * (wp.min(far, 1.0) - near), max_shift)
            wrist_pos[b] = wrist_pos[b] + shift * wp.normalize(v_far)
            state[b, j] = CLOSE_MOVING
            step[b, j] = wp.min(step0[j], shift / wp.length(v_far))  # no farther than the gap that is left
