"""The command line: plan and demo outputs, one-line errors that name the flag or file and come before any
heavy work, no partial files, help and defaults of every sub-command, a quiet Warp."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
import warp as wp
from conftest import ROOT

from warpgrasp.cli import build_parser, main
from warpgrasp.grasps import GraspSet

FAST = ["--starts", "6", "--object-points", "512"]


def test_plan_writes_a_graspset(tmp_path, capsys):
    out = tmp_path / "g.npz"
    assert main(["plan", "--hand", "barrett", "--object", "box", "--out", str(out), *FAST]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1, "plan prints exactly one line"
    assert "6 starts" in lines[0] and "valid" in lines[0] and "ms per valid grasp" in lines[0] and " on cpu" in lines[0]
    g = GraspSet.load(out)
    assert len(g) == 6 and g.meta["hand"] == "barrett" and g.meta["seed"] == 0
    every = tmp_path / "all.npz"
    assert main(["plan", "--hand", "barrett", "--object", "box", "--out", str(every), "--all-hypotheses", *FAST]) == 0
    line = capsys.readouterr().out.strip()
    rolls = g.meta["config"]["rolls"]
    assert f"6 starts ({6 * rolls} hypotheses)" in line
    g_all = GraspSet.load(every)
    assert len(g_all) == 6 * rolls and g_all.meta["hypotheses"] == "all"
    np.testing.assert_array_equal(g_all.valid.reshape(6, rolls).any(1), g.valid)


def test_plan_with_a_urdf_path_the_project_never_saw(tmp_path):
    """Any URDF path works: a two-finger gripper written here."""
    from test_hand import LINK, URDF_HEAD, _joint

    body = ('<link name="palm"><collision><geometry><box size="0.08 0.04 0.02"/></geometry></collision></link>\n'
            + "".join(LINK.format(n=n) for n in ("l1", "r1"))
            + _joint("jl", "palm", "l1").replace('xyz="0 0 0.05"', 'xyz="-0.03 0 0.02"')
            + _joint("jr", "palm", "r1").replace('xyz="0 0 0.05"', 'xyz="0.03 0 0.02" rpy="0 0 3.14159"'))
    urdf = tmp_path / "gripper.urdf"
    urdf.write_text(URDF_HEAD + body + "</robot>\n")
    out = tmp_path / "g.npz"
    assert main(["plan", "--hand", str(urdf), "--object", "can.obj", "--out", str(out), *FAST]) == 0
    assert GraspSet.load(out).joint_names == ["jl", "jr"]


@pytest.mark.parametrize("case", ["nan", "missing", "few", "badurdf", "badhand"])
def test_bad_input_exits_2_without_output(tmp_path, capsys, case):
    out = tmp_path / "g.npz"
    obj, hand = tmp_path / "cloud.npy", "barrett"
    pts = np.random.default_rng(0).normal(size=(200, 3)).astype(np.float32) * 0.05
    if case == "nan":
        pts[3] = np.nan
    if case == "few":
        pts = pts[:5]
    np.save(obj, pts)
    if case == "missing":
        obj = tmp_path / "nothing.ply"
    if case == "badurdf":
        hand = str(tmp_path / "broken.urdf")
        (tmp_path / "broken.urdf").write_text("<robot name='x'><link")
    if case == "badhand":
        hand = "shadow_hand"
    code = main(["plan", "--hand", hand, "--object", str(obj), "--out", str(out), "--starts", "4"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err[-1].startswith("error: ") and len(err[-1]) < 300
    assert not out.exists() and not list(tmp_path.glob("*.tmp*"))


def test_demo(tmp_path, capsys):
    outdir = tmp_path / "demo"
    assert main(["demo", "--out-dir", str(outdir), "--starts", "24", "--object-points", "2048"]) == 0
    assert (outdir / "grasps.npz").is_file() and (outdir / "summary.json").is_file()
    png = (outdir / "grasps.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_hand_command_prints_and_draws_the_set_up(tmp_path, capsys):
    png = tmp_path / "hand.png"
    assert main(["hand", "barrett", "--png", str(png)]) == 0
    out = capsys.readouterr().out
    assert "palm: body" in out and "approach" in out and "bh_j11_joint" in out and "spread" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["hand", str(tmp_path / "missing.urdf")]) == 2


def test_show_draws_the_best_grasps_of_a_file(tmp_path, capsys):
    out = tmp_path / "g.npz"
    assert main(["plan", "--hand", "barrett", "--object", "sphere.obj", "--out", str(out), *FAST]) == 0
    g = GraspSet.load(out)
    assert g.num_valid >= 1 and "eps" in g.extra
    png = tmp_path / "best.png"
    capsys.readouterr()
    assert main(["show", str(out), "--hand", "barrett", "--object", "sphere.obj", "--png", str(png), "--num", "2"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[-1].startswith("picture of") and lines[0].startswith("grasp 0: eps")
    from warpgrasp.render import read_png

    img = read_png(png)
    rows = min(2, g.num_valid)
    assert img.shape[0] > rows * 240 + (rows - 1) * 2 and img.shape[1] > 4 * 240 + 6  # the grid, title, labels
    grid = img[-(rows * 240 + (rows - 1) * 2):, -(4 * 240 + 6):]
    assert ((grid[..., 0] > 200) & (grid[..., 1] < 60)).any(), "contacts are drawn in red"
    assert ((grid[..., 1] > 140) & (grid[..., 0] < 60) & (grid[..., 2] < 80)).any(), "the approach arrow in green"
    assert main(["show", str(out), "--hand", "schunk_svh", "--object", "sphere.obj", "--png", str(png)]) == 2


# ------------------------------------------------------------------------------------------- user errors
def _run(argv, capsys):
    """(exit status, stdout, stderr lines) of ``warpgrasp argv`` in this process (argparse errors included)."""
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err.strip().splitlines()


@pytest.fixture
def no_heavy_work(monkeypatch):
    """Fail the test when a hand is loaded or a planner built: every argument is checked before that."""
    from warpgrasp.hand import Hand
    from warpgrasp.planner import Planner

    def fail(*args, **kwargs):
        raise AssertionError("a hand or planner was built before the arguments were checked")

    monkeypatch.setattr(Hand, "__init__", fail)
    monkeypatch.setattr(Planner, "__init__", fail)


def _png(path):
    from PIL import Image

    Image.new("RGB", (8, 8), (200, 10, 10)).save(path, format="PNG")
    return path


def _plan_case(tmp_path, case):
    """argv of ``warpgrasp plan`` for one bad input, and the text the one error line must contain."""
    out = tmp_path / "g.npz"
    obj = "can"
    extra = []
    if case == "empty .npy":
        (obj := tmp_path / "cloud.npy").write_bytes(b"")
        want = str(obj)
    elif case == "empty .npz":
        (obj := tmp_path / "cloud.npz").write_bytes(b"")
        want = str(obj)
    elif case == "png renamed .obj":
        obj, want = _png(tmp_path / "picture.obj"), "not a mesh"
    elif case == "png renamed .npy":
        obj, want = _png(tmp_path / "picture.npy"), str(tmp_path / "picture.npy")
    elif case == "out under a regular file":
        (tmp_path / "afile").write_text("x")
        out, want = tmp_path / "afile" / "g.npz", "--out"
    elif case == "out in a folder that cannot be written":
        if not os.path.isdir("/proc/self"):
            pytest.skip("needs Linux /proc")
        out, want = "/proc/g.npz", "--out /proc/g.npz"
    elif case == "out is a folder":
        (out := tmp_path / "folder.npz").mkdir()
        want = "--out"
    elif case == "out not .npz":
        out, want = tmp_path / "g.txt", "--out"
    elif case == "device cuda without CUDA":
        if wp.is_cuda_available():
            pytest.skip("this machine has CUDA")
        extra, want = ["--device", "cuda"], "--device cuda"
    elif case == "unknown device":
        extra, want = ["--device", "gpu"], "--device gpu"
    elif case == "negative starts":
        extra, want = ["--starts", "-5"], "--starts"
    elif case == "zero object points":
        extra, want = ["--object-points", "0"], "--object-points"
    elif case == "unknown object":
        obj, want = "no_such_object", "--object no_such_object"
    elif case == "unknown hand":
        extra, want = ["--hand", "shadow_hand"], "--hand shadow_hand"
    elif case == "missing urdf":
        extra, want = ["--hand", str(tmp_path / "nope.urdf")], "nope.urdf"
    return ["plan", "--object", str(obj), "--out", str(out), *extra], want, out


PLAN_CASES = ["empty .npy", "empty .npz", "png renamed .obj", "png renamed .npy", "out under a regular file",
              "out in a folder that cannot be written", "out is a folder", "out not .npz", "device cuda without CUDA",
              "unknown device", "negative starts", "zero object points", "unknown object", "unknown hand",
              "missing urdf"]


@pytest.mark.parametrize("case", PLAN_CASES)
def test_plan_input_errors_are_one_line_exit_2_before_any_work(tmp_path, capsys, no_heavy_work, case):
    argv, want, out = _plan_case(tmp_path, case)
    code, stdout, err = _run(argv, capsys)
    assert code == 2, (case, stdout, err)
    assert len(err) == 1 and err[0].startswith("error: "), err
    assert want in err[0], (want, err[0])
    assert "num_starts" not in err[0] and "allow_pickle" not in err[0] and ".tmp" not in err[0]
    if case == "png renamed .obj":
        assert "picture.obj" in err[0] and "empty" not in err[0]
    assert not os.path.exists(out) or os.path.isdir(out)
    assert not [p for p in tmp_path.rglob("*") if ".tmp" in p.name or p.name == "g.npz"]


@pytest.mark.parametrize("case", ["out under a regular file", "unknown object", "device cuda without CUDA",
                                  "negative starts", "unknown protocol"])
def test_dataset_input_errors(tmp_path, capsys, no_heavy_work, case):
    (tmp_path / "afile").write_text("x")
    out, objects, extra, want = tmp_path / "ds", ["can.obj"], [], None
    if case == "out under a regular file":
        out, want = tmp_path / "afile" / "ds", "--out"
    elif case == "unknown object":
        objects, want = ["can.obj", "nothing.obj"], "--objects nothing.obj"
    elif case == "device cuda without CUDA":
        if wp.is_cuda_available():
            pytest.skip("this machine has CUDA")
        extra, want = ["--device", "cuda"], "--device cuda"
    elif case == "negative starts":
        extra, want = ["--starts", "-1"], "--starts"
    else:
        extra, want = ["--protocol", "shake"], "--protocol"
    code, _, err = _run(["dataset", "--hand", "barrett", "--objects", *objects, "--out", str(out), *extra], capsys)
    assert code == 2 and len(err) == 1 and err[0].startswith("error: ") and want in err[0], err
    assert not (tmp_path / "ds").exists()


@pytest.mark.parametrize("command", ["eval", "validate", "show", "hand"])
def test_other_commands_check_their_arguments_first(tmp_path, capsys, no_heavy_work, command):
    (tmp_path / "afile").write_text("x")
    grasps = tmp_path / "g.npz"
    grasps.write_bytes(b"")  # never read: the output check comes first
    bad_out = str(tmp_path / "afile" / "out")
    argv = {"eval": ["eval", "--hand", "barrett", "--objects", "can", "--out", bad_out + ".json"],
            "validate": ["validate", str(grasps), "--hand", "barrett", "--object", "can", "--out", bad_out + ".npz"],
            "show": ["show", str(grasps), "--hand", "barrett", "--object", "can", "--png", bad_out + ".png"],
            "hand": ["hand", "barrett", "--png", bad_out + ".png"]}[command]
    code, _, err = _run(argv, capsys)
    assert code == 2 and len(err) == 1 and err[0].startswith("error: ") and "afile is a file" in err[0], err
    if command == "hand":
        code, _, err = _run(["hand", str(tmp_path / "missing.urdf")], capsys)
        assert code == 2 and len(err) == 1 and "missing.urdf" in err[0], err
    if command == "validate":
        argv = ["validate", str(grasps), "--hand", "barrett", "--object", "can", "--out", str(tmp_path / "v.npz")]
        code, _, err = _run(argv + ["--set", "no_such_field=1"], capsys)
        assert code == 2 and len(err) == 1 and "--set no_such_field=1" in err[0], err
        code, _, err = _run(argv + ["--device", "gpu"], capsys)
        assert code == 2 and len(err) == 1 and "--device gpu" in err[0], err
    if command == "eval" and not wp.is_cuda_available():
        code, _, err = _run(["eval", "--hand", "barrett", "--objects", "can", "--device", "cuda",
                             "--out", str(tmp_path / "r.json")], capsys)
        assert code == 2 and len(err) == 1 and "--device cuda" in err[0], err
    assert not list(tmp_path.rglob("*.tmp*"))


def test_mesh_root_lets_a_hand_read_meshes_outside_its_folder(tmp_path, capsys):
    import trimesh

    outside = tmp_path / "meshes"
    outside.mkdir()
    trimesh.creation.box(extents=(0.08, 0.04, 0.02)).export(outside / "palm.stl")
    hand_dir = tmp_path / "hand"
    hand_dir.mkdir()
    finger = ('<link name="{n}"><collision><origin xyz="0 0 0.025"/><geometry><box size="0.015 0.015 0.05"/>'
              '</geometry></collision></link>\n')
    joint = ('<joint name="j{n}" type="revolute"><parent link="palm"/><child link="{n}"/><origin xyz="{x} 0 0.01" '
             'rpy="0 0 {r}"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="1.2" effort="1" velocity="1"/></joint>\n')
    (hand_dir / "h.urdf").write_text(
        '<robot name="g"><link name="palm"><collision><geometry><mesh filename="../meshes/palm.stl"/></geometry>'
        '</collision></link>\n' + finger.format(n="l") + finger.format(n="r") + joint.format(n="l", x=-0.03, r=0)
        + joint.format(n="r", x=0.03, r=3.14159) + "</robot>\n")
    code, _, err = _run(["hand", str(hand_dir)], capsys)
    assert code == 2 and len(err) == 1 and "--mesh-root" in err[0] and "palm.stl" in err[0], err
    code, out, _ = _run(["hand", str(hand_dir), "--mesh-root", str(outside)], capsys)
    assert code == 0 and "palm: body" in out


def test_protocol_spellings():
    from warpgrasp.cli_args import protocol_value
    from warpgrasp.sim.config import Protocol

    values = [p.value for p in Protocol]
    args = build_parser().parse_args(["dataset", "--hand", "barrett", "--objects", "can", "--out", "ds",
                                      "--protocol", "six_directions"])
    assert args.protocol == "six-direction" in values
    for text in values:
        assert protocol_value(text) == text
    assert protocol_value("Six_Direction") == "six-direction"
    import argparse

    with pytest.raises(argparse.ArgumentTypeError, match="unknown protocol 'shake'"):
        protocol_value("shake")


def test_every_command_has_a_description_and_every_flag_help_and_default(capsys):
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert set(sub.choices) >= {"plan", "demo", "eval", "validate", "hand", "show", "dataset", "scenes", "view"}
    for name, p in sub.choices.items():
        assert p.description, name
        text = p.format_help()
        for action in p._actions:
            if action.dest in ("help",):
                continue
            assert action.help, (name, action.dest)
            if action.option_strings and action.default not in (None, False, [], argparse_suppress()):
                assert f"(default: {action.default}" in " ".join(text.split()), (name, action.dest)
        devices = [a for a in p._actions if a.dest == "device"]
        assert not devices or devices[0].default == "auto", name
        hands = [a for a in p._actions if a.dest == "hand"]
        assert not hands or hands[0].help.startswith("bundled hand (barrett, schunk_svh), a URDF file"), name
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.startswith("warpgrasp 0.")


def argparse_suppress():
    import argparse

    return argparse.SUPPRESS


def test_dataset_takes_bundled_object_names(tmp_path, capsys):
    out = tmp_path / "ds"
    code, stdout, _ = _run(["dataset", "--hand", "barrett", "--objects", "can.obj", "--out", str(out), "--starts", "4",
                            "--object-points", "512", "--no-progress", "--device", "cpu"], capsys)
    assert code == 0 and (out / "grasps" / "can.npz").is_file() and "1/1 objects" in stdout


def test_a_fresh_process_prints_one_line_and_no_warp_banner(tmp_path):
    """`warpgrasp plan` in a new process (a cached hand): stdout is the one result line, stderr is empty;
    --verbose brings Warp's banner back."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    out = tmp_path / "g.npz"
    run = subprocess.run([sys.executable, "-m", "warpgrasp.cli", "plan", "--object", "box", "--out", str(out), *FAST],
                         capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert run.returncode == 0, run.stderr
    assert len(run.stdout.strip().splitlines()) == 1 and "6 starts" in run.stdout, run.stdout
    assert run.stderr.strip() == "", run.stderr
    run = subprocess.run([sys.executable, "-m", "warpgrasp.cli", "hand", "barrett", "--verbose"],
                         capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert run.returncode == 0 and "Warp " in run.stdout + run.stderr and "palm: body" in run.stdout


def test_validate_best_simulates_only_the_best_grasps_with_a_progress_bar(tmp_path, capsys, monkeypatch, barrett):
    """--best 1 of three valid grasps (the hand 1 m from the box, so the physics is short) simulates the one of
    highest eps; the progress bar counts it."""
    import trimesh

    trimesh.creation.box((0.1, 0.06, 0.05)).export(tmp_path / "box.obj")
    pose = np.zeros((3, 7), np.float32)
    pose[:, 2], pose[:, 6] = -1.0, 1.0
    q = np.tile(barrett.open_q, (3, 1))
    g = GraspSet(pose, list(barrett.joint_names), q, np.zeros(3), np.ones(3, bool), np.zeros((3, 3)),
                 extra={"eps": np.array([0.1, 0.3, 0.2], np.float32)}, meta={"hand": "barrett"})
    src = g.save(tmp_path / "g.npz")
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    fast = ["--set", "close_duration=0.1", "--set", "settle_duration=0.05", "--set", "lift_duration=0.1",
            "--set", "hold_duration=0.1", "--set", "shake_duration=0.1"]
    code, out, err = _run(["validate", str(src), "--hand", "barrett", "--object", str(tmp_path / "box.obj"), "--best",
                           "1", "--device", "cpu", "--out", str(tmp_path / "v.npz"), *fast], capsys)
    assert code == 0, err
    assert "validated 1 of 3 grasps" in out and "simulating" in "\n".join(err)
    v = GraspSet.load(tmp_path / "v.npz")
    assert v.extra["sim_simulated"].tolist() == [False, True, False] and v.valid.all()
