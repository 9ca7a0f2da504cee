"""One object of a grasp dataset: the dataset's settings, the object's cloud, its planned (and validated) grasps
and their bytes (``warpgrasp.data.dataset`` runs these in-process, ``warpgrasp.data.distributed`` as Ray tasks).
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..grasps import GraspSet
from ..object import ObjectCloud
from ..sim import ValidationConfig, add_sim_columns, validate

__all__ = ["DatasetConfig", "MeshError", "load_mesh_cloud", "plan_object", "shard_bytes"]


class MeshError(ValueError):
    """An object file that cannot be used (unreadable, empty, or not watertight when validation needs it)."""


@dataclass
class DatasetConfig:
    """Settings of a dataset run (all of them are part of the settings hash except ``device``)."""

    starts: int = 2000
    """Start poses per object."""
    seed: int = 0
    """Sampling seed (the same for every object)."""
    object_points: int = 4096
    """Surface samples of each mesh."""
    validate: bool = False
    """Simulate the valid grasps in Newton (``sim_success`` columns)."""
    protocol: str = "paper"
    """Validation protocol (``warpgrasp.sim.Protocol``)."""
    require_watertight: bool = True
    """Refuse non-watertight meshes (the physics and the penetration metric need a closed surface)."""
    device: str = "cpu"
    """Warp device of the in-process run (Ray tasks use their own GPU when ``num_gpus`` > 0)."""

    def __post_init__(self):
        for name in ("starts", "object_points"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"DatasetConfig.{name} must be >= 1, got {getattr(self, name)!r}")


def load_mesh_cloud(path: Path, cfg: DatasetConfig):
    """The object's cloud (with its mesh), or MeshError naming the problem."""
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as exc:  # trimesh raises many kinds for bad files
        raise MeshError(f"{path.name}: unreadable mesh ({type(exc).__name__}: {exc})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshError(f"{path.name}: no triangles")
    if cfg.require_watertight and not mesh.is_watertight:
        raise MeshError(f"{path.name}: mesh is not watertight")
    try:
        obj = ObjectCloud.from_mesh(mesh, num_points=cfg.object_points, seed=cfg.seed)
    except ValueError as exc:
        raise MeshError(f"{path.name}: {exc}") from None
    obj.source = str(path)
    return obj


def plan_object(planner, path, cfg: DatasetConfig, settings_sha256: str = "", validation_config=None) -> GraspSet:
    """Plan (and with ``cfg.validate`` simulate) one object file; the unit of work of a dataset run.

    Returns:
        the object's GraspSet with ``meta["dataset"]`` (settings hash, mesh path, seconds).

    Raises:
        MeshError: the file cannot be used.
    """
    path = Path(path)
    tic = time.perf_counter()
    obj = load_mesh_cloud(path, cfg)
    grasps = planner.plan(obj, num_starts=int(cfg.starts), seed=int(cfg.seed))
    if cfg.validate:
        grasps.extra["sim_success"] = np.zeros(len(grasps), bool)
        if grasps.num_valid:
            vcfg = validation_config or ValidationConfig.preset(cfg.protocol)
            add_sim_columns(grasps,
                            validate(grasps.subset(grasps.valid), planner.hand, obj, vcfg, device=planner.device))
    grasps.meta["dataset"] = {"settings_sha256": settings_sha256, "mesh": str(path.resolve()),
                              "seconds": time.perf_counter() - tic}
    return grasps


def shard_bytes(grasps: GraspSet) -> bytes:
    """The ``.npz`` bytes of a GraspSet, as :meth:`GraspSet.save` writes them (for results sent over Ray)."""
    with tempfile.TemporaryDirectory() as tmp:
        return grasps.save(Path(tmp) / "shard.npz").read_bytes()
