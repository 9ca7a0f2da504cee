"""Datasets and scenes: grasp-dataset construction over many objects (resumable, on Ray), table scenes with
simulated RGB-D cameras, and the partial-view clouds planned on them.

    from warpgrasp.data import DatasetConfig, build_dataset, SceneConfig, build_scenes

Modules: ``dataset`` (``warpgrasp dataset``), ``distributed`` (its Ray back end), ``scenes`` (``warpgrasp
scenes``: Newton placement, grasp transfer, rendering), ``partial`` (planning on
masked partial views, measured against the true meshes), ``completion`` (single views completed by a
free-space-consistent mirror plane), ``cli`` (both commands' arguments).
"""

from .completion import MirrorCompletion, complete_mirror, complete_view, mirror_score
from .dataset import FORMAT, DatasetConfig, MeshError, build_dataset, load_dataset, plan_object
from .partial import full_clouds, measure, to_object_frame, view_clouds
from .scenes import SCENE_FORMAT, SceneConfig, build_scenes, load_scene, place_objects, render_scene

__all__ = ["FORMAT", "SCENE_FORMAT", "DatasetConfig", "MeshError", "MirrorCompletion", "SceneConfig", "build_dataset",
           "build_scenes", "complete_mirror", "complete_view", "full_clouds", "load_dataset", "load_scene", "measure",
           "mirror_score", "place_objects", "plan_object", "render_scene", "to_object_frame", "view_clouds"]
