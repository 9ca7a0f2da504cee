"""Datasets and scenes: grasp-dataset construction over many objects (resumable, on Ray), table scenes with
simulated RGB-D cameras, and the partial-view clouds planned on them.

    from warpgrasp.data import DatasetConfig, build_dataset, SceneConfig, build_scenes

Modules: ``dataset`` (``warpgrasp dataset``), ``distributed`` (its Ray back end), ``scenes`` (``warpgrasp
scenes``: Newton placement, grasp transfer, rendering), ``partial`` (planning on
masked partial views, measured against the true meshes), ``cli`` (both commands' arguments).
"""

from .dataset import FORMAT, DatasetConfig, MeshError, build_dataset, load_dataset, plan_object
from .partial import full_clouds, measure, to_object_frame, view_clouds
from .scenes import SCENE_FORMAT, SceneConfig, build_scenes, load_scene, place_objects, render_scene

__all__ = ["FORMAT", "SCENE_FORMAT", "DatasetConfig", "MeshError", "SceneConfig", "build_dataset", "build_scenes",
           "full_clouds", "load_dataset", "load_scene", "measure", "place_objects", "plan_object", "render_scene",
           "to_object_frame", "view_clouds"]
