"""Validation before/after a change: the same planned grasps simulated by two checkouts, outcomes compared.

    python bench/validate_agree.py --baseline ../old-checkout --device cpu --starts 16        # CPU, C MuJoCo
    python bench/validate_agree.py --baseline .gpu/base --device cuda:0 --starts 2000         # one GPU

1. Plans ``--starts`` starts per hand and object with this checkout and saves the grasps (GraspSet ``.npz``).
2. Validates every saved set with the baseline checkout's ``warpgrasp`` (a child process with ``PYTHONPATH``
   set to ``--baseline``), then with this checkout's, each writing per-grasp outcomes.
3. Prints per hand and object: grasps simulated, successes before / after, per-grasp agreement of the outcome
   (target >= 98 %), the largest change of the final object displacement, and both sides' model build and
   simulation seconds. Everything goes under ``--out`` (default ``$OUT/validate_agree``).

``--compare-only`` prints the table again from the outcomes under ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DEFAULT_OBJECTS = ("ycb_013_apple", "ycb_006_mustard_bottle", "ycb_025_mug")


def _objects(folder: Path, names) -> list[Path]:
    out = [folder / f"{n}.obj" for n in names if (folder / f"{n}.obj").is_file()]
    if not out:
        print(f"no objects of {list(names)} in {folder}", flush=True)
    return out


def plan(args, out: Path) -> list[dict]:
    import trimesh
    import warp as wp

    from warpgrasp import Hand, Planner, PlannerConfig
    from warpgrasp.object import ObjectCloud

    jobs = []
    for name in args.hands.split(","):
        with wp.ScopedDevice(args.device):
            hand = Hand.load(name)
        planner = Planner(hand, PlannerConfig(device=args.device))
        for path in _objects(Path(args.objects), args.names.split(",")):
            mesh = trimesh.load(str(path), force="mesh")
            grasps = planner.plan(ObjectCloud.from_mesh(mesh, num_points=10000), num_starts=args.starts, seed=args.seed)
            f = out / f"{name}__{path.stem}.npz"
            grasps.save(f)
            jobs.append(dict(hand=name, object=str(path), grasps=str(f), valid=int(grasps.num_valid)))
            print(f"planned {name} {path.stem}: {grasps.num_valid}/{args.starts} valid", flush=True)
    (out / "jobs.json").write_text(json.dumps(jobs, indent=1))
    return jobs


def validate(args) -> int:
    """Child step: validate the jobs' grasps with the warpgrasp found first on sys.path."""
    import warp as wp

    import warpgrasp
    from warpgrasp import Hand
    from warpgrasp.grasps import GraspSet
    from warpgrasp.sim import ValidationConfig, Validator

    wp.config.quiet = True
    out = Path(args.out)
    jobs = json.loads((out / "jobs.json").read_text())
    hands = {}
    for job in jobs:
        if job["hand"] not in hands:
            with wp.ScopedDevice(args.device):
                hands[job["hand"]] = Hand.load(job["hand"])
        grasps = GraspSet.load(job["grasps"])
        t = time.perf_counter()
        r = Validator(hands[job["hand"]], job["object"], ValidationConfig(), device=args.device).run(grasps)
        wall = time.perf_counter() - t
        f = out / f"{args.tag}__{Path(job['grasps']).stem}.npz"
        np.savez(f, success=r.success, simulated=r.simulated, translation=r.translation, rotation=r.rotation,
                 phase_translation=r.phase_translation, wall_s=wall, build_s=r.meta["model_build_s"],
                 simulate_s=r.meta["simulate_s"], code=str(Path(warpgrasp.__file__).parent))
        print(f"[{args.tag}] {job['hand']} {Path(job['object']).stem}: {int(r.success.sum())}/"
              f"{int(r.simulated.sum())} held, {wall:.1f} s (build {r.meta['model_build_s']:.2f} s) "
              f"code {Path(warpgrasp.__file__).parent}", flush=True)
    return 0


def _child(args, tag: str, code: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(code.resolve()))
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", "--tag", tag, "--out", str(args.out),
           "--device", args.device]
    subprocess.run(cmd, env=env, check=True, cwd=str(code.resolve()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--baseline", type=Path, help="checkout to compare with (its folder holds warpgrasp/)")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--hands", default="barrett,schunk_svh")
    ap.add_argument("--objects", default=str(HERE.parents[1] / "shared" / "objects" / "dev"))
    ap.add_argument("--names", default=",".join(DEFAULT_OBJECTS), help="comma-separated object file stems")
    ap.add_argument("--starts", type=int, default=16)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path(os.environ.get("OUT", "bench-out")) / "validate_agree")
    ap.add_argument("--compare-only", action="store_true", help="compare the outcomes already under --out")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--tag", default="new", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    args.out = args.out.resolve()
    if args.child:
        return validate(args)
    if args.compare_only:
        jobs = json.loads((args.out / "jobs.json").read_text())
    else:
        if args.baseline is None or not (args.baseline / "warpgrasp").is_dir():
            ap.error(f"--baseline must be a checkout holding warpgrasp/, got {args.baseline}")
        args.out.mkdir(parents=True, exist_ok=True)
        sys.path.insert(0, str(HERE.parent))
        jobs = plan(args, args.out)
        _child(args, "old", args.baseline)
        _child(args, "new", HERE.parent)
    rows = []
    for job in jobs:
        stem = Path(job["grasps"]).stem
        a, b = (np.load(args.out / f"{t}__{stem}.npz") for t in ("old", "new"))
        sim = a["simulated"] & b["simulated"]
        agree = float((a["success"][sim] == b["success"][sim]).mean()) if sim.any() else float("nan")
        dt = np.abs(a["translation"][sim] - b["translation"][sim])
        dt = dt[np.isfinite(dt)]
        rows.append(dict(hand=job["hand"], object=Path(job["object"]).stem, simulated=int(sim.sum()),
                         held_old=int(a["success"].sum()), held_new=int(b["success"].sum()), agreement=agree,
                         max_dtrans_mm=float(dt.max() * 1e3) if len(dt) else 0.0,
                         build_old=float(a["build_s"]), build_new=float(b["build_s"]),
                         simulate_old=float(a["simulate_s"]), simulate_new=float(b["simulate_s"])))
    (args.out / "agreement.json").write_text(json.dumps(rows, indent=1))
    n = sum(r["simulated"] for r in rows)
    pooled = sum(r["agreement"] * r["simulated"] for r in rows if r["simulated"]) / n if n else float("nan")
    print(f"\n{'hand':11s} {'object':24s} {'sim':>4s} {'held old':>8s} {'new':>4s} {'agree':>6s} {'max dT mm':>9s} "
          f"{'build old/new s':>16s} {'sim old/new s':>14s}")
    for r in rows:
        print(f"{r['hand']:11s} {r['object'][:24]:24s} {r['simulated']:4d} {r['held_old']:8d} {r['held_new']:4d} "
              f"{r['agreement']:6.3f} {r['max_dtrans_mm']:9.3f} {r['build_old']:7.2f}/{r['build_new']:<7.2f} "
              f"{r['simulate_old']:6.1f}/{r['simulate_new']:<6.1f}")
    print(f"pooled per-grasp agreement {pooled:.4f} over {n} grasps (target >= 0.98)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
