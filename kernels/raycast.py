"""Visibility of hand surface samples from a point light (the palmar-side map, paper Sec. IV-D)."""

import warp as wp


@wp.kernel(enable_backward=False)
def visible_from_kernel(
    mesh: wp.uint64,  # all link meshes of the posed hand, merged
    light: wp.vec3,  # light source [m]
    points: wp.array[wp.vec3],  # (P,) surface samples of the posed hand [m]
    tol: float,  # slack on the hit distance [m]
    # outputs
    out_visible: wp.array[int],  # (P,) 1 when the ray light -> sample first hits the hand at the sample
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


@wp.kernel(enable_backward=False)
def visible_count_kernel(
    mesh: wp.uint64,  # occluding link meshes of the posed hand, merged
    lights: wp.array[wp.vec3],  # (NL,) light sources [m]
    points: wp.array[wp.vec3],  # (P,) surface samples of the posed hand [m]
    normals: wp.array[wp.vec3],  # (P,) their outward normals
    tol: float,  # slack on the hit distance [m]
    min_cos: float,  # a light faces a sample when the cosine between its normal and the light exceeds this
    # outputs
    out_seen: wp.array[int],  # (P,) lights whose ray first hits the hand at the sample, accumulated
    out_facing: wp.array[int],  # (P,) of those, lights in front of the sample's normal (cos > min_cos)
    out_behind: wp.array[int],  # (P,) of those, lights behind it (cos < -min_cos)
):
    k, p = wp.tid()
    light = lights[k]
    d = points[p] - light
    dist = wp.length(d)
    if dist < 1.0e-9:
        return
    query = wp.mesh_query_ray(mesh, light, d / dist, dist + 1.0)
    if not query.result or query.t >= dist - tol:
        wp.atomic_add(out_seen, p, 1)
        c = -wp.dot(normals[p], d) / dist
        if c > min_cos:
            wp.atomic_add(out_facing, p, 1)
        if c < -min_cos:
            wp.atomic_add(out_behind, p, 1)


@wp.kernel(enable_backward=False)
def enclosure_kernel(
    mesh: wp.uint64,  # link meshes of the posed hand, merged
    origins: wp.array[wp.vec3],  # (C,) candidate light positions [m]
    directions: wp.array[wp.vec3],  # (D,) unit ray directions
    max_dist: float,  # rays longer than this escape [m]
    # outputs
    out_hits: wp.array[int],  # (C,) rays that hit the hand, accumulated
):
    c, k = wp.tid()
    query = wp.mesh_query_ray(mesh, origins[c], directions[k], max_dist)
    if query.result:
        wp.atomic_add(out_hits, c, 1)


@wp.kernel(enable_backward=False)
def ray_hit_kernel(
    mesh: wp.uint64,  # link meshes of the posed hand, merged
    origins: wp.array[wp.vec3],  # (P,) ray origins [m]
    direction: wp.vec3,  # unit direction shared by every ray
    max_dist: float,  # rays longer than this escape [m]
    # outputs
    out_hit: wp.array[int],  # (P,) 1 when the ray hits the hand
):
    p = wp.tid()
    query = wp.mesh_query_ray(mesh, origins[p], direction, max_dist)
    out_hit[p] = int(query.result)
