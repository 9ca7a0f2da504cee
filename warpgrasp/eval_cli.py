"""``warpgrasp eval``: the argument parser (light to import) and the checks made before any work; the run is
:func:`warpgrasp.evaluate.run_eval`.

    warpgrasp eval --hand barrett --objects assets/objects --starts 64 --device cpu --out report.json
"""

from __future__ import annotations

import argparse

from .cli_args import (add_device_argument, add_hand_arguments, check_hand, check_output, positive_int,
                       resolve_device, resolve_objects)

__all__ = ["add_eval_parser", "run_eval_cli"]

DESCRIPTION = ("Plan every object, measure each valid grasp (exact Ferrari-Canny epsilon, the BSM energy E*, "
               "penetration into the true mesh) and write report.json, with one .npz and one .png per object beside it "
               "(paper Table I); an object whose complete .npz exists is not planned again.")


def add_eval_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``warpgrasp eval`` on an ``argparse`` subparsers object; returns its parser."""
    p = subparsers.add_parser("eval", help="plan objects and report grasp quality (paper Table I)",
                              description=DESCRIPTION)
    add_hand_arguments(p)
    p.add_argument("--objects", required=True, nargs="+",
                   help="object files and/or folders of them; bundled objects by name (can, can.obj)")
    p.add_argument("--starts", type=positive_int, default=2000, help="start poses per object")
    add_device_argument(p)
    p.add_argument("--seed", type=int, default=0, help="seed of starts, sampling and noise")
    p.add_argument("--noise-std", type=float, default=0.0, help="Gaussian point noise for the planner [m]")
    p.add_argument("--num-points", type=positive_int, default=4096, help="surface samples per mesh object")
    p.add_argument("--mu", type=float, default=0.5, help="friction coefficient of epsilon")
    p.add_argument("--cone-edges", type=positive_int, default=8, help="friction cone edges of epsilon")
    p.add_argument("--contact-tol", type=float, default=0.005, help="contact distance of epsilon [m]")
    p.add_argument("--out", default="report.json", help="report path; per-object .npz/.png go beside it")
    p.add_argument("--overwrite", action="store_true", help="re-plan objects whose complete .npz exists")
    p.add_argument("--no-png", action="store_true", help="skip the start-location images")
    p.add_argument("--validate", action="store_true",
                   help="also simulate every valid grasp in Newton (paper protocol) and report sim_success_fraction")
    p.set_defaults(func=run_eval_cli)
    return p


def run_eval_cli(args) -> int:
    """``warpgrasp eval`` from the command line: check the output, objects, hand and device, then run."""
    check_output(args.out, "--out")
    args.objects = [str(p) for p in resolve_objects(args.objects)]
    check_hand(args)
    args.device = resolve_device(args.device)
    from .evaluate import run_eval

    return run_eval(args)
