"""Physics-validation throughput: grasps validated per second for 256, 2,000 and 8,000 worlds, both hands.

Target: >= 1,000 grasps per second for protocol ``paper`` (5.75 s simulated per grasp) on one H100/H200.

Grasps: an object placed in front of each hand's palm (a 10 x 6 x 5 cm box for the Barrett hand, a 7 cm
sphere for the Schunk SVH), with every closing joint flexed until its finger first touches the object
(forward kinematics with yourdfpy, as in ``tests/test_validation.py``), then jittered per world by a few
millimetres and degrees so the worlds differ. The success rate is printed as a sanity check.

Usage::

    python bench/validate_speed.py --device cuda                 # 256, 2000, 8000 worlds, both hands
    python bench/validate_speed.py --device cpu --quick          # 2 worlds, Barrett, shortened phases

Each size is timed end to end (``Validator.run``: model build, solver setup, graph capture, simulation);
a small warm-up run first compiles the kernels. ``--json`` writes the numbers.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

OBJECTS = {"barrett": ("box", (0.10, 0.06, 0.05)), "schunk_svh": ("sphere", 0.035)}
PRESET = {"barrett": {"bh_j11_joint": 0.0}}  # joints set before closing (Barrett: fingers 1 and 2 side by side)
# palm centre and approach axis in the root frame, as warpgrasp.hand.Hand computes them (copied here so the
# bench needs no CPU kernels: the GPU machine's Warp has no CPU compiler)
PLACEMENT = {
    "barrett": dict(palm_center=(-0.0006, -0.0006, 0.0297), approach=(0.0383, 0.0103, 0.9992)),
    "schunk_svh": dict(palm_center=(-0.0051, -0.0035, 0.0563), approach=(0.1205, 0.9206, 0.3713)),
}


class BenchHand:
    """The attributes :class:`warpgrasp.sim.Validator` uses, from the URDF (no Warp kernels)."""

    def __init__(self, name, urdf_path):
        from warpgrasp.urdf import parse_urdf

        tree = parse_urdf(urdf_path)
        self.name, self.urdf_path = name, Path(urdf_path)
        self.joint_names = list(tree.joint_names)
        self.joint_lower = tree.joint_lower.astype(np.float32)
        self.joint_upper = tree.joint_upper.astype(np.float32)
        self.open_q = np.clip(np.zeros_like(self.joint_lower), self.joint_lower, self.joint_upper)
        for k, v in PLACEMENT.get(name, {}).items():
            setattr(self, k, np.asarray(v))
QUICK = dict(close_duration=0.3, settle_duration=0.1, lift_distance=0.1, lift_duration=0.4, hold_duration=0.3,
             shake_duration=0.2)


def _object_mesh(kind, size):
    import trimesh

    return trimesh.creation.box(size) if kind == "box" else trimesh.creation.icosphere(3, radius=size)


def _signed_distance_fn(kind, size):
    if kind == "box":
        half = np.asarray(size) / 2

        def sdf(p):
            d = np.abs(p) - half
            return np.linalg.norm(np.maximum(d, 0.0), axis=1) + np.minimum(d.max(axis=1), 0.0)
    else:

        def sdf(p):
            return np.linalg.norm(p, axis=1) - size
    return sdf


def design_grasp(hand, kind, size, preset=None):
    """Wrist pose (7,) in the object frame and joints (J,): object on the palm axis, fingers just touching."""
    import trimesh
    import yourdfpy

    u = yourdfpy.URDF.load(str(hand.urdf_path), build_collision_scene_graph=True, load_collision_meshes=True)
    names, scene = list(u.actuated_joint_names), u.collision_scene
    order = [names.index(n) for n in hand.joint_names]

    def links_below(joint):
        out, stack = set(), [u.joint_map[joint].child]
        while stack:
            link = stack.pop()
            out.add(link)
            stack += [j.child for j in u.robot.joints if j.parent == link]
        return out

    def points(q, links=None):
        cfg = np.zeros(len(names))
        cfg[order] = q
        u.update_cfg(cfg)
        pts = []
        for node in scene.graph.nodes_geometry:
            T, geom = scene.graph[node]
            if links is None or scene.graph.transforms.parents[node] in links:
                m = scene.geometry[geom]
                pts.append(trimesh.transform_points(np.vstack([m.vertices, m.triangles_center]), T))
        return np.concatenate(pts) if pts else np.zeros((0, 3))

    open_q = np.asarray(hand.open_q, np.float64).copy()
    for n, v in (preset or {}).items():
        open_q[hand.joint_names.index(n)] = v
    approach = np.asarray(getattr(hand, "approach", (0.0, 0.0, 1.0)), np.float64)
    approach /= np.linalg.norm(approach)
    center = np.asarray(getattr(hand, "palm_center", (0.0, 0.0, 0.0)), np.float64)
    sdf = _signed_distance_fn(kind, size)
    rot = trimesh.geometry.align_vectors([0, 0, 1], approach)[:3, :3]  # object +z along the approach
    moving = {n: links_below(n) for n in hand.joint_names}
    all_links = {link.name for link in u.robot.links}
    half_z = size[2] / 2 if kind == "box" else size

    def place(fixed):  # slide the object along the approach until it clears the fixed links by 2 mm
        base, offset = points(open_q, fixed), 0.0
        while True:
            c = center + approach * (half_z + offset)
            if len(base) == 0 or sdf((base - c) @ rot).min() > 0.002:
                return c
            offset += 0.002

    c = place(all_links - set().union(*moving.values()))
    # closing joints: those whose links get >= 1 cm nearer to the object on average when moved a third of
    # their range (a spread joint swings its finger around the palm axis and does not)
    closing = []
    for j, n in enumerate(hand.joint_names):
        trial = open_q.copy()
        trial[j] = open_q[j] + (hand.joint_upper[j] - open_q[j]) / 3
        d0 = sdf((points(open_q, moving[n]) - c) @ rot).mean()
        if sdf((points(trial, moving[n]) - c) @ rot).mean() < d0 - 0.01:
            closing.append(j)
    c = place(all_links - set().union(*(moving[hand.joint_names[j]] for j in closing)))
    q = open_q.copy()
    for j in closing:
        links = moving[hand.joint_names[j]]
        for value in np.linspace(open_q[j], hand.joint_upper[j], 200):
            trial = q.copy()
            trial[j] = value
            if sdf((points(trial, links) - c) @ rot).min() <= 0.0:
                q[j] = value
                break
    # hand pose in the object frame: inverse of the object pose (c, rot) in the hand frame
    from scipy.spatial.transform import Rotation

    r_inv = Rotation.from_matrix(rot.T)
    return np.concatenate([r_inv.apply(-c), r_inv.as_quat()]).astype(np.float32), q.astype(np.float32)


def jittered(pose, q, joint_names, n, seed=0):
    """``n`` copies of one grasp with +-3 mm / +-3 degree wrist noise, as a GraspSet."""
    from scipy.spatial.transform import Rotation

    from warpgrasp.grasps import GraspSet

    rng = np.random.default_rng(seed)
    poses = np.repeat(pose[None], n, axis=0).astype(np.float64)
    poses[:, :3] += rng.uniform(-0.003, 0.003, (n, 3))
    noise = Rotation.from_rotvec(np.radians(rng.uniform(-3, 3, (n, 3))))
    poses[:, 3:] = (noise * Rotation.from_quat(poses[:, 3:])).as_quat()
    return GraspSet(poses, joint_names, np.repeat(q[None], n, axis=0), np.zeros(n), np.ones(n, bool), np.zeros((n, 3)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--worlds", default="256,2000,8000", help="comma-separated batch sizes")
    ap.add_argument("--hands", default="barrett,schunk_svh",
                    help="comma-separated bundled hand names, or NAME=URDF to time another URDF of that hand")
    ap.add_argument("--protocol", default="paper", choices=["paper", "six-direction", "dexgraspbench"])
    ap.add_argument("--quick", action="store_true", help="2 worlds, Barrett only, shortened phases (CPU smoke run)")
    ap.add_argument("--json", default=None, help="write the results to this JSON file")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="override a ValidationConfig field, e.g. --set dt=0.004 --set iterations=20")
    args = ap.parse_args(argv)

    import warp as wp

    from warpgrasp.sim import ValidationConfig, Validator

    wp.config.quiet = True
    sizes = [2] if args.quick else [int(s) for s in args.worlds.split(",")]
    hands = args.hands.split(",")[:1] if args.quick else args.hands.split(",")
    extra = dict(QUICK) if args.quick else {}
    for item in args.set:
        key, _, value = item.partition("=")
        extra[key] = json.loads(value)
    device = wp.get_device(args.device)
    rows = []
    for spec in hands:
        name, _, urdf = spec.partition("=")
        hand = BenchHand(name, urdf or ROOT / "assets" / "hands" / name / f"{name}.urdf")
        kind, size = OBJECTS[name]
        mesh = _object_mesh(kind, size)
        pose, q = design_grasp(hand, kind, size, PRESET.get(name))
        cfg = ValidationConfig.preset(args.protocol, **extra)
        t = time.perf_counter()
        Validator(hand, mesh, ValidationConfig.preset(args.protocol, **QUICK), device=device).run(
            jittered(pose, q, hand.joint_names, 2 if device.is_cpu else 8))
        print(f"[{name}] warm-up (compile) {time.perf_counter() - t:.1f} s", flush=True)
        for n in sizes:
            grasps = jittered(pose, q, hand.joint_names, n, seed=n)
            t = time.perf_counter()
            r = Validator(hand, mesh, cfg, device=device).run(grasps)
            wall = time.perf_counter() - t
            m = r.meta
            row = dict(settings=extra, hand=name, worlds=n, protocol=args.protocol, device=str(device),
                       backend=m["backend"],
                       worlds_per_model=m["worlds_per_model"], wall_s=wall, build_s=m["model_build_s"],
                       simulate_s=m["simulate_s"], grasps_per_second=n / wall,
                       sim_grasps_per_second=n / m["simulate_s"] if m["simulate_s"] > 0 else 0.0,
                       simulated_seconds=m["simulated_seconds_per_world"], success_rate=r.success_rate)
            rows.append(row)
            print(f"[{name}] {n:6d} worlds: {row['grasps_per_second']:9.1f} grasps/s end to end "
                  f"({wall:.2f} s: build {row['build_s']:.2f} s, simulate {row['simulate_s']:.2f} s = "
                  f"{row['sim_grasps_per_second']:.1f} grasps/s), success {r.success_rate:.3f}", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
