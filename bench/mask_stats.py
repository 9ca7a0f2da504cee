"""Statistics of ``bench/mask_table.py``: pooled rates per start and ratios, with bootstrap intervals over objects.

The unit of resampling is one object of one scene (a row of the table), because the starts of one object are
not independent (a hard object fails most of its starts): a percentile bootstrap draws the rows with
replacement and recomputes each statistic from the summed counts of the draw. A ratio whose denominator is 0
in a draw is undefined there; the share of such draws is reported (``undefined``), and the interval is taken
over the defined ones.
"""

from __future__ import annotations

import numpy as np

__all__ = ["COLUMNS", "LABELS", "bootstrap", "counts", "summarize", "table"]

LABELS = ("partial", "completed", "fused", "full", "isolated")
COLUMNS = ("starts", "valid", "held_scene", "held_alone", "collision")
"""Per-row counts of each condition: starts, valid grasps, valid and held in the scene, valid and held with the
object alone (same pose against gravity), valid grasps that failed in phase collision (hit the table or a
neighbour)."""


def bootstrap(units: np.ndarray, stat, reps: int = 2000, seed: int = 0, level: float = 0.95) -> dict:
    """Percentile bootstrap of ``stat`` over the rows of ``units``.

    Args:
        units: (n, k) counts, one row per resampling unit (object).
        stat: function of the (k,) column sums to a float (inf or NaN where undefined).
        reps: bootstrap draws.
        seed: seed of the draws.
        level: central coverage of the interval.

    Returns:
        dict with ``value`` (on all rows), ``lo`` and ``hi`` (None when no draw is defined), ``undefined`` (share
        of draws where ``stat`` is not finite) and ``n`` (rows).

    Raises:
        ValueError: ``units`` is not 2-D, ``reps`` < 1 or ``level`` outside (0, 1).
    """
    units = np.asarray(units, np.float64)
    if units.ndim != 2:
        raise ValueError(f"bootstrap: units must be (n, k) counts, got shape {units.shape}")
    if reps < 1 or not 0 < level < 1:
        raise ValueError(f"bootstrap: reps must be >= 1 and level in (0, 1), got {reps}, {level}")
    n = len(units)
    value = float(stat(units.sum(0))) if n else float("nan")
    if n == 0:
        return {"value": value, "lo": None, "hi": None, "undefined": 1.0, "n": 0}
    draws = np.random.default_rng(seed).integers(0, n, size=(reps, n))
    sums = units[draws].sum(axis=1)  # (reps, k)
    vals = np.array([stat(s) for s in sums], np.float64)
    ok = np.isfinite(vals)
    out = {"value": value, "lo": None, "hi": None, "undefined": float(1.0 - ok.mean()), "n": n}
    if ok.any():
        a = 100.0 * (1.0 - level) / 2.0
        out["lo"], out["hi"] = (float(v) for v in np.percentile(vals[ok], [a, 100.0 - a]))
    return out


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 else float("nan")


def counts(rows: list[dict], label: str) -> np.ndarray:
    """(n, len(COLUMNS)) counts of condition ``label`` in each row (missing validation counts as 0)."""
    out = np.array([[float(r[label].get(c) or 0) for c in COLUMNS] for r in rows], np.float64)
    return out.reshape(-1, len(COLUMNS))


def summarize(results: dict, reps: int = 2000, seed: int = 0) -> dict:
    """Rates and ratios per hand and condition, and pooled over hands, with bootstrap intervals.

    Args:
        results: {hand: [row, ...]}, every row holding every condition of ``LABELS`` it is summarized for
            (conditions some row lacks are left out for that hand).

    Returns:
        {hand or "pooled": {label: {"objects", "starts", "valid", "held_scene", "held_alone", "collision" (counts),
        "valid_rate", "held_scene_rate", "held_alone_rate" (bootstrap dicts per start), "scene_over_alone" (held in
        the scene over held alone), "over_full" (held in the scene over the full cloud's, not for full and
        isolated), "over_isolated" (held in the scene over the isolated object's held alone: the same objects and
        poses planned without the scene and validated alone; not for isolated)}}}.
    """
    i = {c: k for k, c in enumerate(COLUMNS)}
    out = {}
    groups = dict(results)
    if len(results) > 1:
        groups["pooled"] = None
    for hand, rows in groups.items():
        if rows is None:  # pooled: every hand's rows side by side, each (hand, object) one unit
            labels = [lab for lab in LABELS if all(lab in out[h] for h in results)]
            rows = [r for h in results for r in results[h]]
        else:
            labels = [lab for lab in LABELS if rows and all(lab in r for r in rows)]
        if not rows:
            continue
        res = {}
        full = counts(rows, "full") if "full" in labels else None
        iso = counts(rows, "isolated") if "isolated" in labels else None
        for lab in labels:
            c = counts(rows, lab)
            s = c.sum(0)
            d = {"objects": len(rows), **{col: int(s[k]) for col, k in i.items()}}
            d["valid_rate"] = bootstrap(c, lambda t: _ratio(t[i["valid"]], t[i["starts"]]), reps, seed)
            d["held_scene_rate"] = bootstrap(c, lambda t: _ratio(t[i["held_scene"]], t[i["starts"]]), reps, seed)
            d["held_alone_rate"] = bootstrap(c, lambda t: _ratio(t[i["held_alone"]], t[i["starts"]]), reps, seed)
            d["scene_over_alone"] = bootstrap(c, lambda t: _ratio(t[i["held_scene"]], t[i["held_alone"]]), reps, seed)
            k, m, a = len(COLUMNS), i["held_scene"], i["held_alone"]
            if full is not None and lab not in ("full", "isolated"):
                both = np.concatenate([c, full], axis=1)  # the same objects drawn for both clouds
                d["over_full"] = bootstrap(both, lambda t, k=k, m=m: _ratio(_ratio(t[m], t[i["starts"]]),
                                                                            _ratio(t[k + m], t[k + i["starts"]])),
                                           reps, seed)
            if iso is not None and lab != "isolated":  # held in the scene over the isolated object's held alone
                both = np.concatenate([c, iso], axis=1)
                d["over_isolated"] = bootstrap(both, lambda t, k=k, m=m, a=a: _ratio(
                    _ratio(t[m], t[i["starts"]]), _ratio(t[k + a], t[k + i["starts"]])), reps, seed)
            res[lab] = d
        out[hand] = res
    return out


def _ci(b: dict | None, percent: bool = False) -> str:
    if b is None:
        return ""
    f = 100.0 if percent else 1.0
    if not np.isfinite(b["value"]):
        return "-"
    lo = "?" if b["lo"] is None else f"{f * b['lo']:.{1 if percent else 2}f}"
    hi = "?" if b["hi"] is None else f"{f * b['hi']:.{1 if percent else 2}f}"
    return f"{f * b['value']:.{1 if percent else 2}f} [{lo}, {hi}]"


def table(summary: dict) -> str:
    """The summary as a text table: per start valid / held in the scene / held alone [%, 95 % interval], their
    ratio, held in the scene over the full cloud's and over the isolated object's held alone, and valid grasps
    that hit the table or a neighbour."""
    w = 22  # widest interval, "100.0 [100.0, 100.0]", plus a gap
    head = (f"{'hand':<12}{'cloud':<10}{'obj':>4}{'starts':>7}{'valid %':>{w}}{'held scene %':>{w}}"
            f"{'held alone %':>{w}}{'scene/alone':>{w}}{'scene / full':>{w}}{'scene / isolated':>{w}}{'hits':>6}")
    lines = [head, "-" * len(head)]
    for hand, res in summary.items():
        for lab, d in res.items():
            lines.append(f"{hand:<12}{lab:<10}{d['objects']:>4}{d['starts']:>7}{_ci(d['valid_rate'], True):>{w}}"
                         f"{_ci(d['held_scene_rate'], True):>{w}}{_ci(d['held_alone_rate'], True):>{w}}"
                         f"{_ci(d['scene_over_alone']):>{w}}{_ci(d.get('over_full')):>{w}}"
                         f"{_ci(d.get('over_isolated')):>{w}}{d['collision']:>6}")
    return "\n".join(lines)
