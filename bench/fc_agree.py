"""Do the planner's device force-closure verdicts agree with the exact host metric on planned grasps?

For every hand and object, plans ``--starts`` starts and, for every returned grasp that touches with at least two
links, compares the device epsilon (``eps``, the planner's contact patches on the object cloud) with the exact
Ferrari-Canny epsilon of ``warpgrasp.metrics.epsilon`` (qhull) on the object's mesh, with the planner's own
contact settings (``fc_contact_tolerance``, ``patch_points``, ``patch_separation``, ``mu``, ``cone_edges``,
``torsional_friction``). Force closure: device ``eps > 1e-3``, host ``eps > 0``; valid grasps (device ``eps >
min_epsilon``) are also counted in host force closure.

    python bench/fc_agree.py --hands barrett schunk_svh parallel_jaw shared --starts 8 --geometry mesh cloud

Prints per geometry and hand: grasps compared, agreement of the verdicts, agreement "at margin" (both verdicts ``eps >
min_epsilon``, the planner's own force-closure criterion applied to the exact value too), and the share of valid
grasps the host also finds in force closure; ``--out`` gets the rows as JSON (with every grasp's ``device_eps``
and ``host_eps``). The bundled box is always among the objects (edges, where the two metrics pick different
contacts). Skips cleanly when the objects folder is absent.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench"))
from table1 import DEFAULT_OBJECTS, hand_names, planner_overrides  # noqa: E402  (same hands, objects, --set)

_DEVICE_FC = 1e-3  # the device estimate's force-closure verdict (as tests/test_contact.py): eps above this


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=["barrett", "schunk_svh", "parallel_jaw", "shared"])
    p.add_argument("--objects", type=Path, default=DEFAULT_OBJECTS)
    p.add_argument("--max-objects", type=int, default=None)
    p.add_argument("--starts", type=int, default=8)
    p.add_argument("--device", default="cpu")
    p.add_argument("--geometry", nargs="+", choices=["mesh", "cloud"], default=["mesh"],
                   help="the host metric's object: the true mesh (an independent check, edges ambiguous) and/or "
                        "the planner's own cloud (the same geometry: checks the device computation); one table "
                        "each, from the same plans")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=JSON",
                   help="PlannerConfig field for the planner and the host metric (repeatable), e.g. "
                        "edge_normal_radius=0.003")
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args(argv)
    if not args.objects.is_dir():
        print(f"objects folder {args.objects} not found: nothing to do")
        return 0
    import warp as wp

    from warpgrasp import Hand, ObjectCloud, Planner, PlannerConfig, metrics
    from warpgrasp.assets import ASSETS_DIR

    wp.config.quiet = True
    overrides = planner_overrides(args.set)
    objects = sorted(q for q in args.objects.iterdir() if q.suffix.lower() == ".obj")[: args.max_objects]
    objects.append(ASSETS_DIR / "objects" / "box.obj")
    rows = []
    for name in hand_names(args.hands):
        hand = Hand.load(name)
        planner = Planner(hand, PlannerConfig(device=args.device, **overrides))
        cfg = planner.config
        for path in objects:
            obj = ObjectCloud.from_file(path)
            grasps = planner.plan(obj, num_starts=args.starts, seed=0)
            pick = np.flatnonzero(grasps.extra["contact_links"] >= 2)
            if not len(pick):
                continue
            sub = grasps.subset(pick)
            dev = sub.extra["eps"]
            for geometry in args.geometry:
                surface = metrics.ObjectSurface(obj if geometry == "mesh" else ObjectCloud(obj.points, obj.normals))
                host = metrics.epsilon(sub, hand, surface, cfg.mu, cfg.cone_edges, cfg.fc_contact_tolerance,
                                       patch_points=cfg.patch_points, separation=cfg.patch_separation,
                                       torsional=cfg.torsional_friction, edge_radius=cfg.edge_normal_radius)
                rows.append({"hand": name, "object": path.stem, "geometry": geometry, "grasps": len(pick),
                             "valid": int(sub.valid.sum()),
                             "agree": int(((dev > _DEVICE_FC) == (host > 0)).sum()),
                             "valid_host_fc": int((host[sub.valid] > 0).sum()),
                             "device_only": int(((dev > _DEVICE_FC) & (host <= 0)).sum()),
                             "host_only": int(((dev <= _DEVICE_FC) & (host > 0)).sum()),
                             "agree_margin": int(((dev > cfg.min_epsilon) == (host > cfg.min_epsilon)).sum()),
                             "device_eps": [round(float(e), 5) for e in dev],
                             "host_eps": [round(float(e), 5) for e in host]})
                counts = {k: v for k, v in rows[-1].items() if not k.endswith("_eps")}
                print(f"{Path(name).name} {path.stem}: {counts}", flush=True)
    if args.out:
        args.out.write_text(json.dumps(rows, indent=1))
    for geometry in args.geometry:
        _table(geometry, [r for r in rows if r["geometry"] == geometry])
    return 0


def _table(geometry: str, rows: list) -> None:
    """Print one geometry's agreement table."""
    print(f"\nhost metric on the {geometry}")
    print(f"{'hand':24s} {'grasps':>7s} {'agree':>7s} {'at margin':>10s} {'valid':>6s} {'valid in host FC':>17s} "
          f"{'box agree':>10s}")
    for name in dict.fromkeys(r["hand"] for r in rows):
        mine = [r for r in rows if r["hand"] == name]
        box = [r for r in mine if r["object"] == "box"]
        g, a = sum(r["grasps"] for r in mine), sum(r["agree"] for r in mine)
        v, vh = sum(r["valid"] for r in mine), sum(r["valid_host_fc"] for r in mine)
        bx = f"{box[0]['agree'] / box[0]['grasps']:.2f}" if box else "-"
        am = sum(r["agree_margin"] for r in mine)
        print(f"{Path(name).name[:24]:24s} {g:7d} {a / max(g, 1):7.2f} {am / max(g, 1):10.2f} {v:6d} "
              f"{vh / max(v, 1):17.2f} {bx:>10s}")
    g, a = sum(r["grasps"] for r in rows), sum(r["agree"] for r in rows)
    am = sum(r["agree_margin"] for r in rows)
    print(f"{'all':24s} {g:7d} {a / max(g, 1):7.2f} {am / max(g, 1):10.2f}")


if __name__ == "__main__":
    sys.exit(main())
