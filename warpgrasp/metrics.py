"""Grasp quality metrics: Ferrari-Canny epsilon, BSM energy, penetration depth and contact links.

All functions here are NumPy / scipy host code, except :func:`bsm`, which calls the planner's own energy kernels.
Poses follow :class:`warpgrasp.grasps.GraspSet`: wrist poses (G, 7) float32, position [m] and quaternion
(x, y, z, w) of the hand's root link in the object frame; every metric is computed in the object frame.

Epsilon follows GraspIt!'s convention so its numbers compare with the literature (Ferrari & Canny 1992):

* contacts: for each hand link, its surface sample nearest the object, if within ``contact_tol`` (penetrating
  samples count, the deepest one wins); the contact point is the nearest object surface point, the contact
  normal the object's inward normal there;
* each contact's friction cone as ``cone_edges`` unit force edges ``f_k = (n + mu (cos a_k t1 + sin a_k t2)) /
  sqrt(1 + mu^2)``, ``a_k = 2 pi k / cone_edges`` (half-angle ``atan(mu)``);
* wrench ``w = (f, (p - c) x f / r_max)``: ``c`` the object's centre of mass (uniform density for a watertight
  mesh, area-weighted surface centroid for an open mesh, point centroid for a cloud), ``r_max`` the largest
  distance from ``c`` to the object's surface;
* the L1 grasp wrench space is the convex hull of all edge wrenches (qhull through scipy), and epsilon is the
  smallest distance from the origin to a hull facet; 0 when the origin is not strictly inside (no force closure).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
import warp as wp
from scipy.spatial import ConvexHull, QhullError, cKDTree

from .collision_host import shape_signed_distance_np
from .config import EDGE_SPREAD, LATERAL_SPACINGS, PlannerConfig
from .stages import ObjectData, grasp_energies

__all__ = ["Contacts", "ObjectSurface", "Penetration", "bsm", "contact_links", "contact_wrenches", "edge_normal",
           "epsilon", "epsilon_from_contacts", "find_contacts", "find_patches", "friction_cone_edges", "penetration",
           "wrench_space_epsilon"]

_RANK_RTOL = 1e-9  # singular value / largest one below which the wrench set is flat (no 6-D interior)
_OFFSET_TOL = 1e-10  # hull facets closer than this to the origin count as passing through it
_GRASP_CHUNK = 32  # grasps per batch of hand surface samples
_REFINE_PER_LINK = 3  # approximate nearest candidates per link refined exactly
_REFINE_PER_GRASP = 8  # approximate deepest candidates per grasp refined exactly
_HULL_SCREEN = 24  # largest hull facets tried first when testing points against a link's convex hull


# --------------------------------------------------------------------------------------------- pure core
def _tangent_basis(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents (C, 3) float64 completing each unit normal to a right-handed frame (t1, t2, n)."""
    helper = np.zeros_like(normals)
    helper[np.arange(len(normals)), np.argmin(np.abs(normals), axis=1)] = 1.0
    t1 = np.cross(helper, normals)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, np.cross(normals, t1)


def friction_cone_edges(normals_inward, mu: float = 0.5, cone_edges: int = 8) -> np.ndarray:
    """Unit force edges of each contact's linearised Coulomb friction cone.

    Args:
        normals_inward: (C, 3) float contact normals pointing into the object (need not be unit).
        mu: friction coefficient, >= 0; the cone half-angle is ``atan(mu)``.
        cone_edges: edges per cone, >= 3 (>= 1 when ``mu`` is 0).

    Returns:
        (C, cone_edges, 3) float64 unit force directions.
    """
    n = np.asarray(normals_inward, dtype=np.float64).reshape(-1, 3)
    if not np.isfinite(mu) or mu < 0:
        raise ValueError(f"mu must be a finite friction coefficient >= 0, got {mu!r}")
    if isinstance(cone_edges, bool) or not isinstance(cone_edges, (int, np.integer)) or cone_edges < 1:
        raise ValueError(f"cone_edges must be a positive integer, got {cone_edges!r}")
    if cone_edges < 3 and mu > 0:
        raise ValueError(f"cone_edges must be >= 3 to span a friction cone, got {cone_edges}")
    length = np.linalg.norm(n, axis=1, keepdims=True)
    if len(n) and (not np.isfinite(n).all() or (length < 1e-12).any()):
        raise ValueError("normals_inward must be finite and non-zero")
    n = n / np.where(length > 0, length, 1.0)
    t1, t2 = _tangent_basis(n)
    angle = 2.0 * np.pi * np.arange(cone_edges) / cone_edges
    side = np.cos(angle)[None, :, None] * t1[:, None] + np.sin(angle)[None, :, None] * t2[:, None]  # (C, E, 3)
    edges = n[:, None, :] + mu * side
    return edges / np.sqrt(1.0 + mu * mu)


def contact_wrenches(points, normals_inward, center, r_max: float, mu: float = 0.5, cone_edges: int = 8,
                     torsional: float = 0.0) -> np.ndarray:
    """Edge wrenches ``(f, (p - c) x f / r_max)`` of every contact's friction cone.

    With ``torsional`` > 0 (soft fingers) each contact also spans the two wrenches ``(n, ((p - c) x n +-
    torsional n) / r_max)`` of a unit normal force with the most torsional friction about the normal.

    Args:
        points: (C, 3) float contact points on the object surface [m].
        normals_inward: (C, 3) float inward contact normals.
        center: (3,) float torque origin c, the object's centre of mass [m].
        r_max: torque scale, the largest distance from c to the object's surface [m], > 0.
        mu: friction coefficient.
        cone_edges: edges per friction cone.
        torsional: torsional friction coefficient [m] (0: hard point contacts).

    Returns:
        (C * cone_edges, 6) float64 wrenches (C * (cone_edges + 2) with ``torsional``): force [unitless, unit
        norm] then torque / r_max.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    c = np.asarray(center, dtype=np.float64).reshape(-1)
    if c.shape != (3,) or not np.isfinite(c).all():
        raise ValueError(f"center must be a finite (3,) point, got shape {np.shape(center)}")
    if not np.isfinite(r_max) or r_max <= 0:
        raise ValueError(f"r_max must be a positive length [m], got {r_max!r}")
    if np.shape(normals_inward) != p.shape:
        raise ValueError(f"normals_inward must have shape {p.shape} to match points, got {np.shape(normals_inward)}")
    if not np.isfinite(p).all():
        raise ValueError("points must be finite")
    if not (np.isfinite(torsional) and torsional >= 0):
        raise ValueError(f"torsional must be a friction length >= 0 [m], got {torsional!r}")
    f = friction_cone_edges(normals_inward, mu, cone_edges)  # (C, K, 3)
    tau = np.cross((p - c)[:, None, :], f) / float(r_max)
    w = np.concatenate([f, tau], axis=2)
    if torsional > 0 and len(p):
        n = np.asarray(normals_inward, np.float64).reshape(-1, 3)
        n = n / np.linalg.norm(n, axis=1, keepdims=True)
        base = np.cross(p - c, n)
        soft = [np.concatenate([n, (base + s * torsional * n) / float(r_max)], axis=1)[:, None] for s in (1.0, -1.0)]
        w = np.concatenate([w] + soft, axis=1)
    return w.reshape(-1, 6)


def wrench_space_epsilon(wrenches) -> float:
    """Radius of the largest origin-centred ball inside the convex hull of ``wrenches``.

    Args:
        wrenches: (M, 6) float wrenches.

    Returns:
        The smallest distance from the origin to a facet of the hull, or 0.0 when the origin is not strictly
        inside it (fewer than 7 wrenches, a flat wrench set, or an origin outside or on the boundary).
    """
    w = np.asarray(wrenches, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != 6:
        raise ValueError(f"wrenches must have shape (M, 6), got {w.shape}")
    if len(w) < 7:
        return 0.0
    sv = np.linalg.svd(w - w.mean(axis=0), compute_uv=False)
    if sv[0] <= 0 or sv[5] <= _RANK_RTOL * sv[0]:
        return 0.0  # affine hull below 6-D: no interior, the origin cannot be strictly inside
    try:
        hull = ConvexHull(w)
    except QhullError:
        try:
            hull = ConvexHull(w, qhull_options="QJ")
        except QhullError:
            return 0.0
    offsets = hull.equations[:, -1] / np.linalg.norm(hull.equations[:, :-1], axis=1)
    eps = float(-offsets.max())
    return eps if eps > _OFFSET_TOL else 0.0


def epsilon_from_contacts(points, normals_inward, center, r_max: float, mu: float = 0.5, cone_edges: int = 8,
                          torsional: float = 0.0) -> float:
    """Ferrari-Canny epsilon (Q1) of a set of frictional point contacts, GraspIt!'s convention.

    Args:
        points: (C, 3) float contact points [m].
        normals_inward: (C, 3) float inward contact normals.
        center: (3,) float centre of mass [m].
        r_max: largest distance from ``center`` to the object's surface [m].
        mu: friction coefficient.
        cone_edges: edges per friction cone.
        torsional: soft-finger torsional friction [m] (0: hard point contacts).

    Returns:
        epsilon, unitless, >= 0; 0.0 without force closure (including no or too few contacts).
    """
    if len(np.asarray(points).reshape(-1, 3)) == 0:
        return 0.0
    return wrench_space_epsilon(contact_wrenches(points, normals_inward, center, r_max, mu, cone_edges, torsional))


# --------------------------------------------------------------------------------------- object queries
class ObjectSurface:
    """Signed distances, nearest surface points and normals of one object, for the metrics.

    A mesh object is answered exactly (trimesh closest point and ray containment) where it matters, screened
    with a KD-tree over dense surface samples; a cloud object by point-to-plane distance to its nearest point.
    Signed distances are positive outside the object, negative inside [m].

    Attributes:
        mesh: the object's mesh, or None for a cloud.
        points: (S, 3) float64 dense surface samples (the cloud itself when there is no mesh) [m].
        normals: (S, 3) float64 outward unit normals of ``points``.
        center: (3,) float64 centre of mass [m] (see the module docstring).
        r_max: largest distance from ``center`` to the surface [m].
        spacing: typical distance between neighbouring samples [m].
    """

    def __init__(self, obj, samples_per_m2: float = 1e6, max_samples: int = 100_000, seed: int = 0):
        """Build from an ObjectCloud-like ``obj`` (``points``, ``normals``, ``mesh``) or a trimesh.Trimesh."""
        mesh = obj if isinstance(obj, trimesh.Trimesh) else getattr(obj, "mesh", None)
        self.mesh = mesh
        if mesh is not None:
            self._orient = -1.0 if (mesh.is_watertight and mesh.volume < 0) else 1.0
            n = int(np.clip(mesh.area * samples_per_m2, 20_000, max_samples))
            pts, face = trimesh.sample.sample_surface(mesh, n, seed=seed)
            self.points = np.asarray(pts, np.float64)
            self.normals = self._orient * np.asarray(mesh.face_normals, np.float64)[face]
            self.center = np.asarray(mesh.center_mass if mesh.is_volume else mesh.centroid, np.float64)
            self.r_max = float(np.linalg.norm(np.asarray(mesh.vertices) - self.center, axis=1).max())
            self.spacing = float(np.sqrt(mesh.area / n))
            self._lo, self._hi = np.asarray(mesh.bounds[0], np.float64), np.asarray(mesh.bounds[1], np.float64)
        else:
            self.points = np.asarray(obj.points, np.float64)
            self.normals = np.asarray(obj.normals, np.float64)
            self.center = self.points.mean(axis=0)
            self.r_max = float(np.linalg.norm(self.points - self.center, axis=1).max())
            self._lo, self._hi = self.points.min(axis=0), self.points.max(axis=0)
        self.tree = cKDTree(self.points)
        if mesh is None:
            d, _ = self.tree.query(self.points, k=2)
            self.spacing = float(np.median(d[:, 1]))

    @classmethod
    def of(cls, obj) -> ObjectSurface:
        """``obj`` itself when it already is an :class:`ObjectSurface`, else a new one built from it."""
        return obj if isinstance(obj, cls) else cls(obj)

    def _in_box(self, x: np.ndarray, pad: float) -> np.ndarray:
        return np.all((x >= self._lo - pad) & (x <= self._hi + pad), axis=1)

    def approx_signed_distance(self, x, band: float) -> np.ndarray:
        """Screening signed distance of points, accurate to about ``spacing``; +inf beyond ``band`` outside.

        Args:
            x: (n, 3) float query points [m].
            band: distance outside the object beyond which points are reported as +inf [m].

        Returns:
            (n,) float64 signed distance [m], negative inside.
        """
        x = np.asarray(x, np.float64).reshape(-1, 3)
        s = np.full(len(x), np.inf)
        near = np.flatnonzero(self._in_box(x, band + self.spacing))
        if not len(near):
            return s
        xn = x[near]
        if self.mesh is not None:
            inside = self.mesh.contains(xn)
            d = np.full(len(xn), np.inf)
            if inside.any():
                d[inside] = self.tree.query(xn[inside])[0]
            if (~inside).any():
                d[~inside] = self.tree.query(xn[~inside], distance_upper_bound=band + 2 * self.spacing)[0]
            s[near] = np.where(inside, -d, np.maximum(d - self.spacing, 0.0))
        else:
            s[near] = self._cloud_signed(xn)[0]
        return s

    def _cloud_signed(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(n,) signed distance of (n, 3) points to the cloud and (n,) their nearest points' indices: the
        point-to-plane distance to the nearest point, inside (negative) only within ``2 * LATERAL_SPACINGS``
        spacings of it along the surface (farther aside, beside a rim or an edge, the point is outside), and
        outside at least the distance to that point less one spacing."""
        d, idx = self.tree.query(x)
        plane = np.einsum("ij,ij->i", x - self.points[idx], self.normals[idx])
        lateral = np.sqrt(np.maximum(d * d - plane * plane, 0.0))
        inside = (plane < 0) & (lateral <= 2 * LATERAL_SPACINGS * self.spacing)
        return np.where(inside, plane, np.maximum(plane, d - self.spacing)), idx

    def closest(self, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact signed distance, nearest surface point and outward normal there.

        Args:
            x: (n, 3) float query points [m].

        Returns:
            signed distance (n,) float64 [m] (negative inside), nearest surface points (n, 3) float64 [m] and
            outward unit normals (n, 3) float64 (mesh: the nearest face's; cloud: the nearest point's).
        """
        x = np.asarray(x, np.float64).reshape(-1, 3)
        if not len(x):
            return np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3))
        if self.mesh is None:
            s, idx = self._cloud_signed(x)
            return s, self.points[idx], self.normals[idx]
        q, d, tri = trimesh.proximity.closest_point(self.mesh, x)
        inside = self.mesh.contains(x)
        normal = self._orient * np.asarray(self.mesh.face_normals, np.float64)[tri]
        return np.where(inside, -d, d), np.asarray(q, np.float64), normal


# --------------------------------------------------------------------------------------------- wrappers
def _pose_arrays(grasps) -> tuple[np.ndarray, np.ndarray]:
    """(wrist_pose (G, 7) float32, joint_positions (G, J) float32) of a GraspSet or a (pose, q) pair."""
    if hasattr(grasps, "wrist_pose"):
        pose, q = grasps.wrist_pose, grasps.joint_positions
    else:
        pose, q = grasps
    pose = np.asarray(pose, np.float32)
    q = np.asarray(q, np.float32)
    if pose.ndim != 2 or pose.shape[1] != 7:
        raise ValueError(f"wrist_pose must have shape (G, 7), got {pose.shape}")
    if q.ndim != 2 or len(q) != len(pose):
        raise ValueError(f"joint_positions must have shape ({len(pose)}, J), got {q.shape}")
    if not (np.isfinite(pose).all() and np.isfinite(q).all()):
        raise ValueError("grasps contain NaN or inf wrist poses or joint positions")
    return pose, q


def _hand_points(hand, pose: np.ndarray, q: np.ndarray):
    """Yield (start row, points (g, P, 3) float64 [m], outward normals (g, P, 3) float64) chunks of the hand's
    world-frame surface samples."""
    for lo in range(0, len(pose), _GRASP_CHUNK):
        pts, nrm = hand.surface_points(pose[lo : lo + _GRASP_CHUNK], q[lo : lo + _GRASP_CHUNK])
        yield lo, np.asarray(pts, np.float64), np.asarray(nrm, np.float64)


@dataclass
class Contacts:
    """The nearest object contact of each hand link, per grasp.

    Attributes:
        mask: (G, L) bool, link within ``contact_tol`` of the object (or inside it).
        distance: (G, L) float64 signed distance of the link's nearest sample [m]; +inf when far or sample-less.
        point: (G, L, 3) float64 nearest object surface point [m]; NaN where not in contact.
        normal_inward: (G, L, 3) float64 inward object normal at ``point``; NaN where not in contact.
    """

    mask: np.ndarray
    distance: np.ndarray
    point: np.ndarray
    normal_inward: np.ndarray


def find_contacts(grasps, hand, obj, contact_tol: float = 0.005) -> Contacts:
    """Contacts of each grasp, one per hand link at most (the convention of the module docstring).

    Args:
        grasps: GraspSet (or a (wrist_pose (G, 7), joint_positions (G, J)) pair), object frame.
        hand: Hand with ``link_names``, ``point_link`` (P,) and ``surface_points``.
        obj: ObjectCloud, trimesh.Trimesh or :class:`ObjectSurface`.
        contact_tol: largest link-to-object distance that counts as contact [m].

    Returns:
        :class:`Contacts` with G rows and L = ``len(hand.link_names)`` columns.
    """
    if not np.isfinite(contact_tol) or contact_tol < 0:
        raise ValueError(f"contact_tol must be a distance >= 0 [m], got {contact_tol!r}")
    surf = ObjectSurface.of(obj)
    pose, q = _pose_arrays(grasps)
    link_of = np.asarray(hand.point_link, np.int64)
    num_links = len(hand.link_names)
    g_all = len(pose)
    out = Contacts(
        np.zeros((g_all, num_links), bool),
        np.full((g_all, num_links), np.inf),
        np.full((g_all, num_links, 3), np.nan),
        np.full((g_all, num_links, 3), np.nan),
    )
    members = [np.flatnonzero(link_of == link) for link in range(num_links)]
    band = contact_tol + 2 * surf.spacing
    for lo, pts, _ in _hand_points(hand, pose, q):
        g = len(pts)
        s = surf.approx_signed_distance(pts.reshape(-1, 3), band).reshape(g, -1)
        for link, idx in enumerate(members):
            if not len(idx):
                continue
            k = min(_REFINE_PER_LINK, len(idx))
            cand = idx[np.argpartition(s[:, idx], k - 1, axis=1)[:, :k]]  # (g, k) sample indices
            rows = np.repeat(np.arange(g), k)
            keep = np.isfinite(s[rows, cand.ravel()])
            if not keep.any():
                continue
            rows, cols = rows[keep], cand.ravel()[keep]
            d, qpt, nrm = surf.closest(pts[rows, cols])
            order = np.lexsort((d, rows))  # per grasp row, smallest signed distance first
            first = order[np.r_[True, rows[order][1:] != rows[order][:-1]]]
            r = rows[first]
            out.distance[lo + r, link] = d[first]
            hit = d[first] <= contact_tol
            out.mask[lo + r[hit], link] = True
            out.point[lo + r[hit], link] = qpt[first][hit]
            out.normal_inward[lo + r[hit], link] = -nrm[first][hit]
    return out


def find_patches(grasps, hand, obj, contact_tol: float = 0.005, points: int = 3, separation: float = 0.004,
                 shapes: bool = True, edge_radius: float = 0.0) -> Contacts:
    """Contact patches: up to ``points`` contact points per hand link, spread over its contact area.

    Per link, its samples whose exact distance to the object is at most ``contact_tol`` are in contact. The
    first contact is the link's nearest object point: its nearest sample's surface point or, with ``shapes``
    and where nearer, the dense object surface sample nearest to one of the link's collision shapes (URDF
    primitives exactly, mesh elements as their convex hulls, ``Hand.box_*``: so a link edge pressed between two
    samples counts). Then each next is the in-contact sample whose surface point lies farthest from those
    chosen, at least ``separation`` away (the rule of the planner's ``kernels.hold.patch_kernel``). With
    ``edge_radius`` > 0 a contact at an edge takes :func:`edge_normal` (``kernels.contact.contact_normal_kernel``).

    Args:
        grasps: GraspSet (or a (wrist_pose (G, 7), joint_positions (G, J)) pair), object frame.
        hand: Hand with ``link_names``, ``point_link`` (P,) and ``surface_points``.
        obj: ObjectCloud, trimesh.Trimesh or :class:`ObjectSurface`.
        contact_tol: largest sample-to-object distance in contact [m].
        points: most contact points per link (>= 1).
        separation: least distance between two contact points of one link [m].
        shapes: also the link shapes' nearest object samples (above).
        edge_radius: neighbourhood that decides whether a contact is at an edge [m] (0: never).

    Returns:
        :class:`Contacts` with (G, L, points) ``mask``, ``distance``, and (G, L, points, 3) ``point`` and
        ``normal_inward`` (NaN where a slot is unused).
    """
    if not np.isfinite(contact_tol) or contact_tol < 0:
        raise ValueError(f"contact_tol must be a distance >= 0 [m], got {contact_tol!r}")
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 1:
        raise ValueError(f"points must be a positive integer, got {points!r}")
    surf = ObjectSurface.of(obj)
    pose, q = _pose_arrays(grasps)
    link_of = np.asarray(hand.point_link, np.int64)
    L, G, M = len(hand.link_names), len(pose), int(points)
    out = Contacts(np.zeros((G, L, M), bool), np.full((G, L, M), np.inf), np.full((G, L, M, 3), np.nan),
                   np.full((G, L, M, 3), np.nan))
    band = contact_tol + 2 * surf.spacing
    for lo, pts, hand_normals in _hand_points(hand, pose, q):
        s = surf.approx_signed_distance(pts.reshape(-1, 3), band).reshape(len(pts), -1)
        rows, cols = np.nonzero(s <= band)
        d, qpt, nrm = surf.closest(pts[rows, cols]) if len(rows) else (np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)))
        near = {}
        if shapes:
            near = _shape_contacts(hand, surf, pose[lo : lo + len(pts)], q[lo : lo + len(pts)], contact_tol)
        for g in range(len(pts)):
            mine = rows == g
            for link in set(np.unique(link_of[cols[mine]]).tolist()) | {k[1] for k in near if k[0] == g}:
                sel = np.flatnonzero(mine & (link_of[cols] == link) & (d <= contact_tol))
                first = (d[sel].min(), qpt[sel[np.argmin(d[sel])]], nrm[sel[np.argmin(d[sel])]]) if len(sel) else None
                if (g, link) in near and (first is None or near[(g, link)][0] < first[0]):
                    first = near[(g, link)]
                if first is None:
                    continue
                chosen = [first]
                while len(chosen) < M and len(sel):
                    picked = np.array([c[1] for c in chosen])
                    far = np.min(np.linalg.norm(qpt[sel, None] - picked[None], axis=2), axis=1)
                    k = int(np.argmax(far))
                    if far[k] < separation:
                        break
                    chosen.append((d[sel[k]], qpt[sel[k]], nrm[sel[k]]))
                m = len(chosen)
                if edge_radius > 0:
                    own = np.flatnonzero(link_of == link)
                    for k, (dk, xk, nk) in enumerate(chosen):
                        nl = hand_normals[g, own[np.argmin(np.linalg.norm(pts[g, own] - xk, axis=1))]]
                        chosen[k] = (dk, xk, -edge_normal(surf, xk, nk, nl, edge_radius))
                out.mask[lo + g, link, :m] = True
                out.distance[lo + g, link, :m] = [c[0] for c in chosen]
                out.point[lo + g, link, :m] = [c[1] for c in chosen]
                out.normal_inward[lo + g, link, :m] = [-c[2] for c in chosen]
    return out


def edge_normal(surf: ObjectSurface, x, normal, link_normal, radius: float) -> np.ndarray:
    """Inward normal of a contact at surface point ``x`` (3,) whose outward object normal is ``normal`` (3,), pressed
    by a link whose outward normal there is ``link_normal`` (3,): ``-normal``, except at an edge or a corner (an
    object normal of ``surf`` within ``radius`` [m] of ``x`` lies more than ``config.EDGE_SPREAD`` from
    ``normal``), where a link face pressed on the edge sets it: ``link_normal`` where it lies inside the spread (no
    neighbour farther from it than ``normal`` is from the farthest one), else minus the neighbour's normal that
    opposes the link's best (the planner's ``kernels.contact.contact_normal_kernel``)."""
    n = np.asarray(normal, np.float64)
    nl = np.asarray(link_normal, np.float64)
    nl = nl / np.linalg.norm(nl)
    nb = surf.tree.query_ball_point(np.asarray(x, np.float64), radius)
    if not nb:
        return -n
    nn = surf.normals[nb]
    spread = min(1.0, float((nn @ n).min()))
    if spread >= np.cos(np.radians(EDGE_SPREAD)):
        return -n
    if float((nn @ -nl).min()) >= spread and float(-nl @ n) > 0:
        return nl
    return -nn[int(np.argmin(nn @ nl))]


def _shape_contacts(hand, surf: ObjectSurface, pose: np.ndarray, q: np.ndarray, contact_tol: float) -> dict:
    """{(grasp row, link): (distance, surface point, outward normal)} of the dense object surface sample nearest
    to each link's collision shapes (``Hand.box_*``), where within ``contact_tol`` [m]."""
    out = {}
    frames = hand.box_poses(pose, q)  # (g, K, 4, 4)
    for k in range(len(hand.box_link)):
        planes = hand.hull_planes[hand.hull_start[k] : hand.hull_start[k + 1]].astype(np.float64)
        half = hand.box_half[k].astype(np.float64)
        reach = float(np.linalg.norm(half)) + contact_tol
        for g in range(len(pose)):
            T = frames[g, k]
            idx = surf.tree.query_ball_point(T[:3, 3], reach)
            if not idx:
                continue
            local = (surf.points[idx] - T[:3, 3]) @ T[:3, :3]
            sd = shape_signed_distance_np(int(hand.box_kind[k]), half, planes, local)
            i = int(np.argmin(sd))
            key = (g, int(hand.box_link[k]))
            if sd[i] <= contact_tol and (key not in out or sd[i] < out[key][0]):
                out[key] = (float(sd[i]), surf.points[idx[i]], surf.normals[idx[i]])
    return out


def contact_links(grasps, hand, obj, contact_tol: float = 0.005) -> np.ndarray:
    """Which links touch the object: (G, L) bool, link within ``contact_tol`` [m] (see :func:`find_contacts`)."""
    return find_contacts(grasps, hand, obj, contact_tol).mask


def epsilon(grasps, hand, obj, mu: float = 0.5, cone_edges: int = 8, contact_tol: float = 0.005,
            patch_points: int = 1, separation: float = 0.004, torsional: float = 0.0,
            edge_radius: float = 0.0) -> np.ndarray:
    """Ferrari-Canny epsilon (Q1) of each grasp, GraspIt!'s convention (module docstring).

    With ``patch_points`` > 1 each touching link contributes up to that many contact points spread over its
    contact area (:func:`find_patches`), and with ``torsional`` > 0 every contact is a soft finger.

    Args:
        grasps: GraspSet (or a (wrist_pose (G, 7), joint_positions (G, J)) pair), object frame.
        hand: Hand (``link_names``, ``point_link``, ``surface_points``).
        obj: ObjectCloud (its mesh is used when it has one), trimesh.Trimesh or :class:`ObjectSurface`.
        mu: friction coefficient.
        cone_edges: force edges per friction cone.
        contact_tol: largest link-to-object distance that counts as contact [m].
        patch_points: contact points per touching link (1: its nearest point only).
        separation: least distance between two contact points of one link [m].
        torsional: soft-finger torsional friction [m] (0: hard point contacts).
        edge_radius: contacts at an edge take :func:`edge_normal` (``PlannerConfig.edge_normal_radius``) [m];
            with ``patch_points`` > 1 only.

    Returns:
        (G,) float64 epsilon, unitless; 0 for grasps without force closure.
    """
    surf = ObjectSurface.of(obj)
    if patch_points > 1:
        con = find_patches(grasps, hand, surf, contact_tol, patch_points, separation, edge_radius=edge_radius)
    else:
        con = find_contacts(grasps, hand, surf, contact_tol)
    eps = np.zeros(len(con.mask))
    for g, m in enumerate(con.mask):
        if m.sum() >= 2:
            eps[g] = epsilon_from_contacts(con.point[g][m], con.normal_inward[g][m], surf.center, surf.r_max, mu,
                                           cone_edges, torsional)
    return eps


def bsm(grasps, hand, obj, planner=None, device=None) -> np.ndarray:
    """Barrier-augmented surface-matching energy E* of each grasp, by the planner's own kernels.

    Args:
        grasps: GraspSet (or a (wrist_pose (G, 7), joint_positions (G, J)) pair), object frame.
        hand: Hand the grasps are for.
        obj: ObjectCloud the energy is measured against.
        planner: a ``warpgrasp.planner.Planner`` for ``hand`` (its config and object cache); None: the default
            ``PlannerConfig`` on ``device``.
        device: Warp device without a planner; None for Warp's default.

    Returns:
        (G,) float32 E* (the planner's energy units; lower is better).
    """
    pose, q = _pose_arrays(grasps)
    if not len(pose):
        return np.zeros(0, np.float32)
    if planner is not None:
        return np.asarray(planner.energy(obj, pose, q), np.float32).reshape(len(pose))
    cfg = PlannerConfig(device=None if device is None else str(device)).for_hand(hand.name)
    odata = ObjectData(obj, wp.get_device(cfg.device), cfg.nn_max_radius, cfg.nn_exact_radius)
    q = hand.check_joints(np.asarray(q, np.float32).reshape(len(pose), -1))
    return grasp_energies(hand, cfg, odata, np.asarray(pose, np.float32).reshape(-1, 7), q).reshape(len(pose))


@dataclass
class Penetration:
    """Penetration depths of each grasp [m], 0 when there is none.

    Attributes:
        hand_in_object: (G,) float64 depth of the deepest hand surface sample inside the object.
        object_in_hand: (G,) float64 depth of the deepest object surface point inside a hand link.
    """

    hand_in_object: np.ndarray
    object_in_hand: np.ndarray

    @property
    def depth(self) -> np.ndarray:
        """(G,) float64 the larger of the two depths [m]."""
        return np.maximum(self.hand_in_object, self.object_in_hand)


def _hand_in_object(surf: ObjectSurface, pts: np.ndarray) -> np.ndarray:
    """(g,) deepest exact penetration of each grasp's (g, P, 3) samples into the object [m]."""
    g = len(pts)
    s = surf.approx_signed_distance(pts.reshape(-1, 3), band=0.0).reshape(g, -1)
    depth = np.zeros(g)
    k = min(_REFINE_PER_GRASP, s.shape[1])
    cand = np.argpartition(s, k - 1, axis=1)[:, :k]
    rows = np.repeat(np.arange(g), k)
    cols = cand.ravel()
    keep = s[rows, cols] < surf.spacing  # inside, or close enough that the screen may have missed it
    if keep.any():
        d, _, _ = surf.closest(pts[rows[keep], cols[keep]])
        np.maximum.at(depth, rows[keep], np.maximum(-d, 0.0))
    return depth


class _LinkShape:
    """One link mesh as a containment test: the mesh itself when watertight, else its convex hull."""

    def __init__(self, mesh: trimesh.Trimesh):
        self.mesh = mesh
        self.lo, self.hi = np.asarray(mesh.bounds, np.float64)
        self.center, self.radius = 0.5 * (self.lo + self.hi), 0.5 * float(np.linalg.norm(self.hi - self.lo))
        self.hull = self.screen = None
        if not mesh.is_watertight:
            try:
                hull = ConvexHull(np.asarray(mesh.vertices, np.float64))
            except QhullError:
                self.hull = self.screen = np.zeros((0, 4))  # flat link geometry has no interior
                return
            tri = hull.points[hull.simplices]  # (F, 3, 3)
            area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
            self.hull = hull.equations
            self.screen = hull.equations[np.argsort(-area)[:_HULL_SCREEN]]  # largest facets reject most points

    @classmethod
    def build(cls, meshes) -> list[_LinkShape | None]:
        return [None if m is None or len(m.faces) == 0 else cls(m) for m in meshes]

    def depth(self, x: np.ndarray) -> float:
        """Deepest of the points ``x`` (n, 3), in this mesh's frame, inside the shape [m]; 0 when none is."""
        x = x[np.all((x >= self.lo) & (x <= self.hi), axis=1)]
        if not len(x):
            return 0.0
        if self.hull is None:
            inside = x[self.mesh.contains(x)]
            return float(trimesh.proximity.closest_point(self.mesh, inside)[1].max()) if len(inside) else 0.0
        if not len(self.hull):
            return 0.0
        x = x[(x @ self.screen[:, :3].T + self.screen[:, 3]).max(axis=1) < 0]  # outside a big facet: outside
        if not len(x):
            return 0.0
        margin = -(x @ self.hull[:, :3].T + self.hull[:, 3]).max(axis=1)  # distance inside the hull, < 0 outside
        return max(float(margin.max()), 0.0)


def _object_in_hand(surf: ObjectSurface, hand, pose: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(G,) deepest object sample inside any hand link [m].

    Uses the link-frame meshes and ``hand.link_transforms`` when the hand has them (hulls built once), else the
    posed meshes of ``hand.link_meshes_world`` grasp by grasp.
    """
    depth = np.zeros(len(pose))
    if getattr(hand, "link_meshes", None) is not None and hasattr(hand, "link_transforms"):
        shapes = _LinkShape.build(hand.link_meshes)
        for lo in range(0, len(pose), _GRASP_CHUNK):
            tf = np.asarray(hand.link_transforms(pose[lo : lo + _GRASP_CHUNK], q[lo : lo + _GRASP_CHUNK]), np.float64)
            for link, shape in enumerate(shapes):
                if shape is None:
                    continue
                rot, trans = tf[:, link, :3, :3], tf[:, link, :3, 3]
                centers = np.einsum("gij,j->gi", rot, shape.center) + trans
                for g, idx in enumerate(surf.tree.query_ball_point(centers, shape.radius)):
                    if idx:
                        local = (surf.points[idx] - trans[g]) @ rot[g]  # world -> link frame
                        depth[lo + g] = max(depth[lo + g], shape.depth(local))
        return depth
    for g in range(len(pose)):
        for shape in _LinkShape.build(hand.link_meshes_world(pose[g], q[g])):
            if shape is not None:
                idx = surf.tree.query_ball_point(shape.center, shape.radius)
                if idx:
                    depth[g] = max(depth[g], shape.depth(surf.points[idx]))
    return depth


def penetration(grasps, hand, obj) -> Penetration:
    """Deepest hand-in-object and object-in-hand penetration of each grasp.

    The hand's surface samples are tested against the object (mesh: exact signed distance, watertight meshes
    assumed; cloud: point-to-plane depth against the nearest object point and its outward normal). The object's
    dense surface samples (the cloud itself for a cloud) are tested against each link mesh from
    ``hand.link_meshes_world``: the mesh itself when watertight, else its convex hull.

    Args:
        grasps: GraspSet (or a (wrist_pose (G, 7), joint_positions (G, J)) pair), object frame.
        hand: Hand (``surface_points``, ``link_meshes_world``).
        obj: ObjectCloud, trimesh.Trimesh or :class:`ObjectSurface`.

    Returns:
        :class:`Penetration` with (G,) float64 depths [m].
    """
    surf = ObjectSurface.of(obj)
    pose, q = _pose_arrays(grasps)
    hand_in = np.zeros(len(pose))
    for lo, pts, _ in _hand_points(hand, pose, q):
        hand_in[lo : lo + len(pts)] = _hand_in_object(surf, pts)
    return Penetration(hand_in, _object_in_hand(surf, hand, pose, q))
