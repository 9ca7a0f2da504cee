"""Pose refinement: Planner.refine (NumPy, GraspSet) and Planner.refine_arrays (taped unroll, FD-checked)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh
import warp as wp
from conftest import DEVICES

from warpgrasp.assets import ASSETS_DIR
from warpgrasp.object import ObjectCloud
from warpgrasp.planner import Planner, PlannerConfig
from warpgrasp.refine import energy_arrays
from warpgrasp.stages import Measure


@pytest.fixture(scope="module")
def can():
    return ObjectCloud.from_file(ASSETS_DIR / "objects" / "can.obj", num_points=2048, seed=0)


@pytest.fixture(scope="module")
def sphere():
    return ObjectCloud.from_mesh(trimesh.creation.icosphere(subdivisions=3, radius=0.04), num_points=1024, seed=0)


def coarse_grasps(planner, obj, n: int, seed: int = 0, inward: float = 0.3):
    """(n, 7), (n, J) grasps like a network's coarse guesses: start poses ``inward`` d_gripper closer to the
    surface, joints at random in the middle of their ranges."""
    hand, rng = planner.hand, np.random.default_rng(seed)
    idx = obj.farthest_point_sample(n, seed=seed + 1)
    pose, _ = planner.start_poses(obj.points[idx], obj.normals[idx], seed=seed)
    pose = pose[:: planner.config.rolls].copy()
    pose[:, :3] -= inward * hand.d_gripper * obj.normals[idx]
    mid, span = 0.5 * (hand.joint_lower + hand.joint_upper), hand.joint_upper - hand.joint_lower
    q = (mid + 0.2 * span * rng.uniform(-1, 1, (n, len(hand.joint_names)))).astype(np.float32)
    return pose.astype(np.float32), q


def warp_state(pose, q, device="cpu", grad=True):
    return (wp.array(pose[:, :3], dtype=wp.vec3, device=device, requires_grad=grad),
            wp.array(pose[:, 3:], dtype=wp.quat, device=device, requires_grad=grad),
            wp.array(q, dtype=float, device=device, requires_grad=grad))


# ---------------------------------------------------------------------------------------------- refine
@pytest.mark.parametrize("device", DEVICES)
def test_refine_lowers_energy_and_returns_plan_columns(barrett, can, device):
    planner = Planner(barrett, PlannerConfig(device=device))
    pose, q = coarse_grasps(planner, can, 8)
    out = planner.refine(can, pose, q, steps=30, closing=False)
    assert len(out) == 8 and out.meta["refine_steps"] == 30
    e0 = out.extra["energy_initial"]
    np.testing.assert_allclose(e0, planner.energy(can, pose, q), rtol=1e-4)
    assert (out.energy < e0).mean() >= 0.75 and np.median(out.energy / e0) < 0.5, (e0, out.energy)
    np.testing.assert_allclose(np.linalg.norm(out.wrist_pose[:, 3:], axis=1), 1.0, atol=1e-5)
    assert (out.joint_positions >= barrett.joint_lower - 1e-6).all()
    assert (out.joint_positions <= barrett.joint_upper + 1e-6).all()
    for key in ("eps", "converged", "contact_links", "penetration_estimate", "box_points", "self_collisions"):
        assert out.extra[key].shape == (8,), key
    closed = planner.refine(can, pose, q, steps=30)  # with the approach and closing stages: some hold
    assert closed.num_valid >= 1 and (closed.extra["contact_links"][closed.valid] >= 2).all()


def test_refine_zero_steps_keeps_the_grasps(barrett, can):
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    pose, q = coarse_grasps(planner, can, 3)
    out = planner.refine(can, pose, q, steps=0, closing=False)
    np.testing.assert_allclose(out.wrist_pose, pose, atol=1e-6)
    np.testing.assert_allclose(out.joint_positions, q, atol=1e-6)
    np.testing.assert_allclose(out.energy, out.extra["energy_initial"], rtol=1e-5)


def test_refine_in_chunks_equals_one_batch(barrett, can):
    """max_batch=1 start of 2 rolls = 2 grasps per batch: 5 grasps in 3 chunks give the one-batch answer."""
    cfg = PlannerConfig(device="cpu", rolls=2)
    pose, q = coarse_grasps(Planner(barrett, cfg), can, 5)
    one = Planner(barrett, cfg).refine(can, pose, q, steps=12, closing=False)
    chunked = Planner(barrett, replace(cfg, max_batch=1)).refine(can, pose, q, steps=12, closing=False)
    assert chunked.meta["batch_size"] == 2 and one.meta["batch_size"] == 5
    np.testing.assert_allclose(chunked.wrist_pose, one.wrist_pose, atol=1e-6)
    np.testing.assert_allclose(chunked.energy, one.energy, rtol=1e-5)


def test_refine_rejects_bad_input(barrett, can):
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    pose, q = coarse_grasps(planner, can, 2)
    with pytest.raises(ValueError, match=r"wrist_pose must have shape \(G, 7\)"):
        planner.refine(can, pose[:, :6], q)
    with pytest.raises(ValueError, match="joint_positions must have shape"):
        planner.refine(can, pose, q[:, :2])
    with pytest.raises(ValueError, match="joint_positions has 1 rows"):
        planner.refine(can, pose, q[:1])
    bad = pose.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="wrist_pose contains NaN"):
        planner.refine(can, bad, q)
    bad = pose.copy()
    bad[1, 3:] = 0
    with pytest.raises(ValueError, match=r"rows \[1\] have a zero quaternion"):
        planner.refine(can, bad, q)
    with pytest.raises(ValueError, match="steps must be a non-negative integer"):
        planner.refine(can, pose, q, steps=-1)


# ---------------------------------------------------------------------------------------------- refine_arrays
@pytest.fixture
def frozen_matches(monkeypatch):
    """Measure.match records its matches on the first refine_arrays call and replays them on later calls, so
    finite differences of the whole refine see one smooth piece (matches are piecewise constant)."""
    recorded, state = [], {"replay": None}
    original = Measure.match

    def match(self, obj, active=None):
        original(self, obj, active)
        if state["replay"] is None:
            recorded.append((self.nn_index.numpy().copy(), self.contacts.numpy().copy()))
        else:
            nn, contacts = recorded[state["replay"]]
            state["replay"] += 1
            self.nn_index.assign(nn)
            self.contacts.assign(contacts)

    monkeypatch.setattr(Measure, "match", match)
    return lambda: state.update(replay=0)


def smooth_planner(hand, obj) -> Planner:
    """A CPU planner whose E* on ``obj`` is one smooth piece: the barrier's edge switch (``barrier_distance``:
    a point behind its match's plane but farther beside it than the point spacing sees |x - y| instead of
    the signed distance) is a jump of E* by design, which finite differences of a refine would straddle;
    a spacing of 10 m never switches."""
    planner = Planner(hand, PlannerConfig(device="cpu"))
    planner.object_data(obj).spacing = 10.0
    return planner


def _directional_check(fd, tape, scale):
    """|fd - tape| within 3 % of the value plus 1 % of ``scale`` (the directional derivative's typical size,
    ||grad|| ||d|| / sqrt(n)). Measured errors: the step adjoint's own Hessian probe ~0.1 % (the tape value
    moves by that between fd_step 3e-4 and 3e-3); central FD of the float32 refine (values summed in
    float64) ~1 % at the chosen eps (truncation from the barrier's curvature above, the float32 rounding of
    E* over 2 eps below)."""
    assert abs(fd - tape) <= 0.03 * abs(tape) + 1e-2 * scale, (fd, tape, scale)


def test_refine_arrays_gradient_matches_finite_differences(barrett, sphere, frozen_matches):
    """d/d(pose, quat, joints) of a scalar of the 3-step refine: a random linear functional of the refined
    state plus 100 E*, tape against central finite differences of the whole refine."""
    planner = smooth_planner(barrett, sphere)
    pose, q = coarse_grasps(planner, sphere, 3, seed=3)
    rng = np.random.default_rng(0)
    B, J = q.shape
    w = [rng.normal(size=(B, 3)), rng.normal(size=(B, 4)), rng.normal(size=(B, J))]

    def loss(out):
        state = (out.wrist_pos, out.wrist_quat, out.joint_q)
        return sum((a.numpy().astype(np.float64) * wi).sum() for a, wi in zip(state, w, strict=True)) \
            + 100.0 * out.energy.numpy().astype(np.float64).sum()

    x = warp_state(pose, q)
    tape = wp.Tape()
    with tape:
        out = planner.refine_arrays(sphere, *x, steps=3)
    arrays = (out.wrist_pos, out.wrist_quat, out.joint_q)
    seeds = {a: wp.array(wi.astype(np.float32), dtype=a.dtype) for a, wi in zip(arrays, w, strict=True)}
    seeds[out.energy] = wp.full(B, 100.0, dtype=float)
    tape.backward(grads=seeds)
    grad = np.concatenate([a.grad.numpy() for a in x], 1)
    x0 = np.concatenate([pose, q], 1).astype(np.float64)

    def at(v):
        frozen_matches()
        state = warp_state(v[:, :7].astype(np.float32), v[:, 7:].astype(np.float32), grad=False)
        return loss(planner.refine_arrays(sphere, *state, steps=3))

    eps = 1e-4
    for _ in range(4):
        d = rng.normal(size=x0.shape)
        fd = (at(x0 + eps * d) - at(x0 - eps * d)) / (2 * eps)
        _directional_check(fd, float((grad * d).sum()), np.linalg.norm(grad) * np.linalg.norm(d) / np.sqrt(d.size))


def test_refine_arrays_object_point_gradient(barrett, sphere, frozen_matches):
    """d E*(after 2 steps) / d(object points), d(object normals): tape against central finite differences
    (eps 3e-5 m for points, where the barrier's curvature makes 1e-4 m 5 % off; 1e-4 for normals)."""
    planner = smooth_planner(barrett, sphere)
    pose, q = coarse_grasps(planner, sphere, 2, seed=5)
    pts0, nrm0 = sphere.points.astype(np.float64), sphere.normals.astype(np.float64)

    def run(pts, nrm, grad):
        P = wp.array(pts.astype(np.float32), dtype=wp.vec3, requires_grad=grad)
        N = wp.array(nrm.astype(np.float32), dtype=wp.vec3, requires_grad=grad)
        out = planner.refine_arrays(sphere, *warp_state(pose, q, grad=False), steps=2, obj_points=P, obj_normals=N)
        return P, N, out.energy

    tape = wp.Tape()
    with tape:
        P, N, e = run(pts0, nrm0, True)
    tape.backward(grads={e: wp.ones(len(pose), dtype=float)})
    grad = np.concatenate([P.grad.numpy(), N.grad.numpy()], 1)
    touched = np.abs(grad).sum(1, keepdims=True) > 0  # points matched by the grasps
    assert touched.sum() > 10
    rng = np.random.default_rng(1)
    for part, eps in ((slice(0, 3), 3e-5), (slice(0, 3), 3e-5), (slice(3, 6), 1e-4)):
        d = np.zeros_like(grad)
        d[:, part] = rng.normal(size=(len(d), 3)) * touched
        values = []
        for sign in (1, -1):
            frozen_matches()
            energy = run(pts0 + sign * eps * d[:, :3], nrm0 + sign * eps * d[:, 3:], False)[2]
            values.append(energy.numpy().astype(np.float64).sum())
        fd = (values[0] - values[1]) / (2 * eps)
        g = grad[:, part]
        _directional_check(fd, float((grad * d).sum()),
                           np.linalg.norm(g) * np.linalg.norm(d) / np.sqrt(3 * touched.sum()))


def test_refine_arrays_descends_and_records_nothing_without_grads(barrett, can):
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    pose, q = coarse_grasps(planner, can, 4)
    e0 = planner.energy(can, pose, q)
    out = planner.refine_arrays(can, *warp_state(pose, q, grad=False), steps=10)
    # plain steps at the config's rates are not monotone for every grasp (nor are plan's): most fall
    assert (out.energy.numpy() < e0).sum() >= 3 and out.energy.numpy().sum() < 0.7 * e0.sum(), (e0, out.energy.numpy())
    np.testing.assert_allclose(np.linalg.norm(out.wrist_quat.numpy(), axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(out.energy.numpy(), planner.energy(can, np.concatenate(
        [out.wrist_pos.numpy(), out.wrist_quat.numpy()], 1), out.joint_q.numpy()), rtol=1e-4)
    tape = wp.Tape()
    with tape:  # the same forward values with a tape recording
        taped = planner.refine_arrays(can, *warp_state(pose, q), steps=10)
    np.testing.assert_array_equal(taped.joint_q.numpy(), out.joint_q.numpy())
    same = planner.refine_arrays(can, *warp_state(pose, q, grad=False), steps=0)
    np.testing.assert_allclose(same.energy.numpy(), e0, rtol=1e-5)
    np.testing.assert_allclose(energy_arrays(planner, can, *warp_state(pose, q, grad=False)).numpy(), e0, rtol=1e-5)


def test_refine_arrays_rejects_bad_input(barrett, sphere):
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    pose, q = coarse_grasps(planner, sphere, 2)
    pos, quat, jq = warp_state(pose, q)
    with pytest.raises(ValueError, match="wrist_quat must be a wp.array of quat"):
        planner.refine_arrays(sphere, pos, pos, jq)
    with pytest.raises(ValueError, match=r"joint_q \(B, 4\)"):
        planner.refine_arrays(sphere, pos, quat, wp.array(q[:, :3], dtype=float))
    bad = q.copy()
    bad[0, 1] = np.inf
    with pytest.raises(ValueError, match="joint_q contains NaN or inf"):
        planner.refine_arrays(sphere, pos, quat, wp.array(bad, dtype=float))
    with pytest.raises(ValueError, match="steps must be a non-negative integer"):
        planner.refine_arrays(sphere, pos, quat, jq, steps=1.5)
    with pytest.raises(ValueError, match=r"obj_points must be a \(1024,\) vec3 array"):
        planner.refine_arrays(sphere, pos, quat, jq, obj_points=wp.zeros(10, dtype=wp.vec3))
