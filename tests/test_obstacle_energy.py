"""The obstacle barrier E_obs of E* (``plan(..., obstacles=)``): its value against a NumPy reference, its analytic
gradient (the descent's) against the tape and against finite differences with frozen matches, and what it does
to a plan among obstacles (a can on a table).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh
import warp as wp
from scipy.spatial import cKDTree
from test_energy import _ipc, turned

from warpgrasp.assets import ASSETS_DIR
from warpgrasp.object import ObjectCloud
from warpgrasp.planner import Planner, PlannerConfig

# E_obs alone: every other term off, so that none hides it
OBSTACLE_ONLY = dict(w_point=0.0, w_normal=0.0, w_barrier=0.0, w_force=0.0, w_joint=0.0, w_obstacle=1.0)
PATCH_SIDE = 0.06  # side of each random obstacle patch [m]
PATCH_POINTS = 400  # points per patch


@pytest.fixture(scope="module")
def can():
    return ObjectCloud.from_file(ASSETS_DIR / "objects" / "can.obj", num_points=2048, seed=0)


def _states(planner, obj, n, rng):
    """``n`` start poses (one roll each) pushed towards ``obj`` and random joints inside the limits."""
    hand = planner.hand
    idx = obj.farthest_point_sample(n, seed=1)
    pose, _ = planner.start_poses(obj.points[idx], obj.normals[idx], seed=3)
    pose = pose[:: planner.config.rolls].copy()
    pose[:, :3] -= rng.uniform(0.3, 0.8, (n, 1)) * hand.d_gripper * obj.normals[idx]
    span = hand.joint_upper - hand.joint_lower
    q = rng.uniform(hand.joint_lower + 0.05 * span, hand.joint_upper - 0.05 * span, (n, len(span)))
    return pose.astype(np.float32), q.astype(np.float32)


def _patches(hand, pose, q, rng) -> ObjectCloud:
    """A random obstacle cloud through the hands: per hypothesis one square patch (random normal, random
    points jittered 0.5 mm off its plane) through a random sample of that hand, so that some samples lie
    behind it, some in front within the barrier's reach, some beside its edges."""
    x, _ = hand.surface_points(pose, q, dtype=np.float64)
    pts, nrm = [], []
    for b in range(len(pose)):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        e1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
        c = x[b, rng.integers(hand.num_points)]
        uv = rng.uniform(-0.5 * PATCH_SIDE, 0.5 * PATCH_SIDE, (PATCH_POINTS, 2))
        off = rng.uniform(-5e-4, 5e-4, (PATCH_POINTS, 1))
        pts.append(c + uv[:, :1] * e1 + uv[:, 1:] * e2 + off * n)
        nrm.append(np.tile(n, (PATCH_POINTS, 1)))
    return ObjectCloud(np.concatenate(pts).astype(np.float32), np.concatenate(nrm).astype(np.float32))


def _reference(hand, cfg, obstacles, spacing, pose, q, index):
    """E_obs (B,) in NumPy, float64, for given matches ``index`` (B, P), and each sample's barrier distance and
    point-to-plane distance (inf where unmatched)."""
    x, _ = hand.surface_points(pose, q, dtype=np.float64)
    ok = index >= 0
    y = obstacles.points[np.maximum(index, 0)].astype(np.float64)
    ny = obstacles.normals[np.maximum(index, 0)].astype(np.float64)
    v = x - y
    s = np.einsum("bpi,bpi->bp", v, ny)
    lateral = np.sqrt(np.maximum((v * v).sum(-1) - s * s, 0.0))
    d = np.where((s < 0) & (lateral > spacing - s), np.sqrt((v * v).sum(-1) + 1e-12), s)
    b = _ipc(d, cfg.obstacle_d_hat, cfg.barrier_floor * cfg.obstacle_d_hat)
    return cfg.w_obstacle * (b * ok).sum(1) / hand.num_points, np.where(ok, d, np.inf), np.where(ok, s, np.inf)


def _setup(hand, weights, B=4, seed=0):
    """A planner of ``weights``, B states near the sphere and a random obstacle cloud through them, matched."""
    sphere = ObjectCloud.from_mesh(trimesh.creation.icosphere(subdivisions=3, radius=0.04), num_points=1024, seed=0)
    cfg = replace(PlannerConfig(device="cpu"), **weights).for_hand(hand.name)
    planner = Planner(hand, cfg)
    rng = np.random.default_rng(seed)
    pose, q = _states(planner, sphere, B, rng)
    obstacles = _patches(hand, pose, q, rng)
    odata, obs = planner.object_data(sphere), planner.cloud_data(obstacles)
    stages = planner.stages(B)
    stages.state.load(pose, q)
    stages.measure.match(odata)
    stages.measure.match_obstacles(obs)
    return planner, cfg, sphere, obstacles, odata, obs, stages, pose, q


@pytest.mark.parametrize("seed", [0, 1])
def test_obstacle_energy_value_matches_numpy(barrett, seed):
    planner, cfg, sphere, obstacles, odata, obs, stages, pose, q = _setup(barrett, OBSTACLE_ONLY, seed=seed)
    index = stages.measure.obstacle_index.numpy().copy()
    # the matches are the nearest obstacle points (exact within the exact radius, where the barrier acts)
    x, _ = barrett.surface_points(pose, q)
    dist, nearest = cKDTree(obstacles.points).query(x.reshape(-1, 3))
    near = dist < cfg.nn_exact_radius
    got = np.linalg.norm(obstacles.points[index.reshape(-1)[near]] - x.reshape(-1, 3)[near], axis=1)
    np.testing.assert_allclose(got, dist[near], atol=1e-6)
    ref, d, s = _reference(barrett, cfg, obstacles, obs.spacing, pose, q, index)
    # the inputs reach every piece of the barrier: behind the surface, beside its edge (behind the plane, |v|
    # counts), within its reach, beyond it
    assert (d < 0).any(axis=1).all() and ((s < 0) & (d > 0)).any(axis=1).all()
    assert ((d > 0) & (d < cfg.obstacle_d_hat)).any() and (d > cfg.obstacle_d_hat).any()
    e = stages.energy.evaluate(odata, obstacles=obs).numpy().astype(np.float64)
    assert (ref > 0).all()
    np.testing.assert_allclose(e, ref, rtol=1e-4)
    np.testing.assert_allclose(stages.energy.evaluate(odata).numpy(), 0.0, atol=0.0)  # E* without: every term off
    if seed:
        return
    # the energy of Planner.energy (fresh matches at the same poses)
    np.testing.assert_allclose(planner.energy(sphere, pose, q, obstacles=obstacles), ref, rtol=1e-4)
    # Planner.energy_arrays: taped, same value
    pos = wp.array(pose[:, :3], dtype=wp.vec3, requires_grad=True)
    quat = wp.array(pose[:, 3:], dtype=wp.quat, requires_grad=True)
    jq = wp.array(q, dtype=float, requires_grad=True)
    tape = wp.Tape()
    with tape:
        ea = planner.energy_arrays(sphere, pos, quat, jq, obstacles=obstacles)
    tape.backward(grads={ea: wp.ones(len(pose), dtype=float)})
    np.testing.assert_allclose(ea.numpy(), ref, rtol=1e-4)
    assert np.abs(pos.grad.numpy()).max() > 0 and np.abs(jq.grad.numpy()).max() > 0


def _analytic(stages, odata, obs, pose):
    """dE*/d(t, w, q) of the analytic descent step (the gradient it steps along), taken before its update."""
    stages.descent.step(odata, obs)
    F = stages.descent.body_force.numpy().astype(np.float64).sum(1)
    T = stages.descent.body_torque.numpy().astype(np.float64).sum(1)
    return (stages.state.energy.numpy().copy(), F, T - np.cross(pose[:, :3].astype(np.float64), F),
            stages.descent.grad_q.numpy().copy())


def _taped(stages, odata, obs):
    s = stages.state
    tape = wp.Tape()
    with tape:
        stages.energy.evaluate(odata, obstacles=obs)
    tape.backward(grads={s.energy: stages.descent.ones})
    return s.energy.numpy().copy(), s.wrist_pos.grad.numpy().copy(), s.wrist_dw.grad.numpy().copy(), s.q.grad.numpy()


@pytest.mark.parametrize("which", ["barrett", "svh"])
def test_obstacle_gradient_analytic_tape_and_finite_differences(which, barrett, svh):
    hand = {"barrett": barrett, "svh": svh}[which]
    planner, cfg, _, obstacles, odata, obs, stages, pose, q = _setup(hand, OBSTACLE_ONLY, seed=2)
    index = stages.measure.obstacle_index.numpy().copy()
    tape = _taped(stages, odata, obs)
    stages.state.load(pose, q)  # the taped evaluation left the state as it was; reload for the step's bookkeeping
    mine = _analytic(stages, odata, obs, pose)
    for name, a, b in zip(("energy", "d/dt", "d/dw", "d/dq"), tape, mine, strict=True):
        scale = max(float(np.abs(a).max()), 1e-3)
        np.testing.assert_allclose(b, a, atol=2e-5 * scale, rtol=1e-4, err_msg=name)
    assert np.abs(tape[3]).max() > 1e-3  # the joints feel the obstacles (not 0 == 0)

    def energy_at(pose_, q_, dw=None):
        """The float64 NumPy E_obs with the matches frozen."""
        pose_ = turned(pose_, dw)
        return _reference(hand, cfg, obstacles, obs.spacing, pose_, q_.astype(np.float64), index)[0]

    _, g_t, g_w, g_q = mine
    # a step well below the barrier's floor (1e-5 m), where its curvature changes fastest; float64 keeps the
    # quotient's rounding far below the tolerance
    h, B = 1e-8, len(pose)
    for k in range(3):
        step = np.zeros((B, 7))
        step[:, k] = h
        fd = (energy_at(pose + step, q) - energy_at(pose - step, q)) / (2 * h)
        np.testing.assert_allclose(g_t[:, k], fd, rtol=3e-2, atol=2e-3 * np.abs(g_t).max(), err_msg=f"t{k}")
        dw = np.zeros((B, 3))
        dw[:, k] = h
        fd = (energy_at(pose, q, dw) - energy_at(pose, q, -dw)) / (2 * h)
        np.testing.assert_allclose(g_w[:, k], fd, rtol=3e-2, atol=2e-3 * np.abs(g_w).max(), err_msg=f"w{k}")
    for j in range(q.shape[1]):
        dq = np.zeros_like(q, dtype=np.float64)
        dq[:, j] = h
        fd = (energy_at(pose, q + dq) - energy_at(pose, q - dq)) / (2 * h)
        np.testing.assert_allclose(g_q[:, j], fd, rtol=3e-2, atol=2e-3 * np.abs(g_q).max(), err_msg=f"q{j}")


def test_obstacle_gradient_with_every_term_matches_tape(barrett):
    """Every term of E* on at once: the analytic step's per-body sums still equal the tape."""
    weights = dict(w_point=2.0, w_normal=0.5, w_force=0.3, w_joint=1.0, w_obstacle=1.0)
    _, _, _, _, odata, obs, stages, pose, q = _setup(barrett, weights, seed=3)
    tape = _taped(stages, odata, obs)
    stages.state.load(pose, q)
    mine = _analytic(stages, odata, obs, pose)
    for name, a, b in zip(("energy", "d/dt", "d/dw", "d/dq"), tape, mine, strict=True):
        scale = max(float(np.abs(a).max()), 1e-3)
        np.testing.assert_allclose(b, a, atol=2e-5 * scale, rtol=1e-4, err_msg=name)


def test_no_obstacle_term_without_obstacles_or_weight(barrett):
    planner, _, _, _, odata, obs, stages, _, _ = _setup(barrett, dict(w_obstacle=0.0))
    assert stages.energy.obstacle_term(obs) is None and stages.energy.obstacle_term(None) is None
    with_obs = stages.energy.evaluate(odata, obstacles=obs).numpy().copy()
    np.testing.assert_array_equal(with_obs, stages.energy.evaluate(odata).numpy())
    with pytest.raises(ValueError, match="w_obstacle"):
        PlannerConfig(w_obstacle=-1.0)
    with pytest.raises(ValueError, match="obstacle_d_hat"):
        PlannerConfig(obstacle_d_hat=0.0)


def _table_under(obj, margin=0.08, spacing=0.004, gap=0.002):
    """A table cloud (normals +z) ``gap`` [m] under ``obj``, reaching ``margin`` [m] beyond it, and its height."""
    lo, hi = obj.points.min(0) - margin, obj.points.max(0) + margin
    x, y = np.meshgrid(np.arange(lo[0], hi[0], spacing), np.arange(lo[1], hi[1], spacing), indexing="ij")
    z = float(obj.points[:, 2].min() - gap)
    pts = np.stack([x.ravel(), y.ravel(), np.full(x.size, z)], 1)
    return ObjectCloud(pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1))), z


def test_plan_on_a_table_keeps_the_hand_above_it(barrett, can):
    """Barrett on the can standing on a table: with the obstacle barrier fewer grasps hit the table and fewer
    hand samples end behind it than with ``w_obstacle`` = 0 (the descent blind to the table), at four rolls per
    start (with eight, ``obstacle_rolls``' default, the blind descent's extra hypotheses also find 9 valid grasps
    against the barrier's 7 here, none hitting the table)."""
    table, z = _table_under(can)
    out = {}
    for w in (0.0, PlannerConfig().w_obstacle):
        g = Planner(barrett, PlannerConfig(device="cpu", w_obstacle=w, obstacle_rolls=None)).plan(
            can, num_starts=16, seed=0, obstacles=table)
        x, _ = barrett.surface_points(g.wrist_pose, g.joint_positions)
        out[w] = (int(g.extra["obstacle_collision"].sum()), int((x[..., 2] < z - 1e-3).sum()), int(g.num_valid))
    (hits0, below0, valid0), (hits, below, valid) = out.values()
    assert hits < hits0 and below < below0 and valid >= valid0, out
    # refine among the same obstacles: the column comes back
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    r = planner.refine(can, g.wrist_pose[:2], g.joint_positions[:2], steps=5, closing=False, obstacles=table)
    assert r.extra["obstacle_collision"].shape == (2,)


def test_valid_grasps_keep_their_clearance_from_the_table(barrett, can):
    """Among obstacles a valid grasp keeps ``obstacle_clearance`` from them at the grasp and at the squeeze
    (where a finger that touches nothing closes to); without it (0) some valid grasps of the can on a table
    rest a finger within 2 mm of the table, which the simulator's table then carries the squeeze's torque on."""
    table, z = _table_under(can)
    low = {}
    for clearance in (0.0, 0.002):
        g = Planner(barrett, PlannerConfig(device="cpu", obstacle_clearance=clearance)).plan(
            can, num_starts=16, seed=0, obstacles=table)
        v = g.subset(g.valid)
        heights = [barrett.surface_points(v.wrist_pose, q)[0][..., 2].min(axis=1) - z
                   for q in (v.joint_positions, v.extra["squeeze_joints"])]
        low[clearance] = (np.minimum(*heights) if len(v) else np.zeros(0), int(g.num_valid))
    near, valid0 = low[0.0]
    kept, valid = low[0.002]
    assert valid0 > 0 and (near < 0.002).any(), low
    assert valid > 0 and (kept >= 0.002 - 5e-4).all(), low  # samples vs the link shapes: half a millimetre
    assert valid <= valid0


def test_graph_capture_with_obstacles_gives_the_same_grasps(barrett, can, monkeypatch):
    """The captured descent window re-matches the obstacles too: the replay equals the eager loop."""
    from warpgrasp.stages import descent

    table, _ = _table_under(can)
    cfg = PlannerConfig(device="cpu", outer_iterations=4)
    eager = Planner(barrett, replace(cfg, cuda_graph=False)).plan(can, num_starts=4, seed=0, obstacles=table)
    monkeypatch.setattr(descent, "GRAPH_ON_CPU", True)
    graphed = Planner(barrett, cfg).plan(can, num_starts=4, seed=0, obstacles=table)
    np.testing.assert_allclose(graphed.wrist_pose, eager.wrist_pose, atol=1e-6)
    np.testing.assert_allclose(graphed.joint_positions, eager.joint_positions, atol=1e-6)
