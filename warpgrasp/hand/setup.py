"""Automatic hand set-up: each derivation is one small function, so a failure on a new hand points at one.

The order below is the order of :meth:`warpgrasp.hand.Hand._annotate`; each step uses only the earlier ones,
nothing here looks at a hand's name, and every result can be overridden through ``HandConfig``.

1. :func:`fingertip_bodies`: bodies with surface samples none of whose descendants has any.
2. :func:`palm_body` / :func:`wrist_joints`: the deepest common ancestor of the fingertips is the palm; the
   joints above it (a forearm's wrist) are locked, so the wrist pose of a grasp is the palm's.
3. :func:`palm_frame`: palm centre and approach direction, from the palm surface that the fingertips'
   workspace lights (the palm faces where its fingers can reach).
4. :func:`joint_roles`: per joint, whether it closes the hand (flexion, opposition, a gripper's jaw) or turns a
   finger sideways (spread), and which sign closes it.
5. :func:`open_closed`: the open (start) and closed configurations.
6. :func:`cavity_lights` / :func:`palmar_map`: samples visible from the grasp cavity of the half-closed hand
   (paper Sec. IV-D with lights filling the cavity instead of one light at the mean fingertip).
   The palm's own palmar surface is its face towards the approach that sees out along it
   (:func:`palm_surface`).
7. :func:`point_weights` and :func:`standoff`: fingertip / link weights and d_gripper.

Conventions: every position is in the hand's root frame [m]; configurations are (J,) actuated joint values.
``hand`` arguments are a (possibly partly built) :class:`warpgrasp.hand.Hand`: only its kinematics
(``tree``, ``body_transforms``, ``surface_points``, ``link_transforms``) and samples (``points``,
``normals``, ``point_body``, ``link_meshes``) are used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
import warp as wp
from scipy.spatial import Delaunay, QhullError, cKDTree

from ..kernels.raycast import enclosure_kernel, ray_hit_kernel, visible_count_kernel
from ..object import farthest_point_indices

__all__ = ["ROLE_CLOSE", "ROLE_SPREAD", "ROLE_LOCKED", "FACE_COS", "JointRoles", "points_at", "fingertip_bodies",
           "palm_body", "wrist_joints", "closing_half", "palm_frame", "flat_faces", "dominant_normal", "joint_roles",
           "open_closed", "cavity_lights", "palmar_map", "palm_surface", "point_weights", "standoff", "descendants"]

ROLE_CLOSE, ROLE_SPREAD, ROLE_LOCKED = 0, 1, 2
"""Joint roles: closes the hand along ``sign``; turns a finger sideways (kept at its neutral value when
opening and closing); locked at a fixed value (joints above the palm)."""

_WORKSPACE_SAMPLES = 96
_LIGHTS = 48
_FACING_COS = 0.3  # a sample faces a light within about 72 degrees of its normal
FACE_COS = 0.7  # normals within about 45 degrees belong to one face of the palm
_RAY_OFFSET = 1.0e-3  # rays start this far off the surface they leave, so they do not hit it [m]
_HIT_SLACK = 1.0e-3  # a light's ray sees a sample when it first hits the hand within this of it [m]
_RAY_REACH = 2.0  # rays are cast this many times the hand's size: far enough to cross the whole hand


def _identity_pose() -> np.ndarray:
    return np.array([[0.0, 0, 0, 0, 0, 0, 1]])


def _body_frames(hand, q: np.ndarray) -> np.ndarray:
    """(NB, 4, 4) body poses in the root frame at one configuration (J,)."""
    return hand.body_transforms(_identity_pose(), np.asarray(q, np.float64)[None])[0]


def points_at(hand, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Samples (P, 3) and normals (P, 3), float64, root frame, at one configuration (J,)."""
    x, n = hand.surface_points(_identity_pose(), np.asarray(q, np.float64)[None], dtype=np.float64)
    return x[0], n[0]


def descendants(tree, bodies) -> np.ndarray:
    """(NB,) bool: the given bodies and every body below them."""
    out = np.zeros(tree.num_bodies, bool)
    out[np.asarray(bodies, int)] = True
    for b in range(1, tree.num_bodies):  # bodies are in topological order (parents first)
        out[b] |= out[tree.body_parent[b]]
    return out


def fingertip_bodies(tree, point_body: np.ndarray) -> np.ndarray:
    """Moving bodies that carry surface samples while none of their descendants does, (F,) int, sorted."""
    nb = tree.num_bodies
    has = np.bincount(np.asarray(point_body, int), minlength=nb) > 0
    below = np.zeros(nb, bool)  # some strict descendant has samples
    for b in range(nb - 1, 0, -1):
        below[tree.body_parent[b]] |= has[b] | below[b]
    tips = np.flatnonzero(has & ~below)
    return tips[tips != 0]


def palm_body(tree, tips: np.ndarray, point_body: np.ndarray) -> int:
    """The deepest body above every fingertip that carries samples (the root for a one-finger hand)."""
    def chain(b):
        out = [int(b)]
        while out[-1] != 0:
            out.append(int(tree.body_parent[out[-1]]))
        return out

    if len(tips) == 0:
        return 0
    common = set(chain(tips[0]))
    for t in tips[1:]:
        common &= set(chain(t))
    lca = max(common, key=lambda b: len(chain(b)))  # deepest common ancestor
    if len(tips) == 1 or lca in set(int(t) for t in tips):
        lca = 0
    has = set(np.unique(point_body).tolist())
    while lca != 0 and lca not in has:
        lca = int(tree.body_parent[lca])
    return lca


def wrist_joints(tree, palm: int) -> np.ndarray:
    """(J,) bool: actuated joints that move the palm itself (a wrist or forearm above it), which are locked.

    A joint that also drives a body below the palm (a mimic coupling into a finger) is not locked.
    """
    locked = np.zeros(len(tree.joint_names), bool)
    chain = tree.body_chain[palm]
    above = chain[chain > 0]
    below = descendants(tree, [palm])
    below[palm] = False
    for b in above:
        j = tree.body_dof[b]
        if j >= 0 and not np.any(below & (tree.body_dof == j)):
            locked[j] = True
    return locked


def _tip_centres(hand, X: np.ndarray, tips: np.ndarray) -> np.ndarray:
    """(..., F, 3) centroid of each fingertip body's samples for body poses X (..., NB, 4, 4)."""
    out = []
    for b in tips:
        local = hand.points[hand.point_body == b].astype(np.float64).mean(0)
        out.append(np.einsum("...ij,j->...i", X[..., b, :3, :3], local) + X[..., b, :3, 3])
    return np.stack(out, -2)


def _merged_mesh(hand, q: np.ndarray, links=None):
    """The posed link meshes (all, or the links in ``links``) merged into one trimesh, root frame."""
    T = hand.link_transforms(_identity_pose(), np.asarray(q, np.float64)[None])[0]
    parts = [m.copy().apply_transform(T[i]) for i, m in enumerate(hand.link_meshes)
             if m is not None and (links is None or i in links)]
    return trimesh.util.concatenate(parts) if parts else None


def _visibility(mesh, lights: np.ndarray, x: np.ndarray, n: np.ndarray, min_cos: float = _FACING_COS):
    """(facing, behind) (P,) int: how many of the ``lights`` (L, 3) that see sample ``x`` (P, 3) past ``mesh``
    lie in front of its normal ``n`` (cosine above ``min_cos``), and how many behind it (below -min_cos)."""
    dev = wp.get_device()  # Warp's default device (the GPU build ships no CPU compiler)
    wmesh = wp.Mesh(points=wp.array(mesh.vertices.astype(np.float32), dtype=wp.vec3, device=dev),
                    indices=wp.array(mesh.faces.astype(np.int32).ravel(), dtype=int, device=dev))
    seen, facing, behind = (wp.zeros(len(x), dtype=int, device=dev) for _ in range(3))
    wp.launch(visible_count_kernel, (len(lights), len(x)),
              inputs=[wmesh.id, wp.array(lights.astype(np.float32), dtype=wp.vec3, device=dev),
                      wp.array(x.astype(np.float32), dtype=wp.vec3, device=dev),
                      wp.array(n.astype(np.float32), dtype=wp.vec3, device=dev), _HIT_SLACK, float(min_cos)],
              outputs=[seen, facing, behind], device=dev)
    return facing.numpy(), behind.numpy()


def palm_frame(hand, q_ref: np.ndarray, palm: int, tips: np.ndarray, locked: np.ndarray,
               seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Palm centre (3,) [m] and unit approach (3,) in the root frame; ``q_ref`` (J,) is the URDF zero clipped
    into the limits with locked joints (``locked`` (J,) bool) at their values, ``tips`` (F,) the fingertips.

    The fingertips' workspace (tip centroids over random configurations in :func:`closing_half`, locked
    joints fixed) lights the palm body's surface, occluded by the palm alone; the approach is the dominant
    normal of one flat face of the lit palm (:func:`flat_faces`, samples weighted by how many lights see
    them): among the faces with at least 0.3 of the largest lit weight, the one that best faces the
    fingertips' mean displacement from the URDF zero towards their likely closing limits (fingers curl
    towards the palm's front); the centre is the mean of the well-lit samples of that face. A palm
    that no tip can see falls back to the direction from the palm's centroid to the workspace's.
    """
    tree = hand.tree
    rng = np.random.default_rng(seed)
    lo, hi = tree.joint_lower.astype(np.float64), tree.joint_upper.astype(np.float64)
    half_lo, half_hi = closing_half(lo, hi)
    qs = rng.uniform(half_lo, half_hi, (_WORKSPACE_SAMPLES, len(lo)))
    qs[:, locked] = q_ref[locked]
    X = hand.body_transforms(np.tile(_identity_pose(), (len(qs), 1)), qs)
    lights = _tip_centres(hand, X, tips).reshape(-1, 3)
    x, n = points_at(hand, q_ref)
    on_palm = hand.point_body == palm

    def towards_workspace(points):  # fallback: from the points' centroid to the workspace's
        centroid = points.mean(0)
        a = lights.mean(0) - centroid
        return centroid, a / max(np.linalg.norm(a), 1e-12)

    mesh = _merged_mesh(hand, q_ref, set(np.flatnonzero(tree.link_body == palm).tolist()))
    if not on_palm.any() or mesh is None:
        return towards_workspace(x[descendants(tree, [palm])[hand.point_body]])
    facing, _ = _visibility(mesh, lights, x[on_palm], n[on_palm])
    if facing.max() == 0:
        return towards_workspace(x[on_palm])
    # the palm face the fingertips move towards: weigh lit samples by how well they face the tips' mean
    # displacement from the URDF zero (q_ref) to the likely closing limits (fingers curl towards the palm's front)
    shut = np.where(half_hi < hi, lo, np.where(half_lo > lo, hi, q_ref))
    shut[locked] = q_ref[locked]
    shut_tips = _tip_centres(hand, _body_frames(hand, shut), tips)
    move = (shut_tips - _tip_centres(hand, _body_frames(hand, q_ref), tips)).mean(0)
    faces = flat_faces(n[on_palm], facing.astype(np.float64))
    big = [f for f in faces if f[1] >= 0.3 * faces[0][1]]  # comparable lit area only: the move breaks ties
    d = move / np.linalg.norm(move) if np.linalg.norm(move) > 1e-6 else np.zeros(3)
    a = max(big, key=lambda f: f[1] * (1.0 + f[0] @ d))[0]
    lit = (facing >= 0.25 * facing.max()) & (n[on_palm] @ a > FACE_COS)
    return x[on_palm][lit].mean(0), a


def flat_faces(normals: np.ndarray, weights: np.ndarray, max_faces: int = 6) -> list:
    """Roughly flat faces of a weighted set of unit normals (N, 3): [(unit normal (3,), total weight)], the
    heaviest first; each face is a :func:`dominant_normal` of the samples not yet taken, and takes the
    samples within ~45 degrees of it."""
    left = weights > 0
    faces = []
    while left.any() and len(faces) < max_faces:
        a = dominant_normal(normals[left], weights[left])
        take = left & (normals @ a > FACE_COS)
        if not take.any():
            break
        faces.append((a, float(weights[take].sum())))
        left &= ~take
    return sorted(faces, key=lambda f: -f[1])


def dominant_normal(normals: np.ndarray, weights: np.ndarray, iterations: int = 3) -> np.ndarray:
    """Unit mean (3,) of the normals (N, 3) of the largest roughly flat face: the weighted mean, then again
    over the normals within ~45 degrees of it, ``iterations`` times (side faces of a puck-shaped palm or a
    knuckle must not tilt the palm normal)."""
    a = (weights[:, None] * normals).sum(0)
    a /= max(np.linalg.norm(a), 1e-12)
    for _ in range(iterations):
        near = normals @ a > FACE_COS
        if not (near & (weights > 0)).any():
            break
        b = (weights[near, None] * normals[near]).sum(0)
        if np.linalg.norm(b) < 1e-12:
            break
        a = b / np.linalg.norm(b)
    return a


def closing_half(lo: np.ndarray, hi: np.ndarray, asymmetry: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """Bounds (J,), (J,) of the half of each joint's range that likely closes the hand, before anything is
    known about the palm: the half on the side where the range extends farther from the URDF zero (fingers
    bend much further than they hyper-extend); the whole range when the two sides differ by less than
    ``asymmetry`` of the range. :func:`joint_roles` then decides each joint's sign from the geometry."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    zero = np.clip(0.0, lo, hi)
    up, down = hi - zero, zero - lo
    mid = 0.5 * (lo + hi)
    skew = (up - down) / np.maximum(hi - lo, 1e-12)
    a = np.where(skew > asymmetry, mid, lo)
    b = np.where(skew < -asymmetry, mid, hi)
    return a, b


@dataclass
class JointRoles:
    """What each actuated joint does (see :func:`joint_roles`).

    Attributes:
        role: (J,) int ``ROLE_CLOSE``, ``ROLE_SPREAD`` or ``ROLE_LOCKED``.
        sign: (J,) float +1 when increasing the joint closes the hand, -1 when decreasing it does (spread and
            locked joints: +1, unused).
        closure: (J,) float how much the joint's full range moves its fingertips towards the palm axis,
            relative to how far they travel (0 for spread joints that only turn them about it).
    """

    role: np.ndarray
    sign: np.ndarray
    closure: np.ndarray


def joint_roles(hand, q_ref: np.ndarray, tips: np.ndarray, centre: np.ndarray, approach: np.ndarray,
                locked: np.ndarray, min_closure: float = 0.25, strong_closure: float = 0.45) -> JointRoles:
    """Classify every actuated joint and find its closing sign.

    For joint j and the fingertips below it, with every other joint at ``q_ref``: a revolute joint whose
    axis lies along the approach or along the radial direction (from the palm axis out to the finger)
    turns the finger about the palm axis or about itself (spread); one whose axis is tangential flexes the
    finger towards or away from the palm axis. A prismatic joint along the radial direction is a gripper
    jaw. The closing end of a flexion joint's range is the one that brings its fingertips nearer the palm
    axis (the line through ``centre`` along ``approach``). The joint closes the hand when that distance
    changes by at least ``strong_closure`` of the tips' travel over its range (thumb joints, whose axes
    follow no single convention), or by ``min_closure`` for a flexion axis; otherwise it is a spread joint.
    """
    tree = hand.tree
    J = len(tree.joint_names)
    lo, hi = tree.joint_lower.astype(np.float64), tree.joint_upper.astype(np.float64)
    role = np.where(locked, ROLE_LOCKED, ROLE_SPREAD).astype(np.int32)
    sign = np.ones(J)
    closure = np.zeros(J)
    a = approach / np.linalg.norm(approach)
    X_ref = _body_frames(hand, q_ref)

    def radial(p):  # offset of points (..., 3) from the palm axis
        v = p - centre
        return v - (v @ a)[..., None] * a

    for j in np.flatnonzero(~locked):
        bodies = np.flatnonzero(tree.body_dof == j)
        mine = tips[descendants(tree, bodies)[tips]]
        if not len(mine):
            continue
        lead = bodies[np.argmax(np.abs(tree.body_mult[bodies]))]
        e = X_ref[lead, :3, :3] @ tree.body_axis[lead]
        ends = []
        for val in (lo[j], hi[j]):
            qq = q_ref.copy()
            qq[j] = val
            ends.append(_tip_centres(hand, _body_frames(hand, qq), mine))
        travel = np.linalg.norm(ends[1] - ends[0], axis=1).mean()
        if travel < 1e-6:
            continue
        r_ref = radial(0.5 * (X_ref[lead, :3, 3] + _tip_centres(hand, X_ref, mine).mean(0)))
        r_hat = r_ref / max(np.linalg.norm(r_ref), 1e-9)
        t_hat = np.cross(a, r_hat)
        parts = np.abs([e @ a, e @ r_hat, e @ t_hat])
        flexes = parts[2] >= parts.max() - 1e-9 if tree.body_type[lead] == 1 else parts[1] >= parts.max() - 1e-9
        d_lo, d_hi = (np.linalg.norm(radial(end), axis=1).mean() for end in ends)
        closure[j] = abs(d_hi - d_lo) / travel
        sign[j] = 1.0 if d_hi < d_lo else -1.0
        if closure[j] >= strong_closure or (flexes and closure[j] >= min_closure):
            role[j] = ROLE_CLOSE
    return JointRoles(role, sign, closure)


def open_closed(lo: np.ndarray, hi: np.ndarray, roles: JointRoles, lock_value: np.ndarray,
                band: float = 0.0, beyond_zero: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """Open (start) and closed configurations, (J,) float64 each.

    Closing joints: closed at their closing limit; open at the URDF zero (fingers extended on almost every
    hand) moved ``beyond_zero`` of the way on to the opening limit (a claw's fingers splay a little; a human
    hand's barely hyper-extend), unless the zero lies in the closing quarter of the range (a gripper whose
    zero is shut), then at the opening limit. Spread joints: both at the zero clipped into the range. Locked
    joints: their value. Open values of moving joints are kept ``band`` of the range inside the limits.
    """
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    neutral = np.clip(0.0, lo, hi)
    close_lim = np.where(roles.sign > 0, hi, lo)
    open_lim = np.where(roles.sign > 0, lo, hi)
    shut = np.abs(neutral - close_lim) < 0.25 * (hi - lo)
    opened = np.where(shut, open_lim, neutral + beyond_zero * (open_lim - neutral))
    closing = roles.role == ROLE_CLOSE
    closed = np.where(closing, close_lim, neutral)
    opened = np.where(closing, opened, neutral)
    w = band * (hi - lo)
    opened = np.clip(opened, lo + w, hi - w)
    locked = roles.role == ROLE_LOCKED
    opened[locked] = closed[locked] = lock_value[locked]
    return opened, closed


def cavity_lights(hand, q: np.ndarray, in_hand: np.ndarray, count: int = _LIGHTS, seed: int = 0) -> np.ndarray:
    """Light positions (L, 3) filling the grasp cavity of the hand posed at ``q`` (J,).

    Candidates lie on a grid inside the convex hull of the hand's samples (``in_hand`` (P,) bool: the palm
    and the fingers), outside the hand (the nearest samples' normals point at them) and at least 4 mm from
    it. The cavity is where the hand encloses them (the fraction of 64 rays in all directions that hit the
    hand, at least 0.3; gaps between fingers see out) and where they are far from it: candidates scoring at
    least 0.6 of the best clearance x enclosure are farthest-point sampled down to ``count``. Empty when the hand
    encloses no cavity (a flat, fully open hand).
    """
    x, n = points_at(hand, q)
    x, n = x[in_hand], n[in_hand]
    lo, hi = x.min(0), x.max(0)
    size = float((hi - lo).max())
    step = size / 28.0
    axes = [np.arange(a + 0.5 * step, b, step) for a, b in zip(lo, hi, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    try:
        grid = grid[Delaunay(x).find_simplex(grid) >= 0]
    except QhullError:
        return np.zeros((0, 3))
    if not len(grid):
        return grid
    d, idx = cKDTree(x).query(grid, k=4)
    outside = (np.einsum("gkj,gkj->gk", grid[:, None, :] - x[idx], n[idx]) > 0).sum(1) >= 3
    keep = outside & (d[:, 0] >= 0.004)
    grid, clearance = grid[keep], d[keep, 0]
    if not len(grid):
        return grid
    enclosed = _enclosure(_merged_mesh(hand, q), grid, _RAY_REACH * size)
    score = clearance * enclosed * (enclosed >= 0.3)
    if not score.max() > 0:
        return np.zeros((0, 3))
    grid = grid[score >= 0.6 * score.max()]
    grid = grid[np.random.default_rng(seed).permutation(len(grid))]
    return grid[farthest_point_indices(grid, count)]


def _enclosure(mesh, origins: np.ndarray, max_dist: float, rays: int = 64) -> np.ndarray:
    """(C,) fraction of ``rays`` Fibonacci-sphere directions from each origin (C, 3) that hit ``mesh``."""
    k = np.arange(rays) + 0.5
    z = 1.0 - 2.0 * k / rays
    phi = np.pi * (1.0 + 5.0**0.5) * k
    r = np.sqrt(1.0 - z * z)
    dirs = np.stack([r * np.cos(phi), r * np.sin(phi), z], 1)
    dev = wp.get_device()
    wmesh = wp.Mesh(points=wp.array(mesh.vertices.astype(np.float32), dtype=wp.vec3, device=dev),
                    indices=wp.array(mesh.faces.astype(np.int32).ravel(), dtype=int, device=dev))
    hits = wp.zeros(len(origins), dtype=int, device=dev)
    wp.launch(enclosure_kernel, (len(origins), rays),
              inputs=[wmesh.id, wp.array(origins.astype(np.float32), dtype=wp.vec3, device=dev),
                      wp.array(dirs.astype(np.float32), dtype=wp.vec3, device=dev), float(max_dist)],
              outputs=[hits], device=dev)
    return hits.numpy() / rays


def palmar_map(hand, q: np.ndarray, lights: np.ndarray, in_hand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Palmar samples (P,) bool and which normals to flip (P,) bool.

    A sample of the hand (``in_hand``) is palmar when at least one light (L, 3) in front of its normal sees
    it past the whole posed hand (grazing lights, beside a finger's flank, do not count). When lights see it
    only from behind, its normal points into the link (meshes with inconsistent winding are common): it is
    flipped and the sample is palmar.
    """
    x, n = points_at(hand, q)
    mesh = _merged_mesh(hand, q)
    facing, behind = _visibility(mesh, lights, x, n)
    flip = (facing == 0) & (behind > 0) & in_hand
    return ((facing > 0) & in_hand) | flip, flip


def palm_surface(hand, q: np.ndarray, palm: int, approach: np.ndarray) -> np.ndarray:
    """(P,) bool: the palm's palmar samples, those of the palm body on its face towards ``approach``
    (normal within ~45 degrees) that see out along it past the hand posed at ``q`` (the open hand), as one
    sees a palm looking at it head on."""
    x, n = points_at(hand, q)
    cand = np.flatnonzero((hand.point_body == palm) & (n @ approach > FACE_COS))
    out = np.zeros(len(x), bool)
    if not len(cand):
        return out
    mesh = _merged_mesh(hand, q)
    dev = wp.get_device()
    wmesh = wp.Mesh(points=wp.array(mesh.vertices.astype(np.float32), dtype=wp.vec3, device=dev),
                    indices=wp.array(mesh.faces.astype(np.int32).ravel(), dtype=int, device=dev))
    hit = wp.zeros(len(cand), dtype=int, device=dev)
    origins = x[cand] + _RAY_OFFSET * approach
    size = float(np.ptp(x, axis=0).max())
    wp.launch(ray_hit_kernel, len(cand),
              inputs=[wmesh.id, wp.array(origins.astype(np.float32), dtype=wp.vec3, device=dev),
              wp.vec3(*approach.astype(np.float32)), _RAY_REACH * size], outputs=[hit], device=dev)
    out[cand] = hit.numpy() == 0
    return out


def point_weights(palmar: np.ndarray, on_tip: np.ndarray, tip_weight: float, link_weight: float) -> np.ndarray:
    """(P,) float32 palmar weight: ``tip_weight`` on fingertip bodies, ``link_weight`` elsewhere, 0 dorsal."""
    return np.where(palmar, np.where(on_tip, tip_weight, link_weight), 0.0).astype(np.float32)


def standoff(hand, open_q: np.ndarray, centre: np.ndarray, on_tip: np.ndarray) -> float:
    """d_gripper [m]: 0.8 x the farthest fingertip sample from the palm centre in the open hand."""
    x, _ = points_at(hand, open_q)
    return float(0.8 * np.max(np.linalg.norm(x[on_tip] - centre, axis=1)))
