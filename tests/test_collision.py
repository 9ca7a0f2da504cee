"""The shape-containment test (kernels.contact) and the self-collision SAT against references."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
import warp as wp
from conftest import DEVICES

from warpgrasp import transforms as tf
from warpgrasp.collision_host import boxes_overlap_many, boxes_overlap_np
from warpgrasp.kernels import collision as kc
from warpgrasp.kernels import contact as kt
from warpgrasp.object import ObjectCloud
from warpgrasp.stages import ObjectData


def _random_box(rng):
    q = rng.normal(size=4)
    T = tf.pose_to_matrix(np.concatenate([rng.uniform(-0.05, 0.05, 3), q / np.linalg.norm(q)]))
    return T, rng.uniform(0.005, 0.04, 3)


def _sphere_cloud(device):
    """A 5 cm sphere as a 4,000-point cloud and its device data."""
    obj = ObjectCloud.from_mesh(trimesh.creation.icosphere(subdivisions=3, radius=0.05), num_points=4000)
    return obj, ObjectData(obj, device, r_max=0.1)


def _count_inside(device, odata, frames, halves, kinds, tol):
    """shape_gap_kernel on one pose: object points inside each shape (K,) of one body at the origin."""
    K = len(frames)
    hb = kc.HandBoxes()
    hb.box_body = wp.array(np.zeros(K, np.int32), dtype=int, device=device)
    hb.box_X = wp.array(np.stack([tf.matrix_to_transform7(T) for T in frames]), dtype=wp.transform, device=device)
    hb.box_half = wp.array(np.stack(halves).astype(np.float32), dtype=wp.vec3, device=device)
    hb.box_kind = wp.array(np.asarray(kinds, np.int32), dtype=int, device=device)
    hb.hull_planes = wp.zeros(1, dtype=wp.vec4, device=device)
    hb.hull_start = wp.zeros(K + 1, dtype=int, device=device)
    hb.pair_a = wp.zeros(0, dtype=int, device=device)
    hb.pair_b = wp.zeros(0, dtype=int, device=device)
    body_X = wp.array(np.array([[[0, 0, 0, 0, 0, 0, 1.0]]], np.float32), dtype=wp.transform, device=device)
    out = wp.zeros((1, K), dtype=int, device=device)
    wp.launch(kt.shape_gap_kernel, (1, K), inputs=[hb, body_X, odata.grid.id, odata.points, 0.0, tol,
                                                     wp.ones(1, dtype=int, device=device),
                                                     wp.ones((1, K), dtype=int, device=device)],
              outputs=[wp.zeros((1, K), dtype=float, device=device), wp.zeros((1, K), dtype=int, device=device), out],
              device=device)
    return out.numpy()[0]


@pytest.mark.parametrize("device", DEVICES)
def test_box_containment_matches_trimesh(device):
    rng = np.random.default_rng(0)
    obj, odata = _sphere_cloud(device)
    K, tol = 12, 0.002
    boxes = [_random_box(rng) for _ in range(K)]
    got = _count_inside(device, odata, [T for T, _ in boxes], [h for _, h in boxes], np.zeros(K, np.int32), tol)
    for k, (T, h) in enumerate(boxes):
        shrunk = trimesh.creation.box(extents=2 * (h - tol), transform=T) if (h > tol).all() else None
        ref = int(shrunk.contains(obj.points).sum()) if shrunk is not None else 0
        assert got[k] == ref, (k, got[k], ref)
    assert got.sum() > 0, "no box touched the object: the test proves nothing"


@pytest.mark.parametrize("device", DEVICES)
def test_cylinder_and_sphere_containment_match_trimesh(device):
    """Kinds 1 and 2 count the object points inside the exact (shrunk) cylinder / sphere, not its box."""
    rng = np.random.default_rng(3)
    obj, odata = _sphere_cloud(device)
    K, tol = 12, 0.002
    boxes = [_random_box(rng) for _ in range(K)]
    kinds = np.array([1 + k % 2 for k in range(K)], np.int32)
    halves = []
    for (_, h), kind in zip(boxes, kinds, strict=True):
        r = max(h[0], 0.01)
        halves.append(np.array([r, r, h[2]]) if kind == 1 else np.array([r, r, r]))
    got = _count_inside(device, odata, [T for T, _ in boxes], halves, kinds, tol)
    in_box = 0
    for k, ((T, _), kind, h) in enumerate(zip(boxes, kinds, halves, strict=True)):
        if kind == 1:
            shape = trimesh.creation.cylinder(radius=h[0] - tol, height=2 * (h[2] - tol), sections=256, transform=T)
        else:
            shape = trimesh.creation.icosphere(subdivisions=5, radius=h[0] - tol).apply_transform(T)
        ref = shape.contains(obj.points)
        local = (obj.points - T[:3, 3]) @ T[:3, :3]
        in_box += int((np.abs(local) < h - tol).all(axis=1).sum())
        # the tessellated reference is inscribed: allow the few points within its chord error
        assert abs(int(got[k]) - int(ref.sum())) <= max(2, ref.sum() // 50), (k, kind, got[k], ref.sum())
    assert got.sum() > 20, "no shape touched the object: the test proves nothing"
    assert got.sum() < in_box, "cylinders/spheres counted like their boxes"


@pytest.mark.parametrize("device", DEVICES)
def test_self_collision_sat_matches_numpy_and_sampling(device):
    rng = np.random.default_rng(1)
    n = 300
    A = [_random_box(rng) for _ in range(n)]
    Bx = [_random_box(rng) for _ in range(n)]
    hb = kc.HandBoxes()
    hb.box_body = wp.array(np.arange(2 * n, dtype=np.int32) % 2, dtype=int, device=device)
    hb.box_X = wp.array(np.stack([tf.matrix_to_transform7(T) for T, _ in A + Bx]), dtype=wp.transform, device=device)
    hb.box_half = wp.array(np.stack([h for _, h in A + Bx]).astype(np.float32), dtype=wp.vec3, device=device)
    hb.box_kind = wp.zeros(2 * n, dtype=int, device=device)
    hb.hull_planes = wp.zeros(1, dtype=wp.vec4, device=device)
    hb.hull_start = wp.zeros(2 * n + 1, dtype=int, device=device)
    hb.pair_a = wp.array(np.arange(n, dtype=np.int32), dtype=int, device=device)
    hb.pair_b = wp.array(np.arange(n, 2 * n, dtype=np.int32), dtype=int, device=device)
    hb.box_body = wp.zeros(2 * n, dtype=int, device=device)
    body_X = wp.array(np.array([[[0, 0, 0, 0, 0, 0, 1.0]]], np.float32), dtype=wp.transform, device=device)
    got = np.zeros(n, int)
    for k in range(n):  # one pair per launch so each result is read on its own
        hb_k = kc.HandBoxes()
        hb_k.box_body, hb_k.box_X, hb_k.box_half, hb_k.box_kind = hb.box_body, hb.box_X, hb.box_half, hb.box_kind
        hb_k.hull_planes, hb_k.hull_start = hb.hull_planes, hb.hull_start
        hb_k.pair_a = wp.array([k], dtype=int, device=device)
        hb_k.pair_b = wp.array([n + k], dtype=int, device=device)
        out = wp.zeros(1, dtype=int, device=device)
        wp.launch(kc.self_collision_kernel, (1, 1), inputs=[hb_k, body_X, 0.0], outputs=[out], device=device)
        got[k] = out.numpy()[0]
    ref = np.array([boxes_overlap_np(A[k][0], A[k][1], Bx[k][0], Bx[k][1]) for k in range(n)])
    assert 20 < ref.sum() < n - 20
    np.testing.assert_array_equal(got.astype(bool), ref)
    # independent check of the NumPy SAT: dense samples of box A inside box B means overlap
    for k in range(0, n, 10):
        (Ta, ha), (Tb, hb_) = A[k], Bx[k]
        s = rng.uniform(-1, 1, (20000, 3)) * ha
        pts = s @ Ta[:3, :3].T + Ta[:3, 3]
        local = (pts - Tb[:3, 3]) @ Tb[:3, :3]
        if np.all(np.abs(local) < hb_, axis=1).any():
            assert ref[k], k


def test_all_pairs_sat_gives_the_pair_by_pair_answer():
    """boxes_overlap_many (the hand set-up's self-collision pair search) answers like boxes_overlap_np on
    random pairs, on boxes that exactly touch face to face (margins of zero, decided pair by pair) and on
    boxes with parallel edges (cross products of zero length), with and without a shrink."""
    rng = np.random.default_rng(3)
    A = [_random_box(rng) for _ in range(300)]
    B = [_random_box(rng) for _ in range(300)]
    for k in range(40):  # axis-aligned boxes side by side along x: touching (k even) or 1e-12 apart
        h = rng.uniform(0.005, 0.03, 3)
        Ta, Tb = np.eye(4), np.eye(4)
        Tb[0, 3] = 2 * h[0] + (0.0 if k % 2 == 0 else 1e-12)
        A.append((Ta, h))
        B.append((Tb, h))
    for _ in range(40):  # the same rotation for both: every edge pair parallel
        T, h = _random_box(rng)
        T2 = T.copy()
        T2[:3, 3] += T[:3, 0] * rng.uniform(0.0, 0.1)
        A.append((T, h))
        B.append((T2, rng.uniform(0.005, 0.04, 3)))
    Ta, ha = np.stack([T for T, _ in A]), np.stack([h for _, h in A])
    Tb, hb = np.stack([T for T, _ in B]), np.stack([h for _, h in B])
    for tol in (0.0, 0.002):
        ref = np.array([boxes_overlap_np(Ta[k], ha[k], Tb[k], hb[k], tol) for k in range(len(A))])
        got = boxes_overlap_many(Ta, ha, Tb, hb, tol)
        assert got.dtype == bool and 50 < ref.sum() < len(A) - 50
        np.testing.assert_array_equal(got, ref)
    none = boxes_overlap_many(np.zeros((0, 4, 4)), np.zeros((0, 3)), np.zeros((0, 4, 4)), np.zeros((0, 3)))
    assert none.shape == (0,)
