"""Table scenes of grasp-annotated objects (paper Sec. V-A): Newton drops objects onto a table, the dataset's
grasps move with them, grasps that hit the table or a neighbour are dropped, and simulated RGB-D cameras with
instance masks look at the result.

    from warpgrasp.data.scenes import SceneConfig, build_scenes
    build_scenes("ds/", "scenes/", SceneConfig(num_scenes=10, cameras=4))

One file per scene, ``scene_XXXX.npz`` (format ``warpgrasp-scene/1``; plain ``.npz`` like every file this
project writes: a scene is a few MB, and a chunked format would add a dependency for no gain at that size):

* ``object_names`` (N,) str, ``object_meshes`` (N,) str absolute paths, ``object_poses`` (N, 7) float32
  [x y z qx qy qz qw], object frame -> scene frame; the table top is the plane z = 0 (``table_height``).
* ``grasp_wrist`` (G, 7) float32 scene frame, ``grasp_q`` (G, J) float32, ``grasp_object`` (G,) int32 index
  into the objects, ``grasp_eps`` (G,) float32, ``grasp_index`` (G,) int32 row in the object's shard,
  ``grasp_sim_success`` (G,) bool (False when the dataset was not validated), ``joint_names`` (J,) str,
  ``hand_name``, ``hand_urdf`` str.
* ``depth`` (K, H, W) float32 [m] (z along the optical axis, 0 = no return), ``rgb`` (K, H, W, 3) uint8,
  ``instance`` (K, H, W) int16 (-1 nothing, 0 table, i + 1 object i), ``intrinsics`` (K, 3, 3) [px],
  ``extrinsics`` (K, 4, 4) camera-to-world, OpenCV axes (x right, y down, z forward).
* ``meta``: JSON (seed, config, settled flag, grasps before and after the collision filter per object).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import trimesh
import warp as wp
from tqdm import tqdm

from .. import transforms as tf
from ..grasps import atomic_save_npz
from ..hand import Hand
from ..object import ObjectCloud
from ..planner import Planner, PlannerConfig
from ..render import instance_palette, look_at, pinhole_intrinsics, render_rgbd
from .dataset import load_dataset, write_json

__all__ = ["SceneConfig", "build_scenes", "load_scene", "place_objects", "render_scene", "scene_clouds", "table_cloud"]

SCENE_FORMAT = "warpgrasp-scene/1"


@dataclass
class SceneConfig:
    """Scene sampling, physics and camera settings."""

    num_scenes: int = 10
    objects_per_scene: int = 5
    cameras: int = 4
    image_size: tuple = (240, 320)
    """(height, width) [px]."""
    fov_deg: float = 55.0
    """Vertical field of view [deg]."""
    camera_distance: tuple = (0.45, 0.7)
    """Range of camera distances from the scene centre [m]."""
    camera_elevation_deg: tuple = (35.0, 65.0)
    """Range of camera elevations above the table [deg]."""
    depth_noise: float = 0.0
    """Gaussian depth noise, standard deviation per metre of depth [m/m] (0: exact depth)."""
    drop_radius: float = 0.14
    """Objects start inside this disc on the table [m] (grown when they do not fit)."""
    settle_time: float = 1.5
    """Simulated seconds of free fall and settling [s]."""
    dt: float = 0.002
    """Physics time step [s]."""
    grasps_per_object: int = 64
    """Best valid grasps (highest eps) of each object carried into the scene before the collision filter."""
    table_half_size: float = 0.4
    """Half side of the square table [m]."""
    table_spacing: float = 0.005
    """Spacing of the table's points in the collision cloud [m]."""
    object_points: int = 2048
    """Surface samples per object in the collision cloud."""
    seed: int = 0

    def __post_init__(self):
        if int(self.objects_per_scene) < 1 or int(self.cameras) < 0 or int(self.num_scenes) < 1:
            raise ValueError("SceneConfig: num_scenes and objects_per_scene must be >= 1 and cameras >= 0")
        self.image_size = tuple(int(s) for s in self.image_size)


# ------------------------------------------------------------------------------------------- placement
def place_objects(meshes, rng: np.random.Generator, cfg: SceneConfig, device="cpu") -> tuple[np.ndarray, bool]:
    """Drop ``meshes`` (object frames, metres) onto the table z = 0 with Newton and let them settle.

    Starts: random orientations, centres in a disc of ``cfg.drop_radius`` without overlapping bounding spheres,
    just above the table. Every object collides as its convex hull (what it rests on), with MuJoCo contacts.

    Returns:
        poses (N, 7) float32 [x y z qx qy qz qw] object frame -> table frame, and whether the scene settled
        (every object slower than 2 cm/s and 0.2 rad/s and above the table at the end).
    """
    import newton  # heavy (seconds to import), needed by the simulation only

    n = len(meshes)
    radius = np.array([float(np.linalg.norm(m.vertices, axis=1).max()) for m in meshes])
    centres, disc = [], float(cfg.drop_radius)
    for i in range(n):
        for attempt in range(200):
            r = disc * np.sqrt(rng.uniform())
            a = rng.uniform(0, 2 * np.pi)
            c = np.array([r * np.cos(a), r * np.sin(a)])
            if all(np.linalg.norm(c - cj) > radius[i] + radius[j] + 0.005 for j, cj in enumerate(centres)):
                break
            if attempt % 50 == 49:
                disc *= 1.25
        centres.append(c)
    quats = tf.matrix_to_quat(np.stack([_random_rotation(rng) for _ in range(n)]))
    builder = newton.ModelBuilder()
    newton.solvers.SolverMuJoCo.register_custom_attributes(builder)
    builder.add_ground_plane()
    for i, mesh in enumerate(meshes):
        hull = mesh.convex_hull
        p = (float(centres[i][0]), float(centres[i][1]), float(radius[i] + 0.01))
        body = builder.add_body(xform=wp.transform(p, wp.quat(*quats[i].tolist())), label=f"object_{i}")
        builder.add_shape_mesh(body, mesh=newton.Mesh(np.asarray(hull.vertices, np.float32),
                                                      np.asarray(hull.faces, np.int32).ravel()),
                               cfg=newton.ModelBuilder.ShapeConfig(density=500.0, mu=0.7))
    model = builder.finalize(device=device)
    dev = wp.get_device(device)
    solver = newton.solvers.SolverMuJoCo(model, use_mujoco_cpu=not dev.is_cuda, use_mujoco_contacts=True)
    s0, s1, control = model.state(), model.state(), model.control()
    contacts = None
    steps = max(1, int(round(cfg.settle_time / cfg.dt)))
    for _ in range(steps):
        s0.clear_forces()
        solver.step(s0, s1, control, contacts, cfg.dt)
        s0, s1 = s1, s0
    q = s0.body_q.numpy().reshape(n, 7).astype(np.float32)
    qd = s0.body_qd.numpy().reshape(n, 6)
    settled = bool((np.linalg.norm(qd[:, :3], axis=1) < 0.02).all() and (np.linalg.norm(qd[:, 3:], axis=1) < 0.2).all()
                   and (q[:, 2] > -0.005).all())
    q[:, 3:] /= np.linalg.norm(q[:, 3:], axis=1, keepdims=True)
    return q, settled


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return tf.quat_to_matrix(q / np.linalg.norm(q))


# ------------------------------------------------------------------------------------------- clouds
def table_cloud(half_size: float, spacing: float):
    """The table top z = 0 as an ``ObjectCloud`` grid of ``spacing`` [m] over [-half_size, half_size]^2."""
    g = np.arange(-half_size, half_size + 1e-9, spacing)
    x, y = np.meshgrid(g, g, indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    nrm = np.tile([0.0, 0.0, 1.0], (len(pts), 1))
    return ObjectCloud(pts, nrm, source="table")


def _posed(mesh, pose: np.ndarray):
    m = mesh.copy()
    m.apply_transform(tf.pose_to_matrix(np.asarray(pose, np.float64)))
    return m


def scene_clouds(meshes, poses: np.ndarray, cfg: SceneConfig):
    """Full-information clouds of a scene: per object its surface samples in the scene frame, and the table.

    Returns:
        (list of N ``ObjectCloud``, the table ``ObjectCloud``).
    """
    objs = [ObjectCloud.from_mesh(_posed(m, p), num_points=cfg.object_points, seed=cfg.seed + i)
            for i, (m, p) in enumerate(zip(meshes, poses, strict=True))]
    return objs, table_cloud(cfg.table_half_size, cfg.table_spacing)


def merge_clouds(clouds):
    """One ``ObjectCloud`` of the points and normals of ``clouds`` (None and empty ones skipped)."""
    clouds = [c for c in clouds if c is not None and len(c)]
    return ObjectCloud(np.concatenate([c.points for c in clouds]), np.concatenate([c.normals for c in clouds]),
                       source="obstacles")


# ------------------------------------------------------------------------------------------- cameras
def render_scene(meshes, poses: np.ndarray, cfg: SceneConfig, rng: np.random.Generator, device="cpu") -> dict:
    """Render ``cfg.cameras`` RGB-D views with instance ids (0 table, i + 1 object i) of a placed scene.

    Returns:
        dict of ``depth``, ``rgb``, ``instance``, ``intrinsics``, ``extrinsics`` (see the module docstring).
    """
    h, w = cfg.image_size
    s = cfg.table_half_size
    table = trimesh.creation.box(extents=(2 * s, 2 * s, 0.02))
    table.apply_translation((0.0, 0.0, -0.01))
    posed = [_posed(m, p) for m, p in zip(meshes, poses, strict=True)]
    centre = np.array([*np.asarray(poses, np.float64)[:, :2].mean(0), 0.04])
    K = pinhole_intrinsics(h, w, cfg.fov_deg)
    Ts = []
    for _ in range(cfg.cameras):
        az = rng.uniform(0, 2 * np.pi)
        el = np.radians(rng.uniform(*cfg.camera_elevation_deg))
        dist = rng.uniform(*cfg.camera_distance)
        eye = centre + dist * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        Ts.append(look_at(eye, centre))
    Ts = np.array(Ts).reshape(-1, 4, 4)
    Ks = np.repeat(K[None], len(Ts), axis=0)
    if not len(Ts):
        return {"depth": np.zeros((0, h, w), np.float32), "rgb": np.zeros((0, h, w, 3), np.uint8),
                "instance": np.zeros((0, h, w), np.int16), "intrinsics": Ks, "extrinsics": Ts}
    colors = np.vstack([[0.62, 0.55, 0.45], instance_palette(len(meshes))])
    img = render_rgbd([table] + posed, np.arange(len(meshes) + 1), Ks, Ts, (h, w), colors=colors, device=device)
    depth = img["depth"]
    if cfg.depth_noise > 0:
        hit = depth > 0
        noisy = depth + rng.normal(0.0, 1.0, depth.shape) * cfg.depth_noise * depth
        depth = np.where(hit, noisy, 0.0).astype(np.float32)
    inst = img["instance"].astype(np.int16)
    return {"depth": depth, "rgb": img["rgb"], "instance": inst, "intrinsics": Ks.astype(np.float32),
            "extrinsics": Ts.astype(np.float32)}


# ------------------------------------------------------------------------------------------- scenes
def build_scenes(dataset, out, config: SceneConfig | None = None, *, hand=None, planner_config=None, device="cpu",
                 progress: bool = True) -> dict:
    """Build ``config.num_scenes`` scenes from a dataset folder (see the module docstring); resumable: scenes
    already written with the same settings are skipped.

    Args:
        dataset: a ``warpgrasp dataset`` folder (its finished objects are drawn from).
        out: output folder.
        config: scene settings.
        hand: the dataset's ``Hand`` (default: loaded from the index).
        planner_config: ``PlannerConfig`` of the collision test (default: the dataset's).
        device: Warp device for physics, collision test and rendering.
        progress: tqdm progress bar.

    Returns:
        summary dict (also ``out/summary.json``): per scene the objects, grasps kept, settled flag.
    """
    cfg = config or SceneConfig()
    index, shards = load_dataset(dataset)
    names = sorted(shards)
    if not names:
        raise ValueError(f"{dataset}: no finished objects to build scenes from")
    hand = hand or Hand.load(index["hand"]["urdf"] if index["hand"]["name"] not in ("barrett", "schunk_svh")
                             else index["hand"]["name"])
    planner = Planner(hand, planner_config or PlannerConfig(device=device))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    settings = dict(asdict(cfg), dataset=str(Path(dataset).resolve()), dataset_sha256=index["settings_sha256"])
    settings = json.loads(json.dumps(settings, default=str))
    meshes = {n: trimesh.load(index["objects"][n]["mesh"], force="mesh") for n in names}
    rows = {}
    it = range(cfg.num_scenes)
    if progress:
        it = tqdm(it, desc="scenes", unit="scene", dynamic_ncols=True)
    for k in it:
        path = out / f"scene_{k:04d}.npz"
        old = _existing(path, settings)
        if old is not None:
            rows[path.name] = old
            continue
        rng = np.random.default_rng([cfg.seed, k])
        pick = rng.choice(len(names), size=min(cfg.objects_per_scene, len(names)), replace=False)
        chosen = [names[i] for i in pick]
        ms = [meshes[n] for n in chosen]
        poses, settled = place_objects(ms, rng, cfg, device)
        objs, table = scene_clouds(ms, poses, cfg)
        wrist, q, owner, eps, row, sim, counts = [], [], [], [], [], [], []
        for i, n in enumerate(chosen):
            g = shards[n].best(cfg.grasps_per_object)
            T = tf.pose_to_matrix(poses[i].astype(np.float64))
            Tw = T @ tf.pose_to_matrix(g.wrist_pose.astype(np.float64))
            gw = tf.matrix_to_pose(Tw).astype(np.float32)
            others = merge_clouds([table] + [o for j, o in enumerate(objs) if j != i])
            hit = planner.collides(others, gw, g.joint_positions) if len(g) else np.zeros(0, bool)
            keep = ~hit
            counts.append({"object": n, "carried": int(len(g)), "kept": int(keep.sum())})
            rowidx = _rows_in_shard(shards[n], g)
            wrist.append(gw[keep])
            q.append(g.joint_positions[keep])
            owner.append(np.full(int(keep.sum()), i, np.int32))
            eps.append(np.asarray(g.extra.get("eps", np.zeros(len(g))), np.float32)[keep]), row.append(rowidx[keep])
            sim.append(np.asarray(g.extra.get("sim_success", np.zeros(len(g), bool)), bool)[keep])
        images = render_scene(ms, poses, cfg, rng, device)
        meta = {"format": SCENE_FORMAT, "settings": settings, "scene": k, "settled": settled, "objects": counts}
        J = len(hand.joint_names)
        atomic_save_npz(path, object_names=np.array(chosen),
                        object_meshes=np.array([index["objects"][n]["mesh"] for n in chosen]),
                        object_poses=poses.astype(np.float32), grasp_wrist=np.concatenate(wrist).reshape(-1, 7),
                        grasp_q=np.concatenate(q).reshape(-1, J), grasp_object=np.concatenate(owner),
                        grasp_eps=np.concatenate(eps), grasp_index=np.concatenate(row).astype(np.int32),
                        grasp_sim_success=np.concatenate(sim), joint_names=np.array(hand.joint_names),
                        hand_name=np.array(hand.name), hand_urdf=np.array(str(hand.urdf_path)),
                        table_height=np.float32(0.0), meta=np.array(json.dumps(meta)), **images)
        rows[path.name] = {"settled": settled, "objects": counts}
    summary = {"format": SCENE_FORMAT, "dataset": settings["dataset"], "scenes": rows,
               "grasps_kept": int(sum(c["kept"] for r in rows.values() for c in r["objects"])),
               "grasps_carried": int(sum(c["carried"] for r in rows.values() for c in r["objects"]))}
    write_json(out / "summary.json", summary)
    return summary


def _rows_in_shard(shard, subset) -> np.ndarray:
    """Row of each grasp of ``subset`` (made by ``shard.best``) in ``shard`` (matched on the start point)."""
    key = {tuple(p): i for i, p in enumerate(np.asarray(shard.start_point).round(7).tolist())}
    return np.array([key.get(tuple(p), -1) for p in np.asarray(subset.start_point).round(7).tolist()], np.int64)


def _existing(path: Path, settings: dict) -> dict | None:
    if not path.is_file():
        return None
    try:
        with np.load(path) as f:
            meta = json.loads(str(f["meta"]))
    except Exception:
        return None
    if meta.get("settings") != settings:
        return None
    return {"settled": meta["settled"], "objects": meta["objects"]}


def load_scene(path) -> dict:
    """A scene file as a dict of arrays (``meta`` parsed from JSON; str scalars as str).

    Raises:
        ValueError: not a ``warpgrasp-scene/1`` file.
    """
    with np.load(path) as f:
        d = {k: f[k] for k in f.files}
    meta = json.loads(str(d["meta"]))
    if meta.get("format") != SCENE_FORMAT:
        raise ValueError(f"{path}: not a {SCENE_FORMAT} file")
    d["meta"] = meta
    for k in ("hand_name", "hand_urdf"):
        d[k] = str(d[k])
    return d
