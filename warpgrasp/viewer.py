"""``warpgrasp view``: an interactive 3-D web viewer of planned grasps (viser, ``pip install 'warpgrasp[viewer]'``).

    warpgrasp view grasps.npz --hand barrett --object can.obj   # one GraspSet file (hand, object default to its meta)
    warpgrasp view my_dataset/                                  # a dataset folder (index.json): pick the object
    warpgrasp view my_scenes/                                   # a scene folder (scene_*.npz): pick the scene

Open the printed address in a browser. A slider runs over the grasps sorted by quality (eps, highest first; ties
by lowest energy; only valid grasps unless ``--all``); the panel shows the grasp's eps, energy and, where the file
has them, sim_success and valid. The object is drawn as its mesh (or its points if it is a cloud file), the posed
hand's link meshes in blue, the contacts of :func:`warpgrasp.metrics.find_contacts` (the rule ``warpgrasp show``
draws) as red dots, and every grasp's wrist position as a small dot coloured best (green) to worst (red).

Inputs (``open_source``):

* a GraspSet ``.npz`` (:meth:`GraspSet.load`), poses in the object frame;
* a dataset folder: ``index.json`` = ``{"format": "warpgrasp-dataset/1", "hand": {"name", "urdf", "sha256"},
  "objects": {NAME: {"mesh": absolute path, "shard": "grasps/NAME.npz", "status": "done" | "failed"}}}``, one
  GraspSet shard per object (objects whose status is not "done" are left out);
* a scene folder of ``scene_XXXX.npz`` (or one such file): ``object_names`` (N,), ``object_meshes`` (N,) mesh paths,
  ``object_poses`` (N, 7) [x y z qx qy qz qw] object -> scene frame, ``grasp_wrist`` (G, 7) scene frame,
  ``grasp_q`` (G, J), ``grasp_object`` (G,) int, ``grasp_eps`` (G,), ``joint_names`` (J,), ``hand_urdf``.

From Python, :class:`GraspViewer` starts the server and returns at once (``.show(i)``, ``.select(name)``,
``.stop()``); the command line blocks until Ctrl-C. Quaternions are (x, y, z, w) as everywhere in warpgrasp.
"""

from __future__ import annotations

import argparse
import json
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import metrics
from . import transforms as tf
from .cli_args import HAND_HELP, load_object
from .grasps import GraspSet
from .hand import Hand

__all__ = ["SceneObject", "GraspGroup", "ViewSource", "open_source", "GraspViewer", "add_view_parser", "run_view"]

INSTALL_HINT = "pip install 'warpgrasp[viewer]'"
_COLUMNS = ("eps", "energy", "sim_success", "valid")  # panel columns, in this order, where present


@dataclass
class SceneObject:
    """One object of a view: its file and where it stands.

    Attributes:
        name: object name shown in the panel.
        source: mesh or cloud file (or bundled object name) read by ``ObjectCloud.from_file``.
        pose: (4, 4) float64 object frame -> view frame (identity for a GraspSet or a dataset object).
    """

    name: str
    source: str
    pose: np.ndarray = field(default_factory=lambda: np.eye(4))


@dataclass
class GraspGroup:
    """The grasps of one selectable item (a GraspSet, a dataset object or a scene), best first.

    Attributes:
        name: item name (the dropdown entry).
        objects: the objects drawn, with their poses.
        wrist_pose: (G, 7) float64 hand root position [m] and quaternion (x, y, z, w), view frame.
        joint_positions: (G, J) float32 joint values [rad or m], in the viewer's hand's joint order.
        object_index: (G,) int64 index into ``objects`` of the object each grasp holds.
        columns: per-grasp (G,) arrays shown in the panel: ``row`` (row in the file) and those of ``eps``,
            ``energy``, ``sim_success``, ``valid`` the file has.
    """

    name: str
    objects: list[SceneObject]
    wrist_pose: np.ndarray
    joint_positions: np.ndarray
    object_index: np.ndarray
    columns: dict[str, np.ndarray]

    def __len__(self) -> int:
        return len(self.wrist_pose)


def _quality_order(columns: dict[str, np.ndarray], show_all: bool) -> np.ndarray:
    """Rows to show, best first: valid rows only (unless ``show_all``), highest eps, ties by lowest energy."""
    n = len(columns["row"])
    keep = np.ones(n, bool) if show_all or "valid" not in columns else np.asarray(columns["valid"], bool)
    idx = np.flatnonzero(keep)
    energy = np.asarray(columns.get("energy", np.zeros(n)), np.float64)[idx]
    if "eps" not in columns:
        return idx[np.argsort(energy, kind="stable")]
    eps = np.nan_to_num(np.asarray(columns["eps"], np.float64)[idx], nan=-1.0)
    return idx[np.lexsort((energy, -eps))]


def _make_group(name, objects, wrist, file_joints, q, object_index, columns, hand_joints, show_all,
                where) -> GraspGroup:
    """Check the joints and object indices of raw rows, reorder the joints to the hand's, sort best first."""
    file_joints = [str(j) for j in file_joints]
    missing = [j for j in hand_joints if j not in file_joints]
    unknown = [j for j in file_joints if j not in hand_joints]
    if missing or unknown:
        raise ValueError(f"{where} does not match the hand: it lacks joints {missing} and has joints {unknown} the "
                         f"hand does not (hand joints {list(hand_joints)}); pass the hand the grasps were planned for")
    wrist = np.asarray(wrist, np.float64).reshape(-1, 7)
    q = np.asarray(q, np.float32).reshape(len(wrist), len(file_joints))[:, [file_joints.index(j) for j in hand_joints]]
    object_index = np.asarray(object_index, np.int64).reshape(len(wrist))
    if len(object_index) and (object_index.min() < 0 or object_index.max() >= len(objects)):
        raise ValueError(f"{where}: grasp object indices must lie in [0, {len(objects)}), got {object_index.max()}")
    columns = {"row": np.arange(len(wrist)), **{k: np.asarray(columns[k]).reshape(len(wrist)) for k in _COLUMNS
                                                 if k in columns}}
    order = _quality_order(columns, show_all)
    return GraspGroup(name, objects, wrist[order], q[order], object_index[order],
                      {k: v[order] for k, v in columns.items()})


def _graspset_group(path: Path, name: str, obj: SceneObject, hand_joints, show_all: bool) -> GraspGroup:
    g = GraspSet.load(path)
    cols = {"energy": g.energy, "valid": g.valid, **{k: g.extra[k] for k in ("eps", "sim_success") if k in g.extra}}
    return _make_group(name, [obj], g.wrist_pose, g.joint_names, g.joint_positions, np.zeros(len(g), np.int64), cols,
                       hand_joints, show_all, str(path))


def _scene_group(path: Path, hand_joints, show_all: bool) -> GraspGroup:
    with np.load(path, allow_pickle=False) as f:
        need = ["object_names", "object_meshes", "object_poses", "grasp_wrist", "grasp_q", "grasp_object",
                "joint_names"]
        missing = [k for k in need if k not in f.files]
        if missing:
            raise ValueError(f"{path} is not a warpgrasp scene file: missing {missing}")
        poses = np.asarray(f["object_poses"], np.float64).reshape(-1, 7)
        objects = [SceneObject(str(n), str(m), tf.pose_to_matrix(p))
                   for n, m, p in zip(f["object_names"], f["object_meshes"], poses, strict=True)]
        cols = {k: f[f"grasp_{k}"] for k in _COLUMNS if f"grasp_{k}" in f.files}
        return _make_group(path.stem, objects, f["grasp_wrist"], f["joint_names"], f["grasp_q"], f["grasp_object"],
                           cols, hand_joints, show_all, str(path))


@dataclass
class ViewSource:
    """What a path to view holds, before any grasp is read.

    Attributes:
        kind: "grasps" (a GraspSet file), "dataset" (a folder with index.json) or "scenes" (scene_*.npz files).
        path: the path given.
        hand: the hand the input names (GraspSet meta, dataset index, scene file), or None.
        names: the selectable items (one for a GraspSet file).
        load: ``load(name, hand_joint_names, show_all) -> GraspGroup``.
    """

    kind: str
    path: Path
    hand: str | None
    names: list[str]
    load: Callable[[str, list, bool], GraspGroup]


def open_source(path, object: str | None = None) -> ViewSource:
    """Recognise a GraspSet ``.npz``, a dataset folder or a scene folder / file (formats in the module docstring).

    Args:
        path: file or folder.
        object: object mesh or cloud of a GraspSet file (default: the object its meta names); ignored otherwise.

    Raises:
        FileNotFoundError: ``path`` (or a dataset shard, or the GraspSet's object) does not exist.
        ValueError: a folder with neither index.json nor scene files, a dataset without finished objects, a
            GraspSet whose object is not given and not found from its meta.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"nothing to view at {path}: no such file or folder")
    if path.is_dir() and (path / "index.json").is_file():
        index = json.loads((path / "index.json").read_text())
        if not str(index.get("format", "")).startswith("warpgrasp-dataset/"):
            raise ValueError(f"{path / 'index.json'} is not a warpgrasp dataset index (format {index.get('format')!r})")
        done = {n: e for n, e in index.get("objects", {}).items() if e.get("status") == "done"}
        if not done:
            listed = len(index.get("objects", {}))
            raise ValueError(f"dataset {path} has no object with status 'done' ({listed} listed)")

        def load_dataset(name, hand_joints, show_all):
            entry = done[name]
            shard = path / entry["shard"]
            if not shard.is_file():
                raise FileNotFoundError(f"dataset {path}: shard of {name} not found: {shard}")
            return _graspset_group(shard, name, SceneObject(name, str(entry["mesh"])), hand_joints, show_all)

        return ViewSource("dataset", path, index.get("hand", {}).get("urdf"), sorted(done), load_dataset)
    if path.is_dir():
        scenes = sorted(path.glob("scene_*.npz"))
        if not scenes:
            raise ValueError(f"{path} is neither a dataset folder (index.json) nor a scene folder (scene_*.npz)")
        by_name = {s.stem: s for s in scenes}
        with np.load(scenes[0], allow_pickle=False) as f:
            hand = str(f["hand_urdf"]) if "hand_urdf" in f.files else None
        return ViewSource("scenes", path, hand, list(by_name),
                          lambda name, joints, show_all: _scene_group(by_name[name], joints, show_all))
    with np.load(path, allow_pickle=False) as f:
        if "grasp_wrist" in f.files:  # a single scene file
            hand = str(f["hand_urdf"]) if "hand_urdf" in f.files else None
            return ViewSource("scenes", path, hand, [path.stem],
                              lambda name, joints, show_all: _scene_group(path, joints, show_all))
        meta = json.loads(str(f["meta"])) if "meta" in f.files else {}
    hand = meta.get("hand_urdf") if meta.get("hand_urdf") and Path(meta["hand_urdf"]).is_file() else meta.get("hand")
    obj = object or meta.get("object")
    if obj is None or obj == "arrays":
        raise ValueError(f"{path} does not name its object file: pass --object")
    name = Path(obj).name
    return ViewSource("grasps", path, hand, [name],
                      lambda _, joints, show_all: _graspset_group(path, name, SceneObject(name, str(obj)), joints,
                                                                  show_all))


def _import_viser():
    try:
        import viser  # optional extra: pip install 'warpgrasp[viewer]'
    except ImportError as exc:
        raise ImportError(f"warpgrasp view needs viser: {INSTALL_HINT}") from exc
    return viser


def _wxyz(R: np.ndarray) -> np.ndarray:
    """(3, 3) rotation -> viser's (w, x, y, z) quaternion."""
    x, y, z, w = tf.matrix_to_quat(R)
    return np.array([w, x, y, z])


class GraspViewer:
    """An interactive viser view of grasps; the server runs in the background from construction on.

    Args:
        path: GraspSet ``.npz``, dataset folder or scene folder / file (see the module docstring).
        hand: bundled hand name, URDF path or a loaded :class:`Hand` (default: the hand the input names).
        object: object file of a GraspSet ``.npz`` (default: the object its meta names).
        host: interface to listen on (127.0.0.1: this machine only; 0.0.0.0: every interface).
        port: TCP port (viser takes the next free one if it is busy; the one used is ``self.port``).
        show_all: list every row, valid or not (default: valid grasps only, where the file says which are).
        contact_tol: link-object distance drawn as contact [m] (as ``warpgrasp show``).
        environment_map: light with viser's environment map; False: its default lights only, without shadows
            (browsers rendering WebGL in software, e.g. headless Chromium, take a minute to prepare the map).
        verbose: let viser print its banner and log.

    Attributes:
        server: the ``viser.ViserServer``; hand: the Hand; source: the :class:`ViewSource`; group: the
        :class:`GraspGroup` on display; index: the grasp on display (0 = best), or -1 when there is none.
    """

    def __init__(self, path, hand=None, object: str | None = None, *, host: str = "127.0.0.1", port: int = 8080,
                 show_all: bool = False, contact_tol: float = 0.005, environment_map: bool = True,
                 verbose: bool = False):
        viser = _import_viser()

        self.source = open_source(path, object)
        spec = hand if hand is not None else self.source.hand
        if spec is None:
            raise ValueError(f"{path} does not name its hand: pass --hand")
        self.hand = spec if isinstance(spec, Hand) else Hand.load(str(spec))
        self.show_all, self.contact_tol = bool(show_all), float(contact_tol)
        open_pts, _ = self.hand.surface_points(np.array([[0, 0, 0, 0, 0, 0, 1.0]]), self.hand.open_q[None])
        self._hand_reach = 0.5 * float(np.ptp(open_pts[0], axis=0).max())  # half the open hand's size [m]
        self._objects, self._surfaces = {}, {}
        self._lock = threading.RLock()
        group = self.source.load(self.source.names[0], self.hand.joint_names, self.show_all)
        for o in group.objects:  # bad input raises here, before a server is started
            self._object(o.source)
        self.server = viser.ViserServer(host=host, port=port, verbose=verbose)
        self.port = self.server.get_port()
        self.server.scene.set_up_direction("+z")
        if not environment_map:
            self.server.scene.configure_environment_map(None)
            self.server.scene.configure_default_lights(True, cast_shadow=False)
        self._build_gui()
        self._hand_nodes = [None if m is None else self.server.scene.add_mesh_simple(
            f"/hand/{name}", np.asarray(m.vertices, np.float32), np.asarray(m.faces, np.uint32),
            color=(64, 115, 217), visible=False)
            for name, m in zip(self.hand.link_names, self.hand.link_meshes, strict=True)]
        self._set_group(group)

    # ------------------------------------------------------------------ public
    @property
    def num_grasp_items(self) -> int:
        """Grasps the slider runs over in the current item."""
        return len(self.group)

    @property
    def url(self) -> str:
        """Address to open in a browser."""
        host = self.server.get_host()
        return f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{self.port}"

    def select(self, name: str) -> None:
        """Show the item ``name`` of ``source.names`` (a dataset object or a scene) from its best grasp."""
        if name not in self.source.names:
            raise ValueError(f"no item {name!r} to view; items are {self.source.names}")
        self._set_group(self.source.load(name, self.hand.joint_names, self.show_all))

    def show(self, i: int) -> None:
        """Pose the hand as grasp ``i`` of the current item (0 = best) and draw its contacts and numbers."""
        with self._lock:
            n = len(self.group)
            if not 0 <= i < max(n, 1):
                raise IndexError(f"grasp {i} out of range: {self.group.name} has {n} grasps to show")
            self.index = i if n else -1
            if n == 0:
                for h in self._hand_nodes:
                    if h is not None:
                        h.visible = False
                self._contacts.visible = False
                what = "valid grasps" if not self.show_all and "valid" in self.group.columns else "grasps"
                self._info.content = f"**{self.group.name}**: no {what} (try --all)"
                return
            T = self.hand.link_transforms(self.group.wrist_pose[i : i + 1], self.group.joint_positions[i : i + 1])[0]
            for h, Tl in zip(self._hand_nodes, T, strict=True):
                if h is not None:
                    h.position, h.wxyz, h.visible = Tl[:3, 3], _wxyz(Tl[:3, :3]), True
            pts = self._contact_points(i)
            if len(pts):
                self._contacts.points = pts.astype(np.float32)
                self._contacts.colors = np.tile(np.array([[230, 13, 13]], np.uint8), (len(pts), 1))
            self._contacts.visible = bool(len(pts))
            if int(self._slider.value) != i:
                self._slider.value = i
            self._info.content = self._describe(i, len(pts))

    def stop(self) -> None:
        """Stop the server (its port is free afterwards)."""
        self.server.stop()

    # ------------------------------------------------------------------ internals
    def _build_gui(self) -> None:
        gui = self.server.gui
        label = {"dataset": "object", "scenes": "scene"}.get(self.source.kind, "grasps")
        self._dropdown = gui.add_dropdown(label, tuple(self.source.names), initial_value=self.source.names[0],
                                          disabled=len(self.source.names) < 2)
        self._slider = gui.add_slider("grasp (best first)", min=0, max=1, step=1, initial_value=0)
        self._all_box = gui.add_checkbox("invalid grasps too", initial_value=self.show_all)
        self._info = gui.add_markdown("")

        @self._dropdown.on_update
        def _(_event):
            if self._dropdown.value != self.group.name:
                self.select(self._dropdown.value)

        @self._slider.on_update
        def _(_event):
            i = int(self._slider.value)
            if i != self.index and 0 <= i < len(self.group):
                self.show(i)

        @self._all_box.on_update
        def _(_event):
            if bool(self._all_box.value) != self.show_all:
                self.show_all = bool(self._all_box.value)
                self.select(self.group.name)

    def _set_group(self, group: GraspGroup) -> None:
        with self._lock:
            self.group, self.index = group, -1
            scene = self.server.scene
            scene.remove_by_name("/objects")
            centers, radii = [], []
            for k, o in enumerate(group.objects):
                obj = self._object(o.source)
                if obj.mesh is not None:
                    m = obj.mesh.copy().apply_transform(o.pose)
                    scene.add_mesh_simple(f"/objects/{k}_{o.name}", np.asarray(m.vertices, np.float32),
                                          np.asarray(m.faces, np.uint32), color=(199, 199, 184))
                else:
                    pts = obj.points @ o.pose[:3, :3].T + o.pose[:3, 3]
                    scene.add_point_cloud(f"/objects/{k}_{o.name}", pts.astype(np.float32), (199, 199, 184),
                                          point_size=0.01 * obj.radius, point_shape="circle")
                centers.append(o.pose[:3, :3] @ obj.centroid + o.pose[:3, 3])
                radii.append(obj.radius)
            centers = np.asarray(centers)
            center = centers.mean(0)
            radius = max(np.linalg.norm(centers - center, axis=1).max() + max(radii), 1e-3)
            self._contacts = scene.add_point_cloud("/contacts", np.zeros((1, 3), np.float32), (230, 13, 13),
                                                   point_size=0.12 * min(radii), point_shape="circle", visible=False)
            n = len(group)
            rank = np.linspace(0.0, 1.0, max(n, 1))[:, None]  # 0 best .. 1 worst
            colors = ((1 - rank) * [30, 180, 60] + rank * [220, 40, 30]).astype(np.uint8)[:n]
            self._wrists = scene.add_point_cloud("/grasps/wrists",
                                                 group.wrist_pose[:, :3].astype(np.float32).reshape(-1, 3),
                                                 colors.reshape(-1, 3), point_size=0.04 * min(radii),
                                                 point_shape="circle", visible=n > 0)
            self._slider.max = max(n - 1, 1)
            self._slider.disabled = n < 2
            self._slider.value = 0
            if self._dropdown.value != group.name:
                self._dropdown.value = group.name
            eye = center + 1.2 * (radius + self._hand_reach) * np.array([1.0, -1.0, 0.8]) / np.sqrt(2.64)
            self.server.initial_camera.position, self.server.initial_camera.look_at = eye, center
            self.server.initial_camera.up = (0.0, 0.0, 1.0)
            for client in self.server.get_clients().values():
                client.camera.position, client.camera.look_at = eye, center
            self.show(0)

    def _object(self, source: str):
        """The ObjectCloud of a file, read once (bundled object names work, as on every warpgrasp command)."""
        if source not in self._objects:
            self._objects[source] = load_object(source, 4096, 0)
        return self._objects[source]

    def _contact_points(self, i: int) -> np.ndarray:
        """(C, 3) float64 contact points of grasp ``i`` in the view frame (those of ``find_contacts``)."""
        o = self.group.objects[int(self.group.object_index[i])]
        if o.source not in self._surfaces:
            self._surfaces[o.source] = metrics.ObjectSurface(self._object(o.source))
        inv = np.linalg.inv(o.pose)
        local = tf.matrix_to_pose(inv @ tf.pose_to_matrix(self.group.wrist_pose[i]))[None].astype(np.float32)
        con = metrics.find_contacts((local, self.group.joint_positions[i : i + 1]), self.hand,
                                    self._surfaces[o.source], self.contact_tol)
        pts = con.point[0][con.mask[0]]
        return pts @ o.pose[:3, :3].T + o.pose[:3, 3]

    def _describe(self, i: int, num_contacts: int) -> str:
        g, cols = self.group, self.group.columns
        lines = [f"**{g.name}**: grasp **{i + 1} / {len(g)}** (row {int(cols['row'][i])} of the file)"]
        if len(g.objects) > 1:
            lines.append(f"object: {g.objects[int(g.object_index[i])].name}")
        for k in _COLUMNS:
            if k in cols:
                v = cols[k][i]
                text = ("yes" if v else "no") if np.asarray(v).dtype == bool else (
                    f"{float(v):.4f}" if k == "eps" else f"{float(v):.4g}")
                lines.append(f"{k}: {text}")
        lines.append(f"contacts: {num_contacts} links within {1000 * self.contact_tol:.1f} mm")
        return "  \n".join(lines)


# --------------------------------------------------------------------------------------------- command line
def add_view_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``warpgrasp view`` on an ``argparse`` sub-parser collection and return it."""
    p = subparsers.add_parser("view", help="interactive 3-D web viewer of grasps (viser)",
                              description="Serve an interactive view of grasps (a GraspSet .npz, a dataset folder "
                                          "or a scene folder) and block until Ctrl-C.")
    p.add_argument("grasps", help="GraspSet .npz, dataset folder (index.json) or scene folder (scene_*.npz)")

    p.add_argument("--hand", default=None, help=HAND_HELP + " (default: the one the input names)")
    p.add_argument("--object", default=None, help="object mesh or cloud of a GraspSet file, or a bundled object "
                                                  "(can, can.obj) (default: from its meta)")
    p.add_argument("--all", action="store_true", help="list invalid grasps too")
    p.add_argument("--host", default="127.0.0.1", help="interface to serve on (0.0.0.0 for all)")
    p.add_argument("--port", type=int, default=8080, help="TCP port (the next free one if busy)")
    p.add_argument("--contact-tol", type=float, default=0.005, help="link-object distance drawn as contact [m]")
    p.add_argument("--plain-lights", action="store_true", help="no environment map (fast on software WebGL)")
    p.set_defaults(func=run_view)
    return p


def run_view(args) -> int:
    """``warpgrasp view``: serve :class:`GraspViewer` until Ctrl-C."""
    try:
        viewer = GraspViewer(args.grasps, args.hand, args.object, host=args.host, port=args.port,
                             show_all=args.all, contact_tol=args.contact_tol,
                             environment_map=not args.plain_lights)
    except ImportError as exc:
        if INSTALL_HINT not in str(exc):
            raise
        raise ValueError(str(exc)) from exc  # one-line error, exit status 2
    print(f"{viewer.source.kind} {args.grasps}: {len(viewer.source.names)} item(s), {viewer.num_grasp_items} grasps "
          f"in {viewer.group.name}; open {viewer.url} (Ctrl-C to stop)", flush=True)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        viewer.stop()
    return 0
