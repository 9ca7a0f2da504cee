"""One camera, end to end: a ``warpgrasp scenes`` scene -> one masked RGB-D view of one object -> mirror
completion -> planning among what the camera sees -> validation in the scene -> a picture.

1. The object's pixels in camera ``--camera`` are back-projected (``view_clouds``), everything else the camera
   sees (the table, the neighbours) becomes the obstacle cloud of the planner, with the table plane near the
   object also where the camera does not see it (behind and under the objects).
2. The single view is completed by its free-space-consistent mirror plane(s) (``complete_view``).
3. ``Planner.plan(completed, obstacles=rest_of_view)`` plans ``--starts`` starts in the scene frame.
4. The valid grasps, moved into the object's frame, are measured on the true mesh (epsilon) and simulated in
   Newton in the scene (``ValidationScene.from_scene``: the object on the table among its neighbours, both
   static; paper protocol: close, lift 20 cm off the table, hold, shake; a hand that hits the table or a
   neighbour fails) and, for comparison, alone (the same pose against gravity, nothing around it).
5. ``one_camera.png``: the camera's view with the object's mask, the completed cloud (seen points and mirrored
   ones), and the best grasps (held in the scene first, then by epsilon) posed in the scene, from the camera and
   from the opposite side; ``grasps.npz`` (scene frame, with ``sim_*`` columns of the scene validation and
   ``sim_alone_success``) and ``summary.json``.

    warpgrasp dataset --hand barrett --objects ../shared/objects/dev --starts 8 --out ds/ --device cpu
    warpgrasp scenes --dataset ds/ --out scenes/ --num 1 --objects-per-scene 4 --cameras 1 --device cpu
    python bench/one_camera.py scenes/scene_0000.npz --hand barrett --starts 64 --out one_camera/

(The dataset's own grasps are not used here; ``warpgrasp scenes`` needs one to draw the objects from.)
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

TILE_COLORS = {"table": (0.62, 0.55, 0.45), "object": (0.85, 0.55, 0.15), "other": (0.6, 0.6, 0.62),
               "hand": (0.2, 0.65, 0.3), "seen": (0.15, 0.35, 0.85), "mirrored": (0.95, 0.5, 0.1)}


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scene", type=Path, help="a scene_XXXX.npz of `warpgrasp scenes`, or its folder (with --index)")
    p.add_argument("--index", type=int, default=0, help="scene number when SCENE is a folder")
    p.add_argument("--object", default=None, help="object index or name (default: the most visible one)")
    p.add_argument("--camera", type=int, default=0, help="which view of the scene")
    p.add_argument("--hand", default="barrett")
    p.add_argument("--starts", type=int, default=64)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--best", type=int, default=3, help="grasps drawn")
    p.add_argument("--device", default=None, help="cpu, cuda, cuda:0 (default: Warp's default)")
    p.add_argument("--no-alone", action="store_true", help="skip the object-alone validation")
    p.add_argument("--out", type=Path, default=Path("warpgrasp-bench") / "one_camera")
    return p.parse_args(argv)


def load(scene_path: Path, index: int, camera: int, which) -> tuple[dict, int]:
    """The scene dict (meshes loaded) and the chosen object's index.

    Raises:
        ValueError: no such scene file or camera, an object not in the scene, or one the camera does not see.
    """
    import trimesh

    from warpgrasp.data.scenes import load_scene

    path = scene_path / f"scene_{index:04d}.npz" if scene_path.is_dir() else scene_path
    if not path.is_file():
        raise ValueError(f"no scene file {path}")
    scene = load_scene(path)
    if not 0 <= camera < len(scene["depth"]):
        raise ValueError(f"camera {camera} not in {path.name}, which has {len(scene['depth'])} views")
    names = [str(n) for n in scene["object_names"]]
    seen = scene["depth"][camera] > 0
    pixels = [int(((scene["instance"][camera] == i + 1) & seen).sum()) for i in range(len(names))]
    if which is None:
        i = int(np.argmax(pixels))
    elif str(which).isdigit():
        i = int(which)
    elif str(which) in names:
        i = names.index(str(which))
    else:
        raise ValueError(f"object {which!r} not in the scene; it holds {names}")
    if not 0 <= i < len(names):
        raise ValueError(f"object index {i} out of range: the scene has {len(names)} objects")
    if pixels[i] == 0:
        raise ValueError(f"object {i} ({names[i]}) is not visible from camera {camera}")
    scene["meshes"] = [trimesh.load(str(m), force="mesh") for m in scene["object_meshes"]]
    return scene, i


def run(scene: dict, i: int, args, device) -> dict:
    """Steps 1-4 (module docstring): clouds, grasps (scene frame, validated) and figures."""
    from warpgrasp.data.completion import complete_view
    from warpgrasp.data.partial import measure, to_object_frame, view_clouds
    from warpgrasp.hand import Hand
    from warpgrasp.planner import Planner, PlannerConfig
    from warpgrasp.sim import ValidationConfig, ValidationScene, Validator

    t0 = time.perf_counter()
    partial, obstacles = view_clouds(scene, args.camera, i, seed=args.seed)
    completed, info = complete_view(scene, args.camera, i, partial=partial, seed=args.seed)
    hand = Hand.load(args.hand)
    planner = Planner(hand, PlannerConfig(device=str(device)))
    grasps = planner.plan(completed, num_starts=args.starts, seed=args.seed, obstacles=obstacles)
    local = to_object_frame(grasps, scene["object_poses"][i])
    figures = measure(local, hand, scene["meshes"][i], planner, device=device)
    surroundings = ValidationScene.from_scene(scene, i)  # the table's size from the scene's settings
    cfg = ValidationConfig.preset("paper")
    res = Validator(hand, scene["meshes"][i], cfg, device, scene=surroundings).run(local)
    out = res.apply_to(grasps)
    alone = None
    if not args.no_alone:
        alone = Validator(hand, scene["meshes"][i], cfg, device, scene=surroundings.alone()).run(local)
        out.extra["sim_alone_success"] = alone.success
    from warpgrasp import metrics
    from warpgrasp.object import ObjectCloud

    eps = np.full(len(out), np.nan, np.float32)
    if grasps.num_valid:
        surf = metrics.ObjectSurface(ObjectCloud.from_mesh(scene["meshes"][i], num_points=4096, seed=args.seed))
        eps[out.valid] = metrics.epsilon(local.subset(local.valid), hand, surf)
    out.extra["eps_true"] = eps
    summary = {"object": str(scene["object_names"][i]), "object_index": i, "camera": args.camera, "hand": args.hand,
               "starts": len(grasps), "valid": int(grasps.num_valid), "fc_true_mesh": figures["fc"],
               "held_scene": int(res.success.sum()), "held_alone": None if alone is None else int(alone.success.sum()),
               "collision": int((res.failed_phase == "collision").sum()),
               "scene_failed": {str(p): int(c) for p, c in zip(*np.unique(res.failed_phase[out.valid & ~res.success],
                                                                           return_counts=True), strict=False)},
               "partial_points": len(partial), "completed_points": len(completed),
               "completion": {"plane_normal": info.plane_normal.tolist(), "violation": info.violation,
                              "second_plane": info.second_normal is not None, "mirrored_points": info.mirrored_points},
               "seconds": time.perf_counter() - t0, "device": str(device)}
    return {"grasps": out, "hand": hand, "partial": partial, "completed": completed, "info": info, "summary": summary}


def _cameras(T: np.ndarray, centre: np.ndarray, close: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """Two more views of the object at ``centre`` (3,) [m] than the scene camera ``T`` (4, 4): the camera turned
    180 degrees about the vertical through ``centre``, and a close-up from the camera's side ``close`` [m] away."""
    from warpgrasp.render import look_at

    eye = T[:3, 3] - centre
    return (look_at(centre + np.array([-eye[0], -eye[1], eye[2]]), centre),
            look_at(centre + close * eye / np.linalg.norm(eye), centre))


def picture(scene: dict, i: int, camera: int, completed, visible: int, grasps, hand, path: Path, best: int = 3,
            device=None) -> Path:
    """``path`` (PNG): row 1 the camera's RGB view with the object's mask outlined, and the completed cloud (seen
    points blue, mirrored ones orange) in the scene from the opposite side and close up from the camera's side;
    then one row per drawn grasp (held in the scene first, then highest true-mesh epsilon): the hand posed in the
    scene from the camera, from the opposite side and close up.

    Args:
        scene: the scene dict (``meshes`` loaded). i: the object. camera: the view.
        completed: the completed cloud (scene frame); its first ``visible`` points are the observed ones.
        grasps: scene-frame grasps with ``sim_success`` (and optionally ``sim_alone_success``, ``eps_true``).
        hand: the ``warpgrasp.Hand``. best: grasps drawn.

    Raises:
        ValueError: ``visible`` larger than the cloud.
    """
    import trimesh

    from warpgrasp import transforms as tf
    from warpgrasp.render import annotate, render_rgbd, write_png
    from warpgrasp.show_cli import _spheres

    if not 0 <= visible <= len(completed):
        raise ValueError(f"visible must be in [0, {len(completed)}] (the cloud's points), got {visible}")
    K, T = scene["intrinsics"][camera], scene["extrinsics"][camera]
    h, w = scene["depth"].shape[1:]
    centre = tf.pose_to_matrix(scene["object_poses"][i].astype(np.float64))[:3, 3]
    T2, T3 = _cameras(T, centre)
    s = 0.4
    table = trimesh.creation.box(extents=(2 * s, 2 * s, 0.02))
    table.apply_translation((0.0, 0.0, -0.01))
    posed = [m.copy().apply_transform(tf.pose_to_matrix(p.astype(np.float64)))
             for m, p in zip(scene["meshes"], scene["object_poses"], strict=False)]
    names = ["table", "object", "other", "hand", "seen", "mirrored"]
    colors = np.array([TILE_COLORS[n] for n in names])

    def shot(meshes, ids, cam):
        return render_rgbd(meshes, ids, K, cam, (h, w), colors=colors, device=device)["rgb"][0]

    scene_meshes = [table] + posed
    scene_ids = [0] + [1 if j == i else 2 for j in range(len(posed))]
    rgb = scene["rgb"][camera].copy()
    mask = scene["instance"][camera] == i + 1
    inner = mask.copy()  # the mask less its one-pixel border
    inner[1:-1, 1:-1] = mask[1:-1, 1:-1] & mask[:-2, 1:-1] & mask[2:, 1:-1] & mask[1:-1, :-2] & mask[1:-1, 2:]
    rgb[mask & ~inner] = (255, 255, 0)  # the object's mask outlined
    pts = np.asarray(completed.points)
    step = max(1, len(pts) // 2500)
    seen = np.arange(len(pts)) < visible
    dots = [_spheres(pts[seen][::step], 0.003), _spheres(pts[~seen][::step], 0.003)]
    cloud_meshes = [table] + [p for j, p in enumerate(posed) if j != i] + [d for d in dots if len(d.vertices)]
    cloud_ids = [0] + [2] * (len(posed) - 1) + [k for k, d in zip((4, 5), dots, strict=False) if len(d.vertices)]
    tiles = [[rgb, shot(cloud_meshes, cloud_ids, T2), shot(cloud_meshes, cloud_ids, T3)]]
    labels = ["camera view,\ncompleted cloud"]
    order = _drawn(grasps, best)
    held = np.asarray(grasps.extra.get("sim_success", np.zeros(len(grasps), bool)), bool)
    alone = grasps.extra.get("sim_alone_success")
    eps = np.asarray(grasps.extra.get("eps_true", np.full(len(grasps), np.nan)))
    phase = grasps.extra.get("sim_failed_phase")
    for rank, g in enumerate(order):
        links = [m for m in hand.link_meshes_world(grasps.wrist_pose[g], grasps.joint_positions[g]) if m is not None]
        meshes, ids = scene_meshes + links, scene_ids + [3] * len(links)
        tiles.append([shot(meshes, ids, T), shot(meshes, ids, T2), shot(meshes, ids, T3)])
        text = [f"#{rank + 1} eps {eps[g]:.3f}", f"scene: {'held' if held[g] else 'failed, ' + str(phase[g])}"]
        if alone is not None:
            text.append(f"alone: {'held' if alone[g] else 'failed'}")
        labels.append("\n".join(text))
    sep = 2
    grid = np.full((len(tiles) * (h + sep) - sep, 3 * (w + sep) - sep, 3), 255, np.uint8)
    for r, row in enumerate(tiles):
        for c, tile in enumerate(row):
            grid[r * (h + sep):r * (h + sep) + h, c * (w + sep):c * (w + sep) + w] = tile
    name = str(scene["object_names"][i])
    title = (f"{hand.name} on the {name} from one camera: {grasps.num_valid} valid of {len(grasps)} starts, "
             f"{int(held.sum())} held in the scene" + ("" if alone is None else f", {int(np.sum(alone))} alone"))
    legend = [((1.0, 1.0, 0.0), "mask outline"), (TILE_COLORS["object"], name), (TILE_COLORS["other"], "neighbours"),
              (TILE_COLORS["table"], "table"),
              (TILE_COLORS["seen"], "seen points"), (TILE_COLORS["mirrored"], "mirrored points"),
              (TILE_COLORS["hand"], f"hand {hand.name}")]
    image = annotate(grid, title, legend, row_labels=labels, col_labels=("camera", "opposite side", "close-up"),
                     tile=(h, w), separator=sep)
    return write_png(path, image)


def _drawn(grasps, best: int) -> list[int]:
    """Rows drawn: valid grasps, held in the scene first, then by true-mesh epsilon (highest first)."""
    valid = np.flatnonzero(grasps.valid)
    held = np.asarray(grasps.extra.get("sim_success", np.zeros(len(grasps), bool)), bool)
    eps = np.nan_to_num(np.asarray(grasps.extra.get("eps_true", np.zeros(len(grasps))), np.float64), nan=-1.0)
    return sorted(valid.tolist(), key=lambda g: (not held[g], -eps[g]))[:best]


def main(argv=None) -> int:
    args = parse_args(argv)
    import warp as wp

    wp.config.quiet = True
    device = wp.get_device(args.device)
    try:
        scene, i = load(args.scene, args.index, args.camera, args.object)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    r = run(scene, i, args, device)
    args.out.mkdir(parents=True, exist_ok=True)
    r["grasps"].save(args.out / "grasps.npz")
    png = picture(scene, i, args.camera, r["completed"], r["info"].visible_points, r["grasps"], r["hand"],
                  args.out / "one_camera.png", args.best, device)
    from warpgrasp.grasps import atomic_write

    atomic_write(args.out / "summary.json", lambda tmp: Path(tmp).write_text(json.dumps(r["summary"], indent=1)))
    s = r["summary"]
    print(f"{s['hand']} on {s['object']} (camera {s['camera']}): {s['valid']}/{s['starts']} valid, "
          f"held in the scene {s['held_scene']}, alone {s['held_alone']}, hand hit the table or a neighbour "
          f"{s['collision']}; {s['seconds']:.0f} s on {s['device']}\n-> {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
