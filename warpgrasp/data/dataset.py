"""Grasp-dataset construction over many objects: one shard per object, crash-safe, resumable, optionally on Ray.

    from warpgrasp.data import DatasetConfig, build_dataset
    summary = build_dataset("barrett", "objects/", "ds/", DatasetConfig(starts=2000, validate=True, device="cuda"))

Layout of ``out`` (format ``warpgrasp-dataset/1``):

* ``grasps/<object>.npz``: the object's GraspSet (one row per start, object frame; columns of
  :meth:`warpgrasp.Planner.plan` incl. ``eps``, plus ``sim_success`` and the other ``sim_*`` columns when
  validated), ``meta["dataset"]`` holding the settings hash and the object's mesh path. Written atomically:
  a shard is complete or absent.
* ``index.json``: format, hand (name, URDF path, sha256), the settings and their sha256, library versions, and
  per object ``{"mesh", "shard", "status": "done" | "failed", "error", "starts", "valid", "force_closure",
  "mean_eps", "sim_success", "seconds"}``. Rewritten atomically after every object; the shards are the truth
  (an index lost to a crash is rebuilt from them).
* ``summary.json``: the totals of the index and the wall time of the last run.

Rerunning the same command skips every shard whose settings hash matches and redoes the missing ones; a run
killed at any moment loses at most the object in progress. One run per folder at a time. A run with a different
hand or settings is refused unless ``overwrite`` (which removes the old shards first). An unreadable or
non-watertight mesh is recorded as ``failed`` with the reason, and the run goes on.
"""

from __future__ import annotations

import hashlib
import json
import platform
import time
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
import warp
from tqdm import tqdm

from .. import __version__
from ..evaluate import find_objects
from ..grasps import GraspSet, atomic_write
from ..hand import Hand
from ..planner import Planner, PlannerConfig
from .distributed import run_ray
from .shards import DatasetConfig, MeshError, plan_object, shard_bytes

__all__ = ["DatasetConfig", "FORMAT", "MeshError", "build_dataset", "load_dataset", "plan_object", "shard_bytes",
           "write_json"]

FORMAT = "warpgrasp-dataset/1"


def _stats(grasps: GraspSet) -> dict:
    """Per-object figures of the index: starts, valid, force closure (device eps > 0 among valid), mean eps of
    the valid grasps, simulated successes (None when not validated) and seconds."""
    valid = np.asarray(grasps.valid, bool)
    eps = np.asarray(grasps.extra.get("eps", np.zeros(len(grasps))), np.float64)
    sim = grasps.extra.get("sim_success")
    return {"starts": len(grasps), "valid": int(valid.sum()), "force_closure": int((valid & (eps > 0)).sum()),
            "mean_eps": float(eps[valid].mean()) if valid.any() else None,
            "sim_success": None if sim is None else int(np.asarray(sim, bool).sum()),
            "seconds": float(grasps.meta.get("dataset", {}).get("seconds", 0.0))}


# ------------------------------------------------------------------------------------------- settings
def _settings(hand, planner_config, cfg: DatasetConfig) -> dict:
    s = {k: v for k, v in asdict(cfg).items() if k != "device"}
    pc = dict(planner_config.to_dict())
    pc.pop("device", None)
    s.update(hand=hand.name, hand_urdf_sha256=hand.urdf_sha256, planner=pc)
    return json.loads(json.dumps(s, default=str))


def _sha(settings: dict) -> str:
    return hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()


def _versions() -> dict:
    out = {"warpgrasp": __version__, "warp": warp.__version__, "numpy": np.__version__,
           "python": platform.python_version()}
    try:
        import newton  # heavy (seconds to import), needed by the simulation only

        out["newton"] = newton.__version__
    except ImportError:  # pragma: no cover - newton is a dependency
        pass
    return out


def write_json(path: Path, data: dict) -> None:
    """Write ``data`` to ``path`` as indented JSON, atomically (the dataset's and the scenes' index files)."""
    atomic_write(path, lambda tmp: Path(tmp).write_text(json.dumps(data, indent=2, default=str) + "\n"))


def _shard_ok(path: Path, sha: str) -> GraspSet | None:
    """The shard at ``path`` when it is complete and was made with settings ``sha``, else None."""
    if not path.is_file():
        return None
    try:
        grasps = GraspSet.load(path)
    except Exception:  # a foreign or damaged file is redone, never trusted
        return None
    return grasps if grasps.meta.get("dataset", {}).get("settings_sha256") == sha else None


def _totals(entries: dict) -> dict:
    done = [e for e in entries.values() if e["status"] == "done"]
    tot = {k: int(sum(e[k] or 0 for e in done)) for k in ("starts", "valid", "force_closure")}
    sims = [e["sim_success"] for e in done if e.get("sim_success") is not None]
    tot["sim_success"] = int(sum(sims)) if sims else None
    tot.update(objects=len(entries), done=len(done), failed=len(entries) - len(done),
               seconds=float(sum(e.get("seconds") or 0.0 for e in done)))
    return tot


# ------------------------------------------------------------------------------------------- the run
def _resolve_hand(hand):
    return Hand.load(str(hand)) if isinstance(hand, (str, Path)) else hand


def build_dataset(hand, objects, out, config: DatasetConfig | None = None, planner_config=None, *,
                  overwrite: bool = False, ray: str | bool | None = None, ray_options: dict | None = None,
                  progress: bool = True, validation_config=None) -> dict:
    """Build (or resume) a grasp dataset of ``hand`` over ``objects`` in folder ``out`` (see the module doc).

    Args:
        hand: a ``Hand``, a bundled hand name or a URDF path / hand folder.
        objects: a folder of meshes, a mesh file, or a list of them (``warpgrasp.evaluate.find_objects``).
        out: output folder.
        config: dataset settings.
        planner_config: ``PlannerConfig`` (its ``device`` is replaced by ``config.device``).
        overwrite: rebuild a folder that holds a dataset of other settings (its shards are removed).
        ray: None/False: plan in this process; True or "local": a local Ray cluster; else a Ray address
            ("auto", "ray://host:10001"). One task per object; see :mod:`warpgrasp.data.distributed`.
        ray_options: extra ``ray.remote`` options (``num_gpus``, ``num_cpus``, ``max_retries``) and
            ``init`` kwargs under the key ``"init"`` (e.g. ``{"num_cpus": 2}``).
        progress: a tqdm progress bar on stderr.
        validation_config: a ``warpgrasp.sim.ValidationConfig`` (default: ``ValidationConfig.preset(protocol)``).

    Returns:
        the summary dict (also written to ``out/summary.json``).

    Raises:
        ValueError: ``out`` holds a dataset of other settings and ``overwrite`` is False.
    """
    cfg = config or DatasetConfig()
    hand = _resolve_hand(hand)
    pcfg = replace(planner_config or PlannerConfig(), device=cfg.device).for_hand(hand.name)
    out = Path(out)
    files = find_objects(objects)
    settings = _settings(hand, pcfg, cfg)
    if validation_config is not None:
        settings["validation"] = json.loads(json.dumps(validation_config.to_dict(), default=str))
    sha = _sha(settings)
    index_path = out / "index.json"
    if index_path.is_file():
        old = json.loads(index_path.read_text())
        if old.get("settings_sha256") != sha:
            if not overwrite:
                diff = sorted(k for k in set(settings) | set(old.get("settings", {}))
                              if settings.get(k) != old.get("settings", {}).get(k))
                raise ValueError(f"{out} holds a dataset made with other settings (differing: "
                                 f"{', '.join(diff) or '?'}); use another folder or --overwrite to rebuild it")
            for shard in (out / "grasps").glob("*.npz"):
                shard.unlink()
            index_path.unlink()
    index = {"format": FORMAT, "hand": {"name": hand.name, "urdf": str(hand.urdf_path), "sha256": hand.urdf_sha256},
             "settings": settings, "settings_sha256": sha, "versions": _versions(), "objects": {}}
    entries = index["objects"]
    todo = []
    for f in files:
        shard = out / "grasps" / f"{f.stem}.npz"
        done = _shard_ok(shard, sha)
        if done is not None:
            entries[f.stem] = dict(mesh=str(f), shard=f"grasps/{f.stem}.npz", status="done", error=None, **_stats(done))
        else:
            todo.append(f)
    out.mkdir(parents=True, exist_ok=True)
    for stale in (out / "grasps").glob("*.tmp*") if (out / "grasps").is_dir() else []:
        stale.unlink()  # the temp file of a shard whose writer was killed (one run per folder at a time)
    write_json(index_path, index)
    tic = time.perf_counter()
    bar = _progress(len(files), len(files) - len(todo), progress)

    def record(f: Path, grasps_or_bytes, error: str | None):
        shard = out / "grasps" / f"{f.stem}.npz"
        if error is None:
            if isinstance(grasps_or_bytes, bytes):
                atomic_write(shard, lambda tmp: Path(tmp).write_bytes(grasps_or_bytes), suffix=".tmp.npz")
                grasps = GraspSet.load(shard)
            else:
                grasps = grasps_or_bytes
                grasps.save(shard)
            entries[f.stem] = dict(mesh=str(f), shard=f"grasps/{f.stem}.npz", status="done", error=None,
                                   **_stats(grasps))
        else:
            entries[f.stem] = {"mesh": str(f), "shard": None, "status": "failed", "error": error}
        write_json(index_path, index)
        if bar is not None:
            tot = _totals(entries)
            bar.set_postfix(valid=tot["valid"], failed=tot["failed"], refresh=False)
            bar.update(1)

    if ray:
        run_ray(hand, pcfg, cfg, todo, sha, record, address=None if ray in (True, "local") else str(ray),
                options=ray_options or {}, validation_config=validation_config)
    elif todo:
        planner = Planner(hand, pcfg)
        for f in todo:
            try:
                grasps = plan_object(planner, f, cfg, sha, validation_config)
            except MeshError as exc:
                record(f, None, str(exc))
                continue
            record(f, grasps, None)
    if bar is not None:
        bar.close()
    index["objects"] = {k: entries[k] for k in sorted(entries)}
    write_json(index_path, index)
    summary = {"format": FORMAT, "hand": index["hand"], "settings_sha256": sha, "totals": _totals(entries),
               "run_wall_s": time.perf_counter() - tic, "planned_this_run": len(todo),
               "objects": {k: {kk: v for kk, v in e.items() if kk != "mesh"} for k, e in index["objects"].items()}}
    write_json(out / "summary.json", summary)
    return summary


def _progress(total: int, initial: int, enabled: bool):
    if not enabled:
        return None

    return tqdm(total=total, initial=initial, unit="object", desc="dataset", dynamic_ncols=True)


def load_dataset(folder) -> tuple[dict, dict[str, GraspSet]]:
    """The index and the GraspSets of every finished object of a dataset folder.

    Raises:
        FileNotFoundError / ValueError: no ``index.json``, or one of another format.
    """
    folder = Path(folder)
    path = folder / "index.json"
    if not path.is_file():
        raise FileNotFoundError(f"{folder} is not a dataset folder (no index.json)")
    index = json.loads(path.read_text())
    if index.get("format") != FORMAT:
        raise ValueError(f"{path}: format {index.get('format')!r}, expected {FORMAT!r}")
    shards = {k: GraspSet.load(folder / e["shard"]) for k, e in index["objects"].items() if e["status"] == "done"}
    return index, shards

