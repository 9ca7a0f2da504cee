"""``warpgrasp validate``: argument handling, wired into ``warpgrasp.cli`` by::

    from warpgrasp.sim.cli import add_validate_parser
    add_validate_parser(subparsers)          # sets func=run_validate on the sub-parser

Example::

    warpgrasp validate grasps.npz --hand barrett --object box --best 4 --out val.npz

Every argument (the grasps file, hand, object, output path, device, ``--set`` fields) is checked before a
hand is loaded or a world is built; a progress bar on stderr counts the simulated grasps.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np
import warp as wp
from tqdm import tqdm

from ..cli_args import (
    Parser,
    UsageError,
    add_device_argument,
    add_hand_arguments,
    add_verbose_argument,
    check_hand,
    check_output,
    nonnegative_float,
    positive_int,
    protocol_value,
    resolve_device,
    resolve_object,
    run_command,
)
from ..grasps import GraspSet
from ..hand import Hand, HandConfig
from .config import Protocol, ValidationConfig
from .validator import SIX_DIRECTIONS, Validator

__all__ = ["add_validate_parser", "run_validate", "load_hand"]


def add_validate_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``validate`` sub-command to an ``argparse`` sub-parser collection and return it."""
    p = subparsers.add_parser(
        "validate",
        help="simulate planned grasps in Newton (one world per grasp) and report the success rate",
        description="Simulate planned grasps in Newton and write them back with sim_success and details "
                    "(on the CPU about 10 s per grasp: --best N simulates only the N best valid grasps).",
    )
    p.add_argument("grasps", help="GRASPS.npz written by `warpgrasp plan`")
    add_hand_arguments(p)
    p.add_argument("--object", required=True, dest="object_path",
                   help="object mesh (obj, stl, ...) in metres, or a bundled object (can, can.obj)")
    p.add_argument("--protocol", type=protocol_value, default=Protocol.PAPER.value,
                   metavar="{" + ",".join(m.value for m in Protocol) + "}",
                   help="paper: lift, hold, random gravity; six-direction: forces along +-x, +-y, +-z (this "
                        "project's 10 g setting); dexgraspbench: DexGraspBench's own evaluation and physics "
                        "(ValidationConfig.preset)")
    add_device_argument(p)
    p.add_argument("--out", required=True, help="output .npz: the input plus sim_success and per-grasp details")
    p.add_argument("--all", action="store_true", help="also simulate grasps marked invalid")
    p.add_argument("--best", type=positive_int, default=None, metavar="N",
                   help="simulate only the N best grasps by eps (valid ones, or all with --all); default: every one")
    p.add_argument("--mu", type=float, default=None, help="friction coefficient (default: the protocol's, 0.5 or 0.6)")
    p.add_argument("--density", type=float, default=None, help="object density [kg/m^3] (default: the protocol's, 500)")
    p.add_argument("--mass", type=nonnegative_float, default=None,
                   help="object mass [kg], overrides --density (default: the protocol's; dexgraspbench 0.1)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random gravity directions")
    p.add_argument("--max-worlds", type=positive_int, default=None, help="most worlds per Newton model (default: auto)")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE", dest="overrides",
                   help="any other ValidationConfig field, value as JSON, e.g. --set dt=0.004 "
                        "--set object_collision=convex_hull (repeatable)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_validate)
    return p


def parse_overrides(items) -> dict:
    """``["dt=0.004", "object_collision=convex_hull"]`` -> ValidationConfig keyword arguments.

    Values are read as JSON (numbers, true/false, null, quoted strings); anything else is kept as a string.

    Raises:
        UsageError: an item without ``=`` or a field ValidationConfig does not have.
    """
    known = {f.name for f in dataclasses.fields(ValidationConfig)}
    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or key not in known:
            raise UsageError(f"--set {item}: expected FIELD=VALUE with FIELD a ValidationConfig field "
                             f"({', '.join(sorted(known))})")
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def load_hand(name: str, mesh_roots=()):
    """The hand for ``--hand``: :meth:`warpgrasp.hand.Hand.load` (with ``--mesh-root`` folders)."""
    return Hand.load(name, HandConfig(mesh_roots=tuple(mesh_roots)) if mesh_roots else None)


def _best(grasps, n: int, include_invalid: bool):
    """Indices (k,) of the ``n`` grasps of highest eps (ties: lowest energy) among the valid ones, or all."""
    idx = np.flatnonzero(np.ones(len(grasps), bool) if include_invalid else grasps.valid)
    eps = grasps.extra.get("eps")
    eps = np.zeros(len(idx)) if eps is None else np.nan_to_num(np.asarray(eps, np.float64)[idx], nan=-1.0)
    return idx[np.lexsort((grasps.energy[idx], -eps))][:n]


def _progress_bar(total_grasps: int, worlds_per_grasp: int, enabled: bool):
    """(callback for ``Validator.progress``, closer): a tqdm bar of simulated grasps on stderr."""
    if not enabled or total_grasps == 0:
        return None, lambda: None

    bar = tqdm(total=total_grasps, unit="grasp", desc="simulating", file=sys.stderr, leave=False,
               dynamic_ncols=True)

    def update(done_worlds: int, total_worlds: int):
        bar.update(done_worlds // worlds_per_grasp - bar.n)

    return update, bar.close


def run_validate(args: argparse.Namespace) -> int:
    """Run ``warpgrasp validate``; prints the success rate and speed, returns the exit code."""
    out_path = check_output(args.out, "--out", ".npz")
    if not Path(args.grasps).is_file():
        raise UsageError(f"grasps file not found: {args.grasps}")
    object_path = resolve_object(args.object_path)
    check_hand(args)
    device = resolve_device(args.device)
    overrides = parse_overrides(args.overrides)
    given = {k: v for k, v in (("mu", args.mu), ("density", args.density), ("object_mass", args.mass)) if v is not None}
    cfg = ValidationConfig.preset(args.protocol, **{**given, "seed": args.seed, "max_worlds": args.max_worlds,
                                                    "simulate_invalid": args.all, **overrides})
    grasps = GraspSet.load(args.grasps)
    chosen = grasps
    if args.best is not None:  # the others are not simulated (rows kept, sim_simulated False)
        keep = np.zeros(len(grasps), bool)
        keep[_best(grasps, args.best, args.all)] = True
        chosen = grasps.subset(np.arange(len(grasps)))
        chosen.valid = keep
        cfg = dataclasses.replace(cfg, simulate_invalid=False)
    n_todo = int(chosen.valid.sum()) if not cfg.simulate_invalid else len(chosen)
    hand = load_hand(args.hand, args.mesh_roots)

    with wp.ScopedDevice(device):
        validator = Validator(hand, str(object_path), cfg, device=device)
        repeat = 1 if cfg.protocol is Protocol.PAPER else len(SIX_DIRECTIONS)
        validator.progress, close = _progress_bar(n_todo, repeat, not args.no_progress and sys.stderr.isatty())
        try:
            result = validator.run(chosen)
        finally:
            close()
    out = result.apply_to(grasps)
    path = out.save(out_path)
    m = result.meta
    n_sim = int(result.simulated.sum())
    print(f"validated {n_sim} of {len(grasps)} grasps ({cfg.protocol.value}, {m['backend']} on {m['device']}, "
          f"{m['worlds_per_model']} worlds per model)")
    print(f"success rate: {result.success_rate:.3f} ({int(result.success.sum())}/{n_sim})")
    print(f"speed: {m['grasps_per_second']:.2f} grasps simulated per second ({m['wall_s']:.1f} s wall)")
    print(f"wrote {path}")
    return 0


def main(argv=None) -> int:
    """Stand-alone entry point: ``python -m warpgrasp.sim.cli validate ...``, the same as ``warpgrasp validate``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = Parser(prog="warpgrasp")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    add_verbose_argument(add_validate_parser(sub))
    return run_command(parser, argv if argv[:1] == ["validate"] else ["validate", *argv])


if __name__ == "__main__":
    sys.exit(main())
