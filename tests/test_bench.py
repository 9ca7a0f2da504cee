"""The speed benchmark runs in its tiny CPU form (so the GPU script does not rot)."""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))


def test_plan_speed_quick(tmp_path, capsys):
    import plan_speed

    out = tmp_path / "ps.json"
    assert plan_speed.main(["--device", "cpu", "--quick", "--no-torch", "--no-record", "--hands", "barrett",
                            "--out", str(out)]) == 0
    table = capsys.readouterr().out.strip().splitlines()
    assert table[-2].split()[0] == "card" and "barrett" in table[-1]
    runs = json.loads(out.read_text())["runs"]
    assert runs[0]["warp"]["seconds"] > 0 and runs[0]["starts"] == 8


def test_startup_quick(tmp_path, capsys):
    """bench/startup.py on one hand and 4 starts: every column is filled and the cached load is the fast one."""
    import startup

    out = tmp_path / "startup.json"
    assert startup.main(["--hands", "barrett", "--starts", "4", "--out", str(out)]) == 0
    table = capsys.readouterr().out.strip().splitlines()
    assert table[0].split()[:2] == ["hand", "import"] and table[-1].split()[0] == "barrett"
    row = json.loads(out.read_text())["rows"][0]
    assert row["load_cached"] < row["load_cold"] and 0 < row["planning"] < row["plan_wall"]


def test_mask_stats_bootstrap_and_table():
    """Bootstrap over objects: the value is the pooled ratio, the interval covers it, undefined draws are counted;
    summarize pairs each cloud with the full cloud on the same objects; the table prints every condition."""
    import mask_stats
    import numpy as np
    import pytest

    units = np.array([[10, 2], [10, 0], [10, 4], [10, 1]], float)
    b = mask_stats.bootstrap(units, lambda t: t[1] / t[0], reps=500, seed=1)
    assert b["value"] == pytest.approx(7 / 40) and b["lo"] <= b["value"] <= b["hi"] and b["undefined"] == 0.0
    assert b["n"] == 4 and 0.0 <= b["lo"] and b["hi"] <= 0.4
    zero = mask_stats.bootstrap(np.array([[1, 0], [0, 0]], float), lambda t: t[1] / t[0] if t[0] else np.nan, reps=200)
    assert 0.0 < zero["undefined"] < 1.0 and zero["lo"] == zero["hi"] == 0.0
    assert mask_stats.bootstrap(np.zeros((0, 2)), lambda t: 0.0)["lo"] is None
    with pytest.raises(ValueError, match="units must be"):
        mask_stats.bootstrap(np.zeros(3), lambda t: 0.0)

    def row(full, comp, iso=(64, 30, 5, 12, 9)):
        return {lab: dict(zip(mask_stats.COLUMNS, c, strict=False)) for lab, c in (("full", full), ("completed", comp),
                                                                     ("isolated", iso))}

    rows = [row((64, 10, 4, 8, 1), (64, 6, 2, 4, 0)), row((64, 8, 2, 2, 0), (64, 8, 2, 2, 0))]
    s = mask_stats.summarize({"barrett": rows, "schunk_svh": rows[:1]}, reps=300)
    d = s["barrett"]["completed"]
    assert d["held_scene"] == 4 and d["collision"] == 0 and d["objects"] == 2
    assert d["held_scene_rate"]["value"] == pytest.approx(4 / 128)
    assert d["over_full"]["value"] == pytest.approx(4 / 6) and d["scene_over_alone"]["value"] == pytest.approx(4 / 6)
    assert "over_full" not in s["barrett"]["full"] and s["pooled"]["full"]["objects"] == 3
    assert s["barrett"]["full"]["over_isolated"]["value"] == pytest.approx(6 / 24)  # held alone, isolated: 24
    assert "over_isolated" not in s["barrett"]["isolated"] and "over_full" not in s["barrett"]["isolated"]
    text = mask_stats.table(s)
    assert text.count("\n") == 1 + 9 and "completed" in text and "0.67 [" in text and "isolated" in text
    every = mask_stats.summarize({"jaw": [row((4, 4, 4, 4, 0), (4, 4, 4, 4, 0), (4, 4, 4, 4, 0))]}, reps=50)
    line = mask_stats.table(every).splitlines()[2]  # every rate 100 %: the widest cells stay apart
    assert " 100.0 [100.0, 100.0] " in line and "4100" not in line, line


def test_one_camera_picks_the_object_and_names_bad_input(tmp_path, barrett):
    """bench/one_camera.py: the most visible object by default, by name or index; missing scene files, cameras,
    objects and invisible objects are refused by name; the picture and the drawn order on a synthetic scene."""
    import numpy as np
    import one_camera
    import pytest
    import trimesh

    from warpgrasp.data.scenes import SCENE_FORMAT
    from warpgrasp.grasps import GraspSet
    from warpgrasp.object import ObjectCloud
    from warpgrasp.render import look_at, pinhole_intrinsics, render_rgbd

    boxes = [trimesh.creation.box((0.06, 0.06, 0.1)), trimesh.creation.box((0.05, 0.05, 0.05))]
    files = []
    for k, b in enumerate(boxes):
        files.append(str(tmp_path / f"b{k}.obj"))
        b.export(files[-1])
    poses = np.array([[0.0, 0.0, 0.05, 0, 0, 0, 1], [0.2, 0.0, 0.025, 0, 0, 0, 1], [5.0, 5.0, 0.0, 0, 0, 0, 1]],
                     np.float32)  # the third object lies out of sight
    h, w = 48, 64
    K, T = pinhole_intrinsics(h, w, 55.0), look_at([0.05, -0.5, 0.4], [0.05, 0.0, 0.03])
    posed = [m.copy().apply_translation(p[:3]) for m, p in zip(boxes + [boxes[1]], poses, strict=False)]
    img = render_rgbd(posed, [1, 2, 3], K, T, (h, w), device="cpu")
    meta = np.array(f'{{"format": "{SCENE_FORMAT}", "settings": {{"table_half_size": 0.4}}}}')
    np.savez(tmp_path / "scene_0000.npz", object_names=np.array(["tall", "small", "away"]),
             object_meshes=np.array(files + files[1:]), object_poses=poses, depth=img["depth"],
             rgb=img["rgb"], instance=img["instance"].astype(np.int16), intrinsics=K[None].astype(np.float32),
             extrinsics=T[None].astype(np.float32), table_height=np.float32(0.0), meta=meta,
             hand_name=np.array("barrett"), hand_urdf=np.array(""))
    scene, i = one_camera.load(tmp_path, 0, 0, None)
    assert i == 0 and len(scene["meshes"]) == 3  # the tall box fills the most pixels
    assert one_camera.load(tmp_path / "scene_0000.npz", 0, 0, "small")[1] == 1
    assert one_camera.load(tmp_path, 0, 0, "1")[1] == 1
    for bad, match in (((tmp_path, 3, 0, None), "no scene file"), ((tmp_path, 0, 2, None), "camera 2 not in"),
                       ((tmp_path, 0, 0, "mug"), "not in the scene"), ((tmp_path, 0, 0, "7"), "out of range"),
                       ((tmp_path, 0, 0, "away"), "not visible from camera 0")):
        with pytest.raises(ValueError, match=match):
            one_camera.load(*bad)
    cloud = ObjectCloud.from_mesh(posed[0], num_points=300, seed=0)
    pose = np.array([[0.0, -0.12, 0.05, 0.7071068, 0.0, 0.0, 0.7071068]] * 2, np.float32)
    g = GraspSet(pose, barrett.joint_names, np.tile(barrett.open_q, (2, 1)), np.zeros(2), [True, True],
                 np.zeros((2, 3)))
    g.extra.update(sim_success=np.array([False, True]), eps_true=np.array([0.2, 0.05]),
                   sim_failed_phase=np.array(["collision", ""]), sim_alone_success=np.array([True, True]))
    assert one_camera._drawn(g, 3) == [1, 0]  # held first, then by epsilon
    png = one_camera.picture(scene, 0, 0, cloud, 150, g, barrett, tmp_path / "p.png", best=2, device="cpu")
    from PIL import Image

    im = Image.open(png)
    assert im.size[0] > 3 * w and im.size[1] > 3 * h
    with pytest.raises(ValueError, match="visible must be in"):
        one_camera.picture(scene, 0, 0, cloud, 301, g, barrett, tmp_path / "q.png")


def test_hold_table_summary_per_start_with_every_hypothesis():
    """hold_table's summary: one row per start counts valid and held grasps per start; rows of every roll
    hypothesis (start_index) count the starts with a valid and with a held hypothesis instead."""
    import hold_table

    best = {"hand": "h", "planner": "best", "validate": "v", "object": "o", "starts": 4, "valid": 3,
            "held": [1, 0, 1], "close_shift_mm": [1.0, 2.0, 3.0], "close_rot_deg": [0.0, 0.0, 0.0],
            "plan_s": 1.0, "sim_s": 1.0}
    every = dict(best, planner="all", valid=5, held=[1, 1, 0, 0, 1], start_index=[0, 0, 1, 2, 2],
                 close_shift_mm=[1.0] * 5, close_rot_deg=[0.0] * 5)
    lines = {r["planner"]: r for r in hold_table.summary([best, every])}
    assert (lines["best"]["valid_per_start"], lines["best"]["held_per_start"]) == (0.75, 0.5)
    assert lines["best"]["held_per_valid"] == 2 / 3
    # starts 0, 1, 2 have a valid hypothesis; 0 and 2 one that held
    assert (lines["all"]["valid_per_start"], lines["all"]["held_per_start"]) == (0.75, 0.5)
    assert lines["all"]["held_per_valid"] == 3 / 5
    assert lines["best"]["creep_mm_s_median"] is None  # rows written before the column existed
    creep = {**best, "creep_mm_s": [4.0, float("nan"), 2.0]}
    assert hold_table.summary([creep])[0]["creep_mm_s_median"] == 3.0  # grasps without force checks left out


def test_roll_replay_picks_among_a_subset_as_the_planner_would(tmp_path, capsys):
    """roll_replay: 2 starts x 4 rolls; a subset's pick is its valid hypothesis of highest eps, the oracle counts
    a start where any valid hypothesis held."""
    import roll_replay

    row = {"hand": "h", "validate": "v", "starts": 2, "all_valid": [1, 1, 0, 1, 0, 1, 0, 0],
           "all_eps": [0.1, 0.3, 0.0, 0.2, 0.0, 0.05, 0.0, 0.0], "all_energy": [1.0] * 8,
           "start_index": [0, 0, 0, 1], "roll": [0, 1, 3, 1], "held": [1, 0, 1, 1]}
    path = tmp_path / "rows.jsonl"
    path.write_text(json.dumps(row) + "\n")
    parts = roll_replay.load([path])[("h", "v")]
    assert roll_replay.held_per_start(parts, [0, 2]) == 0.5  # start 0: roll 0 held; start 1: nothing valid
    assert roll_replay.held_per_start(parts, [0, 1, 2, 3]) == 0.5  # start 0 picks roll 1 (eps 0.3): failed
    assert roll_replay.held_per_start(parts, [1, 3]) == 0.5
    assert roll_replay.main([str(path), "--subsets", "0,2"]) == 0
    out = capsys.readouterr().out
    assert "0,2 0.50" in out and "all 4 0.50" in out and "oracle 1.00" in out
    saved = tmp_path / "saved.json"  # a results file keeps the rows under "rows"
    saved.write_text(json.dumps({"command": "c", "rows": [row]}))
    assert roll_replay.held_per_start(roll_replay.load([saved])[("h", "v")], [0, 2]) == 0.5


def test_cuda_compile_table(tmp_path, capsys):
    """bench/cuda_compile.py compiles kernel modules for a CUDA architecture with NVRTC (no GPU needed) and
    prints one row per module and the total; modules without kernels are skipped."""
    import cuda_compile
    import pytest

    out = tmp_path / "cc.json"
    try:
        assert cuda_compile.main(["--modules", "neighbors", "math", "--json", str(out)]) == 0
    except RuntimeError as exc:  # a Warp without CUDA support
        pytest.skip(f"no CUDA compilation here: {exc}")
    table = capsys.readouterr().out.strip().splitlines()
    assert table[0].split()[0] == "module" and table[1].split()[0] == "neighbors" and table[-1].split()[0] == "total"
    data = json.loads(out.read_text())
    assert data["arch"] == 90 and set(data["seconds"]) == {"neighbors"} and data["seconds"]["neighbors"] > 0


def test_scene_why_stages_heights_and_a_bundled_scene(tmp_path, capsys):
    """bench/scene_why.py: a hypothesis stops at its earliest failed criterion (valid ones at "valid"), a start at
    the latest stage of its hypotheses; contact heights are shares of the object's height; on a scene of two
    bundled object every start gets a stage and, validated, every valid grasp an outcome."""
    import numpy as np
    import scene_why
    import trimesh

    extra = {"start_free": np.array([0, 1, 1, 1, 1, 1, 1], bool),
             "start_dropped": np.array([1, 1, 0, 0, 0, 0, 0], bool),
             "converged": np.array([1, 1, 0, 1, 1, 1, 1], bool), "box_points": np.array([0, 0, 0, 3, 0, 0, 0]),
             "self_collisions": np.zeros(7, int), "contact_links": np.array([4, 4, 4, 4, 1, 4, 4]),
             "eps": np.array([0.1, 0.1, 0.1, 0.1, 0.1, 0.0, 0.1]),
             "obstacle_collision": np.zeros(7, bool)}
    valid = np.array([0, 0, 0, 0, 0, 0, 1], bool)
    got = scene_why.hypothesis_stages(extra, valid, min_contact_links=2, min_epsilon=0.02)
    assert got.tolist() == ["not_free", "dropped", "not_converged", "box", "few_links", "no_closure", "valid"]
    del extra["obstacle_collision"]  # a missing column fails nothing
    assert scene_why.hypothesis_stages(extra, np.zeros(7, bool), 2, 0.02)[-1] == "other"
    starts = scene_why.start_stages(np.array(["dropped", "no_closure", "box", "not_free"], dtype=object), 2)
    assert starts.tolist() == ["no_closure", "box"]

    box = trimesh.creation.box((0.1, 0.1, 0.1))
    box.apply_translation([0, 0, 0.05])  # z from 0 to 0.1
    pts = np.array([[0.05, 0.0, 0.02], [-0.05, 0.0, 0.08], [0.2, 0.0, 0.05]])  # two on the sides, one far
    lo, md = scene_why.contact_heights(pts, box, 0.002)
    assert np.isclose(lo, 0.2) and np.isclose(md, 0.5)
    assert np.isnan(scene_why.contact_heights(pts[2:], box, 0.002)[0])

    objects = Path(__file__).resolve().parents[1] / "assets" / "objects"
    assert scene_why.main(["--hands", "barrett", "--objects", str(objects), "--scenes", "1", "--objects-per-scene",
                           "1", "--cameras", "1", "--starts", "3", "--validate", "--device", "cpu",
                           "--out", str(tmp_path)]) == 0
    rows = json.loads((tmp_path / "why_barrett.json").read_text())
    assert len(rows) == 2 and {r["condition"] for r in rows} == {"full", "isolated"}
    assert all(len(r["start_stage"]) == 3 and set(r["start_stage"]) <= set(scene_why.STAGES) for r in rows)
    for r in rows:
        assert len(r["valid"]) == r["start_stage"].count("valid")
        assert all("held" in v and -0.05 <= v["lowest"] <= v["median"] <= 1.05 for v in r["valid"])
    assert "barrett      full" in capsys.readouterr().out


def test_mask_table_ci_size_on_bundled_objects(tmp_path, capsys):
    """bench/mask_table.py at its CI size on a scene of two bundled objects: a row per object with each asked
    condition at the asked starts, the summary file, and a rerun that resumes (plans nothing again)."""
    import mask_table

    objects = Path(__file__).resolve().parents[1] / "assets" / "objects"
    argv = ["--hands", "barrett", "--objects", str(objects), "--scenes", "1", "--objects-per-scene", "2", "--cameras",
            "1", "--starts", "2", "--conditions", "full", "isolated", "--device", "cpu", "--out", str(tmp_path)]
    assert mask_table.main(argv) == 0
    rows_path = tmp_path / "barrett" / "rows.json"
    rows = json.loads(rows_path.read_text())
    assert len(rows) == 2 and all(r["full"]["starts"] == 2 and r["isolated"]["starts"] == 2 for r in rows.values())
    assert all(r["isolated"]["obstacle_hits"] == 0 for r in rows.values())  # no obstacles, nothing to hit
    summary = json.loads((tmp_path / "summary.json").read_text())["summary"]["barrett"]
    assert set(summary) == {"full", "isolated"} and summary["full"]["starts"] == 4
    first = capsys.readouterr().out
    assert "barrett scene 0" in first
    assert mask_table.main(argv) == 0
    assert "barrett scene 0" not in capsys.readouterr().out  # every row done: nothing planned again
    assert json.loads(rows_path.read_text()) == rows
