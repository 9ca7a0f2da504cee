"""DiPGrasp planning: sample starts on the object, optimise all of them in parallel, bring the hand onto the
object, test the grasps and make them hold.

    planner = Planner(Hand.load("barrett"), PlannerConfig(device="cpu"))
    grasps = planner.plan(ObjectCloud.from_file("can.obj"), num_starts=256, seed=0)

``plan`` runs the stages of ``warpgrasp.stages`` in order on batches of hypotheses (``rolls`` per start):
sampling (farthest-point start points, start poses, push-back of colliding starts), the descent on E*
(Algorithm 1 of the paper), the approach, the closing, the validity test (collisions, contacts, force closure)
and the hold stage; the best hypothesis of each start is returned. A grasp is valid when it converged (or the
stages after the descent settled), is collision free, touches the object with at least
``min_contact_links`` links and is in force closure.
"""

from __future__ import annotations

import os
import time
from dataclasses import replace

import numpy as np
import warp as wp

from .config import Optimizer, PlannerConfig
from .grasps import GraspSet
from .refine import refine, refine_arrays
from .stages import (
    HOLD_COLUMNS,
    Check,
    CheckSettings,
    Energy,
    Measure,
    ObjectData,
    PlanState,
    Sampling,
    SamplingSettings,
    Stages,
    Starts,
    energy_of,
    grasp_energies,
    settled,
)

__all__ = ["Planner", "PlannerConfig", "Optimizer", "plan_grasps"]

_BYTES_PER_START_POINT = 64  # device bytes per (start, hand point): points, normals, matches, distances
_BYTES_PER_START = 4096  # per-start buffers independent of P (poses, grads, optimiser state, boxes)
_FREE_MEMORY_SHARE = 0.5  # batches are sized to this share of the device's free memory
_FALLBACK_FREE_MEMORY = 4 << 30  # free host memory assumed where the OS does not say [bytes]


class Planner:
    """Plans grasps for one hand; reusable across objects and calls.

    Args:
        hand: a ``warpgrasp.Hand``.
        config: planner settings; ``None`` fields take the hand's presets.
        progress: optional callable ``progress(done, total)`` called after every outer iteration, with the
            number of starts done (fractional within a batch) out of all starts of the call.
    """

    def __init__(self, hand, config: PlannerConfig | None = None, progress=None):
        self.hand = hand
        self.config = (config or PlannerConfig()).for_hand(hand.name).for_fingertips(len(hand.tip_bodies))
        self.device = wp.get_device(self.config.device)
        self.progress = progress
        self.sampling = Sampling(hand, SamplingSettings.from_config(self.config))
        """The sampling stage: start points, start poses and their collision push-back."""
        self._objects = {}
        self._obstacle_planner = None

    def among_obstacles(self) -> Planner:
        """The planner that ``plan(..., obstacles=)`` runs: this one, or with ``obstacle_rolls`` rolls (kept)."""
        cfg = self.config
        if cfg.obstacle_rolls is None or cfg.obstacle_rolls == cfg.rolls:
            return self
        if self._obstacle_planner is None:
            self._obstacle_planner = Planner(self.hand, replace(cfg, rolls=cfg.obstacle_rolls, obstacle_rolls=None))
        self._obstacle_planner.progress = self.progress  # the caller's, as set now
        return self._obstacle_planner

    # ------------------------------------------------------------------ planning
    def plan(self, obj, num_starts: int = 256, seed: int = 0, mask: np.ndarray | None = None,
             obstacles=None, hypotheses: str = "best") -> GraspSet:
        """Plan from ``num_starts`` farthest-point-sampled starts (restricted to ``mask`` (N,) bool if given).

        Args:
            obj: the ``ObjectCloud`` to grasp (full, partial, or one object's masked part of a scene cloud).
            num_starts: start poses.
            seed: sampling and roll seed.
            mask: (N,) bool points of ``obj`` where starts may be placed (all if None).
            obstacles: an ``ObjectCloud`` of everything else (the rest of a scene cloud, a table): E* gets the
                obstacle barrier E_obs (``w_obstacle``, ``obstacle_d_hat``), so the descent keeps the hand's
                samples off the obstacle surface; with ``free_approach`` starts are sampled where the approach
                corridor is free of them and starts whose open hand hits them are dropped (column
                ``start_free``); the approach and closing stages stop at obstacles as at the object; a grasp
                whose hand boxes contain obstacle points or whose samples sink behind the obstacle surface, or
                whose links come within ``obstacle_clearance`` of it at the grasp or at the squeeze, is invalid
                (column ``obstacle_collision``). The contacts and force closure see ``obj`` only. Planned
                with ``obstacle_rolls`` rolls per start (``among_obstacles``).
            hypotheses: ``"best"``: each start's best roll hypothesis (valid first, then the highest epsilon,
                then the lowest E*); ``"all"``: every hypothesis, ``rolls`` rows per start in start order (column
                ``roll_hypothesis``), e.g. to see what choosing among them could gain.

        Returns:
            A GraspSet with one row per start (``"all"``: per hypothesis), valid or not, in the frame of ``obj``.
        """
        if obstacles is not None and self.among_obstacles() is not self:
            return self.among_obstacles().plan(obj, num_starts, seed, mask, obstacles, hypotheses)
        cfg, K = self.config, self.config.rolls
        if hypotheses not in ("best", "all"):
            raise ValueError(f"hypotheses must be 'best' or 'all', got {hypotheses!r}")
        if not isinstance(num_starts, (int, np.integer)) or num_starts < 1:
            raise ValueError(f"num_starts must be a positive integer, got {num_starts!r}")
        t0 = time.perf_counter()
        odata = self.object_data(obj)
        among = self._obstacle_data(obstacles)
        starts = self._sample_starts(obj, odata, num_starts, seed, mask, obstacles, among)
        if cfg.roll_refill:
            starts, _ = self.sampling.refill_rolls(odata, starts, np.deg2rad(cfg.roll_refill))
        S, timings = len(starts.start_point), {"sampling_s": time.perf_counter() - t0}
        chunk, stages = self.allocate(K * self.batch_size(S), multiple=K)
        rows = []
        for s in range(0, len(starts.wrist_pose), chunk):
            e = min(s + chunk, len(starts.wrist_pose))
            stages = stages if stages.B == e - s else self.stages(e - s)
            report = lambda f, s=s, e=e: self.progress and self.progress((s + f * (e - s)) / K, S)  # noqa: E731
            with _timed(timings, "optimisation_s", self.device):
                dropped = self.sampling.place(stages.state, stages.check, odata, starts.wrist_pose[s:e],
                                              starts.joint_positions[s:e], starts.normal[s:e], among)
                converged = stages.descent.run(odata, cfg.outer_iterations * cfg.inner_iterations, report, among)
                touching = stages.approach.run(odata, among)
                closed = stages.closing.run(odata, among)
            with _timed(timings, "collision_s", self.device):
                rows.append(stages.test(odata, converged, settled(touching, closed), dropped, among))
        cat = {k: np.concatenate([r[k] for r in rows]) for k in rows[0]}
        if hypotheses == "all":
            pick = np.arange(len(cat["valid"]))  # (S * K,) start-major
        else:
            pick = _best_hypotheses(cat["valid"], cat["eps"], cat["energy"], K)  # (S,) one row per start
        cat = {k: v[pick] for k, v in cat.items()}
        start_of = pick // K
        timings["total_s"] = time.perf_counter() - t0
        meta = {
            "hand": self.hand.name,
            "hand_urdf": str(self.hand.urdf_path),
            "hand_urdf_sha256": self.hand.urdf_sha256,
            "object": getattr(obj, "source", "arrays"),
            "object_points": int(len(obj)),
            "num_starts": int(S),
            "seed": int(seed),
            "device": str(self.device),
            "batch_size": int(chunk // K),
            "config": self.config.to_dict(),
            "timings": {k: timings[k] for k in ("sampling_s", "optimisation_s", "collision_s", "total_s")},
            "valid": int(cat["valid"].sum()),
            "hypotheses": hypotheses,
        }
        extra = {k: cat[k] for k in ("eps", "converged", "start_dropped", "contact_links", "penetration_estimate",
                                     "box_points", "self_collisions")}
        extra.update(roll_hypothesis=(pick % K).astype(np.int32), obstacle_collision=cat["obstacle_collision"],
                     start_free=starts.free[start_of],
                     **{k: cat[k] for k in HOLD_COLUMNS})
        return GraspSet(cat["wrist_pose"], self.hand.joint_names, cat["joint_positions"], cat["energy"], cat["valid"],
                        starts.start_point[start_of], meta, extra=extra)

    def refine(self, obj, wrist_pose: np.ndarray, joint_positions: np.ndarray, steps: int | None = None,
               closing: bool = True, obstacles=None) -> GraspSet:
        """Refine given grasps (G, 7) / (G, J) by the descent, approach, closing and validity test of ``plan``
        (among ``obstacles`` as there), one hypothesis per grasp; see ``warpgrasp.refine.refine``."""
        return refine(self, obj, wrist_pose, joint_positions, steps=steps, closing=closing, obstacles=obstacles)

    def refine_arrays(self, obj, wrist_pos: wp.array, wrist_quat: wp.array, joint_q: wp.array, steps: int = 10,
                      **kwargs):
        """``steps`` plain gradient steps of E* on Warp arrays (B,) vec3 / (B,) quat / (B, J), differentiable
        on a ``wp.Tape``; returns ``RefinedArrays``. See ``warpgrasp.refine.refine_arrays``."""
        return refine_arrays(self, obj, wrist_pos, wrist_quat, joint_q, steps=steps, **kwargs)

    # ------------------------------------------------------------------ energies and collisions
    def energy(self, obj, wrist_pose: np.ndarray, joint_positions: np.ndarray, obstacles=None) -> np.ndarray:
        """E* of given grasps (G, 7) / (G, J), float32 (G,), with fresh nearest-neighbour matches (and the
        obstacle barrier against the cloud ``obstacles`` when given, as in ``plan``)."""
        wrist_pose = np.asarray(wrist_pose, np.float32).reshape(-1, 7)
        q = self.hand.check_joints(np.asarray(joint_positions, np.float32).reshape(len(wrist_pose), -1))
        return grasp_energies(self.hand, self.config, self.object_data(obj), wrist_pose, q,
                              self._obstacle_data(obstacles))

    def energy_arrays(self, obj, wrist_pos: wp.array, wrist_quat: wp.array, joint_q: wp.array,
                      obstacles=None) -> wp.array:
        """E* (B,) of Warp arrays, recordable on a ``wp.Tape`` for gradients into other Warp code.

        Args:
            obj: the object.
            wrist_pos: (B,) vec3 wrist positions [m].
            wrist_quat: (B,) quat wrist orientations (x, y, z, w); normalised inside, so the gradient is
                tangent to the unit sphere.
            joint_q: (B, J) float actuated joints [rad or m].
            obstacles: an obstacle ``ObjectCloud`` (E* then has the obstacle barrier, as in ``plan``) or None.

        Returns:
            (B,) float energies. Nearest neighbours and contacts are matched at the given poses outside the
            tape (they are piecewise constant); the energy, its FK and the joint barrier are taped.
        """
        state = PlanState.allocate(self.hand, wrist_pos.shape[0], self.device, wrist_pos=wrist_pos,
                                   wrist_quat=wrist_quat, q=joint_q)
        energy, measure = self.energy_of(state)
        odata = self.object_data(obj)
        among = energy.obstacle_term(self._obstacle_data(obstacles))
        measure.match(odata)  # launched with record_tape=False: matching is not differentiated
        if among is not None:
            measure.match_obstacles(among)
        return energy.evaluate(odata, obstacles=among)

    def energy_of(self, state: PlanState) -> tuple[Energy, Measure]:
        """The ``Energy`` of ``state`` and its ``Measure`` (for E* outside a planning pass)."""
        return energy_of(self.hand, self.config, state)

    def collides(self, obstacles, wrist_pose: np.ndarray, joint_positions: np.ndarray) -> np.ndarray:
        """(G,) bool: grasps (G, 7) / (G, J) whose hand collides with the cloud ``obstacles`` (the test
        ``plan(..., obstacles=...)`` applies; used to drop scene grasps that hit the table or other objects)."""
        wrist_pose = np.asarray(wrist_pose, np.float32).reshape(-1, 7)
        if len(wrist_pose) == 0:
            return np.zeros(0, bool)
        q = self.hand.check_joints(np.asarray(joint_positions, np.float32).reshape(len(wrist_pose), -1))
        odata = self.cloud_data(obstacles)
        out = []
        chunk = max(1, self.batch_size(len(wrist_pose)) * self.config.rolls)
        for s in range(0, len(wrist_pose), chunk):
            e = min(s + chunk, len(wrist_pose))
            state = PlanState.allocate(self.hand, e - s, self.device)
            state.load(wrist_pose[s:e], q[s:e])
            energy, measure = self.energy_of(state)
            check = Check(self.hand, measure.arrays, CheckSettings.from_config(self.config), state, measure, energy)
            out.append(check.obstacle_collision(odata))
        return np.concatenate(out)

    # ------------------------------------------------------------------ start poses (the sampling stage)
    def start_poses(self, points: np.ndarray, normals: np.ndarray, seed: int = 0,
                    obj=None) -> tuple[np.ndarray, np.ndarray]:
        """Start poses (S K, 7) and open joints (S K, J) aiming the palm at ``points`` (S, 3) along ``-normals``
        from ``d_gripper``, K = ``config.rolls``; see ``Sampling.start_poses``."""
        return self.sampling.start_poses(points, normals, seed, obj=obj)

    def grasp_axis(self) -> np.ndarray | None:
        """(3,) unit axis along which the hand's fingertips oppose one another, or None; see
        ``Sampling.grasp_axis``."""
        return self.sampling.grasp_axis()

    def open_q(self) -> np.ndarray:
        """(J,) float32 the open hand inside the joint-barrier band, where starts begin [rad or m]; see
        ``Sampling.open_q`` (the approach and the pregrasp open to ``Hand.open_q`` unless ``reopen_full`` is off)."""
        return self.sampling.open_q()

    # ------------------------------------------------------------------ batches and objects
    def _sample_starts(self, obj, odata: ObjectData, num_starts: int, seed: int, mask, obstacles,
                       among: ObjectData | None) -> Starts:
        """The sampling stage's starts, chosen from more farthest-point candidates than needed: with
        ``fit_candidates`` > 1 the first ``num_starts`` that the open hand can close across
        (``Sampling.fits``), and among obstacles with ``free_approach`` also ``free_approach_candidates`` times
        as many candidates, placed (``Sampling.place``), the first whose open hand clears the obstacles at some
        roll; kept in sampling order, then the others if too few pass: a farthest-point prefix, so when the
        first ``num_starts`` pass the starts are those of a plain sample. ``Starts.free`` then also requires a
        clear roll."""
        cfg, K = self.config, self.config.rolls
        free_test = among is not None and cfg.free_approach and cfg.free_approach_candidates > 1
        factor = max(cfg.fit_candidates, cfg.free_approach_candidates if free_test else 1)
        n = len(obj.points) if mask is None else int(np.count_nonzero(mask))
        plain = self.sampling.sample(obj, odata, num_starts, seed, mask, None if among is None else obstacles)
        if factor <= 1 or n <= num_starts:
            return plain
        if not free_test:
            fit = self.sampling.roll_fits(odata, plain.wrist_pose, plain.normal[::K], plain.start_point)
            if fit.any(axis=1).all():  # every start of the plain sample fits: no candidates needed
                return replace(plain, roll_fit=fit)
        cand = self.sampling.sample(obj, odata, min(n, factor * num_starts), seed, mask,
                                    None if among is None else obstacles)
        C = len(cand.start_point)
        ok = cand.free.copy()
        if free_test:
            clear = np.zeros(C, bool)
            chunk, stages = self.allocate(K * self.batch_size(C), multiple=K)
            for s in range(0, C * K, chunk):
                e = min(s + chunk, C * K)
                stages = stages if stages.B == e - s else self.stages(e - s)
                bad = self.sampling.place(stages.state, stages.check, odata, cand.wrist_pose[s:e],
                                          cand.joint_positions[s:e], cand.normal[s:e], among)
                clear[s // K : e // K] = ~bad.reshape(-1, K).all(axis=1)
            ok &= clear
        passed, fit = ok.copy(), None
        if cfg.fit_candidates > 1:  # among the candidates that passed so far
            sel = np.flatnonzero(passed)
            fit = np.zeros((C, K), bool)
            fit[sel] = self.sampling.roll_fits(odata, cand.wrist_pose.reshape(C, K, 7)[sel].reshape(-1, 7),
                                               cand.normal[::K][sel], cand.start_point[sel])
            passed[sel] = fit[sel].any(axis=1)
        pick = np.concatenate([np.flatnonzero(passed), np.flatnonzero(~passed)])[:num_starts]
        rows = (pick[:, None] * K + np.arange(K)).reshape(-1)
        measured = fit is not None and ok[pick].all()  # (the rolls of a start that failed earlier were not tested)
        return Starts(cand.start_point[pick], cand.wrist_pose[rows], cand.joint_positions[rows], cand.normal[rows],
                      ok[pick], fit[pick] if measured else None)

    def batch_size(self, num_starts: int) -> int:
        """Starts per batch (each ``config.rolls`` hypotheses): ``max_batch`` if set, else what fits half the
        device's free memory."""
        if self.config.max_batch is not None:
            return min(num_starts, self.config.max_batch)
        per = self.config.rolls * (_BYTES_PER_START + _BYTES_PER_START_POINT * self.hand.num_points)
        fit = max(1, int(_FREE_MEMORY_SHARE * _free_memory(self.device) // per))
        return min(num_starts, fit)

    def stages(self, num: int) -> Stages:
        """The state and stages of ``num`` hypotheses on the planner's device."""
        return Stages(self.hand, self.config, num, self.device, self.open_q())

    def allocate(self, chunk: int, multiple: int = 1) -> tuple[int, Stages]:
        """Stages of ``chunk`` hypotheses (a multiple of ``multiple``), halving ``chunk`` while the device runs
        out of memory; returns the chunk that fit and its stages."""
        while True:
            try:
                return chunk, self.stages(chunk)
            except (RuntimeError, MemoryError) as exc:
                if "alloc" not in str(exc).lower() and not isinstance(exc, MemoryError):
                    raise
                if chunk <= multiple:
                    per = _BYTES_PER_START + _BYTES_PER_START_POINT * self.hand.num_points
                    raise MemoryError(f"out of memory on {self.device}: one start of hand {self.hand.name} needs "
                                      f"about {multiple * per / 2**20:.1f} MB of buffers") from None
                chunk = max(multiple, chunk // 2 // multiple * multiple)

    def object_data(self, obj) -> ObjectData:
        """The ``ObjectData`` of ``obj`` on the planner's device (the last object's is kept for the next call)."""
        key = id(obj)
        hit = self._objects.get(key)
        if hit is None or hit[0] is not obj:
            self._objects = {key: (obj, self.cloud_data(obj))}
        return self._objects[key][1]

    def _obstacle_data(self, obstacles) -> ObjectData | None:
        """The ``ObjectData`` of an obstacle cloud, None for None or an empty cloud."""
        return None if obstacles is None or len(obstacles) == 0 else self.cloud_data(obstacles)

    def cloud_data(self, cloud) -> ObjectData:
        """A fresh ``ObjectData`` of ``cloud`` (an obstacle cloud) with the config's matching radii."""
        return ObjectData(cloud, self.device, self.config.nn_max_radius, self.config.nn_exact_radius)


class _timed:
    """``with _timed(timings, key, device):`` adds the block's wall time, after a device sync, to ``timings[key]``."""

    def __init__(self, timings: dict, key: str, device):
        self.timings, self.key, self.device = timings, key, device

    def __enter__(self):
        self.t0 = time.perf_counter()

    def __exit__(self, *exc):
        wp.synchronize_device(self.device)
        self.timings[self.key] = self.timings.get(self.key, 0.0) + time.perf_counter() - self.t0


def _best_hypotheses(valid: np.ndarray, eps: np.ndarray, energy: np.ndarray, k: int) -> np.ndarray:
    """Index (S,) of the best of each start's ``k`` consecutive hypotheses: valid first, then the highest
    epsilon, then the lowest energy."""
    s = len(valid) // k
    key = np.stack([valid.reshape(s, k), eps.reshape(s, k), -energy.reshape(s, k)])
    order = np.lexsort((key[2], key[1], key[0]), axis=-1)  # ascending; the last is the best
    return np.arange(s) * k + order[:, -1]


def _free_memory(device) -> int:
    if device.is_cuda:
        return int(device.free_memory)
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return _FALLBACK_FREE_MEMORY


def plan_grasps(hand, obj, num_starts: int = 256, seed: int = 0, config: PlannerConfig | None = None,
                **overrides) -> GraspSet:
    """One-call planning: ``Planner(hand, config with overrides).plan(obj, num_starts, seed)``."""
    cfg = replace(config or PlannerConfig(), **overrides)
    return Planner(hand, cfg).plan(obj, num_starts=num_starts, seed=seed)
