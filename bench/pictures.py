"""Pictures of planned grasps for the README: per hand, the best grasps on one dev object, contacts marked.

    python bench/pictures.py --device cpu --starts 16            # writes bench/results/pictures/<hand>.png

For every hand (the bundled two and every folder of ``../shared/hands``; ``--hands`` to choose) it plans
``--starts`` starts on ``--object`` (a dev mesh), then draws the ``--num`` best valid grasps (highest epsilon)
with :func:`warpgrasp.show_cli.render_grasps`, and the hand's set-up picture (:meth:`Hand.render`) beside it
(``<hand>_setup.png``). Prints one line per hand: valid grasps and the epsilon of those drawn. Skips hands
and objects that are absent.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=None, help="hands (default: bundled + ../shared/hands folders)")
    p.add_argument("--object", type=Path, default=SHARED / "objects" / "dev" / "ycb_006_mustard_bottle.obj")
    p.add_argument("--starts", type=int, default=16)
    p.add_argument("--num", type=int, default=2, help="grasps drawn per hand")
    p.add_argument("--device", default=None)
    p.add_argument("--out", type=Path, default=REPO / "bench" / "results" / "pictures")
    args = p.parse_args(argv)
    if not args.object.is_file():
        print(f"skip: object {args.object} not found")
        return 0
    import warp as wp

    from warpgrasp.hand import Hand
    from warpgrasp.object import ObjectCloud
    from warpgrasp.planner import Planner, PlannerConfig
    from warpgrasp.show_cli import render_grasps

    hands = args.hands
    if hands is None:
        folders = sorted(d for d in (SHARED / "hands").iterdir() if d.is_dir()) if (SHARED / "hands").is_dir() else []
        hands = ["barrett", "schunk_svh"] + [str(d) for d in folders]
    obj = ObjectCloud.from_file(args.object, num_points=4096, seed=0)
    args.out.mkdir(parents=True, exist_ok=True)
    for name in hands:
        hand = Hand.load(name)
        grasps = Planner(hand, PlannerConfig(device=args.device)).plan(obj, num_starts=args.starts, seed=0)
        hand.render(args.out / f"{hand.name}_setup.png", size=200, device=wp.get_device(args.device))
        if not grasps.num_valid:
            print(f"{hand.name}: no valid grasp in {args.starts} starts")
            continue
        path, best = render_grasps(grasps, hand, obj, args.out / f"{hand.name}.png", args.num, size=200)
        eps = ", ".join(f"{e:.3f}" for e in best.extra["eps"])
        print(f"{hand.name}: {grasps.num_valid}/{len(grasps)} valid, drawn eps {eps} -> {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
