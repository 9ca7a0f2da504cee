"""bench/torch_reference.py (the plain-PyTorch speed baseline) computes warpgrasp's energy and optimisation.

warpgrasp's nearest neighbour is exact only for hand points within ``r_exact`` (``nn_exact_radius`` plus a voxel
diagonal) of the object and a voxel-seed approximation beyond, while the reference's dense ``cdist`` is
exact everywhere. Near-surface Barrett poses always keep ~20-40 % of the points farther than that, so:

* the energy itself is compared with matches and contacts forced equal (warpgrasp's own), tightly;
* the dense matching is compared with warpgrasp's engine on an object whose ``r_exact`` covers every point
  (``ObjectData(r_exact=1.0)``: the exact hash-grid query everywhere): same matches, contacts and E*;
* against the default (approximate) warpgrasp, matches agree wherever warpgrasp is exact and E* loosely;
* optimisation: 2 outer x 10 inner steps from identical starts with exact matching follow warpgrasp's
  trajectory, and a short default plan of both gives final energies of the same order of magnitude.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

from test_energy import _near_starts  # noqa: E402  (starts moved in within d_hat, random joints)
from torch_reference import TorchPlanner, warp_starts  # noqa: E402

from warpgrasp.object import ObjectCloud  # noqa: E402
from warpgrasp.planner import Planner, PlannerConfig  # noqa: E402
from warpgrasp.stages import ObjectData  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def can():
    return ObjectCloud.from_file(ROOT / "assets" / "objects" / "can.obj", num_points=1024)


def _warp_matches(planner, odata, pose, q):
    stages = planner.stages(len(pose))
    stages.state.load(pose, q)
    stages.measure.match(odata)
    e = stages.energy.evaluate(odata).numpy().copy()
    m = stages.measure
    return m.nn_index.numpy(), m.nn_dist.numpy(), m.contacts.numpy(), e


def test_energy_with_forced_matches(barrett, can):
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    ref = TorchPlanner(barrett, PlannerConfig(device="cpu"), device="cpu")
    pose, q = _near_starts(planner, can, 8, np.random.default_rng(7))
    nn, _, contacts, _ = _warp_matches(planner, planner.object_data(can), pose, q)
    assert (nn >= 0).all() and (contacts >= 0).all()
    e_warp = planner.energy(can, pose, q)
    e_ref = ref.energy(can, pose, q, matches=(nn, contacts))
    assert e_warp.min() > 0
    np.testing.assert_allclose(e_ref, e_warp, rtol=1e-4)


def test_dense_matching_equals_exact_warp_matching(barrett, can):
    cfg = PlannerConfig(device="cpu")
    planner = Planner(barrett, cfg)
    ref = TorchPlanner(barrett, cfg, device="cpu")
    pose, q = _near_starts(planner, can, 8, np.random.default_rng(7))
    exact = ObjectData(can, "cpu", cfg.nn_max_radius, r_exact=1.0)
    nn_w, d_w, c_w, e_w = _warp_matches(planner, exact, pose, q)
    nn_r, d_r, c_r = ref.match(can, pose, q)
    assert (nn_r == nn_w).mean() > 0.999  # float32 ties between equidistant object points may differ
    np.testing.assert_allclose(d_r, d_w, atol=1e-6)
    np.testing.assert_array_equal(c_r, c_w)
    np.testing.assert_allclose(ref.energy(can, pose, q), e_w, rtol=1e-3)


def test_dense_matching_against_default_warp(barrett, can):
    """Default warpgrasp: identical matches where it is exact (true distance <= nn_exact_radius); E* close."""
    cfg = PlannerConfig(device="cpu")
    planner = Planner(barrett, cfg)
    ref = TorchPlanner(barrett, PlannerConfig(device="cpu"), device="cpu")
    pose, q = _near_starts(planner, can, 8, np.random.default_rng(7))
    nn_w, _, c_w, _ = _warp_matches(planner, planner.object_data(can), pose, q)
    nn_r, d_r, c_r = ref.match(can, pose, q)
    near = d_r <= cfg.nn_exact_radius
    assert near.mean() > 0.05
    assert (nn_r[near] == nn_w[near]).mean() > 0.999
    np.testing.assert_array_equal(c_r, c_w)  # contacts lie among the nearest points: exact in both
    # far points (> r_exact) use warpgrasp's voxel seed, so E* differs by up to ~0.5 % on these poses
    np.testing.assert_allclose(ref.energy(can, pose, q), planner.energy(can, pose, q), rtol=2e-2)


def test_optimisation_follows_warpgrasp(barrett, can):
    """2 outer x 10 inner steps from identical starts, exact matching in both: the same trajectory."""
    cfg = PlannerConfig(device="cpu", outer_iterations=2)
    planner = Planner(barrett, cfg)
    ref = TorchPlanner(barrett, cfg, device="cpu")
    exact = ObjectData(can, "cpu", cfg.nn_max_radius, r_exact=1.0)
    wrist, q = ref.start_poses(can, 8, seed=0)
    stages = planner.stages(8)
    state = stages.state
    state.load(wrist, q)
    stages.descent.run(exact, cfg.outer_iterations * cfg.inner_iterations)
    w_w, q_w = state.pose()
    stages.measure.match(exact, state.all_active)
    e_w = stages.energy.evaluate(exact, state.all_active).numpy()
    res = ref.plan(can, 8, starts=(wrist, q))
    moved = np.abs(w_w[:, :3] - wrist[:, :3]).max()
    assert moved > 5e-3  # the starts really moved
    np.testing.assert_allclose(res["wrist_pose"][:, :3], w_w[:, :3], atol=2e-3)
    np.testing.assert_allclose(np.abs((res["wrist_pose"][:, 3:] * w_w[:, 3:]).sum(1)), 1.0, atol=1e-4)
    np.testing.assert_allclose(res["q"], q_w, atol=2e-2)
    np.testing.assert_allclose(res["energy"], e_w, rtol=5e-2)
    np.testing.assert_array_equal(res["converged"], state.converged.numpy().astype(bool))


def test_short_plan_energies_correlate(barrett, can):
    # the reference is the paper's descent: one roll per start, no approach or closing stage after it
    # (the paper's roll is the sampled one: no roll aligned to the object's minor axis)
    cfg = PlannerConfig(device="cpu", outer_iterations=3, rolls=1, approach_iterations=0, closing_iterations=0,
                        aligned_rolls=False)
    grasps = Planner(barrett, cfg).plan(can, 8, seed=0)
    ref = TorchPlanner(barrett, cfg, device="cpu", batch_size=4)  # two batches
    starts = warp_starts(barrett, can, 8, seed=0, config=cfg)
    wrist, _ = ref.start_poses(can, 8, seed=0)
    np.testing.assert_allclose(starts[0], wrist, atol=1e-6)  # no push-back needed on the can
    res = ref.plan(can, 8, seed=0)
    assert set(res) >= {"wrist_pose", "q", "energy", "converged", "seconds"}
    assert res["wrist_pose"].shape == (8, 7) and res["q"].shape == (8, len(barrett.joint_names))
    assert np.isfinite(res["energy"]).all() and (res["energy"] > 0).all() and res["seconds"] > 0
    ratio = res["energy"] / grasps.energy
    assert 0.5 < np.median(ratio) < 2.0, ratio
    assert (ratio > 0.1).all() and (ratio < 10).all(), ratio
    if len(np.unique(grasps.energy)) > 2:
        assert np.corrcoef(np.log(res["energy"]), np.log(grasps.energy))[0, 1] > 0.3


def test_energy_batches_and_device_argument(barrett, can):
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    pose, q = _near_starts(planner, can, 5, np.random.default_rng(3))
    a = TorchPlanner(barrett, replace(PlannerConfig(), device="cpu"), device=torch.device("cpu"), batch_size=2)
    b = TorchPlanner(barrett, PlannerConfig(), device="cpu")
    e = a.energy(can, pose, q)
    assert e.dtype == np.float32 and e.shape == (5,)
    np.testing.assert_allclose(e, b.energy(can, pose, q), rtol=1e-6)
