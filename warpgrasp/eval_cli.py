"""``warpgrasp eval``: the argument parser, the checks made before any work and the run (:func:`run_eval`, over
:func:`warpgrasp.evaluate.evaluate`).

    warpgrasp eval --hand barrett --objects assets/objects --starts 64 --device cpu --out report.json
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import warp as wp

from .cli_args import (
    add_device_argument,
    add_hand_arguments,
    check_hand,
    check_output,
    positive_int,
    resolve_device,
    resolve_objects,
)
from .evaluate import EvalConfig, Validate, evaluate, find_objects, format_table
from .hand import Hand, HandConfig
from .sim import validate as _physics

__all__ = ["add_eval_parser", "run_eval", "run_eval_cli"]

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
    return run_eval(args)


def _load_hand(name: str, mesh_roots=()):
    return Hand.load(name, HandConfig(mesh_roots=tuple(mesh_roots)) if mesh_roots else None)


def run_eval(args, validate: Validate | None = None) -> int:
    """Run ``warpgrasp eval`` from parsed ``args``; prints progress and the table. Returns the exit code.

    ``validate`` (or ``args.validate_fn``) is the physics hook that ``--validate`` will supply.
    """
    validate = validate or getattr(args, "validate_fn", None)
    if validate is None and getattr(args, "validate", False):
        def validate(grasps, hand, obj, _device=args.device):
            return _physics(grasps, hand, obj, device=_device)

    try:
        config = EvalConfig(starts=args.starts, seed=args.seed, noise_std=args.noise_std,
                            num_points=args.num_points, mu=args.mu, cone_edges=args.cone_edges,
                            contact_tol=args.contact_tol, render=not args.no_png, overwrite=args.overwrite)
        files = find_objects(args.objects)
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    if not files:
        print(f"error: no object files found in {' '.join(map(str, args.objects))}", file=sys.stderr)
        return 2
    device = wp.get_device(resolve_device(args.device))
    with wp.ScopedDevice(device):
        hand = _load_hand(args.hand, mesh_roots=getattr(args, "mesh_roots", ()))
        print(f"warpgrasp eval: {hand.name} on {len(files)} objects, {config.starts} starts each, device {device}")
        report = evaluate(hand, files, args.out, config, device=device, validate=validate)
    print(format_table([report]))
    print(f"report: {Path(args.out).resolve()}")
    return 0
