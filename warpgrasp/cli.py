"""The ``warpgrasp`` command line: ``plan``, ``demo``, ``eval``, ``validate``, ``hand``, ``show``, ``dataset``,
``scenes`` and ``view``.

Every sub-command prints a one-line summary; bad input exits with status 2 and a one-line ``error:``
message, and never leaves a partial output file (results are written atomically).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

__all__ = ["main"]

DEMO_HAND = "barrett"
DEMO_OBJECT = "can.obj"


def _progress_printer(label: str):
    state = {"last": -1.0}

    def report(done: float, total: int):
        pct = 100.0 * done / max(total, 1)
        if pct - state["last"] >= 10.0 or done >= total:
            state["last"] = pct
            print(f"\r{label}: {pct:5.1f}% of {total} starts", end="\n" if done >= total else "", file=sys.stderr, flush=True)

    return report


def _load_object(path: str, num_points: int, seed: int):
    from .object import ObjectCloud

    p = Path(path)
    if not p.is_file():
        from .assets import ASSETS_DIR

        bundled = ASSETS_DIR / "objects" / path
        if bundled.is_file():
            p = bundled
    return ObjectCloud.from_file(p, num_points=num_points, seed=seed)


def _plan(args, out: Path):
    import warp as wp

    from .hand import Hand
    from .planner import Planner, PlannerConfig

    wp.config.quiet = True
    hand = Hand.load(args.hand)
    obj = _load_object(args.object, args.object_points, args.seed)
    planner = Planner(hand, PlannerConfig(device=args.device), progress=_progress_printer("planning"))
    t0 = time.perf_counter()
    grasps = planner.plan(obj, num_starts=args.starts, seed=args.seed)
    seconds = time.perf_counter() - t0
    grasps.save(out)
    n = grasps.num_valid
    ms = 1000.0 * seconds / n if n else float("inf")
    print(f"{hand.name} on {Path(obj.source).name}: {len(grasps)} starts, {n} valid "
          f"({100 * grasps.valid_fraction:.1f}%), {seconds:.2f} s, {ms:.1f} ms per valid grasp -> {out}")
    return hand, obj, grasps


def cmd_plan(args) -> int:
    """``warpgrasp plan``: plan one hand on one object and write a GraspSet ``.npz``."""
    out = Path(args.out)
    if out.suffix != ".npz":
        raise ValueError(f"--out must end in .npz, got {out}")
    _plan(args, out)
    return 0


def cmd_demo(args) -> int:
    """``warpgrasp demo``: bundled Barrett on the bundled can; writes grasps.npz, summary.json, grasps.png."""
    outdir = Path(args.out_dir)
    outdir.mkdir(parents=True, exist_ok=True)
    args.hand, args.object = DEMO_HAND, DEMO_OBJECT
    hand, obj, grasps = _plan(args, outdir / "grasps.npz")
    from .show_cli import render_grasps

    if not grasps.num_valid:
        print("no valid grasp to draw", file=sys.stderr)
        return 1
    png, best = render_grasps(grasps, hand, obj, outdir / "grasps.png", args.show, size=240)
    summary = {"grasps": str(outdir / "grasps.npz"), "picture": str(png), "starts": len(grasps),
               "valid": grasps.num_valid, "timings": grasps.meta["timings"]}
    (outdir / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"picture of the {len(best)} best grasps (highest epsilon, contacts in red) -> {png}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``warpgrasp`` argument parser with every sub-command."""
    parser = argparse.ArgumentParser(prog="warpgrasp", description="Fast differentiable dexterous grasp planning (DiPGrasp) on Warp.")
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p, starts):
        p.add_argument("--starts", type=int, default=starts, help="start poses (farthest-point sampled)")
        p.add_argument("--device", default="cpu", help="Warp device: cpu, cuda, cuda:0 (default cpu)")
        p.add_argument("--seed", type=int, default=0)
        p.add_argument("--object-points", type=int, default=4096, help="surface samples when the object is a mesh")

    p = sub.add_parser("plan", help="plan grasps of a hand on an object")
    p.add_argument("--hand", default=DEMO_HAND, help="barrett, schunk_svh, or a path to a URDF")
    p.add_argument("--object", required=True, help="mesh (.obj/.stl/.ply/...) or cloud (.ply/.npy/.npz); bundled names work too")
    p.add_argument("--out", required=True, help="output .npz (GraspSet format)")
    common(p, 256)
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser("demo", help="plan with the bundled Barrett hand on a bundled can and draw the best grasps")
    p.add_argument("--out-dir", default="warpgrasp-demo")
    p.add_argument("--show", type=int, default=4, help="grasps drawn")
    common(p, 64)
    p.set_defaults(func=cmd_demo)

    try:
        from .evaluate import add_eval_parser, run_eval

        add_eval_parser(sub).set_defaults(func=run_eval)
    except ImportError:  # pragma: no cover - the harness is optional at import
        pass
    from .show_cli import add_hand_parser, add_show_parser

    add_hand_parser(sub)
    add_show_parser(sub)
    from .data.cli import add_dataset_parser, add_scenes_parser

    add_dataset_parser(sub)
    add_scenes_parser(sub)
    from .viewer import add_view_parser  # viser itself is imported only when the viewer starts

    add_view_parser(sub)
    try:
        from .sim.cli import add_validate_parser, run_validate

        add_validate_parser(sub).set_defaults(func=run_validate)
    except ImportError:  # pragma: no cover
        pass
    return parser


def main(argv=None) -> int:
    """Console entry point; returns the exit status (2 with a one-line ``error:`` for bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError, MemoryError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
