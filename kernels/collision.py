"""The box-containment collision test (paper Sec. IV-B) and contact/penetration bookkeeping.

Each geometry element of a link is bounded by an oriented box, which holds the element's exact shape when it
is a URDF box, cylinder or sphere (a mesh element is tested as its box). A grasp collides when an object
point lies inside such a shape shrunk by a tolerance, when a hand surface point lies deeper than a
tolerance below the object surface (point-to-plane against its nearest object point), or when two
non-adjacent link boxes overlap (separating-axis test). None of this is differentiated.
"""

import warp as wp

from .fk import HandData


@wp.struct
class HandBoxes:
    """Oriented bounding boxes of the links with geometry, and the box pairs tested for self-collision."""

    box_body: wp.array(dtype=int)  # (K,) body carrying the box
    box_X: wp.array(dtype=wp.transform)  # (K,) box frame in the body frame
    box_half: wp.array(dtype=wp.vec3)  # (K,) half extents [m]
    box_kind: wp.array(dtype=int)  # (K,) shape inside the box: 0 box, 1 z-axis cylinder, 2 sphere
    pair_a: wp.array(dtype=int)  # (NP,) first box of each tested pair
    pair_b: wp.array(dtype=int)  # (NP,) second box


@wp.func
def inside_shape(kind: int, X_box: wp.transform, half: wp.vec3, x: wp.vec3, tol: float):
    """True when ``x`` lies inside the shape shrunk by ``tol``: kind 0 the box itself, 1 the cylinder of
    radius ``half[0]`` and half length ``half[2]`` along the box's z axis, 2 the sphere of radius ``half[0]``."""
    p = wp.transform_point(wp.transform_inverse(X_box), x)
    if kind == 1:
        return wp.sqrt(p[0] * p[0] + p[1] * p[1]) < half[0] - tol and wp.abs(p[2]) < half[2] - tol
    if kind == 2:
        return wp.length(p) < half[0] - tol
    return wp.abs(p[0]) < half[0] - tol and wp.abs(p[1]) < half[1] - tol and wp.abs(p[2]) < half[2] - tol


@wp.kernel(enable_backward=False)
def box_containment_kernel(
    boxes: HandBoxes,
    body_X: wp.array2d(dtype=wp.transform),  # (B, NB)
    grid: wp.uint64,
    obj_points: wp.array(dtype=wp.vec3),  # (N,)
    tol: float,  # box shrink [m]
    # outputs
    out_count: wp.array2d(dtype=int),  # (B, K) object points inside each box
):
    b, k = wp.tid()
    X = body_X[b, boxes.box_body[k]] * boxes.box_X[k]
    half = boxes.box_half[k]
    query = wp.hash_grid_query(grid, wp.transform_get_translation(X), wp.length(half))
    index = int(0)
    count = int(0)
    while wp.hash_grid_query_next(query, index):
        if inside_shape(boxes.box_kind[k], X, half, obj_points[index], tol):
            count += 1
    out_count[b, k] = count


@wp.func
def _project_radius(R: wp.mat33, half: wp.vec3, axis: wp.vec3):
    return (
        half[0] * wp.abs(wp.dot(wp.vec3(R[0, 0], R[1, 0], R[2, 0]), axis))
        + half[1] * wp.abs(wp.dot(wp.vec3(R[0, 1], R[1, 1], R[2, 1]), axis))
        + half[2] * wp.abs(wp.dot(wp.vec3(R[0, 2], R[1, 2], R[2, 2]), axis))
    )


@wp.func
def boxes_overlap(Xa: wp.transform, ha: wp.vec3, Xb: wp.transform, hb: wp.vec3, tol: float):
    """Separating-axis test of two oriented boxes, each shrunk by ``tol``: True when they intersect."""
    Ra = wp.quat_to_matrix(wp.transform_get_rotation(Xa))
    Rb = wp.quat_to_matrix(wp.transform_get_rotation(Xb))
    ha = wp.vec3(wp.max(ha[0] - tol, 0.0), wp.max(ha[1] - tol, 0.0), wp.max(ha[2] - tol, 0.0))
    hb = wp.vec3(wp.max(hb[0] - tol, 0.0), wp.max(hb[1] - tol, 0.0), wp.max(hb[2] - tol, 0.0))
    d = wp.transform_get_translation(Xb) - wp.transform_get_translation(Xa)
    separated = False
    for i in range(3):
        ai = wp.vec3(Ra[0, i], Ra[1, i], Ra[2, i])
        bi = wp.vec3(Rb[0, i], Rb[1, i], Rb[2, i])
        if wp.abs(wp.dot(d, ai)) > _project_radius(Ra, ha, ai) + _project_radius(Rb, hb, ai):
            separated = True
        if wp.abs(wp.dot(d, bi)) > _project_radius(Ra, ha, bi) + _project_radius(Rb, hb, bi):
            separated = True
        for j in range(3):
            bj = wp.vec3(Rb[0, j], Rb[1, j], Rb[2, j])
            axis = wp.cross(ai, bj)
            n = wp.length(axis)
            if n > 1.0e-6:
                axis = axis / n
                if wp.abs(wp.dot(d, axis)) > _project_radius(Ra, ha, axis) + _project_radius(Rb, hb, axis):
                    separated = True
    return not separated


@wp.kernel(enable_backward=False)
def self_collision_kernel(
    boxes: HandBoxes,
    body_X: wp.array2d(dtype=wp.transform),  # (B, NB)
    tol: float,  # box shrink [m]
    # outputs
    out_count: wp.array(dtype=int),  # (B,) accumulated number of overlapping pairs
):
    b, k = wp.tid()
    ia = boxes.pair_a[k]
    ib = boxes.pair_b[k]
    Xa = body_X[b, boxes.box_body[ia]] * boxes.box_X[ia]
    Xb = body_X[b, boxes.box_body[ib]] * boxes.box_X[ib]
    if boxes_overlap(Xa, boxes.box_half[ia], Xb, boxes.box_half[ib], tol):
        wp.atomic_add(out_count, b, 1)


@wp.kernel(enable_backward=False)
def surface_contact_kernel(
    hand: HandData,
    hand_points: wp.array2d(dtype=wp.vec3),  # (B, P)
    obj_points: wp.array(dtype=wp.vec3),  # (N,)
    obj_normals: wp.array(dtype=wp.vec3),  # (N,)
    nn_index: wp.array2d(dtype=int),  # (B, P)
    contact_tol: float,  # hand point within this of the surface is in contact [m]
    lateral_tol: float,  # largest offset along the surface from the matched object point still trusted [m]
    penetration_tol: float,  # hand point deeper than this below the surface collides [m]
    # outputs
    out_link_contact: wp.array2d(dtype=int),  # (B, L) 1 where the link touches the object
    out_penetrating: wp.array(dtype=int),  # (B,) accumulated number of penetrating hand points
    out_depth: wp.array(dtype=float),  # (B,) deepest penetration estimate [m] (max over points)
):
    b, p = wp.tid()
    i = nn_index[b, p]
    if i < 0:
        return
    v = hand_points[b, p] - obj_points[i]
    s = wp.dot(v, obj_normals[i])
    lateral = wp.sqrt(wp.max(wp.dot(v, v) - s * s, 0.0))
    if lateral < lateral_tol and wp.abs(s) < contact_tol:
        out_link_contact[b, hand.point_link[p]] = 1
    if s < 0.0 and lateral < 2.0 * lateral_tol + contact_tol:
        wp.atomic_max(out_depth, b, -s)
        if -s > penetration_tol:
            wp.atomic_add(out_penetrating, b, 1)
