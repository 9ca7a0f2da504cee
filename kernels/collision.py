"""The hand's collision shapes (paper Sec. IV-B box test, with exact shapes) and the self-collision test.

Each geometry element of a link is bounded by an oriented box, which holds the element's exact shape: a URDF
box, cylinder or sphere, or a mesh element's convex hull. The containment test against the object (object
points inside a shape shrunk by a tolerance) lives in ``kernels.contact.shape_gap_kernel``, beside the gaps
it shares its query with; here two non-adjacent link boxes overlapping (separating-axis test) is a
self-collision. None of this is differentiated.
"""

import warp as wp


@wp.struct
class HandBoxes:
    """Oriented bounding boxes of the links with geometry, and the box pairs tested for self-collision."""

    box_body: wp.array[int]  # (K,) body carrying the box
    box_X: wp.array[wp.transform]  # (K,) box frame in the body frame
    box_half: wp.array[wp.vec3]  # (K,) half extents [m]
    box_kind: wp.array[int]  # (K,) shape inside the box: 0 box, 1 z-axis cylinder, 2 sphere, 3 hull
    hull_planes: wp.array[wp.vec4]  # (M,) convex hull planes (n, d), n . x + d <= 0 inside, box frame
    hull_start: wp.array[int]  # (K + 1,) CSR offsets of each shape's planes (none unless a hull)
    pair_a: wp.array[int]  # (NP,) first box of each tested pair
    pair_b: wp.array[int]  # (NP,) second box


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
    body_X: wp.array2d[wp.transform],  # (B, NB)
    tol: float,  # box shrink [m]
    # outputs
    out_count: wp.array[int],  # (B,) accumulated number of overlapping pairs
):
    b, k = wp.tid()
    ia = boxes.pair_a[k]
    ib = boxes.pair_b[k]
    Xa = body_X[b, boxes.box_body[ia]] * boxes.box_X[ia]
    Xb = body_X[b, boxes.box_body[ib]] * boxes.box_X[ib]
    if boxes_overlap(Xa, boxes.box_half[ia], Xb, boxes.box_half[ib], tol):
        wp.atomic_add(out_count, b, 1)
