"""Samples on the edges and corners of a hand's collision shapes.

A hand's area samples (``Hand.points``) lie a centimetre apart on a large finger box, so a box edge or corner can
sink a few millimetres into an object between them, where the planner's gaps and penetration test do not see it
(bench/NOTES.md, session 10: 42 % of Allegro's valid grasps had a finger box more than 1 mm inside the true mesh).
:func:`edge_samples` adds points where the shapes are most likely to touch first: box corners and edge
midpoints, and the rim of every cylinder's end faces; farthest from the existing samples first, none nearer than
``min_gap`` to a sample, and none inside another shape of the same body. The hand gives them no palmar weight, so
the energy's surface-matching terms and its contacts ignore them; the gaps, the penetration test and the
penetration barrier see them like any sample. Off by default (``HandConfig.edge_samples`` 0).

    pts, nrm, link = edge_samples(hand, budget=256, min_gap=0.002)   # body frames, (n, 3), (n, 3), (n,)
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.spatial import cKDTree

from ..collision_host import shape_signed_distance_np

__all__ = ["edge_samples", "shape_features"]

_CORNERS = np.array(list(itertools.product([-1.0, 1.0], repeat=3)))  # (8, 3)
_EDGE_MIDPOINTS = np.array([np.insert(np.array(s, float), axis, 0.0) for axis in range(3)
                            for s in itertools.product([-1.0, 1.0], repeat=2)])  # (12, 3)
_RIM_POINTS = 8  # per end face of a cylinder
_INSIDE = 5e-4  # a feature this deep inside another shape of its body is interior [m]


def shape_features(kind: int, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Feature points and outward directions of one shape in its own frame.

    Args:
        kind: ``Hand.box_kind`` code (0 box, 1 z-axis cylinder, 2 sphere, 3 hull).
        half: (3,) half extents (a cylinder: radius, radius, half height) [m].

    Returns:
        (n, 3) points [m] and (n, 3) unit directions: a box's 8 corners and 12 edge midpoints, a cylinder's two
        rims (8 points each); none for spheres and hulls (a sphere has no edge; a hull's samples cover it).
    """
    half = np.asarray(half, np.float64)
    if kind == 0:
        unit = np.concatenate([_CORNERS, _EDGE_MIDPOINTS])
        pts = unit * half
    elif kind == 1:
        t = 2.0 * np.pi * np.arange(_RIM_POINTS) / _RIM_POINTS
        ring = np.stack([np.cos(t), np.sin(t)], axis=1)
        unit = np.concatenate([np.c_[ring, np.full(_RIM_POINTS, s)] for s in (-1.0, 1.0)])
        pts = unit * np.array([half[0], half[0], half[2]])
    else:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return pts, unit / np.linalg.norm(unit, axis=1, keepdims=True)


def edge_samples(hand, budget: int, min_gap: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Edge and corner samples of ``hand``'s collision shapes (``Hand.box_*``), in body frames like
    ``Hand.points``.

    Candidates are :func:`shape_features` of every shape, minus those inside another shape of the same body
    (deeper than 0.5 mm); they are then taken farthest-first from the set of the hand's samples of that body
    (each one taken joins the set), while the farthest is at least ``min_gap`` away, up to ``budget``.

    Args:
        hand: a ``Hand`` with ``points``, ``point_body`` and the ``box_*`` / ``hull_*`` arrays.
        budget: most samples added (>= 0).
        min_gap: least distance from an added sample to any other sample of its body [m].

    Returns:
        (points (n, 3) float32 [m], outward normals (n, 3) float32, link (n,) int32), n <= budget.
    """
    none = np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32), np.zeros(0, np.int32)
    if budget <= 0:
        return none
    cand_p, cand_n, cand_link, cand_body = [], [], [], []
    for k in range(len(hand.box_link)):
        local, direction = shape_features(int(hand.box_kind[k]), hand.box_half[k])
        if not len(local):
            continue
        T = np.asarray(hand.box_T[k], np.float64)
        world = local @ T[:3, :3].T + T[:3, 3]
        body = int(hand.box_body[k])
        inside = np.zeros(len(world), bool)
        for k2 in np.flatnonzero(np.asarray(hand.box_body) == body):
            if k2 == k:
                continue
            T2 = np.asarray(hand.box_T[k2], np.float64)
            planes = hand.hull_planes[hand.hull_start[k2] : hand.hull_start[k2 + 1]].astype(np.float64)
            sd = shape_signed_distance_np(int(hand.box_kind[k2]), hand.box_half[k2].astype(np.float64), planes,
                                          (world - T2[:3, 3]) @ T2[:3, :3])
            inside |= sd < -_INSIDE
        keep = ~inside
        cand_p.append(world[keep])
        cand_n.append(direction[keep] @ T[:3, :3].T)
        cand_link.append(np.full(int(keep.sum()), hand.box_link[k]))
        cand_body.append(np.full(int(keep.sum()), body))
    if not sum(len(c) for c in cand_p):
        return none
    P, N = np.concatenate(cand_p), np.concatenate(cand_n)
    link, body = np.concatenate(cand_link), np.concatenate(cand_body)
    # distance of every candidate to the samples of its own body, then farthest-first with updates
    dist = np.full(len(P), np.inf)
    for b in np.unique(body):
        mine, theirs = body == b, np.asarray(hand.point_body) == b
        if theirs.any():
            dist[mine] = cKDTree(np.asarray(hand.points, np.float64)[theirs]).query(P[mine])[0]
    chosen = []
    while len(chosen) < budget:
        i = int(np.argmax(dist))
        if not dist[i] >= min_gap:
            break
        chosen.append(i)
        same = body == body[i]
        dist[same] = np.minimum(dist[same], np.linalg.norm(P[same] - P[i], axis=1))
    chosen = np.array(chosen, np.int64)
    return P[chosen].astype(np.float32), N[chosen].astype(np.float32), link[chosen].astype(np.int32)
