"""Examples run headless on the CPU and meet their own success criteria; their gradients match FD."""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp
from test_refine import frozen_matches  # noqa: F401  (fixture)

pytest.importorskip("newton")


@pytest.fixture(scope="module")
def object_pose_run():
    from warpgrasp.examples import object_pose

    return object_pose.main(["--device", "cpu", "--iterations", "25"])  # asserts Example.check()


def test_object_pose_example_seats_the_can(object_pose_run):
    example = object_pose_run
    energies = [row[0] for row in example.log]
    ep = example.energy_planned  # E* closes most of the gap to the planned pose's, and ends no higher than it
    assert len(energies) == 25 and energies[-1] - ep < 0.4 * (energies[0] - ep) and energies[-1] <= 1.05 * ep


def test_object_pose_gradient_through_newton_matches_finite_differences(object_pose_run, frozen_matches):
    """dloss/djoint_q (Newton eval_fk -> body_q -> hand in the body frame -> E* + prior), tape against
    central finite differences of the same loss (matches held fixed; float32 loss ~4e-3 summed over ~1,000
    samples, eps 1e-4: rounding ~1e-5 against gradients of 1e-2..0.3; at eps 1e-5 a near-zero component's
    difference was rounding noise of 5e-4)."""
    example = object_pose_run
    # one smooth piece of E* (as test_refine.smooth_planner: the barrier's edge switch is a jump by design,
    # which a finite difference may straddle)
    example.planner.object_data(example.obj).spacing = 10.0
    pose = example.estimate.astype(np.float32)
    example.model.joint_q.assign(pose)
    tape = wp.Tape()
    with tape:
        example.forward()  # records the matches that the finite differences replay
    tape.backward(loss=example.loss)
    grad = example.model.joint_q.grad.numpy().astype(np.float64)
    tape.zero()
    assert np.abs(grad[:3]).max() > 1e-2
    eps = 1e-4
    for k in range(7):
        values = []
        for sign in (1, -1):
            shifted = pose.astype(np.float64).copy()
            shifted[k] += sign * eps
            frozen_matches()
            values.append(example.loss_at(shifted))
        fd = (values[0] - values[1]) / (2 * eps)
        assert fd == pytest.approx(grad[k], rel=3e-2, abs=2e-3 * np.abs(grad).max()), (k, fd, grad[k])
