"""Physics success of planned grasps: plan on each object, simulate every valid grasp, one table.

    python bench/validate_planned.py --device cuda:0 --objects ../shared/objects/dev      # thousands, GPU
    python bench/validate_planned.py --device cpu --starts 16 --objects ../shared/objects/dev/ycb_013_apple.obj

For each hand and object: ``Planner.plan`` with ``--starts`` starts, then ``Validator.run`` on all valid
grasps (one Newton world each; protocol ``--protocol``, default the paper's lift-hold-shake). Prints per row
the valid grasps, the simulated success rate, which phase the failures failed in, and the times; writes the
rows to ``$OUT/validate_planned.json`` (or ``--out``). Objects without a file are skipped with a note.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

DEFAULT_OBJECTS = ("ycb_013_apple", "ycb_002_master_chef_can", "ycb_006_mustard_bottle")


def object_files(specs, every: bool = False) -> list[Path]:
    """Mesh files from files and folders (folders: the DEFAULT_OBJECTS found in them, or every .obj when
    ``every`` or when none of them is there)."""
    out = []
    for spec in specs:
        p = Path(spec)
        if p.is_dir():
            chosen = [] if every else [p / f"{n}.obj" for n in DEFAULT_OBJECTS if (p / f"{n}.obj").is_file()]
            out += chosen or sorted(p.glob("*.obj"))
        elif p.is_file():
            out.append(p)
        else:
            print(f"skipping {spec}: no such file or folder", flush=True)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--device", default="cuda:0")
    ap.add_argument("--hands", default="barrett,schunk_svh")
    ap.add_argument("--objects", nargs="+", default=[str(HERE.parents[1] / "shared" / "objects" / "dev")])
    ap.add_argument("--starts", type=int, default=2000)
    ap.add_argument("--protocol", default="paper", choices=["paper", "six-direction"])
    ap.add_argument("--all-objects", action="store_true", help="every .obj of a folder, not the default three")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="override a ValidationConfig field, e.g. --set dt=0.004")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)

    import trimesh
    import warp as wp

    from warpgrasp import Hand, Planner, PlannerConfig
    from warpgrasp.object import ObjectCloud
    from warpgrasp.sim import ValidationConfig, Validator

    wp.config.quiet = True
    device = wp.get_device(args.device)
    extra = {k: json.loads(v) for k, _, v in (s.partition("=") for s in args.set)}
    cfg = ValidationConfig(protocol=args.protocol, **extra)
    files = object_files(args.objects, every=args.all_objects)
    card = device.name if device.is_cuda else f"CPU ({os.cpu_count()} cores)"
    rows = []
    for name in args.hands.split(","):
        with wp.ScopedDevice(device):
            hand = Hand.load(name)
        planner = Planner(hand, PlannerConfig(device=str(device)))
        for path in files:
            mesh = trimesh.load(str(path), force="mesh")
            obj = ObjectCloud.from_mesh(mesh, num_points=10000)
            t = time.perf_counter()
            grasps = planner.plan(obj, num_starts=args.starts, seed=0)
            wp.synchronize_device(device)
            t_plan = time.perf_counter() - t
            validator = Validator(hand, mesh, cfg, device=device)
            r = validator.run(grasps)
            sim = r.simulated
            failed = Counter(str(p) for p in r.failed_phase[sim] if p)
            row = dict(card=card, hand=name, object=path.stem, starts=args.starts, valid=int(grasps.num_valid),
                       simulated=int(sim.sum()), success=int(r.success.sum()), success_rate=r.success_rate,
                       failed_phases=dict(failed), plan_s=t_plan, validate_s=r.meta["wall_s"],
                       build_s=r.meta["model_build_s"], simulate_s=r.meta["simulate_s"],
                       grasps_per_second=r.meta["grasps_per_second"], protocol=args.protocol, settings=extra)
            rows.append(row)
            print(f"[{name} {path.stem}] valid {row['valid']}/{args.starts}, success {row['success']}/"
                  f"{row['simulated']} ({row['success_rate']:.3f}), failed {dict(failed)}, plan {t_plan:.2f} s, "
                  f"validate {row['validate_s']:.1f} s ({row['grasps_per_second']:.1f} grasps/s)", flush=True)
    out = Path(args.out) if args.out else Path(os.environ.get("OUT", "bench-out")) / "validate_planned.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(rows, indent=1))
    print(f"\n{'card':24s} {'hand':11s} {'object':26s} {'valid':>6s} {'success':>8s} {'rate':>6s} "
          f"{'plan s':>7s} {'valid. s':>8s} {'grasps/s':>8s}  failed phases")
    for r in rows:
        print(f"{r['card'][:24]:24s} {r['hand']:11s} {r['object'][:26]:26s} {r['valid']:6d} {r['success']:8d} "
              f"{r['success_rate']:6.3f} {r['plan_s']:7.2f} {r['validate_s']:8.1f} {r['grasps_per_second']:8.1f}  "
              f"{r['failed_phases']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
