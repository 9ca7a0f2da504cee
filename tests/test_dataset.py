"""warpgrasp.data.dataset: shards, index, resume after SIGKILL, refused settings changes, bad meshes, Ray."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from warpgrasp.assets import ASSETS_DIR
from warpgrasp.data import DatasetConfig, build_dataset, load_dataset
from warpgrasp.grasps import GraspSet

STARTS = 4


def _objects(tmp: Path, names=("box", "can", "sphere"), bad: bool = True) -> Path:
    d = tmp / "objects"
    d.mkdir()
    for n in names:
        (d / f"{n}.obj").write_bytes((ASSETS_DIR / "objects" / f"{n}.obj").read_bytes())
    if bad:
        (d / "open_triangle.obj").write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n")  # not watertight
        (d / "garbage.stl").write_text("this is not a mesh\n")
    return d


def _shards(ds: Path) -> list[Path]:
    """The finished shards <object>.npz (not the temp files of one being written)."""
    if not (ds / "grasps").is_dir():
        return []
    return sorted(p for p in (ds / "grasps").glob("*.npz") if p.name.count(".") == 1)


def _same(a: GraspSet, b: GraspSet) -> None:
    np.testing.assert_array_equal(a.wrist_pose, b.wrist_pose)
    np.testing.assert_array_equal(a.joint_positions, b.joint_positions)
    np.testing.assert_array_equal(a.valid, b.valid)
    np.testing.assert_array_equal(a.energy, b.energy)
    assert sorted(a.extra) == sorted(b.extra)
    for k in a.extra:
        np.testing.assert_array_equal(a.extra[k], b.extra[k])


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted run over three good and two bad object files."""
    tmp = tmp_path_factory.mktemp("ref")
    objs = _objects(tmp)
    summary = build_dataset("barrett", objs, tmp / "ds", DatasetConfig(starts=STARTS), progress=False)
    return objs, tmp / "ds", summary


def test_layout_index_and_bad_meshes(reference):
    objs, ds, summary = reference
    index, shards = load_dataset(ds)
    assert index["format"] == "warpgrasp-dataset/1" and index["hand"]["name"] == "barrett"
    assert len(index["hand"]["sha256"]) == 64 and index["settings"]["starts"] == STARTS
    assert sorted(shards) == ["box", "can", "sphere"]
    st = index["objects"]
    assert st["open_triangle"]["status"] == "failed" and "watertight" in st["open_triangle"]["error"]
    assert st["garbage"]["status"] == "failed" and st["garbage"]["shard"] is None
    for name, g in shards.items():
        assert len(g) == STARTS and "eps" in g.extra
        assert st[name]["valid"] == g.num_valid and st[name]["starts"] == STARTS
        assert g.meta["dataset"]["settings_sha256"] == index["settings_sha256"]
        mode = (ds / st[name]["shard"]).stat().st_mode & 0o777
        assert mode == 0o666 & ~_umask(), oct(mode)  # readable by colleagues, not mkstemp's 0600
    t = summary["totals"]
    assert (t["objects"], t["done"], t["failed"]) == (5, 3, 2)
    assert t["valid"] == sum(g.num_valid for g in shards.values()) and t["valid"] > 0
    assert json.loads((ds / "summary.json").read_text())["totals"] == t


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def test_rerun_skips_done_shards_and_refuses_other_settings(reference, tmp_path):
    objs, ds, _ = reference
    before = {p.name: p.stat().st_mtime_ns for p in (ds / "grasps").glob("*.npz")}
    again = build_dataset("barrett", objs, ds, DatasetConfig(starts=STARTS), progress=False)
    assert {p.name: p.stat().st_mtime_ns for p in (ds / "grasps").glob("*.npz")} == before  # nothing rewritten
    assert again["planned_this_run"] == 2  # only the two bad files are tried again
    with pytest.raises(ValueError, match="other settings.*starts"):
        build_dataset("barrett", objs, ds, DatasetConfig(starts=STARTS + 1), progress=False)
    with pytest.raises(ValueError, match="other settings.*hand"):
        build_dataset("schunk_svh", objs, ds, DatasetConfig(starts=STARTS), progress=False)


def test_overwrite_rebuilds(tmp_path):
    objs = _objects(tmp_path, names=("box",), bad=False)
    ds = tmp_path / "ds"
    build_dataset("barrett", objs, ds, DatasetConfig(starts=2), progress=False)
    s = build_dataset("barrett", objs, ds, DatasetConfig(starts=3), overwrite=True, progress=False)
    assert s["totals"]["starts"] == 3 and len(GraspSet.load(ds / "grasps" / "box.npz")) == 3


def test_sigkill_mid_run_then_resume_matches_uninterrupted(reference, tmp_path):
    """Kill the command line with SIGKILL once the first shard exists, rerun it, compare with the reference."""
    objs, ref_ds, _ = reference
    ds = tmp_path / "ds"
    cmd = [sys.executable, "-m", "warpgrasp.cli", "dataset", "--hand", "barrett", "--objects", str(objs),
           "--starts", str(STARTS), "--out", str(ds), "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 600
        while time.time() < deadline and proc.poll() is None:
            if _shards(ds):
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the run finished before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
    done = _shards(ds)
    assert 1 <= len(done) < 3
    for p in done:  # every shard there is complete (a temp file of the one in progress may remain)
        GraspSet.load(p)
    s = build_dataset("barrett", objs, ds, DatasetConfig(starts=STARTS), progress=False)
    assert s["planned_this_run"] == 5 - len(done)
    assert _shards(ds) == [ds / "grasps" / f"{n}.npz" for n in ("box", "can", "sphere")]
    assert not [p for p in (ds / "grasps").iterdir() if p.name.count(".") > 1]  # stale temp files removed
    _, shards = load_dataset(ds)
    _, ref = load_dataset(ref_ds)
    assert sorted(shards) == sorted(ref)
    for name in ref:
        _same(shards[name], ref[name])


def test_validated_shard_has_sim_columns(tmp_path):
    objs = _objects(tmp_path, names=("box",), bad=False)
    s = build_dataset("barrett", objs, tmp_path / "ds", DatasetConfig(starts=2, validate=True), progress=False)
    g = GraspSet.load(tmp_path / "ds" / "grasps" / "box.npz")
    assert g.extra["sim_success"].dtype == bool and len(g.extra["sim_success"]) == 2
    assert not g.extra["sim_success"][~g.valid].any()  # only valid grasps are simulated
    assert s["totals"]["sim_success"] == int(g.extra["sim_success"].sum())


@pytest.mark.slow
def test_ray_local_cluster_matches_in_process(reference, tmp_path):
    """Two Ray workers (one good object each, plus a bad file): the same shards as the in-process run."""
    ray = pytest.importorskip("ray")
    _, ref_ds, _ = reference
    objs = _objects(tmp_path, names=("box", "sphere"), bad=False)
    (objs / "open_triangle.obj").write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n")
    ds = tmp_path / "ds"
    s = build_dataset("barrett", objs, ds, DatasetConfig(starts=STARTS), ray="local",
                      ray_options={"init": {"num_cpus": 2}}, progress=False)
    assert not ray.is_initialized()  # the cluster this call started is shut down
    assert (s["totals"]["done"], s["totals"]["failed"]) == (2, 1)
    assert "watertight" in s["objects"]["open_triangle"]["error"]
    index, shards = load_dataset(ds)
    _, ref = load_dataset(ref_ds)
    assert index["settings_sha256"] == load_dataset(ref_ds)[0]["settings_sha256"]
    for name in ("box", "sphere"):
        _same(shards[name], ref[name])
