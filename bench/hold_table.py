"""Do planned grasps hold? Plan every hand on every dev object, simulate the valid grasps under one or more
validation protocols, and report per hand: valid per start, held per valid grasp and per start, how far the
closing moved the object, and how well the planner's resistance margin predicts holding.

    python bench/hold_table.py --device cpu --hands barrett --starts 4 --max-objects 2          # CI size
    python bench/hold_table.py --device cuda:0 --hands barrett schunk_svh parallel_jaw shared --starts 32 \\
        --validate dgb='{"protocol": "dexgraspbench"}' paper='{"protocol": "paper"}'

``--hands`` takes bundled names, URDF paths or hand folders, and ``shared`` for every folder of
``../shared/hands``. ``--planner NAME=JSON`` (repeatable) plans with ``PlannerConfig`` overrides (``"_points"``:
the object cloud's samples for that variant; ``"_hypotheses": "all"``: every roll hypothesis of every start is
simulated, see below; its rows also carry each valid one's ``roll`` and every hypothesis's ``all_valid``,
``all_eps`` and ``all_energy``, for ``bench/roll_replay.py``), ``--validate NAME=JSON`` (repeatable) simulates
with ``ValidationConfig.preset(protocol, **overrides)``; every planner variant meets every validation variant (one
Validator per hand, object and physics, reused). Rows go to ``--out``/rows.jsonl as they finish (a rerun skips
finished rows); the summary table is printed last and written to ``--out``/summary.json.

Columns: valid = planner-valid grasps per start; held/valid, held/start = simulated successes (with
``"_hypotheses": "all"``: valid = starts with a valid hypothesis, held/valid over the valid hypotheses, held/start =
starts with a hypothesis that held, i.e. what the best possible choice among the rolls would hold); shift =
median displacement of the object by the closing [mm] and its rotation [deg] (``sim_close_shift_mm``,
``sim_close_rot_deg``); creep = median speed at which the pushes move the object [mm/s] (``sim_creep_mm_s``,
protocols with several force checks); margin table = held per valid grasp by the planner's ``resist_margin``
(0, (0, 1), [1, 3), >= 3). Skips cleanly (exit 0) when the objects folder is absent.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from table1 import DEFAULT_OBJECTS, hand_names  # noqa: E402  (the same hands, 'shared' expanded, and objects)

MARGIN_BINS = ((0.0, 1e-9), (1e-9, 1.0), (1.0, 3.0), (3.0, np.inf))


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=["barrett", "schunk_svh", "parallel_jaw", "shared"],
                   help="bundled names, URDF paths, hand folders, or 'shared' (every ../shared/hands folder)")
    p.add_argument("--objects", type=Path, default=DEFAULT_OBJECTS, help="folder of object meshes")
    p.add_argument("--max-objects", type=int, default=None, help="first N objects only")
    p.add_argument("--starts", type=int, default=16, help="starts per object")
    p.add_argument("--points", type=int, default=4096, help="object surface samples")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--device", default="cpu", help="Warp device for planning and simulation")
    p.add_argument("--planner", nargs="*", default=["default={}"], metavar="NAME=JSON",
                   help="planner variants: PlannerConfig overrides")
    p.add_argument("--validate", nargs="*", default=['dexgraspbench={"protocol": "dexgraspbench"}'],
                   metavar="NAME=JSON", help="validation variants: protocol and ValidationConfig overrides")
    p.add_argument("--pairs", nargs="*", default=None, metavar="PLANNER:VALIDATE",
                   help="only these planner x validation pairs (default: every planner with every validation)")
    p.add_argument("--out", type=Path, default=Path("warpgrasp-bench") / "hold")
    return p.parse_args(argv)


def named(items) -> dict:
    """``["a={...}", ...]`` -> ``{"a": {...}}``."""
    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep:
            raise SystemExit(f"expected NAME=JSON, got {item!r}")
        out[name] = json.loads(text)
    return out


def concatenate(sets):
    """One GraspSet of the rows of several sets of the same hand (their columns' union must be shared)."""
    from warpgrasp.grasps import GraspSet

    first = sets[0]
    cat = lambda name: np.concatenate([getattr(s, name) for s in sets])  # noqa: E731
    extra = {k: np.concatenate([s.extra[k] for s in sets]) for k in first.extra if all(k in s.extra for s in sets)}
    return GraspSet(cat("wrist_pose"), first.joint_names, cat("joint_positions"), cat("energy"), cat("valid"),
                    cat("start_point"), dict(first.meta), extra)


def summary(rows: list[dict]) -> list[dict]:
    """One line per (hand, planner, validation) from the per-object rows."""
    keys = sorted({(r["hand"], r["planner"], r["validate"]) for r in rows})
    out = []
    for hand, planner, validate in keys:
        mine = [r for r in rows if (r["hand"], r["planner"], r["validate"]) == (hand, planner, validate)]
        starts = sum(r["starts"] for r in mine)
        valid = sum(r["valid"] for r in mine)
        # starts with a valid / a held row (rows without start_index: one row per start)
        valid_starts = sum(len(set(r.get("start_index", range(r["valid"])))) for r in mine)
        held_starts = sum(len({s for s, h in zip(r.get("start_index", range(r["valid"])), r["held"], strict=True)
                               if h}) for r in mine)
        held = np.concatenate([r["held"] for r in mine]).astype(bool) if valid else np.zeros(0, bool)
        shift = np.concatenate([r["close_shift_mm"] for r in mine]) if valid else np.zeros(0)
        rot = np.concatenate([r["close_rot_deg"] for r in mine]) if valid else np.zeros(0)
        creep = np.concatenate([r.get("creep_mm_s", []) for r in mine]).astype(float) if valid else np.zeros(0)
        out.append({"hand": hand, "planner": planner, "validate": validate, "starts": starts, "valid": valid,
                    "valid_per_start": valid_starts / max(starts, 1), "held": int(held.sum()),
                    "held_per_valid": float(held.mean()) if len(held) else 0.0,
                    "held_per_start": held_starts / max(starts, 1),
                    "close_shift_mm_median": float(np.nanmedian(shift)) if np.isfinite(shift).any() else None,
                    "close_rot_deg_median": float(np.nanmedian(rot)) if np.isfinite(rot).any() else None,
                    "creep_mm_s_median": float(np.nanmedian(creep)) if np.isfinite(creep).any() else None,
                    "plan_s": sum(r["plan_s"] for r in mine), "sim_s": sum(r["sim_s"] for r in mine)})
    return out


def margin_table(rows: list[dict]) -> list[dict]:
    """Held per valid grasp by resistance-margin bin, per planner and validation variant, pooled over hands
    and objects."""
    out = []
    for planner, validate in sorted({(r["planner"], r["validate"]) for r in rows}):
        mine = [r for r in rows if (r["planner"], r["validate"]) == (planner, validate) and r["valid"]]
        if not mine:
            continue
        m = np.concatenate([r["resist_margin"] for r in mine])
        held = np.concatenate([r["held"] for r in mine]).astype(bool)
        for lo, hi in MARGIN_BINS:
            sel = (m >= lo) & (m < hi)
            out.append({"planner": planner, "validate": validate, "margin": f"[{lo:g}, {hi:g})",
                        "grasps": int(sel.sum()), "held_fraction": float(held[sel].mean()) if sel.any() else None})
    return out


def print_tables(lines: list[dict], margins: list[dict], device: str) -> None:
    print(f"\nhold table ({device}): valid per start, held per valid grasp / per start, median closing shift, "
          "median creep under the pushes [mm/s]")
    print(f"{'hand':24s} {'planner':10s} {'validate':14s} {'starts':>6s} {'valid':>6s} {'held/v':>7s} {'held/s':>7s} "
          f"{'shift mm':>8s} {'rot deg':>7s} {'creep':>6s} {'plan s':>7s} {'sim s':>7s}")
    for r in lines:
        shift = "-" if r["close_shift_mm_median"] is None else f"{r['close_shift_mm_median']:.1f}"
        rot = "-" if r["close_rot_deg_median"] is None else f"{r['close_rot_deg_median']:.1f}"
        creep = "-" if r.get("creep_mm_s_median") is None else f"{r['creep_mm_s_median']:.1f}"
        print(f"{Path(r['hand']).name[:24]:24s} {r['planner'][:10]:10s} {r['validate'][:14]:14s} {r['starts']:6d} "
              f"{r['valid_per_start']:6.2f} {r['held_per_valid']:7.2f} {r['held_per_start']:7.2f} "
              f"{shift:>8s} {rot:>7s} {creep:>6s} "
              f"{r['plan_s']:7.1f} {r['sim_s']:7.1f}")
    print("\nheld per valid grasp by the planner's resist_margin (pooled)")
    for r in margins:
        frac = "-" if r["held_fraction"] is None else f"{r['held_fraction']:.2f}"
        print(f"  {r['planner'][:10]:10s} {r['validate'][:14]:14s} margin {r['margin']:12s} grasps {r['grasps']:5d} "
              f"held {frac}")


def main(argv=None) -> int:
    args = parse_args(argv)
    if not args.objects.is_dir():
        print(f"objects folder {args.objects} not found: nothing to do")
        return 0
    import warp as wp

    wp.config.quiet = True
    from warpgrasp import Hand, ObjectCloud, Planner, PlannerConfig
    from warpgrasp.sim import ValidationConfig, Validator

    objects = sorted(p for p in args.objects.iterdir() if p.suffix.lower() in (".obj", ".stl", ".ply"))
    objects = objects[: args.max_objects] if args.max_objects else objects
    planners, validations = named(args.planner), named(args.validate)
    pairs = None if args.pairs is None else {tuple(p.split(":", 1)) for p in args.pairs}
    args.out.mkdir(parents=True, exist_ok=True)
    rows_path = args.out / "rows.jsonl"
    rows = [json.loads(line) for line in rows_path.read_text().splitlines()] if rows_path.is_file() else []
    done = {(r["hand"], r["planner"], r["validate"], r["object"]) for r in rows}
    for hand_name in hand_names(args.hands):
        hand = Hand.load(hand_name)
        for obj_path in objects:
            todo = [(p, v) for p in planners for v in validations if (hand_name, p, v, obj_path.stem) not in done
                    and (pairs is None or (p, v) in pairs)]
            if not todo:
                continue
            # every planner variant's grasps in one set, so each validation variant simulates them in one run
            parts, plan_s = [], {}
            for pname in dict.fromkeys(p for p, _ in todo):
                pover = dict(planners[pname])
                points = int(pover.pop("_points", args.points))  # the object cloud's samples, per variant
                hypotheses = pover.pop("_hypotheses", "best")
                obj = ObjectCloud.from_file(obj_path, num_points=points, seed=args.seed)
                planner = Planner(hand, PlannerConfig(device=args.device, **pover))
                tic = time.perf_counter()
                parts.append((pname, planner.plan(obj, num_starts=args.starts, seed=args.seed, hypotheses=hypotheses)))
                plan_s[pname] = time.perf_counter() - tic
            grasps = concatenate([g for _, g in parts])
            owner = np.concatenate([np.full(len(g), i) for i, (_, g) in enumerate(parts)])
            validators = {}  # physics settings -> Validator (its model serves every closing variant)
            for vname in dict.fromkeys(v for _, v in todo):
                vover = dict(validations[vname])
                cfg = ValidationConfig.preset(vover.pop("protocol", "dexgraspbench"), **vover)
                closing = ("squeeze_mode", "squeeze_gain")
                physics = json.dumps({k: v for k, v in cfg.to_dict().items() if k not in closing}, sort_keys=True)
                if physics not in validators:
                    validators[physics] = Validator(hand, obj_path, cfg, device=args.device)
                val = validators[physics]
                val.config = cfg  # same physics; the closing settings may differ
                tic = time.perf_counter()
                res = val.run(grasps)
                sim_s = time.perf_counter() - tic
                for i, (pname, g) in enumerate(parts):
                    if (pname, vname) not in todo:
                        continue
                    rows_i = np.flatnonzero(owner == i)
                    valid = rows_i[g.valid]
                    # rows per start: 1, or the rolls with "_hypotheses": "all"
                    per_start = g.meta["config"]["rolls"] if g.meta.get("hypotheses") == "all" else 1
                    row = {"hand": hand_name, "planner": pname, "validate": vname, "object": obj_path.stem,
                           "starts": len(g) // per_start, "valid": int(len(valid)), "plan_s": plan_s[pname],
                           "start_index": (np.flatnonzero(g.valid) // per_start).tolist(),
                           "sim_s": sim_s * len(valid) / max(int(grasps.valid.sum()), 1),
                           "held": res.success[valid].astype(int).tolist(),
                           "close_shift_mm": [float(v) for v in res.close_shift_mm[valid].round(2)],
                           "close_rot_deg": [float(v) for v in res.close_rot_deg[valid].round(2)],
                           "creep_mm_s": [float(v) for v in res.creep_mm_s[valid].round(2)],
                           "failed_phase": res.failed_phase[valid].tolist(),
                           "resist_margin": grasps.extra["resist_margin"][valid].round(3).tolist(),
                           "eps": grasps.extra["eps"][valid].round(4).tolist(),
                           "squeeze_imbalance": grasps.extra["squeeze_imbalance"][valid].round(4).tolist(),
                           "device": str(args.device)}
                    if per_start > 1:  # every hypothesis, to replay choices among the rolls offline
                        row.update(roll=g.extra["roll_hypothesis"][g.valid].tolist(),
                                   all_valid=g.valid.astype(int).tolist(),
                                   all_eps=g.extra["eps"].round(4).tolist(),
                                   all_energy=[float(v) for v in g.energy.round(5)])
                    rows.append(row)
                    with rows_path.open("a") as f:
                        f.write(json.dumps(row) + "\n")
                    print(f"{Path(hand_name).name} {obj_path.stem} {pname} {vname}: valid {len(valid)}/{len(g)} "
                          f"held {int(res.success[valid].sum())} ({plan_s[pname]:.1f} s plan, "
                          f"{row['sim_s']:.1f} s sim)",
                          flush=True)
    lines, margins = summary(rows), margin_table(rows)
    (args.out / "summary.json").write_text(json.dumps({"lines": lines, "margins": margins}, indent=1))
    print_tables(lines, margins, args.device)
    return 0


if __name__ == "__main__":
    sys.exit(main())
