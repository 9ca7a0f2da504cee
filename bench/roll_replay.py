"""Replay choices among the roll hypotheses from ``bench/hold_table.py`` rows planned with ``"_hypotheses": "all"``.

    python bench/hold_table.py --planner r8all='{"rolls": 8, "_hypotheses": "all"}' --out runs/oracle ...
    python bench/roll_replay.py runs/oracle/rows.jsonl --subsets 0,2,4,6 0,1,4,7
    python bench/roll_replay.py bench/results/hold_table_session13_rolls8all_cpu.json     # a saved run

Every valid hypothesis of every start was simulated, so any subset of the rolls can be replayed as if only those
had been planned (the hypotheses are independent: the subset 0,2,4,6 of 8 rolls is what 4 rolls plan) and picked
the planner's way (valid first, then the highest ``eps``, then the lowest ``energy``). Prints per hand and
validation: held per start for each subset and for all rolls, the "oracle" (a start counts if any of its valid
hypotheses held: the ceiling of any choice), and per roll index how often it was valid and held.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np


def load(paths) -> dict:
    """{(hand as hold_table names it, validate): [(valid, eps, energy, held)]} per row, each (S, K): held 1 / 0,
    -1 where not simulated (not valid)."""
    out = defaultdict(list)
    for path in paths:
        text = Path(path).read_text()
        rows = json.loads(text)["rows"] if Path(path).suffix == ".json" else map(json.loads, text.splitlines())
        for r in rows:
            if "all_valid" not in r:
                continue
            S = r["starts"]
            K = len(r["all_valid"]) // S
            held = np.full((S, K), -1)
            for s, k, h in zip(r["start_index"], r["roll"], r["held"], strict=True):
                held[s, k] = h
            valid, eps, energy = (np.asarray(r[k]).reshape(S, K) for k in ("all_valid", "all_eps", "all_energy"))
            out[(r["hand"], r["validate"])].append((valid.astype(bool), eps, energy, held))
    return out


def held_per_start(parts, rolls) -> float:
    """Held per start when only ``rolls`` were planned and the planner picked among them."""
    from warpgrasp.planner import _best_hypotheses  # the planner's own choice among a start's hypotheses

    rolls = np.asarray(rolls)
    held = starts = 0
    for valid, eps, energy, h in parts:
        sub = lambda x: x[:, rolls].reshape(-1)  # noqa: E731  (S * k,) start-major, as plan's rows
        best = _best_hypotheses(sub(valid), sub(eps), sub(energy), len(rolls))  # (S,) rows of sub(...)
        held += int((sub(h)[best] == 1).sum())
        starts += len(valid)
    return held / max(starts, 1)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("rows", nargs="+", type=Path, help="rows.jsonl files or saved .json results (their 'rows')")
    p.add_argument("--subsets", nargs="*", default=["0,2,4,6"], help="roll subsets to replay, e.g. 0,2,4,6")
    args = p.parse_args(argv)
    data = load(args.rows)
    for (hand, validate), parts in sorted(data.items()):
        K = parts[0][0].shape[1]
        starts = sum(len(v) for v, *_ in parts)
        line = [f"{name} {held_per_start(parts, [int(k) for k in name.split(',')]):.2f}" for name in args.subsets]
        line.append(f"all {K} {held_per_start(parts, range(K)):.2f}")
        oracle = sum(int((h == 1).any(axis=1).sum()) for *_, h in parts) / starts
        print(f"{hand} {validate} ({starts} starts): held per start " + "  ".join(line) + f"  oracle {oracle:.2f}")
        valid = sum(v.sum(0) for v, *_ in parts) / starts
        held = sum((h == 1).sum(0) for *_, h in parts) / starts
        print(f"   per roll  valid {np.round(valid, 2).tolist()}\n             held  {np.round(held, 2).tolist()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
