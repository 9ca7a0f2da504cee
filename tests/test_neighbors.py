"""Nearest neighbours (voxel seed + hash grid) against brute force, including queries beyond reach."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
import warp as wp
from conftest import DEVICES

from warpgrasp.kernels import neighbors as kn
from warpgrasp.object import ObjectCloud
from warpgrasp.stages import ObjectData


def _query(odata, q, device):
    B = 1
    queries = wp.array(q[None].astype(np.float32), dtype=wp.vec3, device=device)
    idx = wp.zeros((B, len(q)), dtype=int, device=device)
    dist = wp.zeros((B, len(q)), dtype=float, device=device)
    wp.launch(kn.nearest_neighbor_kernel, (B, len(q)), device=device,
              inputs=[odata.nn_grid.id, odata.field, odata.points, queries, wp.ones(B, dtype=int, device=device),
                      wp.ones((1, len(q)), dtype=int, device=device)],
              outputs=[idx, dist])
    return idx.numpy()[0], dist.numpy()[0]


@pytest.mark.parametrize("device", DEVICES)
def test_nearest_neighbour_matches_brute_force(device):
    rng = np.random.default_rng(0)
    obj = ObjectCloud.from_mesh(trimesh.creation.capsule(height=0.08, radius=0.03), num_points=3000, seed=1)
    r_max = 0.2
    odata = ObjectData(obj, device, r_max=r_max)
    # queries from on the surface out to beyond r_max, and far outside the seed field
    dirs = rng.normal(size=(4000, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    radii = np.concatenate([rng.uniform(0.0, 0.06, 3000), rng.uniform(0.06, 0.5, 1000)])
    q = (dirs * radii[:, None]).astype(np.float32)
    q[:10] = obj.points[:10]  # exactly on object points
    idx, dist = _query(odata, q, device)
    d_all = np.linalg.norm(q[:, None, :] - obj.points[None], axis=2)
    true_d = d_all.min(1)
    exact = true_d <= 0.01  # ObjectData default r_exact
    # exact region: the distance is the true nearest distance (index may differ only on exact ties)
    assert exact.sum() > 500
    np.testing.assert_allclose(dist[exact], true_d[exact], atol=1e-6)
    assert (idx[exact] >= 0).all()
    np.testing.assert_allclose(d_all[exact, idx[exact]], true_d[exact], atol=1e-6)
    # far region: a real point, never nearer than the truth, within a voxel diagonal of it
    far = (idx >= 0) & ~exact
    assert (dist[far] >= true_d[far] - 1e-6).all()
    assert (dist[far] <= true_d[far] + np.sqrt(3) * odata.voxel + 1e-6).all()
    # nothing within reach: index -1 and distance r_max, never a bogus match
    beyond = true_d > r_max + np.sqrt(3) * odata.voxel
    assert beyond.sum() > 50
    assert (idx[beyond] == -1).all()
    np.testing.assert_allclose(dist[beyond], r_max)


def test_point_mask_skips_points():
    """A (1, P) mask applies to every hypothesis, a (B, P) one row by row; skipped entries keep their value."""
    obj = ObjectCloud.from_mesh(trimesh.creation.box(extents=(0.05, 0.05, 0.05)), num_points=500)
    odata = ObjectData(obj, "cpu")
    q = wp.array(np.repeat(obj.points[None, :6] + 0.002, 2, axis=0), dtype=wp.vec3, device="cpu")
    for m in (np.array([[1, 0, 1, 0, 1, 0]]), np.array([[1, 0, 1, 0, 1, 0], [0, 1, 1, 0, 0, 1]])):
        idx = wp.full((2, 6), -7, dtype=int, device="cpu")
        dist = wp.zeros((2, 6), dtype=float, device="cpu")
        mask = wp.array(m.astype(np.int32), dtype=int, device="cpu")
        wp.launch(kn.nearest_neighbor_kernel, (2, 6), device="cpu",
                  inputs=[odata.nn_grid.id, odata.field, odata.points, q, wp.ones(2, dtype=int, device="cpu"), mask],
                  outputs=[idx, dist])
        got, want = idx.numpy(), np.broadcast_to(m, (2, 6)).astype(bool)
        assert (got[~want] == -7).all() and (got[want] >= 0).all()


@pytest.mark.parametrize("device", DEVICES)
def test_query_outside_the_field_is_unmatched(device):
    obj = ObjectCloud.from_mesh(trimesh.creation.box(extents=(0.05, 0.05, 0.05)), num_points=500)
    odata = ObjectData(obj, device, r_max=0.1)
    idx, dist = _query(odata, np.array([[5.0, 0, 0], [0, -3.0, 0], [np.nan, 0, 0]], np.float32), device)
    assert (idx == -1).all()


@pytest.mark.parametrize("device", DEVICES)
def test_device_farthest_point_sampling_equals_numpy(device):
    from warpgrasp.stages import farthest_point_sample_device

    obj = ObjectCloud.from_mesh(trimesh.creation.annulus(r_min=0.02, r_max=0.05, height=0.03), num_points=1500, seed=2)
    odata = ObjectData(obj, device, r_max=0.1)
    mask = obj.points[:, 0] > -0.01
    for m in (None, mask):
        ref = obj.farthest_point_sample(200, mask=m, seed=5)
        got = farthest_point_sample_device(obj, odata, 200, mask=m, seed=5, block_dim=1 if device == "cpu" else 256)
        np.testing.assert_array_equal(got, ref)
