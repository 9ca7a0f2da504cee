"""warpgrasp.torch: E* and the k-step refine as autograd Functions, checked with torch.autograd.gradcheck."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from test_refine import coarse_grasps, frozen_matches, smooth_planner, sphere  # noqa: E402,F401  (fixtures)

import warpgrasp.torch as wgt  # noqa: E402

# gradcheck tolerances. The Warp kernels run in float32; gradcheck's numerical Jacobian is a central
# difference in float64 of that float32 function. eps 1e-4 (m, rad): the float32 rounding of E* (~1e-2,
# relative 6e-8) over 2 eps is ~3e-6, the truncation from the barrier's curvature ~1e-3 relative; the
# entries of dE*/d(pose, joints) here are 1e-4..0.5 and the largest error measured was 8e-5, so atol 2e-4
# with rtol 2e-2.
EPS, ATOL, RTOL = 1e-4, 2e-4, 2e-2


def _inputs(planner, obj, n, seed=3):
    pose, q = coarse_grasps(planner, obj, n, seed=seed)
    return (torch.tensor(pose, dtype=torch.float64, requires_grad=True),
            torch.tensor(q, dtype=torch.float64, requires_grad=True))


def test_energy_matches_the_planner_and_gradchecks(barrett, sphere, frozen_matches):
    planner = smooth_planner(barrett, sphere)
    pose, q = _inputs(planner, sphere, 2)
    e = wgt.energy(planner, sphere, pose, q)
    assert e.dtype == torch.float64 and e.shape == (2,)
    np.testing.assert_allclose(e.detach().numpy(), planner.energy(sphere, pose.detach().numpy(), q.detach().numpy()),
                               rtol=1e-5)

    def f(p, j):
        frozen_matches()
        return wgt.energy(planner, sphere, p, j)

    assert torch.autograd.gradcheck(f, (pose, q), eps=EPS, atol=ATOL, rtol=RTOL)


def test_refine_gradchecks_through_every_output(barrett, sphere, frozen_matches):
    planner = smooth_planner(barrett, sphere)
    pose, q = _inputs(planner, sphere, 2, seed=5)
    out = wgt.refine(planner, sphere, pose, q, steps=3)  # records the matches the checks replay
    assert out.wrist_pose.shape == (2, 7) and out.joints.shape == (2, 4) and out.energy.shape == (2,)
    torch.testing.assert_close(out.wrist_pose[:, 3:].norm(dim=1), torch.ones(2, dtype=torch.float64), atol=1e-5, rtol=0)

    def f(p, j):
        frozen_matches()
        return tuple(wgt.refine(planner, sphere, p, j, steps=3))

    # The refined state responds stiffly (d joint / d wrist x reaches 36 rad/m here): entrywise, the float64
    # central difference of the float32 refine is off by up to 0.04 on such a column (truncation: it grows
    # as eps does) and by the outputs' float32 rounding over 2 eps (~1e-3 for joints of ~2 rad). gradcheck's
    # fast mode compares v^T J u for random unit u, v instead; measured errors <= 4e-3 against values of
    # 0.06..5 (||J||_F = 38), so atol 1e-2 with rtol 2e-2.
    assert torch.autograd.gradcheck(f, (pose, q), eps=EPS, atol=1e-2, rtol=RTOL, fast_mode=True)


def test_float32_tensors_are_wrapped_and_gradients_flow(barrett, sphere):
    planner = smooth_planner(barrett, sphere)
    pose, q = _inputs(planner, sphere, 3)
    pose32, q32 = pose.detach().float().requires_grad_(), q.detach().float().requires_grad_()
    out = wgt.refine(planner, sphere, pose32, q32, steps=2)
    (out.energy.sum() + out.joints.square().sum()).backward()
    assert out.energy.dtype == torch.float32 and pose32.grad.dtype == torch.float32
    assert torch.isfinite(pose32.grad).all() and pose32.grad.abs().sum() > 0 and q32.grad.abs().sum() > 0


def test_bad_tensors_are_rejected(barrett, sphere):
    planner = smooth_planner(barrett, sphere)
    pose, q = _inputs(planner, sphere, 2)
    with pytest.raises(ValueError, match=r"expected wrist_pose \(G, 7\) and joints \(G, 4\)"):
        wgt.energy(planner, sphere, pose[:, :6], q)
    with pytest.raises(ValueError, match="joints must be a floating-point torch.Tensor"):
        wgt.energy(planner, sphere, pose, q.long())
    bad = pose.detach().clone()
    bad[0, 0] = float("nan")
    with pytest.raises(ValueError, match="wrist_pose contains NaN"):
        wgt.refine(planner, sphere, bad, q, steps=1)
    if torch.cuda.is_available():
        with pytest.raises(ValueError, match="the planner on cpu"):
            wgt.energy(planner, sphere, pose.cuda(), q.cuda())
