"""Free approaches for start poses among obstacles (host code in ``warpgrasp.freespace``, used by the sampling stage).

A start aims the open hand at surface point p along -n from ``d_gripper`` away; the hand then comes in along the
approach line. The approach is *free* when the corridor it sweeps, a cylinder of radius ``radius`` around the
line from ``p + lift n`` (just off the surface) to ``p + reach n`` (behind the open hand), holds no obstacle point,
its start ``p + lift n`` is not behind the surface of the obstacle point nearest to it within ``radius`` (where the
object rests on a table of points, a start under the object aims from below the table: the corridor then misses
the table's points, but its start lies behind them), and it lies on the free side of the support plane (a table):
its lowest point, an end cap's rim, stays above it.
"""

import warp as wp


@wp.kernel(enable_backward=False)
def free_approach_kernel(
    points: wp.array[wp.vec3],  # (S,) candidate start points on the object [m]
    normals: wp.array[wp.vec3],  # (S,) their outward unit normals
    grid: wp.uint64,  # hash grid of the obstacle points
    obstacles: wp.array[wp.vec3],  # (N,) obstacle points [m]
    obstacle_normals: wp.array[wp.vec3],  # (N,) their outward normals
    lift: float,  # the corridor starts this far off the surface [m]
    reach: float,  # ... and ends this far out along the normal [m]
    radius: float,  # corridor radius [m]
    plane_point: wp.vec3,  # a point of the support plane [m]
    plane_normal: wp.vec3,  # its unit normal, towards the free side; zero vector: no plane
    # outputs
    free: wp.array[int],  # (S,) 1: no obstacle point in the corridor and the corridor above the plane
):
    s = wp.tid()
    p = points[s]
    n = wp.normalize(normals[s])
    a = p + lift * n
    b = p + reach * n
    ok = int(1)
    if wp.length(plane_normal) > 0.0:
        # lowest point of a cylinder (axis a-b, radius r) along the plane normal: an end cap's rim
        sin = wp.sqrt(wp.max(1.0 - wp.dot(n, plane_normal) * wp.dot(n, plane_normal), 0.0))
        low = wp.min(wp.dot(a - plane_point, plane_normal), wp.dot(b - plane_point, plane_normal)) - radius * sin
        if low < 0.0:
            ok = 0
    if ok == 1 and obstacles.shape[0] > 0:
        length = reach - lift
        mid = 0.5 * (a + b)
        query = wp.hash_grid_query(grid, mid, 0.5 * length + radius)
        index = int(0)
        nearest = float(radius)
        behind = int(0)
        while wp.hash_grid_query_next(query, index):
            v = obstacles[index] - a
            t = wp.dot(v, n)
            if t >= 0.0 and t <= length and wp.length(v - t * n) < radius:
                ok = 0
            if wp.length(v) < nearest:  # the nearest obstacle point to the corridor's start, and its side
                nearest = wp.length(v)
                behind = wp.where(wp.dot(v, obstacle_normals[index]) > 0.0, 1, 0)
        if behind == 1:
            ok = 0
    free[s] = ok
