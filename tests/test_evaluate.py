"""Tests of warpgrasp.evaluate: the harness with a stand-in planner and hand (report fields, npz columns, resume,
noise, physics hook, CLI), and end to end with the bundled Barrett hand and planner on CPU."""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from warpgrasp.grasps import GraspSet
from warpgrasp.metrics import epsilon_from_contacts

ev = importlib.import_module("warpgrasp.evaluate")  # ``warpgrasp.evaluate`` the attribute is the function
eval_cli = importlib.import_module("warpgrasp.eval_cli")

AXES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)
RADIUS = 0.05


class SixPointHand:
    """Six one-sample links 1 mm off a 5 cm sphere centred on the wrist: epsilon of 6 symmetric contacts."""

    name = "sixpoint"
    urdf_sha256 = "0" * 64
    joint_names = ["j0"]
    link_names = [f"l{i}" for i in range(6)]
    point_link = np.arange(6)

    def surface_points(self, wrist_pose, q):
        pose = np.asarray(wrist_pose, np.float64).reshape(-1, 7)
        pts = np.stack([Rotation.from_quat(w[3:]).apply((RADIUS + 0.001) * AXES) + w[:3] for w in pose])
        return pts.astype(np.float32), np.zeros_like(pts, np.float32)

    def link_meshes_world(self, wrist_pose, q):
        return [None] * 6


class FakePlanner:
    """Even rows valid (grasp at the centre), odd rows invalid (hand 1 m away)."""

    def __init__(self):
        self.calls = []

    def plan(self, obj, num_starts, seed):
        self.calls.append(obj)
        rng = np.random.default_rng(seed)
        valid = np.arange(num_starts) % 2 == 0
        pose = np.zeros((num_starts, 7), np.float32)
        pose[:, 3:] = [0.0, 0.0, 0.0, 1.0]
        pose[~valid, 0] = 1.0
        start = obj.points[rng.choice(len(obj.points), num_starts, replace=False)]
        meta = {"timings": {"total_s": 0.01 * num_starts}}
        return GraspSet(pose, ["j0"], np.zeros((num_starts, 1)), np.ones(num_starts), valid, start, meta)

    def energy(self, obj, wrist_pose, joint_positions):
        return np.full(len(wrist_pose), 0.25, np.float32)


class NoPlanner:
    def plan(self, *a, **k):
        raise AssertionError("should have resumed")


@pytest.fixture()
def objects(tmp_path):
    folder = tmp_path / "objects"
    folder.mkdir()
    trimesh.creation.icosphere(subdivisions=4, radius=RADIUS).export(folder / "ball.obj")
    trimesh.creation.icosphere(subdivisions=4, radius=RADIUS).export(folder / "ball_coarse.obj")
    (folder / "objects.json").write_text(json.dumps([{"file": "ball.obj", "category": "sphere"}]))
    return folder


def _run(objects, out, planner=None, **kw):
    config = ev.EvalConfig(**{"starts": 8, "render": False, "num_points": 512, **kw})
    return ev.evaluate(SixPointHand(), [objects], out, config, planner=planner or FakePlanner(), log=None)


FIELDS = ("starts", "valid", "valid_fraction", "eps_mean", "eps_force_closure_fraction", "penetration_mm_mean",
          "seconds", "ms_per_valid_grasp")


def test_report_and_npz_columns(objects, tmp_path):
    out = tmp_path / "run" / "report.json"
    report = _run(objects, out)
    on_disk = json.loads(out.read_text())
    assert on_disk == json.loads(json.dumps(report))
    assert set(on_disk["objects"]) == {"ball", "ball_coarse"}
    assert on_disk["objects"]["ball"]["category"] == "sphere"
    assert on_disk["objects"]["ball_coarse"]["category"] == "uncategorized"
    exact = epsilon_from_contacts(RADIUS * AXES, -AXES, np.zeros(3), RADIUS)
    for row in [*on_disk["objects"].values(), *on_disk["categories"].values(), on_disk["overall"]]:
        for key in FIELDS:
            assert row[key] is not None, key
        assert row["starts"] == (16 if "objects" in row and row["objects"] == 2 else 8)
        assert row["valid_fraction"] == 0.5
        assert row["eps_force_closure_fraction"] == 1.0
        assert row["eps_mean"] == pytest.approx(exact, rel=0.05)  # icosphere facets tilt the normals
        assert row["penetration_mm_mean"] == pytest.approx(0.0, abs=0.1)
        assert row["ms_per_valid_grasp"] == pytest.approx(1e3 * row["seconds"] / row["valid"])
    assert on_disk["overall"]["objects"] == 2
    assert on_disk["config"]["starts"] == 8
    g = GraspSet.load(tmp_path / "run" / "ball.npz")
    for col in ("eps", "bsm", "penetration"):
        assert g.extra[col].shape == (8,) and g.extra[col].dtype == np.float32
        assert np.isnan(g.extra[col][~g.valid]).all() and np.isfinite(g.extra[col][g.valid]).all()
    np.testing.assert_allclose(g.extra["bsm"][g.valid], 0.25)
    assert g.meta["eval"]["complete"] and g.meta["eval"]["starts"] == 8


def test_metric_sample_measures_a_subset(objects, tmp_path):
    """With metric_sample, only that many valid grasps per object are measured (the rest NaN); they still
    count as valid, and the means are over the measured ones."""
    report = _run(objects, tmp_path / "report.json", metric_sample=2)
    g = GraspSet.load(tmp_path / "ball.npz")
    measured = np.isfinite(g.extra["eps"])
    assert measured.sum() == 2 and (measured <= g.valid).all() and g.valid.sum() == 4
    row = report["objects"]["ball"]
    assert row["valid"] == 4 and row["measured"] == 2 and row["eps_force_closure_fraction"] == 1.0
    with pytest.raises(ValueError, match="EvalConfig.metric_sample must be None or >= 1"):
        ev.EvalConfig(metric_sample=0)


def test_resume_skips_complete_objects(objects, tmp_path):
    out = tmp_path / "report.json"
    first = _run(objects, out)
    mtime = (tmp_path / "ball.npz").stat().st_mtime_ns
    assert _run(objects, out, planner=NoPlanner()) == first
    assert (tmp_path / "ball.npz").stat().st_mtime_ns == mtime
    # different settings, overwrite, or an incomplete file: planned again
    planner = FakePlanner()
    _run(objects, out, planner=planner, seed=1)
    assert len(planner.calls) == 2
    _run(objects, out, planner=planner, seed=1, overwrite=True)
    assert len(planner.calls) == 4
    g = GraspSet.load(tmp_path / "ball.npz")
    del g.extra["eps"]
    g.save(tmp_path / "ball.npz")
    _run(objects, out, planner=planner, seed=1)
    assert len(planner.calls) == 5
    assert not list(tmp_path.glob("*.tmp*"))  # atomic writes leave nothing behind


def test_noise_reaches_only_the_planner(objects, tmp_path):
    planner = FakePlanner()
    report = _run(objects, tmp_path / "report.json", planner=planner, noise_std=0.002)
    seen = planner.calls[0]
    assert seen.mesh is None and "noise" in seen.source
    assert report["config"]["noise_std"] == 0.002
    # the metrics use the clean sphere: the same six contacts as without noise
    assert report["overall"]["eps_force_closure_fraction"] == 1.0


def test_validate_hook_adds_sim_columns(objects, tmp_path):
    def validate(grasps, hand, obj):
        out = grasps.subset(np.arange(len(grasps)))
        out.extra["sim_success"] = np.arange(len(grasps)) % 2 == 0
        out.extra["sim_translation"] = np.zeros(len(grasps), np.float32)
        return out

    config = ev.EvalConfig(starts=8, render=False, num_points=512)
    report = ev.evaluate(SixPointHand(), [objects / "ball.obj"], tmp_path / "r.json", config,
                         planner=FakePlanner(), validate=validate, log=None)
    row = report["overall"]
    assert row["sim_success_fraction"] == 0.5 and row["sim_valid_fraction"] == 0.25
    g = GraspSet.load(tmp_path / "ball.npz")
    assert g.extra["sim_success"].dtype == bool and not g.extra["sim_success"][~g.valid].any()
    assert np.isnan(g.extra["sim_translation"][~g.valid]).all()
    assert "after physics" in ev.format_table([report])


def test_png_of_start_locations(objects, tmp_path):
    from warpgrasp.render import read_png

    config = ev.EvalConfig(starts=8, render=True, num_points=512)
    ev.evaluate(SixPointHand(), [objects / "ball.obj"], tmp_path / "r.json", config, planner=FakePlanner(),
                device="cpu", log=None)
    img = read_png(tmp_path / "ball.png")
    assert img.ndim == 3 and img.shape[1] == 4 * img.shape[0]  # four square views side by side
    green = (img[..., 1] > 150) & (img[..., 0] < 80) & (img[..., 2] < 100)
    black = img.max(axis=2) < 30
    assert green.any() and black.any()


def test_summaries_without_valid_grasps_are_json():
    row = ev.summarize(10, [], [], [], seconds=1.0)
    assert row["valid"] == 0 and row["valid_fraction"] == 0.0
    assert row["eps_mean"] is None and row["ms_per_valid_grasp"] is None
    json.dumps(row, allow_nan=False)


def test_find_objects(objects, tmp_path):
    files = ev.find_objects([objects])
    assert [f.name for f in files] == ["ball.obj", "ball_coarse.obj"]  # objects.json skipped
    assert ev.find_objects([objects / "ball.obj", objects]) == files[:1] + files[1:]
    with pytest.raises(FileNotFoundError, match="not found"):
        ev.find_objects([tmp_path / "nope.obj"])
    other = tmp_path / "other"
    other.mkdir()
    (other / "ball.stl").write_bytes((objects / "ball.obj").read_bytes())
    with pytest.raises(ValueError, match="share stems"):
        ev.find_objects([objects, other])
    with pytest.raises(ValueError, match="starts"):
        ev.EvalConfig(starts=0)


def test_format_table_has_paper_rows():
    row = ev.summarize(100, [0.2] * 70, [0.0] * 70, [1.0] * 70, seconds=2.1)
    text = ev.format_table([{"hand": "barrett", "device": "cpu", "overall": row}])
    assert "0.201" in text and "67.66" in text and "0.030" in text
    assert "warpgrasp barrett [cpu]" in text and "70.00" in text and "0.030" in text


def test_cli_parses_and_runs(objects, tmp_path, monkeypatch, capsys):
    parser = argparse.ArgumentParser(prog="warpgrasp")
    eval_cli.add_eval_parser(parser.add_subparsers(dest="command"))
    out = tmp_path / "cli" / "report.json"
    args = parser.parse_args(["eval", "--hand", "sixpoint", "--objects", str(objects), "--starts", "4",
                              "--device", "cpu", "--seed", "3", "--noise-std", "0", "--out", str(out),
                              "--no-png", "--num-points", "512"])
    monkeypatch.setattr(eval_cli, "_load_hand", lambda name, mesh_roots=(): SixPointHand())
    monkeypatch.setattr(ev, "_make_planner", lambda hand, device: FakePlanner())
    assert eval_cli.run_eval(args) == 0
    text = capsys.readouterr().out
    assert "[1/2] ball:" in text and "[2/2] ball_coarse:" in text and "valid proportion" in text
    assert json.loads(out.read_text())["config"]["seed"] == 3
    bad = parser.parse_args(["eval", "--hand", "x", "--objects", str(tmp_path / "missing"), "--out", str(out)])
    assert eval_cli.run_eval(bad) == 2


# ------------------------------------------------------------------------------------------ end to end
def _bundled_barrett():
    from warpgrasp.assets import ASSETS_DIR
    from warpgrasp.hand import BUNDLED_HANDS

    return ASSETS_DIR / "hands" / BUNDLED_HANDS["barrett"], ASSETS_DIR / "objects" / "can.obj"


@pytest.mark.skipif(not all(p.is_file() for p in _bundled_barrett()), reason="bundled Barrett or can.obj missing")
def test_end_to_end_barrett_on_cpu(tmp_path):
    from warpgrasp.hand import Hand

    _, can = _bundled_barrett()
    hand = Hand.load("barrett")
    out = tmp_path / "report.json"
    report = ev.evaluate(hand, [can], out, ev.EvalConfig(starts=16, render=False), device="cpu", log=None)
    row = json.loads(out.read_text())["objects"]["can"]
    for key in FIELDS:
        assert key in row
    assert row["starts"] == 16 and 0 <= row["valid"] <= 16 and row["seconds"] > 0
    g = GraspSet.load(tmp_path / "can.npz")
    assert len(g) == 16
    for col in ("eps", "bsm", "penetration"):
        c = g.extra[col]
        assert c.shape == (16,) and c.dtype == np.float32
        assert np.isnan(c[~g.valid]).all() and np.isfinite(c[g.valid]).all()
    assert (g.extra["eps"][g.valid] >= 0).all() and (g.extra["penetration"][g.valid] >= 0).all()
    assert report["overall"]["starts"] == 16


def _bench(name: str):
    path = Path(__file__).resolve().parents[1] / "bench" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"bench_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", ["table1", "noise_table"])
def test_bench_skips_without_objects(name, tmp_path, capsys):
    assert _bench(name).main(["--objects", str(tmp_path / "absent"), "--out", str(tmp_path)]) == 0
    assert "skip" in capsys.readouterr().out


@pytest.mark.skipif(not _bench("table1").DEFAULT_OBJECTS.is_dir(), reason="dev objects absent")
def test_bench_scripts_at_ci_size(tmp_path, capsys):
    args = ["--device", "cpu", "--starts", "4", "--max-objects", "1", "--out", str(tmp_path)]
    assert _bench("table1").main(args + ["--no-png"]) == 0
    text = capsys.readouterr().out
    assert "Ours (B), paper" in text and "warpgrasp barrett" in text and "warpgrasp schunk_svh" in text
    rows = json.loads((tmp_path / "table.json").read_text())
    assert [r["hand"] for r in rows] == ["barrett", "schunk_svh"] and all(0 <= r["valid"] <= 1 for r in rows)
    assert _bench("noise_table").main(args + ["--hands", "barrett", "--sigmas", "0", "0.005"]) == 0
    text = capsys.readouterr().out
    assert "valid proportion (%)" in text and "67.66" in text and "55.98" in text
