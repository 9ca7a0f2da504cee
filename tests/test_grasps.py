"""GraspSet file format: round trip, documented fields, atomic writes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from warpgrasp.grasps import GraspSet


def _set(g=5, j=3):
    rng = np.random.default_rng(0)
    q = rng.normal(size=(g, 4))
    pose = np.concatenate([rng.normal(size=(g, 3)), q / np.linalg.norm(q, axis=1, keepdims=True)], 1)
    return GraspSet(pose, [f"j{i}" for i in range(j)], rng.normal(size=(g, j)), rng.random(g), rng.random(g) > 0.5,
                    rng.normal(size=(g, 3)), {"hand": "x", "seed": 3}, {"eps": rng.random(g).astype(np.float32)})


def test_round_trip(tmp_path):
    gs = _set()
    path = gs.save(tmp_path / "g.npz")
    back = GraspSet.load(path)
    for k in ("wrist_pose", "joint_positions", "energy", "valid", "start_point"):
        np.testing.assert_array_equal(getattr(back, k), getattr(gs, k))
    assert back.joint_names == gs.joint_names and back.meta == gs.meta
    np.testing.assert_array_equal(back.extra["eps"], gs.extra["eps"])
    with np.load(path) as f:
        assert f["wrist_pose"].dtype == np.float32 and f["wrist_pose"].shape == (5, 7)
        assert f["joint_names"].dtype.kind == "U" and f["valid"].dtype == bool
        assert json.loads(str(f["meta"]))["hand"] == "x"
    assert not list(tmp_path.glob("*.tmp*")), "temporary file left behind"
    # normal permissions (a colleague can read a dataset), not mkstemp's 0600
    import os
    import stat

    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask


def test_best_and_subset():
    gs = _set(8)
    best = gs.best(3)
    assert len(best) == min(3, gs.num_valid) and best.valid.all()
    assert (np.diff(best.extra["eps"]) <= 0).all(), "best ranks by quality (epsilon), highest first"
    assert best.extra["eps"][0] == gs.extra["eps"][gs.valid].max()
    assert len(gs.subset(gs.valid)) == gs.num_valid
    # ties in epsilon (e.g. all without force closure) fall back to the lowest energy; no eps column: energy
    gs.extra["eps"][:] = 0.0
    assert (np.diff(gs.best(3).energy) >= 0).all()
    del gs.extra["eps"]
    assert (np.diff(gs.best(3).energy) >= 0).all()


def test_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        GraspSet.load(tmp_path / "none.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="not a warpgrasp GraspSet"):
        GraspSet.load(tmp_path / "other.npz")
    with pytest.raises(ValueError, match="rows"):
        GraspSet(np.zeros((2, 7)), ["a"], np.zeros((2, 1)), np.zeros(2), np.zeros(2, bool), np.zeros((2, 3)),
                 extra={"eps": np.zeros(3)})
