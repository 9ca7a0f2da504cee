"""Scale-out of :func:`warpgrasp.data.build_dataset` on Ray: one task per object, results written by the driver.

    build_dataset("barrett", "objects/", "ds/", DatasetConfig(device="cuda"), ray="auto")   # an existing cluster

Each task loads the hand and a planner once per worker process (cached), plans (and validates) one object and
returns its shard as ``.npz`` bytes; the driver writes shards atomically as tasks finish (``ray.wait``), so a
driver killed mid-run loses only unfinished objects and a rerun resumes. A task whose worker dies is retried
(``max_retries``); an unusable mesh is not retried but reported as failed; a task that still fails is reported
with its error. On a cluster the object files and the hand's URDF folder must be readable at the same paths on
every node (a shared file system), and every node needs ``pip install warpgrasp[ray]``.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import warp as wp

from ..config import Optimizer, PlannerConfig
from ..hand import Hand
from ..hand.model import BUNDLED_HANDS
from ..planner import Planner
from .shards import DatasetConfig, MeshError, plan_object, shard_bytes

__all__ = ["run_ray"]

_PLANNERS: dict = {}  # per worker process: (hand path, planner config json) -> Planner


def _hand_spec(hand) -> str:
    """What ``Hand.load`` needs to rebuild ``hand`` in a worker: its bundled name, else its URDF path."""
    return hand.name if BUNDLED_HANDS.get(hand.name) and str(hand.urdf_path).endswith(BUNDLED_HANDS[hand.name]) \
        else str(hand.urdf_path)


def _planner(hand_spec: tuple, pcfg_dict: dict, device: str):
    key = (hand_spec[0], repr(hand_spec[1]), json.dumps(pcfg_dict, sort_keys=True, default=str), device)
    if key not in _PLANNERS:
        d = dict(pcfg_dict, device=device, optimizer=Optimizer(pcfg_dict["optimizer"]))
        _PLANNERS[key] = Planner(Hand.load(hand_spec[0], hand_spec[1]), PlannerConfig(**d))
    return _PLANNERS[key]


def _task(hand_spec: tuple, pcfg_dict: dict, cfg_dict: dict, path: str, sha: str, validation_config) -> tuple:
    """One object: ``(name, shard bytes, None)`` or ``(name, None, error)`` for an unusable mesh."""
    wp.config.log_level = wp.LOG_WARNING  # no Warp banner or module-load lines in the workers
    cfg = DatasetConfig(**cfg_dict)
    device = "cuda:0" if cfg.device.startswith("cuda") and wp.is_cuda_available() else cfg.device
    planner = _planner(hand_spec, pcfg_dict, device)
    try:
        grasps = plan_object(planner, path, cfg, sha, validation_config)
    except MeshError as exc:
        return Path(path).stem, None, str(exc)
    return Path(path).stem, shard_bytes(grasps), None


def run_ray(hand, pcfg, cfg, todo: list[Path], sha: str, record, address: str | None = None,
            options: dict | None = None, validation_config=None) -> None:
    """Run ``todo`` objects as Ray tasks and call ``record(path, shard_bytes | None, error | None)`` per object.

    Args:
        hand: the ``Hand`` (workers reload it from ``hand.urdf_path``).
        pcfg: ``PlannerConfig``; cfg: ``DatasetConfig``.
        address: Ray address, None for a local cluster started here.
        options: ``ray.remote`` options (default ``num_gpus`` 1 when ``cfg.device`` is CUDA else 0,
            ``max_retries`` 2) and ``init`` kwargs under ``"init"``.
    """
    try:
        import ray  # optional extra: pip install 'warpgrasp[ray]'
    except ImportError:
        raise ValueError("--ray needs Ray: pip install 'warpgrasp[ray]'") from None
    options = dict(options or {})
    init = dict(options.pop("init", {}))
    started = False
    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, log_to_driver=False, **init)
        started = True
    try:
        remote_opts = {"num_gpus": 1 if cfg.device.startswith("cuda") else 0, "max_retries": 2,
                       "retry_exceptions": False, **options}
        task = ray.remote(**remote_opts)(_task)
        hand_spec = (_hand_spec(hand), getattr(hand, "config", None))
        pcfg_dict, cfg_dict = pcfg.to_dict(), asdict(cfg)
        pending = {task.remote(hand_spec, pcfg_dict, cfg_dict, str(f), sha, validation_config): f for f in todo}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                f = pending.pop(ref)
                try:
                    _, data, error = ray.get(ref)
                except Exception as exc:  # the task failed after its retries: report it, keep going
                    record(f, None,
                           f"task failed: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}")
                    continue
                record(f, data, error)
    finally:
        if started:
            ray.shutdown()
