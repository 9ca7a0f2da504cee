"""Datasets and scenes: grasp-dataset construction over many objects (resumable, on Ray), table scenes with
simulated RGB-D cameras, and the partial-view clouds planned on them.

    from warpgrasp.data import DatasetConfig, build_dataset, SceneConfig, build_scenes

Modules: ``dataset`` (``warpgrasp dataset``), ``distributed`` (its Ray back end), ``scenes`` (``warpgrasp
scenes``: Newton placement, grasp transfer, rendering), ``cli`` (both commands' arguments).
"""

from .dataset import FORMAT, DatasetConfig, MeshError, build_dataset, load_dataset, plan_object

__all__ = ["FORMAT", "DatasetConfig", "MeshError", "build_dataset", "load_dataset", "plan_object"]
