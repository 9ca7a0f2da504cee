"""Farthest point sampling on the device: one thread block walks the k selections, the block's threads
share the candidate points and reduce the farthest one with tile argmax (no host round trip per sample)."""

import warp as wp


@wp.kernel(enable_backward=False)
def farthest_point_kernel(
    points: wp.array[wp.vec3],  # (N,) cloud [m]
    candidates: wp.array[int],  # (M,) indices of the points that may be chosen
    first: int,  # position in ``candidates`` of the first sample
    k: int,  # samples to draw
    dist: wp.array[float],  # (M,) scratch: squared distance to the nearest sample so far
    # outputs
    out_index: wp.array[int],  # (k,) positions in ``candidates``, in selection order
):
    _block, lane = wp.tid()
    stride = wp.block_dim()
    m = candidates.shape[0]
    i = lane
    while i < m:
        dist[i] = 1.0e30
        i += stride
    last = first
    for s in range(k):
        if lane == 0:
            out_index[s] = last
        p = points[candidates[last]]
        best = float(-1.0)
        best_i = int(-1)
        i = lane
        while i < m:
            d = wp.min(dist[i], wp.length_sq(points[candidates[i]] - p))
            if i == last:
                d = -1.0  # never chosen twice, even among duplicate points
            dist[i] = d
            if d > best:
                best = d
                best_i = i
            i += stride
        winner = wp.tile_argmax(wp.tile(best))[0]  # lane holding the farthest candidate
        pick = best_i
        if lane != winner:
            pick = -1
        last = wp.tile_max(wp.tile(pick))[0]


@wp.kernel(enable_backward=False)
def cross_section_kernel(
    points: wp.array[wp.vec3],  # (N,) object cloud [m]
    start: wp.array[wp.vec3],  # (S,) start points [m]
    normal: wp.array[wp.vec3],  # (S,) unit outward normals at them
    axis: wp.array2d[wp.vec3],  # (S, K) unit grasp axis of each roll hypothesis
    depth: float,  # how far below the start point the fingertips reach [m]
    half: float,  # half width of the band about the plane of the normal and the axis [m]
    reach: float,  # only points this close to the start point count [m]
    # outputs
    out_lo: wp.array2d[float],  # (S, K) lowest coordinate along the axis [m]
    out_hi: wp.array2d[float],  # (S, K) highest [m]
    out_count: wp.array2d[int],  # (S, K) points in the band
):
    """The object's extent along each hypothesis' grasp axis, of the points within ``reach`` of its start point,
    between 5 mm above and ``depth`` below it along the normal, and within ``half`` of the plane of the normal
    and the axis (``Sampling.cross_sections``; the host loop ``cross_sections_reference`` is the reference)."""
    s, k = wp.tid()
    p = start[s]
    n = normal[s]
    u = axis[s, k]
    side = wp.cross(n, u)
    lo = float(1.0e9)
    hi = float(-1.0e9)
    count = int(0)
    for i in range(points.shape[0]):
        x = points[i] - p
        below = -wp.dot(x, n)
        if wp.length_sq(x) <= reach * reach and below >= -0.005 and below <= depth and wp.abs(wp.dot(x, side)) <= half:
            a = wp.dot(x, u)
            lo = wp.min(lo, a)
            hi = wp.max(hi, a)
            count += 1
    out_lo[s, k] = lo
    out_hi[s, k] = hi
    out_count[s, k] = count
