"""Table I analogue, extended: per hand, valid grasps per start, force closure among them, epsilon,
penetration into the true mesh and (``--validate``) physics success per start, over the dev objects.

Runs ``warpgrasp eval`` (:func:`warpgrasp.evaluate.evaluate`) for each hand over ``../shared/objects/dev/``
(12 YCB-style objects) and prints one row per hand under the paper's (DiPGrasp Table I: Barrett eps 0.201,
67.66 % valid after simulation, 0.030 s; SVH 0.170, 26.5 %, 0.118 s; RTX 3080).

    python bench/table1.py --device cuda --starts 2000 --validate            # bundled hands, the paper's setting
    python bench/table1.py --hands barrett schunk_svh shared --starts 32 --validate --device cpu
    python bench/table1.py --device cpu --starts 8 --max-objects 1          # CI size

``--hands`` takes bundled names, URDF paths, hand folders, or ``shared`` for every folder of
``../shared/hands``. ``--validate`` simulates every valid grasp in Newton: the paper protocol, or
``--protocol six-direction`` (used for hands without a clear lift direction). Reports go to
``--out``/<hand>/report.json with one .npz (and .png) per object; a rerun resumes finished objects.
Skips cleanly (exit 0) when the objects folder is absent. A JSON of the table rows is written beside.

Columns: valid = planner-valid grasps per start (converged, collision free, touching, device force closure);
FC = valid grasps in force closure by the host metric (exact qhull epsilon, mu 0.5, 8 edges, contacts within
5 mm); eps = mean host epsilon of valid grasps; sim = valid grasps that held in simulation, per start;
pen = median / 95th percentile penetration of valid grasps into the true mesh [mm]; s/valid = planning
seconds per valid grasp.

Success criteria (asserted): every hand's report has all per-object, per-category and overall fields, every
planned object is in it, and the fractions lie in [0, 1]. The paper's figures are targets, not asserted.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OBJECTS = REPO.parent / "shared" / "objects" / "dev"
SHARED_HANDS = REPO.parent / "shared" / "hands"
PAPER_OTHERS = [("ISF (B)", 0.159, 61.9, 2.13), ("EigenGrasp (B)", 0.237, None, 18.75),
                ("DexGraspNet*", 0.1145, 18.0, 2.47)]
FIELDS = ("starts", "valid", "valid_fraction", "eps_mean", "eps_force_closure_fraction", "penetration_mm_mean",
          "penetration_mm_median", "penetration_mm_p95", "seconds", "ms_per_valid_grasp")


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=["barrett", "schunk_svh"],
                   help="bundled names, URDF paths, hand folders, or 'shared' (every ../shared/hands folder)")
    p.add_argument("--objects", type=Path, default=DEFAULT_OBJECTS, help="folder of object meshes")
    p.add_argument("--starts", type=int, default=2000)
    p.add_argument("--device", default=None, help="cpu, cuda, cuda:0 (default: Warp's default)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-objects", type=int, default=None, help="first N objects only (CI)")
    p.add_argument("--validate", action="store_true", help="simulate every valid grasp in Newton")
    p.add_argument("--metric-sample", type=int, default=None,
                   help="measure eps and penetration on at most this many valid grasps per object (default all)")
    p.add_argument("--protocol", nargs="+", default=["paper"],
                   help="validation protocols (ValidationConfig.preset names: paper, six-direction, dexgraspbench) or "
                        "'all' for the three; the first fills the sim column, each gets a sim/start column")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE", dest="overrides",
                   help="PlannerConfig field override, value as JSON (repeatable)")
    p.add_argument("--out", type=Path, default=Path("warpgrasp-bench") / "table1")
    p.add_argument("--overwrite", action="store_true")
    p.add_argument("--no-png", action="store_true")
    return p.parse_args(argv)


def hand_names(names: list[str]) -> list[str]:
    """``names`` with ``shared`` expanded to every hand folder of ../shared/hands (skipped when absent)."""
    out = []
    for n in names:
        if n == "shared":
            out += [str(d) for d in sorted(SHARED_HANDS.iterdir()) if d.is_dir()] if SHARED_HANDS.is_dir() else []
        else:
            out.append(n)
    return out


def row(rep: dict) -> dict:
    """The table row of one hand's report."""
    o = rep["overall"]
    return {"hand": rep["hand"], "device": rep.get("device"), "starts": o["starts"], "valid": o["valid_fraction"],
            "fc": o["eps_force_closure_fraction"], "eps": o["eps_mean"], "sim": o.get("sim_valid_fraction"),
            "sim_of_valid": o.get("sim_success_fraction"), "pen_median_mm": o["penetration_mm_median"],
            "pen_p95_mm": o["penetration_mm_p95"], "s_per_valid": None if o["ms_per_valid_grasp"] is None
            else o["ms_per_valid_grasp"] / 1e3, "plan_s": o["seconds"]}


def table(rows: list[dict], ev) -> str:
    """The paper's rows, then one row per hand (paper row first where the paper has the hand)."""
    f = lambda x, spec, s=1.0: "-" if x is None else format(x * s, spec)  # noqa: E731
    head = (f"{'Method':<30}{'valid/start':>12}{'FC':>7}{'eps':>7}{'sim/start':>10}{'pen med/p95 mm':>16}"
            f"{'s/valid':>9}")
    lines = [head, "-" * len(head)]
    for name, eps, valid, sec in PAPER_OTHERS:
        lines.append(f"{name + ', paper':<30}{'-' if valid is None else f'{valid:.1f} %':>12}{'':>7}{eps:>7.3f}"
                     f"{'':>10}{'':>16}{sec:>9.3f}")
    for r in rows:
        ref = ev.PAPER_TABLE1.get(r["hand"])
        if ref:
            lines.append(f"{ref['method'] + ' [RTX 3080]':<30}{'':>12}{'':>7}{ref['eps']:>7.3f}"
                         f"{100 * ref['valid_fraction']:>8.2f} %{'':>16}{ref['s_per_valid']:>9.3f}")
        lines.append(f"{'warpgrasp ' + r['hand']:<30}{f(r['valid'], '.1f', 100) + ' %':>12}{f(r['fc'], '.2f'):>7}"
                     f"{f(r['eps'], '.3f'):>7}{(f(r['sim'], '.1f', 100) + ' %') if r['sim'] is not None else '-':>10}"
                     f"{f(r['pen_median_mm'], '.2f') + ' / ' + f(r['pen_p95_mm'], '.2f'):>16}"
                     f"{f(r['s_per_valid'], '.3f'):>9}")
    return "\n".join(lines)


def check(report: dict, stems: list[str]) -> None:
    """The success criteria of the module docstring."""
    assert set(report["objects"]) == set(stems), (sorted(report["objects"]), stems)
    for r in [*report["objects"].values(), *report["categories"].values(), report["overall"]]:
        missing = [k for k in FIELDS if k not in r]
        assert not missing, missing
        assert 0.0 <= r["valid_fraction"] <= 1.0
        if r.get("sim_valid_fraction") is not None:
            assert 0.0 <= r["sim_valid_fraction"] <= r["valid_fraction"] + 1e-9
    assert report["overall"]["starts"] == report["config"]["starts"] * len(stems)


def dev_object_files(folder: Path, max_objects: int | None) -> list | None:
    """Object files in ``folder`` (the first ``max_objects``), or None after printing why the bench skips."""
    if not folder.is_dir():
        print(f"skip: objects folder {folder} not found")
        return None
    files = importlib.import_module("warpgrasp.evaluate").find_objects([folder])[:max_objects]
    if not files:
        print(f"skip: no object files in {folder}")
        return None
    return files


def planner_overrides(items) -> dict:
    """``["field=json", ...]`` -> ``{field: value}`` (a value that is not JSON stays a string)."""
    out = {}
    for item in items:
        key, _, value = item.partition("=")
        try:
            out[key] = json.loads(value)
        except ValueError:
            out[key] = value
    return out


def main(argv=None) -> int:
    args = parse_args(argv)
    files = dev_object_files(args.objects, args.max_objects)
    if files is None:
        return 0
    import warp as wp

    from warpgrasp.hand import Hand
    from warpgrasp.planner import Planner, PlannerConfig

    ev = importlib.import_module("warpgrasp.evaluate")
    device = wp.get_device(args.device)
    config = ev.EvalConfig(starts=args.starts, seed=args.seed, render=not args.no_png, overwrite=args.overwrite,
                           metric_sample=args.metric_sample)
    hook = None
    protocols = ["paper", "six-direction", "dexgraspbench"] if args.protocol == ["all"] else list(args.protocol)
    if args.validate:
        from warpgrasp.sim import ValidationConfig
        from warpgrasp.sim import validate as physics

        def simulate(grasps, hand, obj):  # the first protocol's sim_* columns, and each one's sim_success_<name>
            out = None
            for name in protocols:
                checked = physics(grasps, hand, obj, ValidationConfig.preset(name), device=device)
                out = checked if out is None else out
                out.extra[f"sim_success_{name}"] = checked.extra["sim_success"]
            return out

        hook = simulate

    rows = []
    with wp.ScopedDevice(device):
        for name in hand_names(args.hands):
            hand = Hand.load(name)
            planner = Planner(hand, PlannerConfig(device=str(device), **planner_overrides(args.overrides)))
            print(f"== {hand.name}: {len(files)} objects x {args.starts} starts on {device}", flush=True)
            report = ev.evaluate(hand, files, args.out / hand.name / "report.json", config, planner=planner,
                                 device=device, validate=hook)
            check(report, [f.stem for f in files])
            rows.append(row(report))
            if args.validate:  # held per start under every protocol, from the objects' saved columns
                from warpgrasp.grasps import GraspSet

                sets = [GraspSet.load(args.out / hand.name / f"{f.stem}.npz") for f in files]
                starts = sum(len(g) for g in sets)
                rows[-1]["sim_by_protocol"] = {p: sum(int(np.sum(g.extra.get(f"sim_success_{p}", 0))) for g in sets)
                                               / max(starts, 1) for p in protocols}
    print()
    print(table(rows, ev))
    print("\nvalid = planner-valid per start; FC = host force closure among valid; sim = simulated successes "
          f"per start ({protocols[0]} protocol)" if args.validate else "\n(no --validate: sim column empty)")
    if args.validate:
        print("\nheld per start by protocol: " + "; ".join(
            f"{r['hand']}: " + ", ".join(f"{p} {100 * v:.1f} %" for p, v in r["sim_by_protocol"].items())
            for r in rows))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table.json").write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
