"""What the automatic set-up derived for a hand, as text (:func:`describe`) and as a picture (:func:`render`).

    print(hand.describe())
    hand.render("hand.png")                      # or: warpgrasp hand my_hand.urdf --png hand.png

The picture has one row per configuration (open, the half-closed palmar-map pose, closed) and four views:
looking at the palm along the approach, from the side, from the back and obliquely. Palmar samples are red
(fingertips dark red), dorsal ones grey, the approach arrow from the palm centre green, the palmar-map lights
yellow.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..render import annotate, arrow_mesh, marker_cubes, render_grid, write_png
from . import setup

__all__ = ["describe", "render"]

_ROLE_NAMES = {setup.ROLE_CLOSE: "closes", setup.ROLE_SPREAD: "spread", setup.ROLE_LOCKED: "locked"}


def describe(hand) -> str:
    """A multi-line report of the hand's derived set-up (palm, approach, joints, palmar map, standoff)."""
    tree = hand.tree
    tips = [tree.body_names[b] for b in hand.tip_bodies]
    palmar_links = {}
    for li in np.unique(hand.point_link[hand.palmar]):
        palmar_links[hand.link_names[li]] = int(np.sum(hand.palmar & (hand.point_link == li)))
    on_palm = int(np.sum(hand.palmar & (hand.point_body == hand.palm_body)))
    lines = [
        f"hand {hand.name}: {hand.urdf_path}",
        f"  {len(hand.joint_names)} actuated joints, {len(hand.link_names)} links, {tree.num_bodies} bodies, "
        f"{hand.num_points} surface samples, {len(hand.box_link)} collision shapes, "
        f"{len(hand.self_pairs)} self-collision pairs",
        f"  palm: body {tree.body_names[hand.palm_body]!r} (link {hand.link_names[hand.palm_link]!r}), "
        f"centre {np.round(hand.palm_center, 4).tolist()} m, approach {np.round(hand.approach, 3).tolist()} "
        f"(root frame)",
        f"  fingertips: {tips}",
        f"  palmar samples: {int(hand.palmar.sum())} of {hand.num_points} ({on_palm} on the palm), "
        f"lit by {len(hand.lights)} cavity lights",
        f"  standoff d_gripper: {hand.d_gripper:.3f} m",
        "  joints (role: closes = flexion/opposition/jaw, spread = turns a finger sideways, locked = above the palm):",
        f"    {'joint':<34}{'lower':>8}{'upper':>8}  {'role':<7}{'sign':>5}{'closure':>9}{'open':>8}{'closed':>8}",
    ]
    for j, name in enumerate(hand.joint_names):
        lines.append(f"    {name:<34}{hand.joint_lower[j]:>8.3f}{hand.joint_upper[j]:>8.3f}  "
                     f"{_ROLE_NAMES[int(hand.joint_role[j])]:<7}{int(hand.closing_sign[j]):>+5d}"
                     f"{hand.joint_closure[j]:>9.2f}{hand.open_q[j]:>8.3f}{hand.closed_q[j]:>8.3f}")
    lines.append("  palmar samples per link: " + ", ".join(f"{k} {v}" for k, v in palmar_links.items()))
    return "\n".join(lines)


def _views(approach: np.ndarray) -> list:
    a = np.asarray(approach, np.float64)
    side = np.cross(a, [0.0, 0.0, 1.0]) if abs(a[2]) < 0.9 else np.cross(a, [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    up = np.cross(side, a)
    return [tuple(a), tuple(side), tuple(-a), tuple(a + side + up)]


VIEW_NAMES = ("along the approach", "side", "back", "oblique")
ROWS = (("open", "open hand\n(start pose)"), ("light", "half-closed\n(palmar-map pose)"), ("closed", "closed hand"))
PALMAR, TIP, DORSAL, APPROACH, LIGHT, LINK = ((0.95, 0.1, 0.1), (0.55, 0.0, 0.0), (0.25, 0.25, 0.25), (0.0, 0.7, 0.1),
                                             (1.0, 0.85, 0.0), (0.62, 0.64, 0.9))


def render(hand, path, size: int = 260, device=None) -> Path:
    """Write the set-up picture (module docstring) to ``path`` (PNG), with a title, a legend and the names of
    the rows and views, and return the path."""
    identity = np.array([0.0, 0, 0, 0, 0, 0, 1])
    on_tip = hand.leaf_body[hand.point_body]
    scale = float(np.ptp(hand.points, axis=0).max())
    s = 0.012 * scale
    arrow = arrow_mesh(hand.palm_center, hand.palm_center + 0.4 * scale * hand.approach, 0.012 * scale)
    scenes = []
    for name, _ in ROWS:
        q = getattr(hand, f"{name}_q")
        meshes = [m for m in hand.link_meshes_world(identity, q) if m is not None]
        x = hand.surface_points(identity[None], np.asarray(q)[None])[0][0]
        extra = [(x[hand.palmar & ~on_tip], s, PALMAR), (x[hand.palmar & on_tip], s, TIP),
                 (x[~hand.palmar], 0.6 * s, DORSAL)]
        if name == "light":
            extra.append((hand.lights, 1.2 * s, LIGHT))
        extra = [(p, z, c) for p, z, c in extra if len(p)]
        scenes.append((meshes + [marker_cubes(p, z) for p, z, _ in extra] + [arrow],
                       [LINK] * len(meshes) + [c for _, _, c in extra] + [APPROACH]))
    image = render_grid(scenes, views=_views(hand.approach), size=(size, size), device=device)
    palm = hand.link_names[hand.palm_link]
    title = (f"hand {hand.name}: palm {palm}, {len(hand.joint_names)} joints, {int(hand.palmar.sum())} of "
             f"{hand.num_points} samples palmar, d_gripper {hand.d_gripper * 1000:.0f} mm")
    legend = [(LINK, "links"), (PALMAR, "palmar samples"), (TIP, "palmar fingertip samples"),
              (DORSAL, "dorsal samples"), (APPROACH, "approach from the palm centre"), (LIGHT, "palmar-map lights")]
    image = annotate(image, title, legend, row_labels=[label for _, label in ROWS], col_labels=VIEW_NAMES,
                     tile=(size, size))
    return write_png(path, image)
