"""Visibility of hand surface samples from a point light (the palmar-side map, paper Sec. IV-D)."""

import warp as wp


@wp.kernel(enable_backward=False)
def visible_from_kernel(
    mesh: wp.uint64,  # all link meshes of the posed hand, merged
    light: wp.vec3,  # light source [m]
    points: wp.array(dtype=wp.vec3),  # (P,) surface samples of the posed hand [m]
    tol: float,  # slack on the hit distance [m]
    # outputs
    out_visible: wp.array(dtype=int),  # (P,) 1 when the ray light -> sample first hits the hand at the sample
):
    p = wp.tid()
    d = points[p] - light
    dist = wp.length(d)
    out_visible[p] = 0
    if dist < 1.0e-9:
        return
    query = wp.mesh_query_ray(mesh, light, d / dist, dist + 1.0)
    if not query.result or query.t >= dist - tol:
        out_visible[p] = 1
