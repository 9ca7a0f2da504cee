"""E* and each of its terms: value against a NumPy reference, tape gradient against finite differences."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh
import warp as wp
from conftest import DEVICES

from warpgrasp import transforms as tf
from warpgrasp.object import ObjectCloud
from warpgrasp.planner import Planner, PlannerConfig
from warpgrasp.stages import ObjectData

TERMS = {
    "point": dict(w_point=2.0, w_normal=0.0, w_barrier=0.0, w_force=0.0, w_joint=0.0),
    "normal": dict(w_point=0.0, w_normal=1.0, w_barrier=0.0, w_force=0.0, w_joint=0.0),
    "barrier": dict(w_point=0.0, w_normal=0.0, w_barrier=1.0, w_force=0.0, w_joint=0.0),
    "force": dict(w_point=0.0, w_normal=0.0, w_barrier=0.0, w_force=1.0, w_joint=0.0),
    "joint": dict(w_point=0.0, w_normal=0.0, w_barrier=0.0, w_force=0.0, w_joint=1.0),
}


@pytest.fixture(scope="module")
def sphere_cloud():
    return ObjectCloud.from_mesh(trimesh.creation.icosphere(subdivisions=3, radius=0.04), num_points=1024, seed=0)


def turned(pose: np.ndarray, dw: np.ndarray | None) -> np.ndarray:
    """A float64 copy of wrist poses (B, 7) [m, (x, y, z, w)] turned by the rotation vectors ``dw`` (B, 3) [rad]
    applied on the left (the descent's ``wrist_dw``); unturned when ``dw`` is None."""
    pose = pose.astype(np.float64).copy()
    if dw is not None:
        angle = np.linalg.norm(dw, axis=1)
        axis = np.where(angle[:, None] > 0, dw / np.maximum(angle, 1e-30)[:, None], [1.0, 0, 0])
        pose[:, 3:] = tf.quat_multiply(tf.quat_from_axis_angle(axis, angle), pose[:, 3:])
    return pose


def _ipc(d, dhat, d0):
    d = np.asarray(d, np.float64)
    raw = lambda x: -((x - dhat) ** 2) * np.log(x / dhat)  # noqa: E731
    r = d0 - dhat
    g = -2 * r * np.log(d0 / dhat) - r * r / d0
    h = -2 * np.log(d0 / dhat) - 4 * r / d0 + r * r / d0**2
    out = np.where(d > d0, raw(np.maximum(d, d0)), raw(d0) + g * (d - d0) + 0.5 * h * (d - d0) ** 2)
    return np.where(d >= dhat, 0.0, out)


def _reference_energy(hand, cfg, obj, pose, q, nn, contacts):
    """E* in NumPy, float64, for given matches nn (B, P) and contacts (B, 4)."""
    x, n = hand.surface_points(pose, q, dtype=np.float64)
    w = hand.point_weight.astype(np.float64)
    y, ny = obj.points[nn].astype(np.float64), obj.normals[nn].astype(np.float64)
    ok = nn >= 0
    s = np.einsum("bpi,bpi->bp", x - y, ny)
    c = np.einsum("bpi,bpi->bp", n, ny) + 1
    e = (w * (cfg.w_point * s**2 + cfg.w_normal * c**2) * ok).sum(1) / w.sum()
    v = x - y
    dist = np.sqrt((v * v).sum(-1) + 1e-12)
    lateral2 = np.maximum((v * v).sum(-1) - s**2, 0.0)
    spacing = ObjectData(obj, "cpu").spacing
    d = np.where((s < 0) & (np.sqrt(lateral2) > spacing - s), dist, s)
    e += cfg.w_barrier * (_ipc(d, cfg.d_hat, cfg.barrier_floor * cfg.d_hat) * ok).sum(1) / hand.num_points
    centre = obj.centroid
    for b in range(len(pose)):
        idx = contacts[b][contacts[b] >= 0]
        if len(idx):
            f = n[b, idx].sum(0)
            t = np.cross(x[b, idx] - centre, n[b, idx]).sum(0)
            e[b] += cfg.w_force * (f @ f + t @ t)
    lo, hi = hand.joint_lower.astype(np.float64), hand.joint_upper.astype(np.float64)
    band = cfg.joint_band * (hi - lo)
    e += cfg.w_joint * (_ipc(q - lo, band, 0.01 * band) + _ipc(hi - q, band, 0.01 * band)).sum(1)
    return e


def _near_starts(planner, obj, B, rng):
    idx = obj.farthest_point_sample(B, seed=1)
    hand = planner.hand
    pose, q = planner.start_poses(obj.points[idx], obj.normals[idx], seed=3)
    k = planner.config.rolls
    pose, q = pose[::k].copy(), q[::k].copy()  # one roll per point
    # move in so that part of the hand lies within d_hat and some points penetrate; random joints
    pose[:, :3] -= 0.8 * hand.d_gripper * obj.normals[idx]
    q = rng.uniform(hand.joint_lower + 0.02, hand.joint_upper - 0.02, q.shape).astype(np.float32)
    q[0] = hand.joint_lower + 0.01 * (hand.joint_upper - hand.joint_lower)  # inside the joint barrier band
    return pose, q


@pytest.mark.parametrize("device", DEVICES)
@pytest.mark.parametrize("term", list(TERMS))
def test_energy_term_value_and_gradient(barrett, sphere_cloud, term, device):
    hand, obj = barrett, sphere_cloud
    cfg = replace(PlannerConfig(device=device), **TERMS[term]).for_hand(hand.name)
    planner = Planner(hand, cfg)
    rng = np.random.default_rng(7)
    B = 4
    pose, q = _near_starts(planner, obj, B, rng)
    odata = ObjectData(obj, device, cfg.nn_max_radius)
    stages = planner.stages(B)
    state, measure = stages.state, stages.measure
    state.load(pose, q)
    measure.match(odata)
    nn, contacts = measure.nn_index.numpy(), measure.contacts.numpy()
    assert (nn >= 0).mean() > 0.5

    e = stages.energy.evaluate(odata).numpy().astype(np.float64)
    ref = _reference_energy(hand, cfg, obj, pose, q, nn, contacts)
    assert np.abs(ref).max() > 0, f"term {term} is zero on the test inputs"
    np.testing.assert_allclose(e, ref, rtol=2e-3, atol=1e-8)

    tape = wp.Tape()
    with tape:
        stages.energy.evaluate(odata)
    tape.backward(grads={state.energy: stages.descent.ones})
    g_t, g_w, g_q = state.wrist_pos.grad.numpy(), state.wrist_dw.grad.numpy(), state.q.grad.numpy()

    def energy_at(pose_, q_, dw=None):
        """Float64 finite differences of the independent NumPy E* (same matches and contacts)."""
        pose_ = turned(pose_, dw)
        return _reference_energy(hand, cfg, obj, pose_, q_.astype(np.float64), nn, contacts)

    h = {"t": 1e-5, "w": 1e-5, "q": 1e-5}
    for b in range(B):
        for k in range(3):
            up, dn = pose.copy(), pose.copy()
            up[b, k] += h["t"]
            dn[b, k] -= h["t"]
            fd = (energy_at(up, q)[b] - energy_at(dn, q)[b]) / (2 * h["t"])
            tol = 2e-3 * max(float(np.abs(g_t).max()), 1e-3)
            assert fd == pytest.approx(g_t[b, k], rel=3e-2, abs=tol), (term, "t", b, k)
            dw = np.zeros((B, 3))
            dw[b, k] = h["w"]
            fd = (energy_at(pose, q, dw)[b] - energy_at(pose, q, -dw)[b]) / (2 * h["w"])
            tol = 2e-3 * max(float(np.abs(g_w).max()), 1e-3)
            assert fd == pytest.approx(g_w[b, k], rel=3e-2, abs=tol), (term, "R", b, k)
        for j in range(q.shape[1]):
            up, dn = q.copy(), q.copy()
            up[b, j] += h["q"]
            dn[b, j] -= h["q"]
            fd = (energy_at(pose, up)[b] - energy_at(pose, dn)[b]) / (2 * h["q"])
            tol = 2e-3 * max(float(np.abs(g_q).max()), 1e-3)
            assert fd == pytest.approx(g_q[b, j], rel=3e-2, abs=tol), (term, "q", b, j)


def test_planner_energy_arrays_on_a_tape(barrett, sphere_cloud):
    """Planner.energy_arrays is recordable: gradients reach user arrays (wrist pos, quat, joints)."""
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    obj = sphere_cloud
    pose, q = _near_starts(planner, obj, 3, np.random.default_rng(0))
    pos = wp.array(pose[:, :3], dtype=wp.vec3, requires_grad=True)
    quat = wp.array(pose[:, 3:], dtype=wp.quat, requires_grad=True)
    jq = wp.array(q, dtype=float, requires_grad=True)
    tape = wp.Tape()
    with tape:
        e = planner.energy_arrays(obj, pos, quat, jq)
    tape.backward(grads={e: wp.ones(3, dtype=float)})
    assert np.abs(pos.grad.numpy()).sum() > 0 and np.abs(jq.grad.numpy()).sum() > 0
    # the quaternion gradient is tangent to the unit sphere (the kernel normalises)
    gq = quat.grad.numpy()
    qn = pose[:, 3:] / np.linalg.norm(pose[:, 3:], axis=1, keepdims=True)
    assert np.abs(np.einsum("bi,bi->b", gq, qn)).max() < 1e-4 * max(1.0, np.abs(gq).max())
    np.testing.assert_allclose(e.numpy(), planner.energy(obj, pose, q), rtol=1e-5)
