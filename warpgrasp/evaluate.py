"""Evaluation harness (``warpgrasp eval``): plan each object, measure every valid grasp, write a report.

For each object file the harness plans ``starts`` grasps (paper Sec. V-B), measures each valid one with
:mod:`warpgrasp.metrics` (epsilon, BSM energy E*, penetration) against the clean object, and writes, in the folder
of ``report.json``:

* ``<object file stem>.npz``: the :class:`~warpgrasp.grasps.GraspSet` fields plus per-grasp columns ``eps`` (exact,
  qhull), ``bsm`` and ``penetration`` [m], (G,) float32, NaN for invalid (or, with ``metric_sample``, unmeasured)
  grasps, and ``eps_planner``, the planner's own device estimate; ``meta["eval"]`` records the settings and timings.
  An object whose ``.npz`` exists and is complete for the same settings is not planned again (resume), unless
  ``overwrite``.
* ``<object file stem>.png``: the start locations over the object, valid green, invalid black (paper Fig. 5 style).
* ``report.json`` (rewritten atomically after every object): per object, per category (``objects.json`` beside the
  files, else ``uncategorized``) and overall: ``starts``, ``valid``, ``valid_fraction``, ``eps_mean`` (over valid
  grasps, zeros included), ``eps_mean_force_closure``, ``eps_force_closure_fraction``, ``penetration_mm_mean``,
  ``penetration_mm_median``, ``penetration_mm_p95``,
  ``bsm_mean``, ``seconds`` (planning wall time), ``metric_seconds``, ``ms_per_valid_grasp``. Category and overall
  rows pool all grasps (sums of counts and times, means over all valid grasps), as a dataset would.

"Valid" is the planner's flag (converged and collision free). The paper's Table I valid proportions are counted
after physics simulation; pass a ``validate`` callable (physics, added separately) to add ``sim_*`` columns and
``sim_valid_fraction``. With ``noise_std`` > 0 the planner sees only the noisy cloud (points jittered, normals
re-estimated, no mesh); metrics are still measured on the clean object.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from . import metrics
from .grasps import GraspSet, atomic_write
from .object import ObjectCloud
from .planner import Planner, PlannerConfig
from .render import marker_cubes, render_views, write_png
from .sim import add_sim_columns

__all__ = ["PAPER_TABLE1", "PAPER_NOISE", "EvalConfig", "find_objects", "evaluate", "evaluate_object",
           "summarize", "format_table", "render_starts"]

PAPER_TABLE1 = {
    "barrett": {"method": "Ours (B), paper", "eps": 0.201, "valid_fraction": 0.6766, "s_per_valid": 0.030},
    "schunk_svh": {"method": "Ours (S), paper", "eps": 0.170, "valid_fraction": 0.265, "s_per_valid": 0.118},
}
"""DiPGrasp Table I (RTX 3080; valid proportion after physics simulation)."""

PAPER_NOISE = {
    "barrett": {0.0: (0.6766, 0.030), 0.002: (0.6432, 0.032), 0.005: (0.5598, 0.036), 0.01: (0.3745, 0.054)},
    "schunk_svh": {0.0: (0.2650, 0.118), 0.002: (0.2511, 0.125), 0.005: (0.2121, 0.147), 0.01: (0.1470, 0.213)},
}
"""DiPGrasp Table IV: noise sigma [m] -> (valid proportion, seconds per valid grasp)."""

OBJECT_SUFFIXES = (".obj", ".stl", ".ply", ".off", ".glb", ".gltf", ".dae", ".npy", ".npz")
_COLUMNS = ("eps", "bsm", "penetration")
_MATCH_KEYS = ("hand", "urdf_sha256", "starts", "seed", "noise_std", "num_points", "mu", "cone_edges", "contact_tol",
               "metric_sample", "planner")

Validate = Callable[[GraspSet, object, object], GraspSet]
"""Physics hook: (valid grasps, hand, clean object) -> the same grasps with a ``sim_success`` (G,) bool column."""


@dataclass(frozen=True, kw_only=True)
class EvalConfig:
    """Settings of one evaluation run."""

    starts: int = 2000
    """Start poses planned per object [count]."""
    seed: int = 0
    """Seed of the planner's start sampling, the object sampling and the noise."""
    noise_std: float = 0.0
    """Gaussian noise added to the planner's points [m]; 0 for none."""
    num_points: int = 4096
    """Object surface samples of a mesh file [count]."""
    mu: float = 0.5
    """Friction coefficient of the epsilon metric."""
    cone_edges: int = 8
    """Friction cone edges of the epsilon metric."""
    contact_tol: float = 0.005
    """Hand-object distance that counts as contact for epsilon [m]."""
    metric_sample: int | None = None
    """Measure epsilon, penetration and BSM on at most this many valid grasps per object (a seeded random
    subset; the others get NaN); None measures all. Physics validation still simulates every valid grasp."""
    render: bool = True
    """Write a PNG of the start locations per object."""
    overwrite: bool = False
    """Re-plan objects whose complete ``.npz`` exists."""

    def __post_init__(self):
        if self.starts < 1:
            raise ValueError(f"EvalConfig.starts must be >= 1, got {self.starts}")
        if not (math.isfinite(self.noise_std) and self.noise_std >= 0):
            raise ValueError(f"EvalConfig.noise_std must be >= 0 [m], got {self.noise_std}")
        if not (math.isfinite(self.contact_tol) and self.contact_tol >= 0):
            raise ValueError(f"EvalConfig.contact_tol must be >= 0 [m], got {self.contact_tol}")
        if self.metric_sample is not None and self.metric_sample < 1:
            raise ValueError(f"EvalConfig.metric_sample must be None or >= 1, got {self.metric_sample}")


# ------------------------------------------------------------------------------------------- objects
def find_objects(paths) -> list[Path]:
    """Object files named by ``paths`` (files, or folders searched non-recursively for ``OBJECT_SUFFIXES``).

    Returns:
        sorted-per-folder, de-duplicated file paths; raises ValueError when two share a stem (their outputs would
        collide) and FileNotFoundError for a path that does not exist.
    """
    files: list[Path] = []
    for p in [Path(p) for p in ([paths] if isinstance(paths, (str, os.PathLike)) else paths)]:
        if p.is_dir():
            files += sorted(f for f in p.iterdir() if f.is_file() and f.suffix.lower() in OBJECT_SUFFIXES)
        elif p.is_file():
            files.append(p)
        else:
            raise FileNotFoundError(f"object path not found: {p}")
    files = list(dict.fromkeys(f.resolve() for f in files))
    stems = [f.stem for f in files]
    dup = sorted({s for s in stems if stems.count(s) > 1})
    if dup:
        raise ValueError(f"object files share stems {dup}: their .npz outputs would overwrite each other")
    return files


def _category(path: Path) -> str:
    """The object's category from ``objects.json`` beside it (``file`` -> ``category``), else ``uncategorized``."""
    index = path.parent / "objects.json"
    if index.is_file():
        try:
            for entry in json.loads(index.read_text()):
                if entry.get("file") == path.name:
                    return str(entry.get("category", "uncategorized"))
        except (ValueError, AttributeError):
            pass
    return "uncategorized"


# ------------------------------------------------------------------------------------------- summaries
def _mean(x) -> float | None:
    x = np.asarray(x, np.float64)
    return float(x.mean()) if len(x) else None


def summarize(starts: int, eps, pen, bsm, seconds: float, metric_seconds: float = 0.0, sim=None) -> dict:
    """Summary row of one object or a pool of objects.

    Args:
        starts: start poses planned.
        eps, pen, bsm: per valid grasp (V,) epsilon, penetration [m] and E*; NaN for valid grasps left
            unmeasured (``EvalConfig.metric_sample``), which count as valid but not in the means.
        seconds: planning wall time [s].
        metric_seconds: measuring wall time [s].
        sim: (V,) bool physics success of the valid grasps, or None.

    Returns:
        dict of JSON-ready numbers (None where undefined, e.g. means over no valid grasp).
    """
    eps, pen = np.asarray(eps, np.float64), np.asarray(pen, np.float64)
    valid = len(eps)
    measured = np.isfinite(eps)  # valid grasps measured (all, unless EvalConfig.metric_sample subsamples)
    eps, pen = eps[measured], pen[measured]
    m = len(eps)
    fc = eps[eps > 0]
    row = {
        "starts": int(starts),
        "valid": valid,
        "valid_fraction": valid / starts if starts else 0.0,
        "measured": m,
        "eps_mean": _mean(eps),
        "eps_mean_force_closure": _mean(fc),
        "eps_force_closure_fraction": len(fc) / m if m else None,
        "penetration_mm_mean": None if not m else 1e3 * float(pen.mean()),
        "penetration_mm_median": None if not m else 1e3 * float(np.median(pen)),
        "penetration_mm_p95": None if not m else 1e3 * float(np.percentile(pen, 95)),
        "penetration_mm_max": None if not m else 1e3 * float(pen.max()),
        "bsm_mean": _mean(np.asarray(bsm, np.float64)[np.isfinite(bsm)]),
        "seconds": float(seconds),
        "metric_seconds": float(metric_seconds),
        "ms_per_valid_grasp": 1e3 * seconds / valid if valid else None,
    }
    if sim is not None:
        sim = np.asarray(sim, bool)
        row["sim_success_fraction"] = float(sim.mean()) if valid else None
        row["sim_valid_fraction"] = float(sim.sum()) / starts if starts else 0.0
        row["ms_per_sim_valid_grasp"] = 1e3 * seconds / int(sim.sum()) if sim.any() else None
    return row


def _record(grasps: GraspSet) -> dict:
    """What pooling needs from one evaluated grasp set: valid-grasp columns and the timings."""
    ev, v = grasps.meta["eval"], grasps.valid
    sim = grasps.extra.get("sim_success")
    return {"starts": len(grasps), "eps": grasps.extra["eps"][v], "pen": grasps.extra["penetration"][v],
            "bsm": grasps.extra["bsm"][v], "seconds": ev["seconds"], "metric_seconds": ev["metric_seconds"],
            "sim": None if sim is None else np.asarray(sim, bool)[v]}


def _pool(records: list[dict]) -> dict:
    cat = lambda k: np.concatenate([np.asarray(r[k], np.float64) for r in records]) if records else np.zeros(0)  # noqa: E731
    sim = None
    if records and all(r["sim"] is not None for r in records):
        sim = np.concatenate([r["sim"] for r in records])
    row = summarize(sum(r["starts"] for r in records), cat("eps"), cat("pen"), cat("bsm"),
                    sum(r["seconds"] for r in records), sum(r["metric_seconds"] for r in records), sim)
    row["objects"] = len(records)
    return row


# ------------------------------------------------------------------------------------------- one object
def _settings(hand, config: EvalConfig, planner=None) -> dict:
    return {"hand": hand.name, "urdf_sha256": getattr(hand, "urdf_sha256", None), "starts": config.starts,
            "seed": config.seed, "noise_std": config.noise_std, "num_points": config.num_points, "mu": config.mu,
            "cone_edges": config.cone_edges, "contact_tol": config.contact_tol, "metric_sample": config.metric_sample,
            "planner": _planner_settings(planner)}


def _planner_settings(planner) -> dict | None:
    """The planner's config as plain JSON (None for a planner without one, e.g. a test double)."""
    cfg = getattr(planner, "config", None)
    return json.loads(json.dumps(cfg.to_dict(), default=str)) if hasattr(cfg, "to_dict") else None


def _complete(path: Path, settings: dict) -> GraspSet | None:
    """The evaluated grasp set at ``path`` when it exists and matches ``settings``, else None."""
    if not path.is_file():
        return None
    try:
        grasps = GraspSet.load(path)
    except (OSError, ValueError, KeyError):
        return None
    ev = grasps.meta.get("eval", {})
    if not ev.get("complete") or any(ev.get(k) != settings[k] for k in _MATCH_KEYS):
        return None
    if len(grasps) != settings["starts"] or any(c not in grasps.extra for c in _COLUMNS):
        return None
    return grasps


def _noisy(obj, std: float, seed: int):
    """The planner's view of ``obj`` with noise: jittered points, re-estimated normals, no mesh."""
    noisy = obj.with_noise(std, seed=seed)
    return ObjectCloud(noisy.points, noisy.normals, source=f"{obj.source} + noise {std:g} m")


def evaluate_object(path, hand, planner, config: EvalConfig, out_dir, validate: Validate | None = None,
                    device=None) -> GraspSet:
    """Plan, measure and save one object (see the module docstring); returns the evaluated grasp set."""
    path, out_dir = Path(path), Path(out_dir)
    obj = ObjectCloud.from_file(path, num_points=config.num_points, seed=config.seed)
    plan_obj = _noisy(obj, config.noise_std, config.seed) if config.noise_std > 0 else obj
    tic = time.perf_counter()
    grasps = planner.plan(plan_obj, num_starts=config.starts, seed=config.seed)
    wall = time.perf_counter() - tic
    seconds = float(grasps.meta.get("timings", {}).get("total_s", wall))

    tic = time.perf_counter()
    valid = grasps.subset(grasps.valid)
    pick = np.flatnonzero(grasps.valid)
    if config.metric_sample is not None and len(pick) > config.metric_sample:
        pick = np.sort(np.random.default_rng(config.seed).choice(pick, config.metric_sample, replace=False))
    measured = grasps.subset(pick)
    surf = metrics.ObjectSurface(obj, seed=config.seed)
    cols = {k: np.full(len(grasps), np.nan, np.float32) for k in _COLUMNS}
    if len(measured):
        cols["eps"][pick] = metrics.epsilon(measured, hand, surf, config.mu, config.cone_edges, config.contact_tol)
        cols["penetration"][pick] = metrics.penetration(measured, hand, surf).depth
        cols["bsm"][pick] = metrics.bsm(measured, hand, obj, planner=planner)
    if "eps" in grasps.extra:  # the planner's own (device) epsilon, kept beside the exact one
        grasps.extra["eps_planner"] = grasps.extra["eps"]
    grasps.extra.update(cols)
    if validate is not None and len(valid):
        add_sim_columns(grasps, validate(valid, hand, obj))
    elif validate is not None:  # nothing to simulate: no success, so pooled rates still count these starts
        grasps.extra["sim_success"] = np.zeros(len(grasps), bool)
    grasps.meta["eval"] = dict(_settings(hand, config, planner), complete=True, seconds=seconds, plan_wall_s=wall,
                               metric_seconds=time.perf_counter() - tic, category=_category(path),
                               object=str(path), device=str(device) if device is not None else None)
    grasps.save(out_dir / f"{path.stem}.npz")
    if config.render:
        render_starts(out_dir / f"{path.stem}.png", obj, grasps, device=device)
    return grasps


# ------------------------------------------------------------------------------------------- many objects
def _write_json(path: Path, data: dict) -> None:
    def _write(tmp):
        with open(tmp, "w") as f:
            json.dump(data, f, indent=1, allow_nan=False)
            f.write("\n")

    atomic_write(path, _write)


def _report(hand, config: EvalConfig, device, done: dict[str, tuple[Path, GraspSet]]) -> dict:
    objects, by_cat, records = {}, {}, []
    for stem, (path, grasps) in done.items():
        rec = _record(grasps)
        cat = _category(path)
        objects[stem] = dict(category=cat, source=str(path), **_pool([rec]))
        objects[stem].pop("objects")
        by_cat.setdefault(cat, []).append(rec)
        records.append(rec)
    return {
        "hand": hand.name, "urdf_sha256": getattr(hand, "urdf_sha256", None),
        "device": str(device) if device is not None else None, "config": asdict(config),
        "valid_means": "planner-valid (converged, collision free); sim_* fields count physics successes",
        "objects": objects,
        "categories": {c: _pool(r) for c, r in sorted(by_cat.items())},
        "overall": _pool(records),
    }


def evaluate(hand, objects, out, config: EvalConfig | None = None, planner=None, device=None,
             validate: Validate | None = None, log: Callable[[str], None] | None = print) -> dict:
    """Evaluate ``hand`` on every object and write the report (see the module docstring).

    Args:
        hand: :class:`~warpgrasp.hand.Hand`.
        objects: object files and/or folders (see :func:`find_objects`).
        out: path of ``report.json``; the per-object files go beside it.
        config: :class:`EvalConfig`; default settings when None.
        planner: a ``Planner`` for ``hand``; None builds one on ``device``.
        device: Warp device ("cpu", "cuda", ...); None for Warp's default.
        validate: optional physics hook (:data:`Validate`).
        log: receives one progress line per object; None for silence.

    Returns:
        the report dict written to ``out``.
    """
    config = config or EvalConfig()
    out = Path(out)
    files = find_objects(objects)
    if not files:
        raise ValueError(f"no object files ({', '.join(OBJECT_SUFFIXES)}) found in {list(map(str, objects))}")
    planner = planner if planner is not None else _make_planner(hand, device)
    settings = _settings(hand, config, planner)
    done: dict[str, tuple[Path, GraspSet]] = {}
    for i, path in enumerate(files, 1):
        npz = out.parent / f"{path.stem}.npz"
        grasps = None if config.overwrite else _complete(npz, settings)
        status = "resumed"
        if grasps is None:
            grasps = evaluate_object(path, hand, planner, config, out.parent, validate, device)
            status = "planned"
        done[path.stem] = (path, grasps)
        report = _report(hand, config, device, done)
        _write_json(out, report)
        if log is not None:
            row = report["objects"][path.stem]
            log(f"[{i}/{len(files)}] {path.stem}: {status}, {_row_text(row)}")
    return report


# ------------------------------------------------------------------------------------------- presentation
def _fmt(x, spec: str, scale: float = 1.0) -> str:
    return "-" if x is None else format(x * scale, spec)


def _row_text(row: dict) -> str:
    if not row["valid"]:
        return f"valid 0/{row['starts']}, {row['seconds']:.1f} s plan"
    return (f"valid {row['valid']}/{row['starts']} ({100 * row['valid_fraction']:.1f}%), "
            f"eps {row['eps_mean']:.3f}, force closure {100 * row['eps_force_closure_fraction']:.0f}%, "
            f"penetration {row['penetration_mm_mean']:.2f} mm, {row['seconds']:.1f} s plan "
            f"+ {row['metric_seconds']:.1f} s metrics")


def format_table(reports: list[dict], paper: bool = True) -> str:
    """The paper's Table I layout (method, eps, valid proportion %, ave. time s per valid grasp).

    Args:
        reports: reports returned by :func:`evaluate` (one per hand).
        paper: add the paper's row for each hand above ours.

    Returns:
        the table as text, one line per row.
    """
    lines = [f"{'Method':<34}{'eps':>8}{'valid proportion (%)':>22}{'ave. time (s)':>15}", "-" * 79]
    for rep in reports:
        ref = PAPER_TABLE1.get(rep["hand"])
        if paper and ref:
            lines.append(f"{ref['method'] + ' [RTX 3080]':<34}{ref['eps']:>8.3f}{100 * ref['valid_fraction']:>22.2f}"
                         f"{ref['s_per_valid']:>15.3f}")
        o = rep["overall"]
        name = f"warpgrasp {rep['hand']} [{rep.get('device') or 'default'}]"
        lines.append(f"{name:<34}{_fmt(o['eps_mean'], '.3f'):>8}{_fmt(o['valid_fraction'], '.2f', 100):>22}"
                     f"{_fmt(o['ms_per_valid_grasp'], '.3f', 1e-3):>15}")
        if "sim_valid_fraction" in o:
            lines.append(f"{'  after physics validation':<34}{'':>8}{_fmt(o['sim_valid_fraction'], '.2f', 100):>22}"
                         f"{_fmt(o['ms_per_sim_valid_grasp'], '.3f', 1e-3):>15}")
    return "\n".join(lines)


def render_starts(path, obj, grasps: GraspSet, device=None, size=(240, 240)) -> Path:
    """PNG of the start locations over the object from four views: valid green, invalid black, object grey."""
    radius = float(obj.radius)
    meshes, colors = [], []
    if obj.mesh is not None:
        meshes.append(obj.mesh)
    else:
        meshes.append(marker_cubes(obj.points[:: max(1, len(obj.points) // 4096)], 0.015 * radius))
    colors.append((0.82, 0.82, 0.82))
    for mask, color in ((grasps.valid, (0.1, 0.75, 0.2)), (~grasps.valid, (0.0, 0.0, 0.0))):
        if mask.any():
            meshes.append(marker_cubes(grasps.start_point[mask], 0.04 * radius))
            colors.append(color)
    views = render_views(meshes, colors, size=size, device=device)  # (V, H, W, 3)
    return write_png(path, np.concatenate(list(views), axis=1))


def _make_planner(hand, device):
    return Planner(hand, PlannerConfig(device=None if device is None else str(device)))
