"""``warpgrasp hand`` (what the automatic set-up derived for a URDF hand) and ``warpgrasp show`` (pictures of
the best grasps of a saved file, contacts marked).

    warpgrasp hand path/to/hand.urdf --png hand.png
    warpgrasp show grasps.npz --hand barrett --object can.obj --png best.png --num 4
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import trimesh

from . import metrics
from . import transforms as tf
from .cli_args import (
    HAND_HELP,
    UsageError,
    add_device_argument,
    add_hand_arguments,
    check_hand,
    check_output,
    load_hand,
    load_object,
    positive_int,
    resolve_device,
    resolve_object,
)
from .grasps import GraspSet
from .render import annotate, arrow_mesh, marker_cubes, render_grid, write_png

__all__ = ["add_hand_parser", "add_show_parser", "run_hand", "run_show", "render_grasps"]


def add_hand_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``warpgrasp hand`` on an ``argparse`` sub-parser collection and return it."""
    p = subparsers.add_parser("hand", help="print (and draw) what the automatic set-up derives for a hand",
                              description="Load a hand and report its palm, approach, joint roles and palmar map; "
                                          "--png also draws them.")
    add_hand_arguments(p, positional=True)
    p.add_argument("--png", default=None, help="also draw the set-up (open, half-closed, closed hand) to this PNG")
    add_device_argument(p)
    p.set_defaults(func=run_hand)
    return p


def run_hand(args) -> int:
    """``warpgrasp hand``: print :meth:`Hand.describe` and optionally write :meth:`Hand.render`."""
    png = check_output(args.png, "--png", ".png") if args.png else None
    check_hand(args, flag="")
    device = resolve_device(args.device)
    hand = load_hand(args)
    print(hand.describe())
    if png is not None:
        print(f"picture -> {hand.render(png, device=device)}")
    return 0


def add_show_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``warpgrasp show`` on an ``argparse`` sub-parser collection and return it."""
    p = subparsers.add_parser("show", help="draw the best grasps of a saved GraspSet, contacts marked",
                              description="Draw the best valid grasps of a .npz (highest eps first), four views each, "
                                          "with a title and legend.")
    p.add_argument("grasps", help="GraspSet .npz (warpgrasp plan / eval / validate output)")
    add_hand_arguments(p, help=HAND_HELP + ", the one the grasps were planned for")
    p.add_argument("--object", required=True, help="object mesh or cloud file the grasps were planned on, or a "
                                                   "bundled object (can, can.obj)")
    p.add_argument("--png", required=True, help="output PNG")
    p.add_argument("--num", type=positive_int, default=4, help="grasps drawn")
    p.add_argument("--contact-tol", type=float, default=0.005, help="link-object distance drawn as contact [m]")
    add_device_argument(p)
    p.set_defaults(func=run_show)
    return p


OBJECT_COLOR, HAND_COLOR = (0.78, 0.78, 0.72), (0.25, 0.45, 0.85)
CONTACT_COLOR, APPROACH_COLOR = (0.9, 0.05, 0.05), (0.0, 0.7, 0.1)
VIEW_NAMES = ("front", "side", "top", "oblique")


def _spheres(points: np.ndarray, radius: float):
    """One mesh of small spheres of ``radius`` [m] centred at ``points`` (n, 3)."""
    ball = trimesh.creation.icosphere(subdivisions=1, radius=radius)
    v = (np.asarray(points, np.float64)[:, None, :] + ball.vertices[None]).reshape(-1, 3)
    f = (ball.faces[None] + len(ball.vertices) * np.arange(len(points))[:, None, None]).reshape(-1, 3)
    return trimesh.Trimesh(v, f, process=False)


def approach_arrow(hand, wrist_pose: np.ndarray, q: np.ndarray, length: float, radius: float):
    """The approach direction of a grasp as an arrow mesh behind the hand, pointing along the approach at the
    palm centre (so it is not hidden in the palm or the object)."""
    pose = np.asarray(wrist_pose, np.float64).reshape(1, 7)
    T = tf.pose_to_matrix(pose)[0]
    centre = T[:3, :3] @ hand.palm_center + T[:3, 3]
    a = T[:3, :3] @ hand.approach
    x = hand.surface_points(pose, np.asarray(q, np.float64).reshape(1, -1), dtype=np.float64)[0][0]
    back = max(float(np.max((centre - x) @ a)), 0.0)  # how far the hand reaches behind its palm centre
    return arrow_mesh(centre - (back + 1.1 * length) * a, centre - (back + 0.1 * length) * a, radius)


def render_grasps(grasps, hand, obj, path, num: int = 4, contact_tol: float = 0.005, size: int = 240,
                  device=None) -> tuple:
    """Draw the ``num`` best valid grasps of ``grasps`` (one row each, four views) with their contacts, the
    approach direction, a title (hand, object, grasps drawn), a legend and per-row labels (rank, eps, valid,
    energy, and sim_success when the file has it).

    Contacts are those of :func:`warpgrasp.metrics.find_contacts` (red balls on the object surface); the green
    arrow ends at the palm centre along the direction the hand approached from.

    Returns:
        (path of the PNG, the drawn GraspSet).
    """
    best = grasps.best(num)
    if not len(best):
        raise ValueError("no valid grasp to draw")
    surf = metrics.ObjectSurface(obj)
    con = metrics.find_contacts(best, hand, surf, contact_tol)
    target = obj.mesh if obj.mesh is not None else marker_cubes(obj.points[:: max(1, len(obj.points) // 4096)],
                                                            0.012 * obj.radius)
    scale = max(float(obj.radius), 0.5 * hand.d_gripper)
    scenes, labels = [], []
    eps = best.extra.get("eps", np.full(len(best), np.nan))
    sim = best.extra.get("sim_success")
    for i in range(len(best)):
        links = [m for m in hand.link_meshes_world(best.wrist_pose[i], best.joint_positions[i]) if m is not None]
        contacts = con.point[i][con.mask[i]]
        extra = [_spheres(contacts, 0.07 * scale)] if len(contacts) else []
        arrow = approach_arrow(hand, best.wrist_pose[i], best.joint_positions[i], 0.8 * scale, 0.045 * scale)
        scenes.append(([target] + links + extra + [arrow],
                       [OBJECT_COLOR] + [HAND_COLOR] * len(links) + [CONTACT_COLOR] * len(extra) + [APPROACH_COLOR]))
        text = [f"#{i + 1}", f"eps {float(eps[i]):.3f}", f"valid {'yes' if best.valid[i] else 'no'}",
                f"{int(len(contacts))} contacts", f"E* {best.energy[i]:.2e}"]
        if sim is not None:
            text.append(f"sim {'held' if sim[i] else 'dropped'}")
        labels.append("\n".join(text))
    image = render_grid(scenes, views=VIEW_NAMES, size=(size, size), device=device)
    name = Path(getattr(obj, "source", "object")).name
    title = (f"{hand.name} on {name}: the {len(best)} best of {grasps.num_valid} valid grasps "
             f"({len(grasps)} planned), highest epsilon first")
    legend = [(OBJECT_COLOR, f"object {name}"), (HAND_COLOR, f"hand {hand.name}"),
              (CONTACT_COLOR, f"contacts (within {1000 * contact_tol:.0f} mm)"), (APPROACH_COLOR, "approach direction")]
    image = annotate(image, title, legend, row_labels=labels, col_labels=VIEW_NAMES, tile=(size, size))
    return write_png(path, image), best


def run_show(args) -> int:
    """``warpgrasp show``: the picture of :func:`render_grasps`, and one line per drawn grasp."""
    png = check_output(args.png, "--png", ".png")
    if not Path(args.grasps).is_file():
        raise UsageError(f"grasps file not found: {args.grasps}")
    resolve_object(args.object)
    check_hand(args)
    device = resolve_device(args.device)
    grasps = GraspSet.load(args.grasps)
    hand = load_hand(args)
    missing = [n for n in hand.joint_names if n not in grasps.joint_names]
    if missing:
        raise ValueError(f"{args.grasps} was not planned for hand {hand.name}: it lacks joints {missing}")
    grasps.joint_positions = grasps.joint_positions[:, [grasps.joint_names.index(n) for n in hand.joint_names]]
    grasps.joint_names = list(hand.joint_names)
    obj = load_object(args.object, 4096, 0)
    path, best = render_grasps(grasps, hand, obj, png, args.num, args.contact_tol, device=device)
    eps = best.extra.get("eps", np.full(len(best), np.nan))
    for i in range(len(best)):
        print(f"grasp {i}: eps {float(eps[i]):.3f}, energy {best.energy[i]:.3e}")
    print(f"picture of {len(best)} grasps -> {Path(path)}")
    return 0
