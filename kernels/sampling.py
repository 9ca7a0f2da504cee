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
