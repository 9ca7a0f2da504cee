"""The command line: plan and demo outputs, one-line errors, no partial files."""

from __future__ import annotations

import numpy as np
import pytest

from warpgrasp.cli import main
from warpgrasp.grasps import GraspSet

FAST = ["--starts", "6", "--object-points", "512"]


def test_plan_writes_a_graspset(tmp_path, capsys):
    out = tmp_path / "g.npz"
    assert main(["plan", "--hand", "barrett", "--object", "box.obj", "--out", str(out), *FAST]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert "6 starts" in line and "valid" in line and "ms per valid grasp" in line
    g = GraspSet.load(out)
    assert len(g) == 6 and g.meta["hand"] == "barrett" and g.meta["seed"] == 0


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
    assert img.shape[0] == min(2, g.num_valid) * 240 + (min(2, g.num_valid) - 1) * 2
    assert ((img[..., 0] > 200) & (img[..., 1] < 60)).any(), "contacts are drawn in red"
    assert main(["show", str(out), "--hand", "schunk_svh", "--object", "sphere.obj", "--png", str(png)]) == 2
