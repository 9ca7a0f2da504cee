"""Behaviour guard: one hash of every GraspSet column per hand x object, so a refactor can show that the same
seed still gives bit-identical plans (and, with ``--validate``, identical validation outcomes).

    PYTHONPATH=. python bench/plan_hash.py --out before.json                  # every hand, two dev objects
    PYTHONPATH=. python bench/plan_hash.py --out after.json --compare before.json
    PYTHONPATH=. python bench/plan_hash.py --hands barrett --objects can --validate 3 --time 3

Hands: the bundled ones (barrett, schunk_svh, parallel_jaw) and every folder of ``../shared/hands``; objects:
dev meshes by stem (``../shared/objects/dev``) or bundled names. Each plan: ``--starts`` starts, ``--seed``,
``--points`` surface samples, CPU unless ``--device``. A hash covers every column (``wrist_pose``,
``joint_positions``, ``energy``, ``valid``, ``start_point`` and every ``extra`` column: dtype, shape and bytes),
not ``meta`` (it holds timings). ``--validate N`` simulates the N best valid grasps of the first hand on the first
object with the ``dexgraspbench`` preset and hashes ``success``, ``simulated``, ``failed_phase``,
``translation``, ``rotation`` and the phase arrays. Unless ``--no-extras``, the first hand on the first object also
hashes ``refine`` of its plan, a plan among obstacles (a table cloud), ``energy`` and ``collides``. ``--time R``
times ``Planner.plan`` of 64 starts of the bundled Barrett and SVH on the bundled can (warm: after one untimed
plan), median of R. Prints one line per entry; ``--out`` writes them as JSON; ``--compare`` exits 1 when a hash
differs from the given file's.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
BUNDLED_HANDS = ("barrett", "schunk_svh", "parallel_jaw")
DEFAULT_OBJECTS = ("ycb_013_apple", "ycb_003_cracker_box")
TIME_STARTS = 64  # starts of the timed plans (the README's CPU figure)


def array_hash(arrays: dict) -> str:
    """sha256 (first 16 hex digits) of named arrays: every name, dtype, shape and the C-order bytes."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(np.asarray(arrays[name]))
        if a.dtype.kind in "OUS":  # strings: hash their text
            a = np.asarray([str(x) for x in a.reshape(-1)], dtype=str).reshape(a.shape)
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()[:16]


def grasp_columns(grasps) -> dict:
    """Every per-grasp column of a GraspSet (core and extra), by name."""
    cols = {k: getattr(grasps, k) for k in ("wrist_pose", "joint_positions", "energy", "valid", "start_point")}
    cols.update({f"extra.{k}": v for k, v in grasps.extra.items()})
    return cols


def hand_list(names) -> list[str]:
    out = []
    for n in names:
        if n == "shared":
            root = SHARED / "hands"
            out += [str(d) for d in sorted(root.iterdir()) if d.is_dir()] if root.is_dir() else []
        else:
            out.append(n)
    return out


def object_path(name: str) -> Path:
    dev = SHARED / "objects" / "dev" / f"{name}.obj"
    return dev if dev.is_file() else REPO / "assets" / "objects" / f"{Path(name).stem}.obj"


def table_under(obj, spacing: float = 0.004, margin: float = 0.05):
    """A flat cloud (normals +z) 2 mm under ``obj``, reaching ``margin`` [m] beyond it: an obstacle to plan among."""
    from warpgrasp import ObjectCloud

    lo, hi = obj.points.min(0) - margin, obj.points.max(0) + margin
    x, y = np.meshgrid(np.arange(lo[0], hi[0], spacing), np.arange(lo[1], hi[1], spacing), indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), np.full(x.size, obj.points[:, 2].min() - 0.002)], 1)
    return ObjectCloud(pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1)))


def extras(hand, path: Path, args):
    """(key, arrays) of the other planner entry points on one hand and object: ``refine`` (10 steps) of the
    plan's grasps, ``plan`` among obstacles (a table under the object, 8 starts), ``energy`` and ``collides``."""
    from warpgrasp import ObjectCloud, Planner, PlannerConfig

    obj = ObjectCloud.from_file(path, num_points=args.points, seed=args.seed)
    planner = Planner(hand, PlannerConfig(device=args.device))
    grasps = planner.plan(obj, num_starts=args.starts, seed=args.seed)
    name = f"extra/{hand.name}/{path.stem}"
    refined = planner.refine(obj, grasps.wrist_pose, grasps.joint_positions, steps=10)
    yield f"{name}/refine", grasp_columns(refined)
    table = table_under(obj)
    yield f"{name}/obstacles", grasp_columns(planner.plan(obj, num_starts=8, seed=args.seed, obstacles=table))
    yield f"{name}/energy", {"energy": planner.energy(obj, grasps.wrist_pose, grasps.joint_positions)}
    yield f"{name}/collides", {"collides": planner.collides(table, grasps.wrist_pose, grasps.joint_positions)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=[*BUNDLED_HANDS, "shared"])
    p.add_argument("--objects", nargs="+", default=list(DEFAULT_OBJECTS))
    p.add_argument("--starts", type=int, default=16)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--points", type=int, default=4096)
    p.add_argument("--device", default="cpu")
    p.add_argument("--validate", type=int, default=0, metavar="N", help="simulate the N best grasps (0: no)")
    p.add_argument("--time", type=int, default=0, metavar="R", help="time 64-start plans, median of R (0: no)")
    p.add_argument("--no-extras", dest="extras", action="store_false",
                   help="skip refine / obstacles / energy / collides of the first hand")
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--compare", type=Path, default=None)
    args = p.parse_args(argv)

    import warp as wp

    wp.config.quiet = True
    from warpgrasp import Hand, ObjectCloud, Planner, PlannerConfig

    result = {"hashes": {}, "columns": {}, "valid": {}}
    first = None
    for hand_name in hand_list(args.hands):
        hand = Hand.load(hand_name)
        planner = Planner(hand, PlannerConfig(device=args.device))
        for obj_name in args.objects:
            obj = ObjectCloud.from_file(object_path(obj_name), num_points=args.points, seed=args.seed)
            grasps = planner.plan(obj, num_starts=args.starts, seed=args.seed)
            cols = grasp_columns(grasps)
            key = f"{hand_name if hand_name in BUNDLED_HANDS else 'shared:' + Path(hand_name).name}/{obj_name}"
            result["hashes"][key] = array_hash(cols)
            result["columns"][key] = {k: array_hash({k: v}) for k, v in cols.items()}
            result["valid"][key] = int(grasps.num_valid)
            print(f"{key:40s} {result['hashes'][key]}  valid {grasps.num_valid}/{len(grasps)}", flush=True)
            if first is None:
                first = (hand, obj_name, grasps)
    if args.extras and first is not None:
        for key, arrays in extras(first[0], object_path(first[1]), args):
            result["hashes"][key] = array_hash(arrays)
            print(f"{key:40s} {result['hashes'][key]}", flush=True)
    if args.validate and first is not None:
        from warpgrasp.sim import ValidationConfig, Validator

        hand, obj_name, grasps = first
        best = grasps.best(args.validate)
        validator = Validator(hand, object_path(obj_name), ValidationConfig.preset("dexgraspbench"), device=args.device)
        res = validator.run(best)
        arrays = {"success": res.success, "simulated": res.simulated, "failed_phase": res.failed_phase,
                  "translation": res.translation, "rotation": res.rotation,
                  "phase_translation": res.phase_translation, "phase_rotation": res.phase_rotation,
                  "final_hand_q": res.final_hand_q}
        key = f"validate/{hand.name}/{obj_name}/best{args.validate}"
        result["hashes"][key] = array_hash(arrays)
        result["validation"] = {"success": res.success.tolist(), "failed_phase": [str(f) for f in res.failed_phase]}
        failed = [str(f) for f in res.failed_phase]
        print(f"{key:40s} {result['hashes'][key]}  success {res.success.tolist()} failed {failed}", flush=True)
    if args.time:
        result["plan_s"] = {}
        can = ObjectCloud.from_file(REPO / "assets" / "objects" / "can.obj", num_points=args.points, seed=0)
        for hand_name in ("barrett", "schunk_svh"):
            planner = Planner(Hand.load(hand_name), PlannerConfig(device=args.device))
            planner.plan(can, num_starts=TIME_STARTS, seed=0)  # warm-up: kernel loads
            times = []
            for _ in range(args.time):
                tic = time.perf_counter()
                planner.plan(can, num_starts=TIME_STARTS, seed=0)
                times.append(time.perf_counter() - tic)
            result["plan_s"][hand_name] = {"median": statistics.median(times), "all": times}
            print(f"time {hand_name} can {TIME_STARTS} starts: median {statistics.median(times):.2f} s "
                  f"({', '.join(f'{t:.2f}' for t in times)})", flush=True)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=1))
    if args.compare is not None:
        ref = json.loads(args.compare.read_text())["hashes"]
        diff = [k for k in result["hashes"] if k in ref and ref[k] != result["hashes"][k]]
        missing = [k for k in result["hashes"] if k not in ref]
        print(f"compare with {args.compare}: {len(result['hashes']) - len(diff) - len(missing)} identical, "
              f"{len(diff)} differ {diff}, {len(missing)} not in the reference")
        return 1 if diff else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
