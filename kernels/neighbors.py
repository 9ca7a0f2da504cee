"""Nearest object point for every hand point: a voxel seed refined exactly on a ``wp.HashGrid``.

A coarse voxel field over the object's box padded by ``r_max`` stores, per voxel, the object point nearest to
the voxel centre (built once per object). A query starts from its voxel's point ``i0`` at distance ``d0``:

* ``d0 <= r_exact`` (the exact radius plus the coarse voxel diagonal): a hash-grid radius query returns every
  point that could be nearer, so the answer is the exact nearest neighbour. A second, fine field (voxels about
  the point spacing) over the object's box plus the exact band gives a nearer seed near the object, and its
  distance is then the query's radius: the same answer from far fewer candidates;
* ``r_exact < d0 <= r_max``: the voxel seed is returned; its distance exceeds the true one by at most the
  voxel diagonal (these far points only steer the approach);
* outside the field or ``d0 > r_max``: no neighbour (index -1, distance ``r_max``).
"""

import warp as wp


@wp.struct
class NeighborField:
    """Voxel seeds for nearest-neighbour queries (see the module docstring)."""

    origin: wp.vec3  # corner of voxel (0, 0, 0) [m]
    voxel: float  # voxel edge [m]
    seed: wp.array3d[int]  # (NX, NY, NZ) object point nearest to each voxel centre
    r_exact: float  # seeds closer than this are refined exactly [m]
    r_max: float  # farthest match [m]
    fine_origin: wp.vec3  # corner of the fine field over the object's box (plus a margin) [m]
    fine_voxel: float  # its voxel edge [m]
    fine_seed: wp.array3d[int]  # (FX, FY, FZ) object point nearest to each fine voxel centre


@wp.func
def voxel_seed(origin: wp.vec3, voxel: float, seed: wp.array3d[int], x: wp.vec3):
    """The seed of the voxel holding ``x`` in a field with corner ``origin`` and edge ``voxel``; -1 outside."""
    rel = (x - origin) / voxel
    ix = int(wp.floor(rel[0]))
    iy = int(wp.floor(rel[1]))
    iz = int(wp.floor(rel[2]))
    if ix < 0 or iy < 0 or iz < 0 or ix >= seed.shape[0] or iy >= seed.shape[1] or iz >= seed.shape[2]:
        return int(-1)
    return seed[ix, iy, iz]


@wp.func
def nearest_point(grid: wp.uint64, field: NeighborField, points: wp.array[wp.vec3], x: wp.vec3):
    """Nearest point of ``points`` to ``x`` -> (index or -1, distance [m]); exact within ``r_exact``."""
    best = voxel_seed(field.origin, field.voxel, field.seed, x)
    if best < 0:
        return int(-1), field.r_max
    best_d2 = wp.length_sq(points[best] - x)
    d0 = wp.sqrt(best_d2)
    if d0 > field.r_max:
        return int(-1), field.r_max
    if d0 > field.r_exact:
        return best, d0  # the coarse seed (within the coarse voxel diagonal of the truth)
    # exact: a radius query around x; a nearer fine seed (where x lies in the fine field) shrinks its radius
    r = d0
    fine = voxel_seed(field.fine_origin, field.fine_voxel, field.fine_seed, x)
    if fine >= 0:
        fd2 = wp.length_sq(points[fine] - x)
        if fd2 < best_d2:
            best_d2 = fd2
            best = fine
            r = wp.sqrt(fd2)
    query = wp.hash_grid_query(grid, x, r * 1.0001 + 1.0e-7)
    index = int(0)
    while wp.hash_grid_query_next(query, index):
        d2 = wp.length_sq(points[index] - x)
        if d2 < best_d2:
            best_d2 = d2
            best = index
    return best, wp.sqrt(best_d2)


@wp.kernel(enable_backward=False)
def nearest_neighbor_kernel(
    grid: wp.uint64,
    field: NeighborField,
    obj_points: wp.array[wp.vec3],  # (N,) object cloud [m]
    queries: wp.array2d[wp.vec3],  # (B, P) hand points [m]
    active: wp.array[int],  # (B,) 0 = skip this start
    point_mask: wp.array2d[int],  # (1 or B, P) 0 = skip this hand point (it kept its last match); one row: all b
    # outputs
    out_index: wp.array2d[int],  # (B, P) nearest object point, -1 if none
    out_dist: wp.array2d[float],  # (B, P) its distance [m] (r_max if none)
):
    b, p = wp.tid()
    if active[b] == 0 or point_mask[wp.min(b, point_mask.shape[0] - 1), p] == 0:
        return
    i, d = nearest_point(grid, field, obj_points, queries[b, p])
    out_index[b, p] = i
    out_dist[b, p] = d
