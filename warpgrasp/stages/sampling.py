"""The sampling stage (DiPGrasp Sec. IV-C): start points by farthest-point sampling of the object surface, and
per point ``rolls`` start poses aiming the open hand's palm at it from ``d_gripper`` away (rolls across which the
open hand cannot close turned beside those it can, :meth:`Sampling.refill_rolls`); starts that collide are pushed
back along the surface normal, and dropped if they still collide.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp
from scipy.spatial import cKDTree

from .. import transforms as tf
from ..freespace import free_approaches
from ..kernels import sampling as ks
from .check import Check
from .objects import ObjectData
from .state import PlanState

__all__ = ["Sampling", "SamplingSettings", "Starts", "farthest_point_sample_device", "opposition_anisotropy",
           "opposition_axis", "tip_motion_axis"]

ISOTROPIC_OPPOSITION = 2.0
"""Below this :func:`opposition_anisotropy` a hand's fingertips converge about equally from every side and its
grasp axis marks no preferred roll: ``Sampling.refill_rolls`` leaves its rolls as they are (the D'Claw, 1.04,
lost valid and held grasps to the refill: ``bench/NOTES.md``, session 21; every other hand measured is above 10)."""
FPS_BLOCK_DIM = 256  # threads of the one block that runs the device farthest-point sampling


def farthest_point_sample_device(obj, odata: ObjectData, k: int, mask=None, seed: int = 0,
                                 block_dim: int = FPS_BLOCK_DIM) -> np.ndarray:
    """``ObjectCloud.farthest_point_sample`` (its documented host reference) on ``odata``'s device, one thread
    block (``kernels.sampling``): the same first sample, and the same result unless two candidates' distances
    tie within float32 rounding.

    Returns:
        (k,) int64 indices into ``obj.points``.
    """
    n = len(obj.points)
    cand = np.arange(n) if mask is None else np.flatnonzero(np.asarray(mask, bool))
    if mask is not None and np.asarray(mask).shape != (n,):
        raise ValueError(f"mask must be a ({n},) bool array, got shape {np.asarray(mask).shape}")
    if not 1 <= k <= len(cand):
        raise ValueError(f"k={k} exceeds the {len(cand)} candidate points")
    first = int(np.random.default_rng(seed).integers(len(cand)))
    d = odata.device
    cand_w = wp.array(cand.astype(np.int32), dtype=int, device=d)
    out = wp.zeros(k, dtype=int, device=d)
    wp.launch_tiled(ks.farthest_point_kernel, dim=[1], inputs=[odata.points, cand_w, first, int(k),
                    wp.zeros(len(cand), dtype=float, device=d)], outputs=[out], block_dim=block_dim, device=d)
    return cand[out.numpy()].astype(np.int64)


@dataclass(frozen=True)
class SamplingSettings:
    """The ``PlannerConfig`` fields of the sampling stage (units there); ``d_gripper`` None = the hand's."""

    rolls: int
    aligned_rolls: bool
    d_gripper: float | None
    joint_band: float
    start_pushback: float
    start_pushback_tries: int
    free_approach: bool
    free_approach_radius: float
    free_approach_beyond: float

    @classmethod
    def from_config(cls, cfg) -> SamplingSettings:
        return cls(cfg.rolls, cfg.aligned_rolls, cfg.d_gripper, cfg.joint_band, cfg.start_pushback,
                   cfg.start_pushback_tries, cfg.free_approach, cfg.free_approach_radius, cfg.free_approach_beyond)


@dataclass
class Starts:
    """Start hypotheses: S points, K = ``rolls`` consecutive hypotheses per point.

    Attributes:
        start_point: (S, 3) float32 surface points the starts aim at [m].
        wrist_pose: (S K, 7) float32 start wrist poses [m, (x, y, z, w)].
        joint_positions: (S K, J) float32 open-hand joints [rad or m].
        normal: (S K, 3) float32 the surface normal at each hypothesis' point (the push-back direction).
        free: (S,) bool the point's approach corridor is free of the obstacles (all True without obstacles).
        roll_fit: (S, K) bool which hypotheses the open hand can close across (:meth:`Sampling.roll_fits` of
            these poses), or None where not measured yet.
    """

    start_point: np.ndarray
    wrist_pose: np.ndarray
    joint_positions: np.ndarray
    normal: np.ndarray
    free: np.ndarray
    roll_fit: np.ndarray | None = None


class Sampling:
    """Start points, start poses and their collision push-back for one hand.

    Args:
        hand: the ``Hand``.
        settings: ``SamplingSettings``.
    """

    def __init__(self, hand, settings: SamplingSettings):
        self.hand, self.settings = hand, settings
        self._reach = False  # not yet derived (reach())
        self._last_tree = None  # (points, cKDTree) of the last object (_tree())

    def open_q(self) -> np.ndarray:
        """(J,) float32 the open hand (``Hand.open_q``) moved inside the joint-barrier band (locked joints
        excepted), where starts begin [rad or m] (and the approach and pregrasp with ``reopen_full`` off)."""
        hand = self.hand
        lo, hi = hand.joint_lower.astype(np.float64), hand.joint_upper.astype(np.float64)
        band = np.where(hand.locked_joint, 0.0, self.settings.joint_band * (hi - lo))
        return np.clip(hand.open_q, lo + band, hi - band).astype(np.float32)

    def sample(self, obj, odata: ObjectData, num_starts: int, seed: int = 0, mask=None, obstacles=None) -> Starts:
        """``num_starts`` farthest-point-sampled start points of ``obj`` (within ``mask`` (N,) bool if given; on the
        device for CUDA, with the same samples) and their start poses.

        With ``obstacles`` (an ``ObjectCloud``) each point's approach corridor is tested (:meth:`free_points`,
        ``Starts.free``), and with ``free_approach`` the points are sampled from the free ones first, and from
        the blocked ones only for the starts that the free ones cannot fill."""
        n = len(obj.points)
        allowed = np.ones(n, bool) if mask is None else np.asarray(mask, bool)
        if allowed.shape != (n,):
            raise ValueError(f"mask must be a ({n},) bool array, got shape {allowed.shape}")
        free = None
        if obstacles is not None and len(obstacles):  # measured for the column even when not used to choose
            free = self.free_points(obj, obstacles, odata.device, allowed)
        if free is None or not self.settings.free_approach or not free.any():
            idx = self._fps(obj, odata, int(num_starts), mask, seed)
        elif free.sum() >= num_starts:
            idx = self._fps(obj, odata, int(num_starts), free, seed)
        else:  # every free point, then as many blocked ones as the rest needs (spread over the blocked points)
            idx = np.concatenate([self._fps(obj, odata, int(free.sum()), free, seed),
                                  self._fps(obj, odata, int(num_starts - free.sum()), allowed & ~free, seed)])
        wrist, q = self.start_poses(obj.points[idx], obj.normals[idx], seed, obj=obj)
        ok = np.ones(len(idx), bool) if free is None else free[idx]
        return Starts(obj.points[idx], wrist, q, np.repeat(obj.normals[idx], self.settings.rolls, axis=0), ok)

    @staticmethod
    def _fps(obj, odata: ObjectData, k: int, mask, seed: int) -> np.ndarray:
        if odata.device.is_cuda:  # one thread block on the GPU; the same samples as the NumPy version
            return farthest_point_sample_device(obj, odata, k, mask=mask, seed=seed)
        return obj.farthest_point_sample(k, mask=mask, seed=seed)

    def free_points(self, obj, obstacles, device, allowed: np.ndarray) -> np.ndarray:
        """(N,) bool: the points of ``obj`` within ``allowed`` (N,) bool whose approach corridor (radius
        ``free_approach_radius``, from just off the surface to ``d_gripper + free_approach_beyond`` along the
        normal) holds no point of the ``obstacles`` cloud and does not start behind their surface."""
        d = self.settings.d_gripper if self.settings.d_gripper is not None else self.hand.d_gripper
        reach = float(d + self.settings.free_approach_beyond)
        out = np.zeros(len(obj.points), bool)
        sel = np.flatnonzero(allowed)
        r = self.settings.free_approach_radius
        out[sel] = free_approaches(obj.points[sel], obj.normals[sel], obstacles.points, reach=reach, radius=r,
                                   device=device, cell=0.25 * reach + r, obstacle_normals=obstacles.normals)
        return out

    def start_poses(self, points: np.ndarray, normals: np.ndarray, seed: int = 0,
                    obj=None) -> tuple[np.ndarray, np.ndarray]:
        """Start poses aiming the palm at ``points`` (S, 3) along ``-normals`` from ``d_gripper``.

        With ``aligned_rolls`` and the object ``obj`` given, the first roll of each start turns the hand's
        grasp axis (:meth:`grasp_axis`: the way its fingertips close towards each other) onto the object's
        thinnest direction around the point (the minor axis of its nearby points, within half the open hand's
        span, in the tangent plane), so that one hypothesis closes across the object's narrow side and the next
        one across its wide side; otherwise (and where either axis is undefined) the first roll is uniform
        random (seeded).

        Returns:
            wrist poses (S K, 7) float32 and open joints (S K, J) float32, K = ``rolls`` consecutive
            hypotheses per point: rolls about the approach axis evenly spaced from the first one.
        """
        hand, cfg = self.hand, self.settings
        d = cfg.d_gripper if cfg.d_gripper is not None else hand.d_gripper
        rng = np.random.default_rng(seed)
        K = cfg.rolls
        base = rng.uniform(-np.pi, np.pi, len(normals))
        if cfg.aligned_rolls and obj is not None:
            base = self._aligned_rolls(obj, np.asarray(points, np.float64), np.asarray(normals, np.float64), base)
        roll = (base[:, None] + 2.0 * np.pi * np.arange(K) / K).reshape(-1)
        n = np.repeat(np.asarray(normals, np.float64), K, axis=0)
        points = np.repeat(np.asarray(points, np.float64), K, axis=0)
        R0 = tf.rotation_between(hand.approach, -n)  # (S K, 3, 3)
        Rr = tf.quat_to_matrix(tf.quat_from_axis_angle(-n, roll))
        R = Rr @ R0
        t = np.asarray(points, np.float64) + d * n - R @ hand.palm_center
        pose = np.concatenate([t, tf.matrix_to_quat(R)], 1).astype(np.float32)
        return pose, np.tile(self.open_q(), (len(n), 1))

    def refill_rolls(self, odata: ObjectData, starts: Starts, angle: float) -> tuple[Starts, int]:
        """``starts`` with each roll hypothesis that the open hand cannot close across (:meth:`cross_sections`
        wider than the fingertips' aperture) turned onto a roll that it can: the start's j-th such hypothesis
        becomes its (j mod F)-th fitting one (of F) turned by ``angle`` [rad] about the start point's normal,
        alternately one way and the other, where that turned pose fits too (else it stays as it was). Starts
        where every roll fits, or none does, are unchanged; so is everything without a grasp axis, and a hand
        whose fingertips converge about equally from every side (:meth:`opposition_anisotropy` below
        ``ISOTROPIC_OPPOSITION``, a three-finger claw), whose axis is one direction among equals.

        A roll that cannot straddle the object closes on one side of it: on the dev objects 9 of 624 such
        hypotheses came back valid against 263 of 912 fitting ones (parallel jaw and shared SVH, ``bench/NOTES.md``,
        session 20); a start keeps its ``rolls`` hypotheses, now all where a grasp can be.

        Returns:
            (the new ``Starts``, the number of hypotheses turned).
        """
        reach, S, K = self.reach(), len(starts.start_point), self.settings.rolls
        if reach is None or S == 0 or K < 2 or angle == 0 or self.opposition_anisotropy() < ISOTROPIC_OPPOSITION:
            return starts, 0
        normals, points = starts.normal[::K], starts.start_point
        fit = starts.roll_fit  # (S, K) as the sampling stage measured it (Planner._sample_starts), or None
        if fit is None:
            fit = self.roll_fits(odata, starts.wrist_pose, normals, points)
        rows, src, turn = [], [], []
        for i in np.flatnonzero(fit.any(axis=1) & ~fit.all(axis=1)):
            good, bad = np.flatnonzero(fit[i]), np.flatnonzero(~fit[i])
            for j, k in enumerate(bad):
                rows.append(i * K + k)
                src.append(i * K + good[j % len(good)])
                turn.append(angle if j % 2 == 0 else -angle)
        if not rows:
            return starts, 0
        rows, src = np.asarray(rows), np.asarray(src)
        cand = self.turned(starts.wrist_pose[src], starts.normal[src], np.repeat(points, K, axis=0)[src],
                           np.asarray(turn))
        # test the turned poses in their own slots (the cross-section kernel works per (start, roll) pose)
        trial = starts.wrist_pose.copy()
        trial[rows] = cand
        ok = self.roll_fits(odata, trial, normals, points).reshape(-1)[rows]
        wrist = starts.wrist_pose.copy()
        wrist[rows[ok]] = cand[ok]
        return Starts(starts.start_point, wrist, starts.joint_positions, starts.normal, starts.free), int(ok.sum())

    @staticmethod
    def turned(wrist: np.ndarray, normals: np.ndarray, points: np.ndarray, angle: np.ndarray) -> np.ndarray:
        """(H, 7) float32 wrist poses ``wrist`` (H, 7) turned by ``angle`` (H,) [rad] about the lines through
        ``points`` (H, 3) along ``-normals`` (H, 3): the start pose's roll changed by ``angle``."""
        wrist, n = np.asarray(wrist, np.float64), np.asarray(normals, np.float64)
        n = n / np.linalg.norm(n, axis=-1, keepdims=True)
        Rt = tf.quat_to_matrix(tf.quat_from_axis_angle(-n, np.asarray(angle, np.float64)))
        R = Rt @ tf.quat_to_matrix(wrist[:, 3:])
        p = np.asarray(points, np.float64)
        t = p + (Rt @ (wrist[:, :3] - p)[..., None])[..., 0]
        return np.concatenate([t, tf.matrix_to_quat(R)], 1).astype(np.float32)

    def grasp_axis(self) -> np.ndarray | None:
        """(3,) unit axis in the root frame, across the approach, along which the hand's fingertips oppose one
        another, or None when they barely move across the approach.

        Every pair of fingertips that closing brings together (their gap across the approach is shorter in
        the closed hand than in the open one) votes for the direction of its open gap, weighted by how much
        it shrinks; the axis is the votes' principal direction (sign-free). On a hand with a thumb the
        thumb-finger pairs decide it, since fingers that curl side by side barely converge; on a gripper it
        is the direction its fingers close along. Where no pair converges, the principal direction of the
        fingertips' open-to-closed motions (:func:`tip_motion_axis`), which on a hand with a thumb follows the
        fingers' curl and lies 25-45 deg off the thumb's opposition (``bench/NOTES.md``, session 12)."""
        return opposition_axis(*self._tips(), self.hand.approach)

    def opposition_anisotropy(self) -> float:
        """:func:`opposition_anisotropy` of the hand's open and closed fingertips: how clearly one direction
        (:meth:`grasp_axis`) dominates their convergence."""
        return opposition_anisotropy(*self._tips(), self.hand.approach)

    def _tips(self) -> tuple[np.ndarray, np.ndarray]:
        """(F, 3) fingertip body origins of the open (``open_q``) and closed (``closed_q``) hand, root frame [m]."""
        hand = self.hand
        pose = np.array([[0.0, 0, 0, 0, 0, 0, 1]])
        X = hand.body_transforms(np.repeat(pose, 2, 0), np.stack([hand.open_q, hand.closed_q]).astype(np.float64))
        return X[0, hand.tip_bodies, :3, 3], X[1, hand.tip_bodies, :3, 3]

    def reach(self) -> tuple[np.ndarray, float, float, float] | None:
        """How far the open hand (``open_q``) reaches around an object, in the root frame: (grasp axis (3,)
        (:meth:`grasp_axis`), aperture [m]: the widest gap along it between two fingertip links' samples, depth
        [m]: how far past the palm centre the fingertips reach along the approach, half width [m]: half the
        fingertips' spread across both, at least 1 cm), or None when the hand has no grasp axis."""
        if self._reach is not False:
            return self._reach
        hand, axis = self.hand, self.grasp_axis()
        self._reach = None
        if axis is not None and len(hand.tip_bodies) > 1:
            pose = np.array([[0.0, 0, 0, 0, 0, 0, 1]], np.float32)
            pts = hand.surface_points(pose, self.open_q()[None])[0][0].astype(np.float64) - hand.palm_center
            a = np.asarray(hand.approach, np.float64)
            side = np.cross(a, axis)
            tip = np.isin(hand.point_body, hand.tip_bodies)
            iv = [(p.min(), p.max()) for p in (pts[hand.point_body == b] @ axis for b in hand.tip_bodies)]
            aperture = max(lo - hi for lo, _ in iv for _, hi in iv)
            depth = float((pts[tip] @ a).max())
            if aperture > 0 and depth > 0:
                half = max(0.01, 0.5 * float(np.ptp(pts[tip] @ side)))
                self._reach = (axis, float(aperture), depth, half)
        return self._reach

    def cross_sections(self, odata: ObjectData, wrist: np.ndarray, normals: np.ndarray, points: np.ndarray
                       ) -> np.ndarray:
        """The object's extent across each start hypothesis, where its fingertips would close (:meth:`reach`):
        along the hypothesis' grasp axis, of the object points within the fingertips' depth below the start
        point and within their half width of the plane of the normal and that axis, as far as the open
        fingertips reach around the point (half the aperture) plus 2 cm (``kernels.sampling.cross_section_kernel``
        on ``odata``'s device; :meth:`cross_sections_reference` is the host reference).

        Args:
            odata: the object's ``ObjectData``.
            wrist: (S K, 7) start poses (``start_poses``), K = ``rolls`` per point.
            normals: (S, 3) outward normals at ``points`` (S, 3).

        Returns:
            (S, K, 2) float64 (lowest, highest) coordinate along the grasp axis from the start point [m]; (0, 0)
            where the band holds fewer than 2 points; all NaN without a grasp axis.
        """
        S, K = len(points), self.settings.rolls
        args = self._section_args(wrist, normals, S, K)
        if args is None or S == 0:
            return np.full((S, K, 2), np.nan)
        u, n, depth, half, radius = args
        d = odata.device
        lo, hi = wp.zeros((S, K), dtype=float, device=d), wp.zeros((S, K), dtype=float, device=d)
        count = wp.zeros((S, K), dtype=int, device=d)
        wp.launch(ks.cross_section_kernel, (S, K),
                  inputs=[odata.points, wp.array(np.asarray(points, np.float32), dtype=wp.vec3, device=d),
                          wp.array(n.astype(np.float32), dtype=wp.vec3, device=d),
                          wp.array(u.astype(np.float32), dtype=wp.vec3, device=d), depth, half, radius],
                  outputs=[lo, hi, count], device=d)
        out = np.stack([lo.numpy(), hi.numpy()], axis=-1).astype(np.float64)
        out[count.numpy() < 2] = 0.0
        return out

    def cross_sections_reference(self, obj, wrist: np.ndarray, normals: np.ndarray, points: np.ndarray
                                 ) -> np.ndarray:
        """:meth:`cross_sections` on the host (a k-d tree ball query per start point, NumPy per roll), of the
        ``ObjectCloud`` ``obj``: the reference of the device kernel."""
        S, K = len(points), self.settings.rolls
        out = np.full((S, K, 2), np.nan)
        args = self._section_args(wrist, normals, S, K)
        if args is None:
            return out
        u, n, depth, half, radius = args
        tree = self._tree(obj)
        for i in range(S):
            x = obj.points[tree.query_ball_point(points[i], radius)] - points[i]
            below = -(x @ n[i])
            x = x[(below >= -0.005) & (below <= depth)]
            for k in range(K):
                across = x @ u[i, k]
                band = np.abs(x @ np.cross(n[i], u[i, k])) <= half
                out[i, k] = (across[band].min(), across[band].max()) if band.sum() >= 2 else (0.0, 0.0)
        return out

    def _section_args(self, wrist, normals, S: int, K: int):
        """(axes (S, K, 3), unit normals (S, 3), depth, half width, reach) of the cross-section test, or None
        without a grasp axis."""
        reach = self.reach()
        if reach is None:
            return None
        axis, aperture, depth, half = reach
        u = tf.quat_to_matrix(np.asarray(wrist[:, 3:], np.float64)).reshape(S, K, 3, 3) @ axis
        n = np.asarray(normals, np.float64).reshape(S, 3)
        n = n / np.linalg.norm(n, axis=1, keepdims=True)
        return u, n, float(depth), float(half), float(np.hypot(0.5 * aperture + 0.02, depth))

    def fits(self, odata: ObjectData, wrist: np.ndarray, normals: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Which start points the open hand can close across: (S,) bool, True where at some roll hypothesis the
        object's cross-section (:meth:`cross_sections`) is no wider than the fingertips' aperture (:meth:`reach`);
        all True without a grasp axis. A hand whose fingertips cannot straddle the object there can only close on
        one side of it (a parallel gripper on a 16 cm box face: an edge pinch without force closure). Arguments as
        :meth:`cross_sections`."""
        return self.roll_fits(odata, wrist, normals, points).any(axis=1)

    def roll_fits(self, odata: ObjectData, wrist: np.ndarray, normals: np.ndarray, points: np.ndarray) -> np.ndarray:
        """(S, K) bool: at which roll hypotheses the object's cross-section (:meth:`cross_sections`) is no wider
        than the fingertips' aperture (:meth:`reach`); all True without a grasp axis. Arguments as
        :meth:`cross_sections`."""
        reach = self.reach()
        if reach is None:
            return np.ones((len(points), self.settings.rolls), bool)
        sections = self.cross_sections(odata, wrist, normals, points)
        return sections[..., 1] - sections[..., 0] <= reach[1]

    def _tree(self, obj) -> cKDTree:
        """A k-d tree of ``obj.points`` (the last object's is kept)."""
        last = self._last_tree
        if last is None or last[0] is not obj.points:
            last = self._last_tree = (obj.points, cKDTree(obj.points))
        return last[1]

    def _aligned_rolls(self, obj, points: np.ndarray, normals: np.ndarray, fallback: np.ndarray) -> np.ndarray:
        """(S,) rolls: where the grasp axis and the object's local minor axis both exist, the roll about
        ``-normals`` (S, 3) that turns the one onto the other at ``points`` (S, 3); ``fallback`` elsewhere."""
        hand = self.hand
        axis = self.grasp_axis()
        if axis is None:
            return fallback
        tips = self._tips()[0]
        span = float(np.linalg.norm(tips[:, None] - tips[None], axis=2).max()) if len(tips) > 1 else hand.d_gripper
        tree = self._tree(obj)
        rolls = fallback.copy()
        u = tf.rotation_between(hand.approach, -normals) @ axis  # (S, 3) the grasp axis before the roll
        for i, near in enumerate(tree.query_ball_point(points, 0.5 * max(span, 1e-3))):
            if len(near) < 3:
                continue
            n = normals[i] / np.linalg.norm(normals[i])
            x = obj.points[near] - points[i]
            x = x - np.outer(x @ n, n)
            w, v = np.linalg.eigh(x.T @ x)
            if w[-1] <= 1e-12 or w[-2] < 1e-9 or w[-1] / max(w[-2], 1e-12) < 1.1:  # no clear thin direction
                continue
            m = v[:, -2]  # the in-plane minor axis (the smallest eigenvector is the normal)
            rolls[i] = np.arctan2(np.cross(u[i], m) @ (-n), u[i] @ m)
        return rolls

    def place(self, state: PlanState, check: Check, obj: ObjectData, wrist: np.ndarray, q: np.ndarray,
              normals: np.ndarray, obstacles: ObjectData | None = None) -> np.ndarray:
        """Load the starts (B, 7) / (B, J) into ``state``, pushing each one that collides with ``obj`` back along
        its ``normals`` (B, 3) by ``start_pushback`` up to ``start_pushback_tries`` times; with ``obstacles``
        (and ``free_approach``) a start whose open hand then hits them (``Check.obstacle_collision``) is dropped.

        Returns:
            (B,) bool ``start_dropped``: the starts still in collision (loaded inactive).
        """
        cfg = self.settings
        wrist = wrist.copy()
        for _ in range(cfg.start_pushback_tries + 1):
            state.load(wrist, q)
            res = check.collisions(obj, epsilon=False)
            bad = (res.box_points > 0) | (res.penetrating_points > 0) | (res.self_collisions > 0)
            if not bad.any() or cfg.start_pushback <= 0:
                break
            wrist[bad, :3] += cfg.start_pushback * normals[bad]
        if obstacles is not None and cfg.free_approach:
            state.load(wrist, q)
            bad = bad | check.obstacle_collision(obstacles)
        state.load(wrist, q, active=~bad)
        return bad


def _across(p: np.ndarray, approach) -> np.ndarray:
    """``p`` (..., 3) without its component along ``approach`` (3,)."""
    a = np.asarray(approach, np.float64) / np.linalg.norm(approach)
    return p - (p @ a)[..., None] * a


def tip_motion_axis(open_tips: np.ndarray, closed_tips: np.ndarray, approach) -> np.ndarray | None:
    """(3,) principal direction, across ``approach``, of the fingertips' motions from ``open_tips`` (F, 3) to
    ``closed_tips`` (F, 3) [m] (sign-free), or None when none moves 0.1 mm across it."""
    move = _across(np.asarray(closed_tips, np.float64) - np.asarray(open_tips, np.float64), approach)
    if len(move) == 0 or np.linalg.norm(move, axis=1).max() < 1e-4:
        return None
    return np.linalg.eigh(move.T @ move)[1][:, -1]


def opposition_axis(open_tips: np.ndarray, closed_tips: np.ndarray, approach) -> np.ndarray | None:
    """(3,) unit axis across ``approach`` along which fingertips at ``open_tips`` (F, 3) converge when they
    close to ``closed_tips`` (F, 3) [m]: the principal direction of the pairs' open gaps, each pair weighted by
    how much its gap across the approach shrinks (``Sampling.grasp_axis``), signed to point along
    :func:`tip_motion_axis`; that axis where no pair converges, None where the tips barely move across the
    approach."""
    motion = tip_motion_axis(open_tips, closed_tips, approach)
    if motion is None:
        return None
    votes = _opposition_votes(open_tips, closed_tips, approach)
    if votes is None:
        return motion
    axis = np.linalg.eigh(votes)[1][:, -1]
    if abs(axis @ motion) > 1.0 - 1e-6:  # they agree (grippers, the Barrett): the motion axis, bit for bit
        return motion
    return axis if axis @ motion >= 0 else -axis


def opposition_anisotropy(open_tips: np.ndarray, closed_tips: np.ndarray, approach) -> float:
    """How much one direction dominates the convergence of fingertips at ``open_tips`` (F, 3) closing to
    ``closed_tips`` (F, 3) [m] (:func:`opposition_axis`; ``approach`` (3,)): the ratio (unitless) of the
    largest to the second eigenvalue of the pairs' weighted gap directions across ``approach``; ``inf``
    where the pairs converge along one line (grippers, a single pair) or none converges. About 1 on a hand
    whose fingertips close toward a common centre from every side (a three-finger claw: 1.04), 10 or more
    on hands with a thumb (10-15) and the Barrett (92) (``bench/NOTES.md``, session 21)."""
    votes = _opposition_votes(open_tips, closed_tips, approach)
    if votes is None:
        return float("inf")
    w = np.linalg.eigvalsh(votes)
    return float(w[-1] / w[-2]) if w[-2] > 1e-9 * max(w[-1], 1e-30) else float("inf")


def _opposition_votes(open_tips: np.ndarray, closed_tips: np.ndarray, approach) -> np.ndarray | None:
    """(3, 3) sum over fingertip pairs that converge of shrink x u u^T (u: the pair's open gap direction across
    ``approach``, shrink: how much that gap closes [m]), or None where no pair converges."""
    po = _across(np.asarray(open_tips, np.float64), approach)
    pc = _across(np.asarray(closed_tips, np.float64), approach)
    i, j = np.triu_indices(len(po), 1)
    gap = po[i] - po[j]  # (P, 3) open gaps of the pairs
    length = np.linalg.norm(gap, axis=1)
    shrink = np.clip(length - np.linalg.norm(pc[i] - pc[j], axis=1), 0.0, None)
    keep = (shrink > 1e-4) & (length > 1e-6)
    if not keep.any():
        return None
    u = gap[keep] / length[keep, None]
    return (u * shrink[keep, None]).T @ u
