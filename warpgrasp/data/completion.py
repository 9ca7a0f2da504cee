"""Symmetry completion of single-view partial clouds, in the spirit of Bohg et al. 2011 ("Mind the gap -
robotic grasping under incomplete observation", ICRA).

A single depth view sees one side of an object; the planner then finds contacts only there and its grasps are
not in force closure on the true object. Objects resting on a table are very often mirror symmetric about a
plane that contains the table normal (boxes, cans, bottles, bowls, mugs, fruit, tools lying flat), so the
hidden side is guessed by mirroring the visible points through such a plane, chosen by free-space consistency
with the depth image, with no per-object knowledge:

* candidates: plane normals ``n`` in the table plane every ``angle_step_deg`` over 180 degrees (from the
  camera's viewing direction projected on the table), offsets ``d`` every ``offset_step`` across the visible
  points' extent along ``n`` (+ ``offset_margin``: a symmetry plane cuts the object); then a finer pass (a
  fifth of the angle step, half the offset step) around the best;
* each candidate mirrors a seeded subsample of the visible points, ``p' = p - 2 (n.p - d) n``, into the camera.
  A mirrored point is a **violation** when it lies where the camera saw empty space: in front of the nearest
  observed depth of its ``(2 window + 1)^2`` pixel neighbourhood by more than ``depth_tol`` (the neighbourhood
  forgives silhouette pixels), on a pixel with no return, or below the table. It is **occluded** (a plausible
  guess at the hidden side) when it lies more than ``depth_tol`` behind the observed surface of the object
  itself (``mask``; behind a neighbour it is unverifiable and counts as neither);
* per orientation the offset is the middle of the run of least-violating offsets (free space bounds the
  plane from the front, where mirrored points come out in front of the visible surface, and from the back,
  where they leave the silhouette; the middle is an unbiased pick between the two); the orientation with the
  lowest ``violation - occlusion_weight * occluded + crossing_weight * crossing`` wins. The occlusion term
  prefers planes that complete the hidden side over planes along the view that mirror the visible side onto
  itself. Free space alone does not fix the orientation: every plane turned towards the camera puts its
  mirrored points behind the visible surface, and the occlusion term grows as it turns, so on its own it
  picks planes up to 25 degrees off an object's symmetry plane (the dev mustard bottle: mirrored points a
  median 5.4 mm, 90th percentile 13.5 mm off the true surface). The *crossing* term is the visible
  points' mean ``|normal . n|`` within ``crossing_band`` of the plane: a surface mirror symmetric about a
  plane crosses it at right angles, so it is near 0 at a symmetry plane and grows as the plane turns away
  (1 when no visible point is that near). It is off by default (``crossing_weight=0``): with 0.5 the dev
  scenes' mirrored points came nearer the true surface, but grasps that hold did not clearly follow
  (bench/RESULTS.md, 2026-12-17). Ties go to the first candidate: the result is deterministic.
* ``planes=2`` (default) then tries the orthogonal vertical plane (boxes, cylinders, bottles, bowls have two),
  scored on the visible and first mirrored points together, and keeps it only when at most
  ``second_max_violation`` of its mirrored points violate free space (a mug's handle or a drill's grip,
  mirrored, would show in empty space and is refused).

Mirrored normals are reflected with the points (``m' = m - 2 (m.n) n``), which keeps outward normals outward
for a symmetric object; mirrored points that violate free space are dropped (``drop_violating``).

A view from above sees an object's top and little of its sides, and mirroring about a vertical plane adds no
side that was not seen (a box lying flat came out as its top face alone, a plate the planner cannot grasp
around). With ``support=True`` (off by default: on the dev scenes it added valid grasps but not grasps that
hold, bench/RESULTS.md, session 15) the object is also taken to fill the column between its lowest points and
the table it rests on: the visible and mirrored points are projected onto the table on a grid of
``support_cell`` (holes closed), and under every cell at the footprint's boundary whose outermost point still
faces up (an edge: normal up component >= ``support_min_up``; a horizontal normal there is a silhouette
tangent, a side that turns under, and gets no wall) a vertical wall of points runs from the table up to that
cell's lowest point, under the outermost point, with a horizontal outward normal (the gradient of the smoothed
footprint); wall points in observed free space are dropped. The completed
cloud is the visible points, unchanged and first, then the mirrored ones, then the wall.

    cloud, info = complete_view(scene, camera=0, object_index=2)      # or complete_mirror(partial, depth, K, T)
    info.plane_normal, info.plane_offset, info.violation, info.occluded, info.second_normal
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from ..object import MIN_POINTS, ObjectCloud

__all__ = ["MirrorCompletion", "complete_mirror", "complete_view", "mirror_score"]


@dataclass
class MirrorCompletion:
    """Diagnostics of :func:`complete_mirror` (world / scene frame).

    Attributes:
        plane_normal: (3,) float64 unit normal of the chosen symmetry plane (perpendicular to the table normal).
        plane_offset: the plane is ``{x : plane_normal . x = plane_offset}`` [m].
        violation: fraction of the plane's mirrored (scored) points in observed free space or below the table.
        occluded: fraction of them hidden behind the object's observed surface.
        crossing: the visible points' mean ``|normal . plane_normal|`` within ``crossing_band`` of the plane
            (0: the visible surface crosses the plane at right angles, as at a symmetry plane).
        score: ``violation - occlusion_weight * occluded + crossing_weight * crossing``.
        candidates: number of (orientation, offset) planes scored, both planes together.
        visible_points: points of the input cloud (the completed cloud's first rows).
        mirrored_points: mirrored points kept in the completed cloud (both planes).
        second_normal: (3,) the orthogonal second plane's normal when ``planes=2`` kept one, else None.
        second_offset: its offset [m], else None.
        second_violation: its violation fraction, kept or not (None with ``planes=1``).
    """

    plane_normal: np.ndarray
    plane_offset: float
    violation: float
    occluded: float
    crossing: float
    score: float
    candidates: int
    visible_points: int
    mirrored_points: int
    second_normal: np.ndarray | None = None
    second_offset: float | None = None
    second_violation: float | None = None
    support_points: int = 0
    """Wall points added under the footprint's boundary (``support``)."""


class _DepthTest:
    """Free-space and occlusion tests of world points against one depth image (pinhole, OpenCV camera)."""

    def __init__(self, depth: np.ndarray, K: np.ndarray, T: np.ndarray, window: int, mask: np.ndarray | None,
                 up: np.ndarray, table_height: float, tol: float):
        self.K, self.R, self.t = K, T[:3, :3], T[:3, 3]
        self.mask, self.up, self.table_height, self.tol = mask, up, float(table_height), float(tol)
        self.H, self.W = depth.shape
        z = np.where(depth > 0, depth, np.inf)  # no return: empty up to infinity
        pad = np.pad(z, window, mode="edge")
        near = np.full_like(z, np.inf)
        for dr in range(2 * window + 1):
            for dc in range(2 * window + 1):
                near = np.minimum(near, pad[dr : dr + self.H, dc : dc + self.W])
        self.near = near  # nearest observed surface of each pixel's neighbourhood [m]
        self.centre = z

    def classify(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(violating, occluded) bool masks of world points ``pts`` (..., 3) [m] (module docstring)."""
        cam = (pts - self.t) @ self.R  # world -> camera: R^T (p - t), row vectors
        z = cam[..., 2]
        front = z > 1e-6
        zs = np.where(front, z, 1.0)
        # the pixel whose centre (from_depth's col + 0.5) is nearest the projection
        col = np.rint(cam[..., 0] / zs * self.K[0, 0] + self.K[0, 2] - 0.5).astype(np.int64)
        row = np.rint(cam[..., 1] / zs * self.K[1, 1] + self.K[1, 2] - 0.5).astype(np.int64)
        inside = front & (col >= 0) & (col < self.W) & (row >= 0) & (row < self.H)
        r, c = np.where(inside, row, 0), np.where(inside, col, 0)
        violating = (inside & (z < self.near[r, c] - self.tol)) | (pts @ self.up < self.table_height - self.tol)
        occluded = inside & (z > self.centre[r, c] + self.tol) & ~violating
        if self.mask is not None:
            occluded &= self.mask[r, c]
        return violating, occluded


def _mirror(p: np.ndarray, m: np.ndarray, n: np.ndarray, d: float) -> tuple[np.ndarray, np.ndarray]:
    """Points ``p`` (N, 3) and normals ``m`` (N, 3) mirrored through the plane ``n . x = d``."""
    return p - 2.0 * np.outer(p @ n - d, n), m - 2.0 * np.outer(m @ n, n)


def _crossing(sub: np.ndarray, subn: np.ndarray, n: np.ndarray, d: float, band: float) -> float:
    """Mean ``|m . n|`` of the points of ``sub`` (normals ``subn``) within ``band`` of the plane ``n . x = d``: a
    surface that is mirror symmetric about the plane crosses it at right angles (its normals there lie in the
    plane), so 0 for a symmetry plane; 1 (no evidence) when no visible point is that near."""
    near = np.abs(sub @ n - d) < band
    return float(np.mean(np.abs(subn[near] @ n))) if near.any() else 1.0


def _best_plane(test: _DepthTest, sub: np.ndarray, subn: np.ndarray, normals, dstep: float, margin: float,
                weight: float, slack: float, cross_weight: float, cross_band: float,
                best: dict | None = None) -> tuple[dict, int]:
    """The best plane over ``normals`` x offsets every ``dstep`` across ``sub``'s extent (+ ``margin``), or
    ``best`` when none scores lower; and the number of planes scored."""
    count = 0
    for n in normals:
        s = sub @ n
        offsets = np.arange(s.min() - margin, s.max() + margin + 1e-12, dstep)
        mirrored = (sub - 2.0 * np.outer(s, n))[None] + 2.0 * offsets[:, None, None] * n  # (D, S, 3)
        viol, occ = test.classify(mirrored)
        v, o = viol.mean(1), occ.mean(1)
        ok = v <= v.min() + slack  # the run of least-violating offsets around the least, and its middle
        lo = hi = int(np.argmin(v))
        while lo > 0 and ok[lo - 1]:
            lo -= 1
        while hi < len(ok) - 1 and ok[hi + 1]:
            hi += 1
        j = (lo + hi) // 2
        cross = _crossing(sub, subn, n, float(offsets[j]), cross_band) if cross_weight > 0 else 0.0
        score = float(v[j] - weight * o[j] + cross_weight * cross)
        count += len(offsets)
        if best is None or score < best["score"] - 1e-12:
            best = {"score": score, "normal": n, "offset": float(offsets[j]), "violation": float(v[j]),
                    "occluded": float(o[j]), "crossing": cross}
    return best, count


def _support_walls(p: np.ndarray, m: np.ndarray, up: np.ndarray, e1: np.ndarray, e2: np.ndarray,
                   table_height: float, cell: float, spacing: float, min_up: float,
                   test: _DepthTest) -> tuple[np.ndarray, np.ndarray]:
    """Wall points (W, 3) and outward normals (W, 3) under the footprint boundary of the points ``p`` (N, 3)
    (normals ``m``) on the table ``{x : up . x = table_height}`` (module docstring): horizontal axes ``e1``,
    ``e2``; footprint grid ``cell`` [m]; wall points every ``spacing`` [m] upwards; only under boundary points
    whose normal's up component is at least ``min_up`` (an edge); those ``test`` finds in free space dropped."""
    u, v, h = p @ e1, p @ e2, p @ up - table_height
    lo = np.array([u.min(), v.min()]) - 2 * cell
    ij = np.floor((np.stack([u, v], 1) - lo) / cell).astype(np.int64)
    shape = tuple(ij.max(0) + 3)
    flat = np.ravel_multi_index(ij.T, shape)
    occ = np.zeros(shape, bool)
    occ.flat[flat] = True
    occ = ndimage.binary_fill_holes(ndimage.binary_closing(occ, iterations=1, border_value=0))
    edge = occ & ~ndimage.binary_erosion(occ, border_value=0)
    smooth = ndimage.gaussian_filter(occ.astype(np.float64), 1.0)
    gu, gv = np.gradient(smooth)
    lowest = np.full(occ.size, np.inf)  # lowest point of each cell above the table [m]
    np.minimum.at(lowest, flat, h)
    walls, normals = [], []
    for a, b in zip(*np.nonzero(edge), strict=True):
        g = -np.array([gu[a, b], gv[a, b]])
        if np.linalg.norm(g) < 1e-9:
            continue
        g /= np.linalg.norm(g)
        k = np.ravel_multi_index((a, b), shape)
        top = lowest[k]
        if not np.isfinite(top) or top < 1.5 * spacing:
            continue  # the visible or mirrored points reach the table here
        mine = np.flatnonzero(flat == k)
        if not len(mine):  # a cell the closing added
            continue
        o = mine[np.argmax(u[mine] * g[0] + v[mine] * g[1])]  # under the cell's outermost point
        if m[o] @ up < min_up:
            continue  # a silhouette tangent (the side turns under), not an edge
        base = np.array([u[o], v[o]])
        heights = np.arange(0.5 * spacing, top - 0.5 * spacing, spacing)
        xy = base[0] * e1 + base[1] * e2
        walls.append(xy[None] + (table_height + heights)[:, None] * up[None])
        normals.append(np.tile(g[0] * e1 + g[1] * e2, (len(heights), 1)))
    if not walls:
        return np.zeros((0, 3)), np.zeros((0, 3))
    wp_, wn = np.concatenate(walls), np.concatenate(normals)
    keep = ~test.classify(wp_)[0]
    return wp_[keep], wn[keep]


def _check_inputs(cloud, depth, intrinsics, extrinsics, mask, table_normal):
    if not isinstance(cloud, ObjectCloud):
        raise ValueError(f"cloud must be an ObjectCloud, got {type(cloud).__name__}")
    if len(cloud) < MIN_POINTS:
        raise ValueError(f"cloud has {len(cloud)} points; need at least {MIN_POINTS} to complete")
    z = np.asarray(depth, dtype=np.float64)
    if z.ndim != 2 or z.size == 0:
        raise ValueError(f"depth must be an (H, W) image, got shape {z.shape}")
    z = np.where(np.isfinite(z), z, 0.0)
    K = np.asarray(intrinsics, dtype=np.float64)
    if K.shape != (3, 3) or not np.isfinite(K).all() or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ValueError(f"intrinsics must be a finite (3, 3) pinhole matrix with fx, fy > 0, got {K.tolist()!r}")
    T = np.asarray(extrinsics, dtype=np.float64)
    if T.shape != (4, 4) or not np.isfinite(T).all() or not np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-4):
        raise ValueError(f"extrinsics must be a finite (4, 4) camera-to-world transform with an orthonormal rotation, "
                         f"got shape {T.shape}")
    if mask is not None:
        mask = np.asarray(mask)
        if mask.shape != z.shape:
            raise ValueError(f"mask must have the depth image's shape {z.shape}, got {mask.shape}")
        mask = mask.astype(bool)
    up = np.asarray(table_normal, dtype=np.float64)
    if up.shape != (3,) or not np.isfinite(up).all() or np.linalg.norm(up) < 1e-9:
        raise ValueError(f"table_normal must be a finite non-zero (3,) vector, got "
                         f"{np.asarray(table_normal).tolist()!r}")
    return z, K, T, mask, up / np.linalg.norm(up)


def mirror_score(cloud, depth, intrinsics, extrinsics, plane_normal, plane_offset: float, mask=None, *,
                 table_normal=(0.0, 0.0, 1.0), table_height: float = 0.0, depth_tol: float = 0.004,
                 window: int = 1) -> tuple[float, float]:
    """Free-space consistency of one mirror plane ``{x : plane_normal . x = plane_offset}`` (world frame, [m]):
    (violation fraction, occluded fraction) of ``cloud``'s mirrored points; arguments as :func:`complete_mirror`."""
    z, K, T, mask, up = _check_inputs(cloud, depth, intrinsics, extrinsics, mask, table_normal)
    n = np.asarray(plane_normal, dtype=np.float64)
    if n.shape != (3,) or not np.isfinite(n).all() or np.linalg.norm(n) < 1e-9:
        raise ValueError(f"plane_normal must be a finite non-zero (3,) vector, got "
                         f"{np.asarray(plane_normal).tolist()!r}")
    n = n / np.linalg.norm(n)
    test = _DepthTest(z, K, T, int(window), mask, up, table_height, depth_tol)
    mp, _ = _mirror(cloud.points.astype(np.float64), cloud.normals.astype(np.float64), n, float(plane_offset))
    viol, occ = test.classify(mp)
    return float(viol.mean()), float(occ.mean())


def complete_mirror(cloud, depth, intrinsics, extrinsics, mask=None, *, table_normal=(0.0, 0.0, 1.0),
                    table_height: float = 0.0, planes: int = 2, angle_step_deg: float = 5.0, offset_step: float = 0.002,
                    offset_margin: float = 0.01, depth_tol: float = 0.004, window: int = 1,
                    occlusion_weight: float = 0.2, crossing_weight: float = 0.0, crossing_band: float = 0.006,
                    violation_slack: float = 0.005, second_max_violation: float = 0.01,
                    drop_violating: bool = True, score_points: int = 1024, support: bool = False,
                    support_cell: float = 0.004, support_min_up: float = 0.5, seed: int = 0):
    """Complete a single-view partial cloud by its free-space-consistent mirror plane(s) (module docstring).

    Args:
        cloud: the visible part, an ``ObjectCloud`` in the world frame with normals facing the camera (e.g.
            ``ObjectCloud.from_depth(depth, K, T, mask=...)``), at least ``MIN_POINTS`` points.
        depth: (H, W) depth image the cloud came from, along the optical axis [m]; 0 or non-finite = no return.
        intrinsics: (3, 3) pinhole matrix [px].
        extrinsics: (4, 4) camera-to-world transform, OpenCV axes (x right, y down, z forward).
        mask: (H, W) bool pixels of the object (its instance mask): only mirrored points hidden behind the
            object itself count as occluded. None: hidden behind anything counts.
        table_normal: (3,) up direction of the supporting plane (world frame); symmetry planes contain it.
        table_height: the supporting plane is ``{x : table_normal . x = table_height}`` [m].
        planes: 1 (one mirror plane) or 2 (also the orthogonal one, when free space allows it).
        angle_step_deg: spacing of the candidate plane orientations [deg], in (0, 90].
        offset_step: spacing of the candidate plane offsets [m], > 0.
        offset_margin: offsets searched beyond the visible points' extent [m], >= 0.
        depth_tol: free-space / occlusion margin along the optical axis [m], >= 0.
        window: half size of the pixel neighbourhood of the free-space test [px], >= 0.
        occlusion_weight: weight of the occluded fraction in the score, >= 0.
        crossing_weight: weight of the crossing term in the score (the visible points' mean ``|normal . n|``
            within ``crossing_band`` of the plane; module docstring), >= 0; 0 (default) leaves it out. 0.5
            brings the mirrored points nearer the true surface (bench/RESULTS.md 2026-12-17), but its effect
            on grasps that hold is not settled, so it is not the default.
        crossing_band: distance from the plane of the points of the crossing term [m], > 0.
        violation_slack: violation fraction above the least that still counts as least (offset run), >= 0.
        second_max_violation: most violation fraction of a kept second plane, >= 0.
        drop_violating: drop mirrored points that violate free space.
        score_points: points scored per candidate (seeded subsample; all when fewer), >= ``MIN_POINTS``.
        support: add walls from the table up to the lowest points at the footprint's boundary (module
            docstring): the object is taken to rest on the table and to fill the column under its points.
            Off by default (bench/RESULTS.md, session 15: more valid grasps, not more that hold).
        support_cell: footprint grid of the walls [m], > 0 (wall points every visible-point spacing upwards).
        support_min_up: a wall stands only under a boundary point whose normal has at least this up component
            (a surface that ends while facing up ends at an edge; one whose normal is horizontal there is a
            silhouette tangent, a side that turns under, as a lying bottle's or a bowl's), in [-1, 1].
        seed: subsample seed.

    Returns:
        (``ObjectCloud``: the visible points, then the mirrored ones, then the walls; world frame, outward
        normals, no mesh; :class:`MirrorCompletion` diagnostics).

    Raises:
        ValueError: a cloud of fewer than ``MIN_POINTS`` points or without horizontal extent, a bad image, mask
            or camera, a zero table normal, or bad search settings.
    """
    z, K, T, mask, up = _check_inputs(cloud, depth, intrinsics, extrinsics, mask, table_normal)
    if int(planes) not in (1, 2):
        raise ValueError(f"planes must be 1 or 2, got {planes!r}")
    if not 0.0 < float(angle_step_deg) <= 90.0:
        raise ValueError(f"angle_step_deg must be in (0, 90], got {angle_step_deg!r}")
    if not float(offset_step) > 0.0:
        raise ValueError(f"offset_step must be > 0, got {offset_step!r}")
    if not float(crossing_band) > 0.0:
        raise ValueError(f"crossing_band must be > 0, got {crossing_band!r}")
    if not float(support_cell) > 0.0:
        raise ValueError(f"support_cell must be > 0, got {support_cell!r}")
    if not -1.0 <= float(support_min_up) <= 1.0:
        raise ValueError(f"support_min_up must be in [-1, 1], got {support_min_up!r}")
    nonneg = dict(offset_margin=offset_margin, depth_tol=depth_tol, occlusion_weight=occlusion_weight,
                  crossing_weight=crossing_weight,
                  violation_slack=violation_slack, second_max_violation=second_max_violation, window=window)
    for name, value in nonneg.items():
        if not float(value) >= 0.0:
            raise ValueError(f"{name} must be >= 0, got {value!r}")
    if int(score_points) < MIN_POINTS:
        raise ValueError(f"score_points must be >= {MIN_POINTS}, got {score_points!r}")

    pts = cloud.points.astype(np.float64)
    nrm = cloud.normals.astype(np.float64)
    # horizontal frame: e1 along the camera's viewing direction projected on the table, e2 = up x e1
    view = pts.mean(0) - T[:3, 3]
    e1 = view - (view @ up) * up
    if np.linalg.norm(e1) < 1e-9:  # camera straight above the object: any horizontal axis
        e1 = np.eye(3)[int(np.argmin(np.abs(up)))]
        e1 = e1 - (e1 @ up) * up
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(up, e1)
    size = float(np.hypot(np.ptp(pts @ e1), np.ptp(pts @ e2)))
    if size < 1e-4:
        raise ValueError(f"cloud has no horizontal extent ({size:.2g} m); cannot place a symmetry plane")

    test = _DepthTest(z, K, T, int(window), mask, up, table_height, depth_tol)
    rng = np.random.default_rng(seed)

    def subsample(p, m):
        if len(p) <= int(score_points):
            return p, m
        pick = np.sort(rng.choice(len(p), int(score_points), replace=False))
        return p[pick], m[pick]

    sub, subn = subsample(pts, nrm)
    args = (float(offset_margin), float(occlusion_weight), float(violation_slack), float(crossing_weight),
            float(crossing_band))
    step, dstep = np.radians(float(angle_step_deg)), float(offset_step)
    coarse = [np.cos(a) * e1 + np.sin(a) * e2 for a in np.arange(0.0, np.pi - 1e-9, step)]
    best, count = _best_plane(test, sub, subn, coarse, dstep, *args)
    a0 = float(np.arctan2(best["normal"] @ e2, best["normal"] @ e1))
    fine = [np.cos(a) * e1 + np.sin(a) * e2 for a in a0 + step * np.linspace(-1.0, 1.0, 11)]
    best, more = _best_plane(test, sub, subn, fine, 0.5 * dstep, *args, best=best)
    count += more

    def mirrored_kept(p, m, n, d):
        mp, mn = _mirror(p, m, n, d)
        keep = ~test.classify(mp)[0] if drop_violating else np.ones(len(mp), bool)
        return mp[keep], mn[keep]

    mp, mn = mirrored_kept(pts, nrm, best["normal"], best["offset"])
    all_p, all_n = np.concatenate([pts, mp]), np.concatenate([nrm, mn])
    second, kept2 = None, False
    if int(planes) == 2:
        second, more = _best_plane(test, *subsample(all_p, all_n), [np.cross(up, best["normal"])], 0.5 * dstep, *args)
        count += more
        kept2 = second["violation"] <= float(second_max_violation)
        if kept2:
            mp2, mn2 = mirrored_kept(all_p, all_n, second["normal"], second["offset"])
            all_p, all_n = np.concatenate([all_p, mp2]), np.concatenate([all_n, mn2])
    walls = 0
    if support:
        sp = subsample(pts, nrm)[0]
        spacing = float(np.median(cKDTree(sp).query(sp, k=2)[0][:, 1])) * np.sqrt(len(sp) / len(pts))
        wp_, wn = _support_walls(all_p, all_n, up, e1, e2, float(table_height), float(support_cell),
                                 float(np.clip(spacing, 1e-3, float(support_cell))), float(support_min_up), test)
        walls = len(wp_)
        all_p, all_n = np.concatenate([all_p, wp_]), np.concatenate([all_n, wn])
    out = ObjectCloud(all_p, all_n, source=f"{cloud.source}, mirror completed")
    info = MirrorCompletion(plane_normal=best["normal"], plane_offset=best["offset"], violation=best["violation"],
                            occluded=best["occluded"], crossing=best["crossing"], score=best["score"], candidates=count,
                            visible_points=len(pts),
                            mirrored_points=len(all_p) - len(pts) - walls, support_points=walls,
                            second_normal=second["normal"] if kept2 else None,
                            second_offset=second["offset"] if kept2 else None,
                            second_violation=None if second is None else second["violation"])
    return out, info


def complete_view(scene: dict, camera: int, object_index: int, *, max_points: int = 8192, k: int = 16, seed: int = 0,
                  partial=None, **kw):
    """Object ``object_index``'s cloud seen by scene camera ``camera``, completed by :func:`complete_mirror`
    against that camera's depth image and the object's instance mask (table normal +z, table top
    ``scene["table_height"]`` or z = 0: the ``warpgrasp.data.scenes`` convention).

    Args:
        scene: a ``load_scene`` dict (``depth``, ``instance``, ``intrinsics``, ``extrinsics``).
        camera: view index.
        object_index: which object (instance ``object_index + 1``).
        max_points, k, seed: as :func:`warpgrasp.data.view_clouds`.
        partial: the view's back-projected object cloud when already made (by ``view_clouds`` with the same
            settings), else made here.
        **kw: settings of :func:`complete_mirror`.

    Returns:
        (completed ``ObjectCloud``, :class:`MirrorCompletion`), scene frame.

    Raises:
        ValueError: the object shows fewer than ``MIN_POINTS`` pixels in that view (an empty mask included),
            or anything :func:`complete_mirror` refuses.
    """
    c = int(camera)
    depth, inst = scene["depth"][c], scene["instance"][c]
    mask = (inst == object_index + 1) & (depth > 0)
    if mask.sum() < MIN_POINTS:
        raise ValueError(f"object {object_index} shows {int(mask.sum())} pixels in camera {c}; "
                         f"need at least {MIN_POINTS} to complete")
    K, T = scene["intrinsics"][c], scene["extrinsics"][c]
    part = partial if partial is not None else ObjectCloud.from_depth(depth, K, T, mask=mask, k=k,
                                                                      max_points=max_points, seed=seed)
    kw.setdefault("table_height", float(scene.get("table_height", 0.0)))
    out, info = complete_mirror(part, depth, K, T, mask, seed=seed, **kw)
    out.source = f"scene view {c}, object {object_index}, mirror completed"
    return out, info
