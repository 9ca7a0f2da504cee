"""``warpgrasp hand`` (what the automatic set-up derived for a URDF hand) and ``warpgrasp show`` (pictures of
the best grasps of a saved file, contacts marked).

    warpgrasp hand path/to/hand.urdf --png hand.png
    warpgrasp show grasps.npz --hand barrett --object can.obj --png best.png --num 4
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

__all__ = ["add_hand_parser", "add_show_parser", "run_hand", "run_show", "render_grasps"]


def add_hand_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``warpgrasp hand`` on an ``argparse`` sub-parser collection and return it."""
    p = subparsers.add_parser("hand", help="print (and draw) what the automatic set-up derives for a hand",
                              description="Load a hand and report its palm, approach, joint roles and palmar map.")
    p.add_argument("hand", help="bundled hand name (barrett, schunk_svh) or a URDF path")
    p.add_argument("--png", default=None, help="also draw the set-up (open, half-closed, closed hand) to this PNG")
    p.set_defaults(func=run_hand)
    return p


def run_hand(args) -> int:
    """``warpgrasp hand``: print :meth:`Hand.describe` and optionally write :meth:`Hand.render`."""
    from .hand import Hand

    hand = Hand.load(args.hand)
    print(hand.describe())
    if args.png:
        print(f"picture -> {hand.render(args.png)}")
    return 0


def add_show_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``warpgrasp show`` on an ``argparse`` sub-parser collection and return it."""
    p = subparsers.add_parser("show", help="draw the best grasps of a saved GraspSet, contacts marked",
                              description="Draw the best valid grasps of a .npz (highest eps first), four views each.")
    p.add_argument("grasps", help="GraspSet .npz (warpgrasp plan / eval / validate output)")
    p.add_argument("--hand", required=True, help="bundled hand name or URDF path the grasps were planned for")
    p.add_argument("--object", required=True, help="object mesh or cloud file the grasps were planned on")
    p.add_argument("--png", required=True, help="output PNG")
    p.add_argument("--num", type=int, default=4, help="grasps drawn (default 4)")
    p.add_argument("--contact-tol", type=float, default=0.005, help="link-object distance drawn as contact [m]")
    p.set_defaults(func=run_show)
    return p


def render_grasps(grasps, hand, obj, path, num: int = 4, contact_tol: float = 0.005, size: int = 240) -> tuple:
    """Draw the ``num`` best valid grasps of ``grasps`` (one row each, four views) with their contacts.

    Contacts are those of :func:`warpgrasp.metrics.find_contacts` (red cubes on the object surface).

    Returns:
        (path of the PNG, the drawn GraspSet).
    """
    from . import metrics
    from .evaluate import _markers
    from .render import render_grid, write_png

    best = grasps.best(num)
    if not len(best):
        raise ValueError("no valid grasp to draw")
    surf = metrics.ObjectSurface(obj)
    con = metrics.find_contacts(best, hand, surf, contact_tol)
    target = obj.mesh if obj.mesh is not None else _markers(obj.points[:: max(1, len(obj.points) // 4096)],
                                                            0.012 * obj.radius)
    marker = 0.1 * obj.radius
    scenes = []
    for i in range(len(best)):
        links = [m for m in hand.link_meshes_world(best.wrist_pose[i], best.joint_positions[i]) if m is not None]
        contacts = con.point[i][con.mask[i]]
        extra = [_markers(contacts, marker)] if len(contacts) else []
        scenes.append(([target] + links + extra,
                       [(0.78, 0.78, 0.72)] + [(0.25, 0.45, 0.85)] * len(links) + [(0.9, 0.05, 0.05)] * len(extra)))
    return write_png(path, render_grid(scenes, size=(size, size))), best


def run_show(args) -> int:
    """``warpgrasp show``: the picture of :func:`render_grasps`, and one line per drawn grasp."""
    from .cli import _load_object
    from .grasps import GraspSet
    from .hand import Hand

    grasps = GraspSet.load(args.grasps)
    hand = Hand.load(args.hand)
    missing = [n for n in hand.joint_names if n not in grasps.joint_names]
    if missing:
        raise ValueError(f"{args.grasps} was not planned for hand {hand.name}: it lacks joints {missing}")
    grasps.joint_positions = grasps.joint_positions[:, [grasps.joint_names.index(n) for n in hand.joint_names]]
    grasps.joint_names = list(hand.joint_names)
    obj = _load_object(args.object, 4096, 0)
    path, best = render_grasps(grasps, hand, obj, args.png, args.num, args.contact_tol)
    eps = best.extra.get("eps", np.full(len(best), np.nan))
    for i in range(len(best)):
        print(f"grasp {i}: eps {float(eps[i]):.3f}, energy {best.energy[i]:.3e}")
    print(f"picture of {len(best)} grasps -> {Path(path)}")
    return 0
