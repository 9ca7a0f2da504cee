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
from ..object import ObjectCloud, backproject_depth
from ..sim import validate as physics
from .completion import complete_view
from .scenes import merge_clouds, scene_clouds

__all__ = ["full_clouds", "measure", "support_plane", "to_object_frame", "view_clouds"]


SUPPORT_SPACING = 0.005
"""Grid spacing of the table plane's points that :func:`view_clouds` adds to the obstacles [m] (the full
scene cloud's ``SceneConfig.table_spacing``)."""
SUPPORT_RADIUS = 0.25
"""Half side of the square of the table plane, about the object's visible centre, that :func:`view_clouds`
adds to the obstacles [m] (further than a hand reaches from its grasp)."""


def support_plane(scene: dict, cams, centre: np.ndarray, radius: float = SUPPORT_RADIUS,
                  spacing: float = SUPPORT_SPACING):
    """The table top the objects rest on, where the cameras do not see it too: points every ``spacing`` [m]
    on the plane z = ``scene["table_height"]`` (or 0; normal +z, the plane :func:`complete_view` assumes) over
    the square of half side ``radius`` [m] about ``centre`` (3,), clipped to the rectangle the table pixels
    (instance 0) of cameras ``cams`` span. A camera sees no table behind and under the objects; a hand planned
    against the seen table alone reached through those holes (``bench/NOTES.md``, session 17).

    Returns:
        an ``ObjectCloud`` (normals +z), scene frame, or None when no camera sees the table.
    """
    height = float(scene.get("table_height", 0.0))
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for c in cams:
        table = scene["instance"][c] == 0
        if table.sum() < 3:
            continue
        seen = backproject_depth(scene["depth"][c], scene["intrinsics"][c], scene["extrinsics"][c], table,
                                 max_points=4096, seed=0).astype(np.float32)  # as clouds store points
        lo, hi = np.minimum(lo, seen[:, :2].min(0)), np.maximum(hi, seen[:, :2].max(0))
    lo = np.maximum(lo, np.asarray(centre, np.float64)[:2] - radius)
    hi = np.minimum(hi, np.asarray(centre, np.float64)[:2] + radius)
    if not (hi > lo).all():
        return None
    x, y = np.meshgrid(np.arange(lo[0], hi[0] + 1e-9, spacing), np.arange(lo[1], hi[1] + 1e-9, spacing), indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), np.full(x.size, height)], 1)
    return ObjectCloud(pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1)), source="table plane")


def view_clouds(scene: dict, camera, object_index: int, max_points: int = 8192, k: int = 16, seed: int = 0,
                complete: bool = False, completion: dict | None = None, table_plane: bool = True):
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
        table_plane: add the table plane near the object to the obstacles (:func:`support_plane`), also where
            the cameras do not see it; False: only what they see.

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
    if table_plane:
        rests.append(support_plane(scene, cams, obj.points.mean(0)))
    rests = [r for r in rests if r is not None]
    obstacles = None if not rests else (rests[0] if len(rests) == 1 else merge_clouds(rests))
    return obj, obstacles


def full_clouds(meshes, poses: np.ndarray, object_index: int, cfg):
    """The full-information counterpart of :func:`view_clouds`: the object's complete surface samples and every
    other object's plus the table's (``warpgrasp.data.scenes.scene_clouds``), scene frame."""
    objs, table = scene_clouds(meshes, poses, cfg)
    return objs[object_index], merge_clouds([table] + [o for j, o in enumerate(objs) if j != object_index])


def to_object_frame(grasps, pose: np.ndarray):
    """A copy of scene-frame ``grasps`` moved into the frame of the object at ``pose`` (7,) [x y z qx qy qz qw]:
    the wrist, the start point and, when there is one, the ``pregrasp_pose`` column."""
    T_inv = np.linalg.inv(tf.pose_to_matrix(np.asarray(pose, np.float64)))
    out = grasps.subset(np.arange(len(grasps)))
    pose = T_inv @ tf.pose_to_matrix(grasps.wrist_pose.astype(np.float64))
    out.wrist_pose = tf.matrix_to_pose(pose).astype(np.float32)
    if "pregrasp_pose" in grasps.extra:
        pre = np.asarray(grasps.extra["pregrasp_pose"], np.float64)
        out.extra["pregrasp_pose"] = tf.matrix_to_pose(T_inv @ tf.pose_to_matrix(pre)).astype(np.float32)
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
