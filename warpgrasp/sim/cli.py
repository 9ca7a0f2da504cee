"""``warpgrasp validate``: argument handling, wired into ``warpgrasp.cli`` by::

    from warpgrasp.sim.cli import add_validate_parser
    add_validate_parser(subparsers)          # sets func=run_validate on the sub-parser

Example::

    warpgrasp validate grasps.npz --hand barrett --object assets/objects/box.obj --device cpu --out val.npz
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_validate_parser", "run_validate", "load_hand"]


def add_validate_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``validate`` sub-command to an ``argparse`` sub-parser collection and return it."""
    from .validator import Protocol

    p = subparsers.add_parser(
        "validate",
        help="simulate planned grasps in Newton (one world per grasp) and report the success rate",
        description="Simulate planned grasps in Newton and write them back with sim_success and details.",
    )
    p.add_argument("grasps", help="GRASPS.npz written by `warpgrasp plan`")
    p.add_argument("--hand", required=True, help="bundled hand name (barrett, schunk_svh) or a URDF path")
    p.add_argument("--object", required=True, dest="object_path", help="object mesh (obj, stl, ...), metres")
    p.add_argument("--protocol", choices=[m.value for m in Protocol], default=Protocol.PAPER.value,
                   help="paper: lift, hold, random gravity (default); six-direction: DexGraspBench forces")
    p.add_argument("--device", default="cpu", help="Warp device: cpu, cuda or cuda:N (default cpu)")
    p.add_argument("--out", required=True, help="output .npz: the input plus sim_success and per-grasp details")
    p.add_argument("--all", action="store_true", help="also simulate grasps marked invalid")
    p.add_argument("--mu", type=float, default=0.5, help="friction coefficient (default 0.5)")
    p.add_argument("--density", type=float, default=500.0, help="object density [kg/m^3] (default 500)")
    p.add_argument("--mass", type=float, default=None, help="object mass [kg], overrides --density")
    p.add_argument("--seed", type=int, default=0, help="seed of the random gravity directions (default 0)")
    p.add_argument("--max-worlds", type=int, default=None, help="most worlds per Newton model (default: auto)")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE", dest="overrides",
                   help="any other ValidationConfig field, value as JSON, e.g. --set dt=0.004 "
                        "--set object_collision=convex_hull (repeatable)")
    p.set_defaults(func=run_validate)
    return p


def parse_overrides(items) -> dict:
    """``["dt=0.004", "object_collision=convex_hull"]`` -> ValidationConfig keyword arguments.

    Values are read as JSON (numbers, true/false, null, quoted strings); anything else is kept as a string.

    Raises:
        SystemExit: an item without ``=`` or a field ValidationConfig does not have.
    """
    import dataclasses
    import json

    from .validator import ValidationConfig

    known = {f.name for f in dataclasses.fields(ValidationConfig)}
    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or key not in known:
            raise SystemExit(f"--set {item!r}: expected FIELD=VALUE with FIELD one of {sorted(known)}")
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def load_hand(name: str):
    """The hand for ``--hand``: :meth:`warpgrasp.hand.Hand.load`."""
    from ..hand import Hand

    return Hand.load(name)


def run_validate(args: argparse.Namespace) -> int:
    """Run ``warpgrasp validate``; prints the success rate and speed, returns the exit code."""
    import warp as wp

    from ..grasps import GraspSet
    from .validator import ValidationConfig, Validator

    grasps = GraspSet.load(args.grasps)
    hand = load_hand(args.hand)
    cfg = ValidationConfig(protocol=args.protocol, mu=args.mu, density=args.density, object_mass=args.mass,
                           seed=args.seed, max_worlds=args.max_worlds, simulate_invalid=args.all,
                           **parse_overrides(args.overrides))
    with wp.ScopedDevice(args.device):
        result = Validator(hand, args.object_path, cfg, device=args.device).run(grasps)
    out = result.apply_to(grasps)
    path = out.save(args.out)
    m = result.meta
    n_sim = int(result.simulated.sum())
    print(f"validated {n_sim} of {len(grasps)} grasps ({cfg.protocol.value}, {m['backend']} on {m['device']}, "
          f"{m['worlds_per_model']} worlds per model)")
    print(f"success rate: {result.success_rate:.3f} ({int(result.success.sum())}/{n_sim})")
    print(f"speed: {m['grasps_per_second']:.2f} grasps simulated per second ({m['wall_s']:.1f} s wall)")
    print(f"wrote {path}")
    return 0


def main(argv=None) -> int:
    """Stand-alone entry point: ``python -m warpgrasp.sim.cli validate ...``."""
    parser = argparse.ArgumentParser(prog="warpgrasp")
    sub = parser.add_subparsers(dest="command", required=True)
    add_validate_parser(sub)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
