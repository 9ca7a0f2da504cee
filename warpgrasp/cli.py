"""The ``warpgrasp`` command line: ``plan``, ``demo``, ``eval``, ``validate``, ``hand``, ``show``, ``dataset``,
``scenes`` and ``view``.

Every sub-command checks its arguments (flags, input files, whether the output can be written) before it loads
a hand or compiles a kernel; bad input exits with status 2 and one ``error:`` line on stderr naming the flag or
file, and never leaves a partial output file (results are written atomically). Warp's banner and module-load
lines are shown only with ``--verbose``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from . import __version__
from .cli_args import (
    Parser,
    add_device_argument,
    add_hand_arguments,
    add_verbose_argument,
    check_hand,
    check_output,
    check_output_folder,
    load_hand,
    positive_int,
    resolve_device,
    resolve_object,
    run_command,
)
from .data.cli import add_dataset_parser, add_scenes_parser
from .eval_cli import add_eval_parser
from .grasps import atomic_write
from .object import ObjectCloud
from .planner import Planner, PlannerConfig
from .show_cli import add_hand_parser, add_show_parser, render_grasps
from .sim.cli import add_validate_parser
from .viewer import add_view_parser

__all__ = ["main", "build_parser"]

DEMO_HAND = "barrett"
DEMO_OBJECT = "can"


def _progress_printer(label: str):
    """A ``progress(done, total)`` that redraws one line on an interactive stderr and erases it when done
    (nothing when stderr is not a terminal, so logs and pipes hold only the result line)."""
    if not sys.stderr.isatty():
        return None
    state = {"last": -1.0}

    def report(done: float, total: int):
        pct = 100.0 * done / max(total, 1)
        if done >= total:
            print("\r\033[K", end="", file=sys.stderr, flush=True)
        elif pct - state["last"] >= 5.0:
            state["last"] = pct
            print(f"\r{label}: {pct:5.1f}% of {total} starts", end="", file=sys.stderr, flush=True)

    return report


def _check_plan_args(args) -> Path:
    """Everything ``plan`` / ``demo`` read, found before any work: the hand's URDF, the object file, the device."""
    check_hand(args)
    obj = resolve_object(args.object)
    args.device = resolve_device(args.device)
    return obj


def _plan(args, obj_path: Path):
    obj = ObjectCloud.from_file(obj_path, num_points=args.object_points, seed=args.seed)  # bad files fail first
    hand = load_hand(args)
    planner = Planner(hand, PlannerConfig(device=args.device), progress=_progress_printer("planning"))
    t0 = time.perf_counter()
    hypotheses = "all" if getattr(args, "all_hypotheses", False) else "best"
    grasps = planner.plan(obj, num_starts=args.starts, seed=args.seed, hypotheses=hypotheses)
    return hand, obj, grasps, time.perf_counter() - t0


def _plan_line(hand, obj, grasps, seconds: float, device: str, out: Path) -> str:
    n = grasps.num_valid
    ms = 1000.0 * seconds / n if n else float("inf")
    rows = f" ({len(grasps)} hypotheses)" if grasps.meta.get("hypotheses") == "all" else ""
    return (f"{hand.name} on {Path(obj.source).name}: {grasps.meta['num_starts']} starts{rows}, {n} valid "
            f"({100 * grasps.valid_fraction:.1f}%), {seconds:.2f} s on {device}, {ms:.1f} ms per valid grasp -> {out}")


def cmd_plan(args) -> int:
    """``warpgrasp plan``: plan one hand on one object and write a GraspSet ``.npz``."""
    out = check_output(args.out, "--out", ".npz")
    obj_path = _check_plan_args(args)
    hand, obj, grasps, seconds = _plan(args, obj_path)
    grasps.save(out)
    print(_plan_line(hand, obj, grasps, seconds, args.device, out))
    return 0


def cmd_demo(args) -> int:
    """``warpgrasp demo``: bundled Barrett on the bundled can; writes grasps.npz, summary.json, grasps.png."""
    outdir = check_output_folder(args.out_dir, "--out-dir")
    args.hand, args.object, args.mesh_roots = DEMO_HAND, DEMO_OBJECT, []
    obj_path = _check_plan_args(args)
    hand, obj, grasps, seconds = _plan(args, obj_path)
    grasps.save(outdir / "grasps.npz")
    print(_plan_line(hand, obj, grasps, seconds, args.device, outdir / "grasps.npz"))

    if not grasps.num_valid:
        print("error: no valid grasp to draw (try more --starts)", file=sys.stderr)
        return 1
    png, best = render_grasps(grasps, hand, obj, outdir / "grasps.png", args.show, size=240)
    summary = {"grasps": str(outdir / "grasps.npz"), "picture": str(png), "starts": len(grasps),
               "valid": grasps.num_valid, "device": args.device, "timings": grasps.meta["timings"]}

    atomic_write(outdir / "summary.json", lambda tmp: Path(tmp).write_text(json.dumps(summary, indent=2)))
    print(f"picture of the {len(best)} best grasps (highest epsilon first, contacts in red) -> {png}")
    return 0


def _version() -> str:
    try:
        warp = version("warp-lang")
    except PackageNotFoundError:  # pragma: no cover
        warp = "?"
    return f"warpgrasp {__version__} (Warp {warp})"


def build_parser() -> argparse.ArgumentParser:
    """The ``warpgrasp`` argument parser with every sub-command (importing none of the heavy modules)."""
    parser = Parser(prog="warpgrasp", description="Fast differentiable dexterous grasp planning (DiPGrasp) on Warp.")
    parser.add_argument("--version", action="version", version=_version())
    add_verbose_argument(parser, default=False)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def common(p, starts):
        p.add_argument("--starts", type=positive_int, default=starts, help="start poses (farthest-point sampled)")
        add_device_argument(p)
        p.add_argument("--seed", type=int, default=0,
                       help="seed of the start poses and of the object's surface samples")
        p.add_argument("--object-points", type=positive_int, default=4096,
                       help="surface samples when the object is a mesh")

    p = sub.add_parser("plan", help="plan grasps of a hand on an object",
                       description="Plan grasps of one hand on one object and write them as a GraspSet .npz; "
                                   "prints one line: starts, valid, seconds, device, ms per valid grasp.")
    add_hand_arguments(p, default=DEMO_HAND)
    p.add_argument("--object", required=True, help="mesh (.obj/.stl/.ply/...) or cloud (.ply/.npy/.npz) file, or a "
                                                   "bundled object: box, bottle, can, mug, sphere (.obj optional)")
    p.add_argument("--out", required=True, help="output .npz (GraspSet format)")
    p.add_argument("--all-hypotheses", action="store_true",
                   help="write every roll hypothesis of every start (rolls rows per start) instead of each start's "
                        "best")
    common(p, 256)
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser("demo", help="plan with the bundled Barrett hand on a bundled can and draw the best grasps",
                       description="Plan the bundled Barrett hand on the bundled can and write grasps.npz, "
                                   "summary.json and grasps.png (the best grasps, four views each) to --out-dir.")
    p.add_argument("--out-dir", default="warpgrasp-demo", help="output folder (created if missing)")
    p.add_argument("--show", type=positive_int, default=4, help="grasps drawn")
    common(p, 64)
    p.set_defaults(func=cmd_demo)

    add_eval_parser(sub)
    add_hand_parser(sub)
    add_show_parser(sub)

    add_dataset_parser(sub)
    add_scenes_parser(sub)

    add_view_parser(sub)

    add_validate_parser(sub)
    for p in sub.choices.values():
        add_verbose_argument(p)
    return parser


def main(argv=None) -> int:
    """Console entry point; returns the exit status (2 with a one-line ``error:`` for bad input)."""
    return run_command(build_parser(), argv)


if __name__ == "__main__":
    sys.exit(main())
