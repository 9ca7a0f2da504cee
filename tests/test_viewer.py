"""``warpgrasp view`` (warpgrasp/viewer.py): the three input kinds, sorting, errors, and the page in a real browser.

The browser test starts the viewer on a free localhost port, opens it in headless Chromium (software WebGL) through
the DevTools protocol, and checks that a client connected, that the scene holds one wrist marker per grasp and the
hand's link meshes, and that the screenshot shows the blue hand and the grey object (not only the white page).
"""

from __future__ import annotations

import base64
import json
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, bundled_hand

viser = pytest.importorskip("viser", reason="the viewer needs viser: pip install 'warpgrasp[viewer]'")

from warpgrasp import transforms as tf  # noqa: E402
from warpgrasp.viewer import GraspViewer, open_source  # noqa: E402

CAN = ROOT / "assets" / "objects" / "can.obj"
BOX = ROOT / "assets" / "objects" / "box.obj"
CHROMIUM = next((p for p in (shutil.which("chromium"), shutil.which("chromium-browser"), "/usr/bin/chromium")
                 if p and Path(p).is_file()), None)
SCENE_POSE = np.array([0.30, -0.10, 0.05, 0.0, 0.0, np.sin(0.4), np.cos(0.4)])  # can -> scene: 0.8 rad about z


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """8 starts of the bundled Barrett on the bundled can (CPU), with a sim_success column; saved as a GraspSet."""
    import warpgrasp as wg

    hand = bundled_hand("barrett")
    grasps = wg.Planner(hand, wg.PlannerConfig(device="cpu")).plan(wg.ObjectCloud.from_file(CAN), num_starts=8, seed=0)
    assert grasps.num_valid >= 3, "the fixture needs a few valid grasps"
    grasps.extra["sim_success"] = np.arange(len(grasps)) % 2 == 0
    path = grasps.save(tmp_path_factory.mktemp("grasps") / "can.npz")
    return hand, grasps, path


@pytest.fixture(scope="module")
def dataset(planned, tmp_path_factory):
    """A dataset folder: can and can_again done (same shard), box failed."""
    hand, grasps, path = planned
    root = tmp_path_factory.mktemp("dataset")
    (root / "grasps").mkdir()
    shutil.copy(path, root / "grasps" / "can.npz")
    shutil.copy(path, root / "grasps" / "can_again.npz")
    objects = {"can": {"mesh": str(CAN), "shard": "grasps/can.npz", "status": "done"},
               "can_again": {"mesh": str(CAN), "shard": "grasps/can_again.npz", "status": "done"},
               "box": {"mesh": str(BOX), "shard": "grasps/box.npz", "status": "failed"}}
    index = {"format": "warpgrasp-dataset/1", "objects": objects,
             "hand": {"name": hand.name, "urdf": str(hand.urdf_path), "sha256": hand.urdf_sha256}}
    (root / "index.json").write_text(json.dumps(index))
    return root


@pytest.fixture(scope="module")
def scenes(planned, tmp_path_factory):
    """A scene folder: scene_0000 (can at SCENE_POSE holding the valid grasps, a box beside it) and scene_0001."""
    hand, grasps, _ = planned
    root = tmp_path_factory.mktemp("scenes")
    v = grasps.subset(grasps.valid)
    wrist = tf.matrix_to_pose(tf.pose_to_matrix(SCENE_POSE) @ tf.pose_to_matrix(v.wrist_pose))
    for k in range(2):
        np.savez(root / f"scene_{k:04d}.npz", object_names=np.array(["can", "box"]),
                 object_meshes=np.array([str(CAN), str(BOX)]),
                 object_poses=np.array([SCENE_POSE, [0.5, 0.2, 0.05, 0, 0, 0, 1]]), grasp_wrist=wrist[: len(v) - k],
                 grasp_q=v.joint_positions[: len(v) - k], grasp_object=np.zeros(len(v) - k, int),
                 grasp_eps=v.extra["eps"][: len(v) - k], joint_names=np.array(v.joint_names),
                 hand_urdf=str(hand.urdf_path), rgb=np.zeros((4, 4, 3), np.uint8))
    return root


# --------------------------------------------------------------------------------------------- inputs
def test_graspset_sorted_best_first_valid_only(planned):
    hand, grasps, path = planned
    src = open_source(path, str(CAN))
    assert src.kind == "grasps" and src.names == ["can.obj"] and Path(src.hand) == hand.urdf_path
    g = src.load(src.names[0], hand.joint_names, False)
    assert len(g) == grasps.num_valid
    eps = g.columns["eps"]
    assert np.all(np.diff(eps) <= 0), f"not sorted by eps, highest first: {eps}"
    assert g.columns["valid"].all()
    rows = g.columns["row"]
    np.testing.assert_allclose(g.wrist_pose, grasps.wrist_pose[rows], atol=1e-6)
    np.testing.assert_array_equal(g.columns["sim_success"], grasps.extra["sim_success"][rows])
    np.testing.assert_allclose(g.wrist_pose, grasps.best(len(grasps)).wrist_pose, atol=1e-6)  # GraspSet.best's rule
    every = src.load(src.names[0], hand.joint_names, True)
    assert len(every) == len(grasps) and sorted(every.columns["row"]) == list(range(len(grasps)))


def test_joint_order_follows_the_hand_and_mismatch_is_an_error(planned, tmp_path):
    hand, grasps, _ = planned
    perm = grasps.subset(np.arange(len(grasps)))
    perm.joint_names, perm.joint_positions = perm.joint_names[::-1], perm.joint_positions[:, ::-1]
    g = open_source(perm.save(tmp_path / "perm.npz"), str(CAN)).load("perm", hand.joint_names, True)
    np.testing.assert_array_equal(g.joint_positions, grasps.joint_positions[g.columns["row"]])
    bad = grasps.subset(np.arange(len(grasps)))
    bad.joint_names = ["not_a_joint"] + bad.joint_names[1:]
    src = open_source(bad.save(tmp_path / "bad.npz"), str(CAN))
    with pytest.raises(ValueError, match=r"does not match the hand: it lacks joints \['.*'\] and has joints "
                                         r"\['not_a_joint'\]"):
        src.load(src.names[0], hand.joint_names, False)
    with pytest.raises(ValueError, match="does not match the hand"):
        GraspViewer(tmp_path / "bad.npz", hand, str(CAN), port=free_port())


def test_missing_inputs_are_clear_errors(planned, dataset, tmp_path):
    hand, grasps, path = planned
    with pytest.raises(FileNotFoundError, match="nothing to view at"):
        open_source(tmp_path / "nope.npz")
    with pytest.raises(ValueError, match="neither a dataset folder"):
        open_source(tmp_path)
    with pytest.raises(FileNotFoundError):
        GraspViewer(path, hand, str(tmp_path / "no_such_mesh.obj"), port=free_port())
    arrays = grasps.subset(np.arange(2))
    arrays.meta["object"] = "arrays"
    with pytest.raises(ValueError, match="pass --object"):
        open_source(arrays.save(tmp_path / "arrays.npz"))
    broken = tmp_path / "broken"
    shutil.copytree(dataset, broken)
    (broken / "grasps" / "can.npz").unlink()
    with pytest.raises(FileNotFoundError, match="shard of can not found"):
        open_source(broken).load("can", hand.joint_names, False)
    index = json.loads((broken / "index.json").read_text())
    for e in index["objects"].values():
        e["status"] = "failed"
    (broken / "index.json").write_text(json.dumps(index))
    with pytest.raises(ValueError, match="no object with status 'done'"):
        open_source(broken)


def test_dataset_folder(planned, dataset):
    hand, grasps, _ = planned
    src = open_source(dataset)
    assert src.kind == "dataset" and src.names == ["can", "can_again"]  # the failed box is left out
    assert Path(src.hand) == hand.urdf_path
    g = src.load("can_again", hand.joint_names, False)
    assert len(g) == grasps.num_valid and g.objects[0].source == str(CAN)
    np.testing.assert_array_equal(g.objects[0].pose, np.eye(4))


def test_scene_folder_poses_and_contacts(planned, scenes):
    """Scene grasps are drawn in the scene frame; their contacts are the object-frame contacts moved by the pose."""
    hand, grasps, path = planned
    src = open_source(scenes)
    assert src.kind == "scenes" and src.names == ["scene_0000", "scene_0001"] and Path(src.hand) == hand.urdf_path
    viewer = GraspViewer(scenes, hand, port=free_port())  # (the scene's hand_urdf, already loaded)
    try:
        assert viewer.num_grasp_items == grasps.num_valid
        assert [o.name for o in viewer.group.objects] == ["can", "box"]
        np.testing.assert_allclose(viewer.group.objects[0].pose, tf.pose_to_matrix(SCENE_POSE))
        assert np.all(np.diff(viewer.group.columns["eps"]) <= 0)
        in_scene = viewer._contact_points(0)
        viewer.select("scene_0001")
        assert viewer.num_grasp_items == grasps.num_valid - 1 and viewer._dropdown.value == "scene_0001"
        assert len(viewer.server.scene._handle_from_node_name["/grasps/wrists"].points) == grasps.num_valid - 1
    finally:
        viewer.stop()
    single = GraspViewer(path, hand, str(CAN), port=free_port())
    try:
        local = single._contact_points(0)  # the same best grasp, object frame
    finally:
        single.stop()
    assert len(local) >= 2 and len(in_scene) == len(local)
    T = tf.pose_to_matrix(SCENE_POSE)
    np.testing.assert_allclose(in_scene, local @ T[:3, :3].T + T[:3, 3], atol=1e-4)


def test_cli_registers_view_and_reports_bad_input(tmp_path, capsys):
    from warpgrasp.cli import build_parser, main
    from warpgrasp.viewer import run_view

    args = build_parser().parse_args(["view", "g.npz", "--hand", "barrett", "--port", "9001", "--all"])
    assert args.func is run_view and args.port == 9001 and args.all and args.host == "127.0.0.1"
    assert main(["view", str(tmp_path / "missing.npz")]) == 2
    assert "nothing to view at" in capsys.readouterr().err
    assert main(["view", str(tmp_path)]) == 2
    assert "neither a dataset folder" in capsys.readouterr().err


# --------------------------------------------------------------------------------------------- browser
def _cdp(ws, method: str, **params) -> dict:
    """Send one DevTools command on a page's websocket and return its result (events in between are skipped)."""
    _cdp.next_id = getattr(_cdp, "next_id", 0) + 1
    ws.send(json.dumps({"id": _cdp.next_id, "method": method, "params": params}))
    while True:
        msg = json.loads(ws.recv(timeout=30))
        if msg.get("id") == _cdp.next_id:
            if "error" in msg:
                raise RuntimeError(f"{method}: {msg['error']}")
            return msg.get("result", {})


def _hand_and_object_pixels(png: bytes) -> tuple[float, float, int]:
    """Fractions of the screenshot's pixels that are hand blue and object grey, and its distinct colours (the
    white page with the GUI panel alone has under 0.2 % blue, the slider, and no grey)."""
    import io

    from PIL import Image

    a = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    blue = (b > r + 60) & (b > g + 30)
    grey = (np.abs(r - g) < 12) & (np.abs(g - b) < 25) & (r > 90) & (r < 235)
    return float(blue.mean()), float(grey.mean()), len(np.unique(a.reshape(-1, 3), axis=0))


@pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium not installed (Debian: apt-get install chromium)")
def test_viewer_renders_in_a_real_browser(planned, tmp_path):
    from websockets.sync.client import connect

    hand, grasps, path = planned
    viewer = GraspViewer(path, hand, str(CAN), port=free_port(), environment_map=False)
    profile = tempfile.mkdtemp(prefix="chromium-")
    proc = subprocess.Popen([CHROMIUM, "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
                             "--enable-unsafe-swiftshader", "--window-size=900,640", "--no-first-run",
                             "--remote-debugging-port=0", f"--user-data-dir={profile}", "about:blank"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        assert viewer.num_grasp_items == grasps.num_valid
        nodes = viewer.server.scene._handle_from_node_name
        assert len(nodes["/grasps/wrists"].points) == grasps.num_valid  # one wrist marker per grasp item
        assert sum(n.startswith("/hand/") for n in nodes) == sum(m is not None for m in hand.link_meshes)
        assert int(viewer._slider.max) == grasps.num_valid - 1
        viewer.show(1)
        assert "grasp **2 /" in viewer._info.content and "sim_success" in viewer._info.content

        port_file, deadline = Path(profile) / "DevToolsActivePort", time.time() + 30
        while not port_file.is_file() and time.time() < deadline:
            time.sleep(0.1)
        assert port_file.is_file(), "Chromium did not open its DevTools port"
        debug_port = int(port_file.read_text().split()[0])
        pages = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{debug_port}/json").read())
        ws_url = next(p["webSocketDebuggerUrl"] for p in pages if p["type"] == "page")
        with connect(ws_url, max_size=None, open_timeout=30) as ws:
            _cdp(ws, "Page.navigate", url=viewer.url)
            deadline = time.time() + 40
            while not viewer.server.get_clients() and time.time() < deadline:
                time.sleep(0.2)
            assert viewer.server.get_clients(), "no browser client connected to the viewer"
            blue = grey = colours = 0
            while time.time() < deadline:  # poll until the hand and the object are drawn
                time.sleep(1.0)
                _cdp(ws, "Runtime.evaluate", expression="document.querySelectorAll("
                     "'.mantine-Notifications-root, .mantine-Notification-root').forEach(e => e.remove())")
                png = base64.b64decode(_cdp(ws, "Page.captureScreenshot", format="png")["data"])
                blue, grey, colours = _hand_and_object_pixels(png)
                if blue > 0.01 and grey > 0.005:
                    break
        shot = tmp_path / "viewer.png"
        shot.write_bytes(png)
        assert colours > 200, f"screenshot {shot} is nearly uniform ({colours} colours)"
        assert blue > 0.01, f"the hand is not drawn in {shot} ({100 * blue:.1f} % blue pixels)"
        assert grey > 0.005, f"the object is not drawn in {shot} ({100 * grey:.1f} % grey pixels)"
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(profile, ignore_errors=True)
        viewer.stop()
