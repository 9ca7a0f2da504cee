"""Nearest object point for every hand point: a voxel seed refined exactly on a ``wp.HashGrid``.

A coarse voxel field over the object's padded bounding box stores, per voxel, the object point nearest to
the voxel centre (built once per object). A query starts from its voxel's point ``i0`` at distance ``d0``:

* ``d0 <= r_exact``: a hash-grid radius query of radius ``d0`` around the query returns every point that
  could be nearer, so the answer is the exact nearest neighbour;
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
    seed: wp.array3d(dtype=int)  # (NX, NY, NZ) object point nearest to each voxel centre
    r_exact: float  # seeds closer than this are refined exactly [m]
    r_max: float  # farthest match [m]


@wp.func
def nearest_point(grid: wp.uint64, field: NeighborField, points: wp.array(dtype=wp.vec3), x: wp.vec3):
    """Nearest point of ``points`` to ``x`` -> (index or -1, distance [m]); exact within ``r_exact``."""
    rel = (x - field.origin) / field.voxel
    ix = int(wp.floor(rel[0]))
    iy = int(wp.floor(rel[1]))
    iz = int(wp.floor(rel[2]))
    if ix < 0 or iy < 0 or iz < 0 or ix >= field.seed.shape[0] or iy >= field.seed.shape[1] or iz >= field.seed.shape[2]:
        return int(-1), field.r_max
    best = field.seed[ix, iy, iz]
    best_d2 = wp.length_sq(points[best] - x)
    d0 = wp.sqrt(best_d2)
    if d0 > field.r_max:
        return int(-1), field.r_max
    if d0 <= field.r_exact:
        query = wp.hash_grid_query(grid, x, d0 * 1.0001 + 1.0e-7)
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
    obj_points: wp.array(dtype=wp.vec3),  # (N,) object cloud [m]
    queries: wp.array2d(dtype=wp.vec3),  # (B, P) hand points [m]
    active: wp.array(dtype=int),  # (B,) 0 = skip this start
    # outputs
    out_index: wp.array2d(dtype=int),  # (B, P) nearest object point, -1 if none
    out_dist: wp.array2d(dtype=float),  # (B, P) its distance [m] (r_max if none)
):
    b, p = wp.tid()
    if active[b] == 0:
        return
    i, d = nearest_point(grid, field, obj_points, queries[b, p])
    out_index[b, p] = i
    out_dist[b, p] = d
