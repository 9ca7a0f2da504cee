"""The analytic gradient step (``kernels.descent``) against the tape (``kernels.energy`` + ``wp.Tape``).

On random states of the bundled hands (SVH: mimic joints) and a prismatic gripper, with every term of E*
switched on, the energy and dE*/d(wrist position, wrist rotation, joints) of the analytic path equal the
tape's to float rounding; a plan with either path gives the same grasps.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh
import warp as wp
from test_hand_setup import _box, _joint, _write

from warpgrasp import Hand
from warpgrasp.hand import HandConfig
from warpgrasp.object import ObjectCloud
from warpgrasp.planner import Planner, PlannerConfig
from warpgrasp.stages import ObjectData


@pytest.fixture(scope="module")
def cloud():
    return ObjectCloud.from_mesh(trimesh.creation.icosphere(subdivisions=3, radius=0.04), num_points=1024, seed=0)


def _gripper(tmp_path):
    body = (_box("hand", "0.1 0.03 0.03") + _box("left", "0.01 0.02 0.05", "0 0 0.025")
            + _box("right", "0.01 0.02 0.05", "0 0 0.025"))
    body += _joint("jl", "hand", "left", "-0.006 0 0.015", "-1 0 0", 0.0, 0.04, "prismatic")
    body += _joint("jr", "hand", "right", "0.006 0 0.015", "1 0 0", 0.0, 0.04, "prismatic")
    return Hand.from_urdf(_write(tmp_path, body, "gripper.urdf"), HandConfig(num_points=400))


def _states(planner, obj, n, rng):
    """Starts pushed into the object (barrier and penetration active) with random joints, one in the joint
    barrier band."""
    hand = planner.hand
    idx = obj.farthest_point_sample(n, seed=1)
    pose, q = planner.start_poses(obj.points[idx], obj.normals[idx], seed=3)
    k = planner.config.rolls
    pose, q = pose[::k].copy(), q[::k].copy()
    pose[:, :3] -= rng.uniform(0.5, 1.0, (n, 1)) * hand.d_gripper * obj.normals[idx]
    span = hand.joint_upper - hand.joint_lower
    q = rng.uniform(hand.joint_lower + 0.02 * span, hand.joint_upper - 0.02 * span, q.shape).astype(np.float32)
    q[0] = hand.joint_lower + 0.01 * span
    return pose, q


def _gradients(hand, cfg, obj, pose, q, taped):
    odata = ObjectData(obj, "cpu")
    stages = Planner(hand, replace(cfg, taped_descent=taped)).stages(len(pose))
    state, descent = stages.state, stages.descent
    state.load(pose, q)
    stages.measure.match(odata)
    if taped:
        tape = wp.Tape()
        with tape:
            stages.energy.evaluate(odata)
        tape.backward(grads={state.energy: descent.ones})
        return (state.energy.numpy().copy(), state.wrist_pos.grad.numpy().copy(),
                state.wrist_dw.grad.numpy().copy(), state.q.grad.numpy().copy())
    descent.step(odata)  # the gradients are taken at the state before the update
    F = descent.body_force.numpy().astype(np.float64).sum(1)
    T = descent.body_torque.numpy().astype(np.float64).sum(1)
    return (state.energy.numpy().copy(), F, T - np.cross(pose[:, :3].astype(np.float64), F),
            descent.grad_q.numpy().copy())


@pytest.mark.parametrize("squared", [True, False])
@pytest.mark.parametrize("which", ["barrett", "svh", "gripper"])
def test_analytic_gradient_matches_tape(which, squared, cloud, barrett, svh, tmp_path):
    hand = {"barrett": barrett, "svh": svh}.get(which) or _gripper(tmp_path)
    # every term weighted so that none hides behind another
    cfg = PlannerConfig(device="cpu", w_point=2.0, w_normal=0.5, w_force=0.3, w_joint=1.0,
                        force_closure_squared=squared).for_hand(hand.name)
    pose, q = _states(Planner(hand, cfg), cloud, 8, np.random.default_rng(0))
    tape = _gradients(hand, cfg, cloud, pose, q, taped=True)
    mine = _gradients(hand, cfg, cloud, pose, q, taped=False)
    for name, a, b in zip(("energy", "d/dt", "d/dw", "d/dq"), tape, mine, strict=True):
        assert np.isfinite(b).all(), name
        scale = max(float(np.abs(a).max()), 1e-3)
        np.testing.assert_allclose(b, a, atol=2e-5 * scale, rtol=1e-4, err_msg=name)
    assert np.abs(tape[3]).max() > 1e-3  # the joints do feel the energy (the comparison is not 0 == 0)


def test_plans_agree_with_taped_descent(barrett, cloud):
    """Whole plans with the analytic and the taped descent agree hypothesis by hypothesis (every roll kept, so
    the choice among near-tied rolls, which a rounding difference can tip, does not amplify them)."""
    cfg = PlannerConfig(device="cpu", max_batch=8)
    a = Planner(barrett, cfg).plan(cloud, num_starts=6, seed=0, hypotheses="all")
    b = Planner(barrett, replace(cfg, taped_descent=True)).plan(cloud, num_starts=6, seed=0, hypotheses="all")
    assert len(a) == len(b) == 6 * cfg.rolls
    assert (a.valid == b.valid).mean() >= 0.9
    # rounding differences can tip a discrete step (a re-match, a closing joint's stop) and move a grasp; most agree
    close = np.linalg.norm(a.wrist_pose[:, :3] - b.wrist_pose[:, :3], axis=1) < 1e-3
    assert close.mean() >= 0.8, close
