"""Mask-conditioned planning on rendered scenes: plan on one object's masked partial view with the rest of the
scene as obstacles, then measure the grasps against the true mesh (paper Sec. V-B, simulated).

    scene = load_scene("scenes/scene_0000.npz")
    obj, obstacles = view_clouds(scene, camera=0, object_index=2)            # partial cloud, everything else
    grasps = planner.plan(obj, num_starts=256, obstacles=obstacles)          # scene frame
    local = to_object_frame(grasps, scene["object_poses"][2])                # the object's own frame
    figures = measure(local, hand, mesh, planner, validate=True)
"""

from __future__ import annotations

import numpy as np

from .. import metrics
from .. import transforms as tf
from ..object import ObjectCloud
from ..sim import validate as physics
from .completion import complete_view
from .scenes import merge_clouds, scene_clouds

__all__ = ["full_clouds", "measure", "to_object_frame", "view_clouds"]


def view_clouds(scene: dict, camera, object_index: int, max_points: int = 8192, k: int = 16, seed: int = 0,
                complete: bool = False, completion: dict | None = None):
    """Partial clouds seen by one camera (or fused from several): the object (instance ``object_index + 1``)
    and everything else the cameras see.

    Args:
        scene: a :func:`warpgrasp.data.scenes.load_scene` dict (``depth``, ``instance``, ``intrinsics``,
            ``extrinsics``).
        camera: view index, or a list of them: each view is back-projected with normals facing its own camera
            and the clouds are concatenated (multi-view fusion).
        object_index: which object.
        max_points: points kept per cloud and view.
        k: PCA neighbours of the camera-facing normals.
        seed: subsampling seed.
        complete: complete the object's single-view cloud by its free-space-consistent mirror plane
            (:func:`warpgrasp.data.completion.complete_view`; one camera only).
        completion: keyword settings of :func:`warpgrasp.data.completion.complete_mirror` (with ``complete``).

    Returns:
        (object ``ObjectCloud``, obstacles ``ObjectCloud`` or None when the cameras see nothing else), scene frame.

    Raises:
        ValueError: the object is (nearly) invisible from every camera given (fewer than 3 pixels; with
            ``complete``, fewer than ``MIN_POINTS``), or ``complete`` with several cameras.
    """
    cams = [int(camera)] if np.ndim(camera) == 0 else [int(c) for c in camera]
    if complete and len(cams) != 1:
        raise ValueError(f"complete=True completes a single view; got cameras {cams}")
    objs, rests = [], []
    for c in cams:
        depth, inst = scene["depth"][c], scene["instance"][c]
        K, T = scene["intrinsics"][c], scene["extrinsics"][c]
        mask = inst == object_index + 1
        if mask.sum() >= 3:
            objs.append(ObjectCloud.from_depth(depth, K, T, mask=mask, k=k, max_points=max_points, seed=seed))
        rest = (inst >= 0) & ~mask
        if rest.sum() >= 3:
            rests.append(ObjectCloud.from_depth(depth, K, T, mask=rest, k=k, max_points=4 * max_points, seed=seed))
    if not objs:
        raise ValueError(f"object {object_index} is not visible from cameras {cams}")
    obj = objs[0] if len(objs) == 1 else merge_clouds(objs)
    obj.source = f"scene views {cams}, object {object_index}"
    if complete:
        obj, _ = complete_view(scene, cams[0], object_index, partial=obj, seed=seed, **(completion or {}))
    obstacles = None if not rests else (rests[0] if len(rests) == 1 else merge_clouds(rests))
    return obj, obstacles


def full_clouds(meshes, poses: np.ndarray, object_index: int, cfg):
    """The full-information counterpart of :func:`view_clouds`: the object's complete surface samples and every
    other object's plus the table's (``warpgrasp.data.scenes.scene_clouds``), scene frame."""
    objs, table = scene_clouds(meshes, poses, cfg)
    return objs[object_index], merge_clouds([table] + [o for j, o in enumerate(objs) if j != object_index])


def to_object_frame(grasps, pose: np.ndarray):
    """A copy of scene-frame ``grasps`` moved into the frame of the object at ``pose`` (7,) [x y z qx qy qz qw]
    (the wrist poses, the ``pregrasp_pose`` column where there is one, and the start points)."""
    T_inv = np.linalg.inv(tf.pose_to_matrix(np.asarray(pose, np.float64)))
    out = grasps.subset(np.arange(len(grasps)))
    pose = T_inv @ tf.pose_to_matrix(grasps.wrist_pose.astype(np.float64))
    out.wrist_pose = tf.matrix_to_pose(pose).astype(np.float32)
    if "pregrasp_pose" in grasps.extra:  # the validator starts the wrist there: same frame as the grasp
        pre = T_inv @ tf.pose_to_matrix(np.asarray(grasps.extra["pregrasp_pose"], np.float64))
        out.extra["pregrasp_pose"] = tf.matrix_to_pose(pre).astype(np.float32)
    out.start_point = (np.asarray(grasps.start_point, np.float64) @ T_inv[:3, :3].T + T_inv[:3, 3]).astype(np.float32)
    return out


def measure(grasps, hand, mesh, planner=None, validate: bool = False, validation_config=None, device=None,
            seed: int = 0, mu: float = 0.5) -> dict:
    """Figures of object-frame ``grasps`` against the true ``mesh``: per start, valid; among valid, the exact
    epsilon, force closure, penetration depth [m] and (``validate``) Newton success of the single object.

    Returns:
        dict with ``starts``, ``valid``, ``fc`` (valid and eps > 0), ``eps_mean``, ``penetration_median`` [m],
        ``sim_success`` (valid and held; None without ``validate``) and ``valid_success_fraction`` (per start:
        valid and held, or valid and in force closure without ``validate``).
    """
    obj = ObjectCloud.from_mesh(mesh, num_points=4096, seed=seed)
    valid = grasps.subset(grasps.valid)
    out = {"starts": len(grasps), "valid": int(len(valid)), "fc": 0, "eps_mean": None, "penetration_median": None,
           "sim_success": None}
    if len(valid):
        surf = metrics.ObjectSurface(obj, seed=seed)
        eps = metrics.epsilon(valid, hand, surf, mu=mu)
        out.update(fc=int((eps > 0).sum()), eps_mean=float(np.nanmean(eps)),
                   penetration_median=float(np.median(metrics.penetration(valid, hand, surf).depth)))
    if validate:
        held = 0
        if len(valid):
            simulated = physics(valid, hand, obj, validation_config, device=device)
            held = int(np.asarray(simulated.extra["sim_success"]).sum())
        out["sim_success"] = held
    good = out["sim_success"] if validate else out["fc"]
    out["valid_success_fraction"] = good / max(len(grasps), 1)
    return out
