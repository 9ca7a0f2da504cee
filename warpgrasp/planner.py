"""DiPGrasp planning: sample starts on the object, optimise all of them in parallel, filter by collision.

    planner = Planner(Hand.load("barrett"), PlannerConfig(device="cpu"))
    grasps = planner.plan(ObjectCloud.from_file("can.obj"), num_starts=256, seed=0)

Algorithm 1 of the paper: starts aim the palm at farthest-point-sampled surface points from ``d_gripper``
away with the hand open and a random roll; the outer loop re-matches nearest neighbours and contacts, the
inner loop takes gradient steps of E* on (R, t, q); a start stops once |dE*| < eps0. A grasp is valid when
it converged, passes the box-containment and penetration tests, has no self-collision and touches the
object with at least ``min_contact_links`` links.
"""

from __future__ import annotations

import time

import numpy as np
import warp as wp

from . import transforms as tf
from .config import Optimizer, PlannerConfig
from .engine import Batch, ObjectData, farthest_point_sample
from .grasps import GraspSet
from .hold import HOLD_COLUMNS

__all__ = ["Planner", "PlannerConfig", "Optimizer", "plan_grasps"]

_BYTES_PER_START_POINT = 64  # device bytes per (start, hand point): points, normals, matches, distances
_BYTES_PER_START = 4096
_GRAPH_ON_CPU = False  # tests set this to exercise graph capture on the CPU device  # per-start buffers independent of P (poses, grads, optimiser state, boxes)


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
        self.config = (config or PlannerConfig()).for_hand(hand.name)
        self.device = wp.get_device(self.config.device)
        self.progress = progress
        self._objects = {}

    # ------------------------------------------------------------------ public API
    def plan(self, obj, num_starts: int = 256, seed: int = 0, mask: np.ndarray | None = None, obstacles=None) -> GraspSet:
        """Plan from ``num_starts`` farthest-point-sampled starts (restricted to ``mask`` (N,) bool if given).

        Args:
            obj: the ``ObjectCloud`` to grasp (full, partial, or one object's masked part of a scene cloud).
            num_starts: start poses.
            seed: sampling and roll seed.
            mask: (N,) bool points of ``obj`` where starts may be placed (all if None).
            obstacles: an ``ObjectCloud`` of everything else (the rest of a scene cloud, a table): a grasp whose
                hand boxes contain obstacle points or whose samples sink behind the obstacle surface is invalid
                (column ``obstacle_collision``). The approach and closing stages stop at obstacles as at the
                object; the energy, the contacts and force closure see ``obj`` only.

        Returns:
            A GraspSet with one row per start (valid or not), in the frame of ``obj``.
        """
        cfg = self.config
        if not isinstance(num_starts, (int, np.integer)) or num_starts < 1:
            raise ValueError(f"num_starts must be a positive integer, got {num_starts!r}")
        t0 = time.perf_counter()
        odata = self._object_data(obj)
        obstacle_data = None if obstacles is None or len(obstacles) == 0 else ObjectData(
            obstacles, self.device, self.config.nn_max_radius, self.config.nn_exact_radius)
        if self.device.is_cuda:  # one thread block on the GPU; the same samples as the NumPy version
            idx = farthest_point_sample(obj, odata, int(num_starts), mask=mask, seed=seed)
        else:
            idx = obj.farthest_point_sample(int(num_starts), mask=mask, seed=seed)
        K = cfg.rolls
        wrist, q = self.start_poses(obj.points[idx], obj.normals[idx], seed, obj=obj)  # (S K, 7), (S K, J)
        normals = np.repeat(obj.normals[idx], K, axis=0)
        t_sample = time.perf_counter() - t0

        chunk, batch = self._allocate(K * self.batch_size(len(idx)), multiple=K)  # hypotheses per batch
        parts = []
        t_opt = t_col = 0.0
        for s in range(0, len(wrist), chunk):
            e = min(s + chunk, len(wrist))
            if batch is None or batch.B != e - s:
                batch = Batch(self.hand, cfg, e - s, self.device)
            ta = time.perf_counter()
            report = lambda f, s=s, e=e: self.progress and self.progress((s + f * (e - s)) / K, len(idx))  # noqa: E731
            dropped = self._resolve_start_collisions(batch, odata, wrist[s:e], q[s:e], normals[s:e])
            self._optimise(batch, odata, report)
            if cfg.approach_iterations:
                batch.approach(odata, cfg.approach_iterations, cfg.approach_step, self._open_q() if cfg.reopen else None,
                               obstacles=obstacle_data)
            if cfg.closing_iterations:
                batch.close(odata, cfg.closing_iterations, obstacles=obstacle_data)
            wp.synchronize_device(self.device)
            tb = time.perf_counter()
            parts.append(self._finalise(batch, odata, dropped, obstacle_data))
            wp.synchronize_device(self.device)
            t_opt += tb - ta
            t_col += time.perf_counter() - tb
        cat = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
        pick = _best_hypotheses(cat["valid"], cat["eps"], cat["energy"], K)  # (S,) one row per start
        cat = {k: v[pick] for k, v in cat.items()}
        total = time.perf_counter() - t0
        meta = {
            "hand": self.hand.name,
            "hand_urdf": str(self.hand.urdf_path),
            "hand_urdf_sha256": self.hand.urdf_sha256,
            "object": getattr(obj, "source", "arrays"),
            "object_points": int(len(obj)),
            "num_starts": int(len(idx)),
            "seed": int(seed),
            "device": str(self.device),
            "batch_size": int(chunk // K),
            "config": self.config.to_dict(),
            "timings": {"sampling_s": t_sample, "optimisation_s": t_opt, "collision_s": t_col, "total_s": total},
            "valid": int(cat["valid"].sum()),
        }
        return GraspSet(
            cat["wrist"], self.hand.joint_names, cat["q"], cat["energy"], cat["valid"], obj.points[idx], meta,
            extra={"eps": cat["eps"].astype(np.float32), "converged": cat["converged"], "start_dropped": cat["dropped"],
                   "contact_links": cat["contacts"].astype(np.int32), "penetration_estimate": cat["depth"],
                   "box_points": cat["box"].astype(np.int32), "self_collisions": cat["self"].astype(np.int32),
                   "roll_hypothesis": (pick % K).astype(np.int32), "obstacle_collision": cat["obstacle"],
                   **{k: cat[k] for k in HOLD_COLUMNS}},
        )

    def energy(self, obj, wrist_pose: np.ndarray, joint_positions: np.ndarray) -> np.ndarray:
        """E* of given grasps (G, 7) / (G, J), float32 (G,), with fresh nearest-neighbour matches."""
        wrist_pose = np.asarray(wrist_pose, np.float32).reshape(-1, 7)
        q = self.hand.check_joints(np.asarray(joint_positions, np.float32).reshape(len(wrist_pose), -1))
        batch = Batch(self.hand, self.config, len(wrist_pose), self.device)
        batch.set_state(wrist_pose, q)
        odata = self._object_data(obj)
        batch.match(odata)
        return batch.energy(odata).numpy().copy()

    def energy_arrays(self, obj, wrist_pos: wp.array, wrist_quat: wp.array, joint_q: wp.array) -> wp.array:
        """E* (B,) of Warp arrays, recordable on a ``wp.Tape`` for gradients into other Warp code.

        Args:
            obj: the object.
            wrist_pos: (B,) vec3 wrist positions [m].
            wrist_quat: (B,) quat wrist orientations (x, y, z, w); normalised inside, so the gradient is
                tangent to the unit sphere.
            joint_q: (B, J) float actuated joints [rad or m].

        Returns:
            (B,) float energies. Nearest neighbours and contacts are matched at the given poses outside the
            tape (they are piecewise constant); the energy, its FK and the joint barrier are taped.
        """
        B = wrist_pos.shape[0]
        batch = Batch(self.hand, self.config, B, self.device)
        batch.wrist_pos, batch.wrist_quat, batch.q = wrist_pos, wrist_quat, joint_q
        odata = self._object_data(obj)
        batch.match(odata)  # launched with record_tape=False: matching is not differentiated
        return batch.energy(odata)

    def start_poses(self, points: np.ndarray, normals: np.ndarray, seed: int = 0, obj=None) -> tuple[np.ndarray, np.ndarray]:
        """Start poses aiming the palm at ``points`` (S, 3) along ``-normals`` from ``d_gripper``.

        With ``config.aligned_rolls`` and the object ``obj`` given, the first roll of each start turns the hand's
        grasp axis (``grasp_axis``: the way its fingertips close towards each other) onto the object's thinnest
        direction around the point (the minor axis of its nearby points, within half the open hand's span,
        in the tangent plane), so that one hypothesis closes across the object's narrow side and the next one
        across its wide side; otherwise (and where either axis is undefined) the first roll is uniform random
        (seeded).

        Returns:
            wrist poses (S K, 7) float32 and open joints (S K, J) float32, K = ``config.rolls`` consecutive
            hypotheses per point: rolls about the approach axis evenly spaced from the first one.
        """
        hand = self.hand
        d = self.config.d_gripper if self.config.d_gripper is not None else hand.d_gripper
        rng = np.random.default_rng(seed)
        K = self.config.rolls
        base = rng.uniform(-np.pi, np.pi, len(normals))
        if self.config.aligned_rolls and obj is not None:
            base = self._aligned_rolls(obj, np.asarray(points, np.float64), np.asarray(normals, np.float64), base)
        roll = (base[:, None] + 2.0 * np.pi * np.arange(K) / K).reshape(-1)
        n = np.repeat(np.asarray(normals, np.float64), K, axis=0)
        points = np.repeat(np.asarray(points, np.float64), K, axis=0)
        R0 = tf.rotation_between(hand.approach, -n)  # (S K, 3, 3)
        Rr = tf.quat_to_matrix(tf.quat_from_axis_angle(-n, roll))
        R = Rr @ R0
        t = np.asarray(points, np.float64) + d * n - R @ hand.palm_center
        pose = np.concatenate([t, tf.matrix_to_quat(R)], 1).astype(np.float32)
        return pose, np.tile(self._open_q(), (len(n), 1))

    def grasp_axis(self) -> np.ndarray | None:
        """(3,) unit axis in the root frame, across the approach, along which the hand's fingertips close
        towards each other (the principal direction of their open-to-closed motions, sign-free), or None when
        they barely move across the approach."""
        hand = self.hand
        pose = np.array([[0.0, 0, 0, 0, 0, 0, 1]])
        X = hand.body_transforms(np.repeat(pose, 2, 0), np.stack([hand.open_q, hand.closed_q]).astype(np.float64))
        move = X[1, hand.tip_bodies, :3, 3] - X[0, hand.tip_bodies, :3, 3]  # (F, 3)
        a = np.asarray(hand.approach, np.float64)
        move = move - np.outer(move @ a, a)
        if np.linalg.norm(move, axis=1).max() < 1e-4:
            return None
        w, v = np.linalg.eigh(move.T @ move)
        return v[:, -1]

    def _aligned_rolls(self, obj, points: np.ndarray, normals: np.ndarray, fallback: np.ndarray) -> np.ndarray:
        """(S,) rolls: where the grasp axis and the object's local minor axis both exist, the roll about
        ``-normals`` (S, 3) that turns the one onto the other at ``points`` (S, 3); ``fallback`` elsewhere."""
        from scipy.spatial import cKDTree

        hand = self.hand
        axis = self.grasp_axis()
        if axis is None:
            return fallback
        pose = np.array([[0.0, 0, 0, 0, 0, 0, 1]])
        tips = hand.body_transforms(pose, hand.open_q[None].astype(np.float64))[0, hand.tip_bodies, :3, 3]
        span = float(np.linalg.norm(tips[:, None] - tips[None], axis=2).max()) if len(tips) > 1 else hand.d_gripper
        tree = cKDTree(obj.points)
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

    def _open_q(self) -> np.ndarray:
        """(J,) float32 the open hand (``Hand.open_q``) moved inside this config's joint-barrier band (locked
        joints excepted), where starts and the approach stage begin [rad or m]."""
        hand = self.hand
        lo, hi = hand.joint_lower.astype(np.float64), hand.joint_upper.astype(np.float64)
        band = np.where(hand.locked_joint, 0.0, self.config.joint_band * (hi - lo))
        return np.clip(hand.open_q, lo + band, hi - band).astype(np.float32)

    def batch_size(self, num_starts: int) -> int:
        """Starts per batch (each ``config.rolls`` hypotheses): ``max_batch`` if set, else what fits half the
        device's free memory."""
        if self.config.max_batch is not None:
            return min(num_starts, self.config.max_batch)
        per = self.config.rolls * (_BYTES_PER_START + _BYTES_PER_START_POINT * self.hand.num_points)
        free = _free_memory(self.device)
        fit = max(1, int(0.5 * free // per))
        return min(num_starts, fit)

    def refine(self, obj, wrist_pose: np.ndarray, joint_positions: np.ndarray, steps: int | None = None,
               closing: bool = True) -> GraspSet:
        """Refine given grasps (G, 7) / (G, J) by the descent, approach, closing and validity test of ``plan``,
        one hypothesis per grasp; see ``warpgrasp.refine.refine``."""
        from .refine import refine

        return refine(self, obj, wrist_pose, joint_positions, steps=steps, closing=closing)

    def refine_arrays(self, obj, wrist_pos: wp.array, wrist_quat: wp.array, joint_q: wp.array, steps: int = 10,
                      **kwargs):
        """``steps`` plain gradient steps of E* on Warp arrays (B,) vec3 / (B,) quat / (B, J), differentiable
        on a ``wp.Tape``; returns ``RefinedArrays``. See ``warpgrasp.refine.refine_arrays``."""
        from .refine import refine_arrays

        return refine_arrays(self, obj, wrist_pos, wrist_quat, joint_q, steps=steps, **kwargs)

    # ------------------------------------------------------------------ internals
    def _allocate(self, chunk: int, multiple: int = 1) -> tuple[int, Batch]:
        """A batch of ``chunk`` hypotheses (a multiple of ``multiple``), halving ``chunk`` while the device
        runs out of memory."""
        while True:
            try:
                return chunk, Batch(self.hand, self.config, chunk, self.device)
            except (RuntimeError, MemoryError) as exc:
                if "alloc" not in str(exc).lower() and not isinstance(exc, MemoryError):
                    raise
                if chunk <= multiple:
                    per = _BYTES_PER_START + _BYTES_PER_START_POINT * self.hand.num_points
                    raise MemoryError(f"out of memory on {self.device}: one start of hand {self.hand.name} needs "
                                      f"about {multiple * per / 2**20:.1f} MB of buffers") from None
                chunk = max(multiple, chunk // 2 // multiple * multiple)

    def _object_data(self, obj) -> ObjectData:
        key = id(obj)
        hit = self._objects.get(key)
        if hit is None or hit[0] is not obj:
            self._objects = {key: (obj, ObjectData(obj, self.device, self.config.nn_max_radius, self.config.nn_exact_radius))}
        return self._objects[key][1]

    def _resolve_start_collisions(self, batch: Batch, odata: ObjectData, wrist, q, normals) -> np.ndarray:
        wrist = wrist.copy()
        cfg = self.config
        for _ in range(cfg.start_pushback_tries + 1):
            batch.set_state(wrist, q)
            res = batch.collision(odata, epsilon=False)
            bad = (res["box_points"] > 0) | (res["penetrating_points"] > 0) | (res["self_pairs"] > 0)
            if not bad.any() or cfg.start_pushback <= 0:
                break
            wrist[bad, :3] += cfg.start_pushback * normals[bad]
        batch.set_state(wrist, q, active=~bad)
        return bad

    def _optimise(self, batch: Batch, odata: ObjectData, report=None):
        cfg = self.config

        def outer_iteration():
            batch.match(odata)
            for _inner in range(cfg.inner_iterations):
                batch.step(odata)

        graph = None
        for outer in range(cfg.outer_iterations):
            if graph is not None:
                wp.capture_launch(graph)
            else:
                outer_iteration()  # eager the first time: loads every module before any capture
                if cfg.cuda_graph and (self.device.is_cuda or _GRAPH_ON_CPU) and outer + 1 < cfg.outer_iterations:
                    with wp.ScopedCapture(device=self.device) as capture:
                        outer_iteration()
                    graph = capture.graph
                    continue  # the capture recorded but did not run the next iteration
            last = outer + 1 == cfg.outer_iterations
            if (outer + 1) % cfg.check_every and not last:
                continue
            done = not batch.active.numpy().any()
            if report is not None:
                report(1.0 if done else (outer + 1) / cfg.outer_iterations)
            if done:
                break

    def _finalise(self, batch: Batch, odata: ObjectData, dropped: np.ndarray, obstacles: ObjectData | None = None) -> dict:
        """Per hypothesis of the batch: the final state, its diagnostics and the validity test (against the
        object and, when given, the obstacle cloud)."""
        cfg = self.config
        res = batch.collision(odata)  # fresh matches of every start, then contacts and force closure
        energy = batch.energy(odata, batch.all_active).numpy().copy()
        collision_free = (res["box_points"] == 0) & (res["penetrating_points"] == 0) & (res["self_pairs"] == 0)
        converged = batch.converged.numpy().astype(bool)
        if cfg.approach_iterations or cfg.closing_iterations:  # or the stages after the descent settled
            converged |= batch.settled(cfg.approach_iterations > 0, cfg.closing_iterations > 0)
        converged &= ~dropped
        valid = converged & collision_free & (res["contact_links"] >= cfg.min_contact_links)
        if cfg.require_force_closure:
            valid &= res["eps"] > cfg.min_epsilon
        wrist, q = batch.get_state()
        hold = self._hold(batch, odata, valid)
        if cfg.hold and cfg.require_opposition:
            valid &= hold["opposed"]
        if cfg.hold and cfg.min_resist_margin > 0:
            valid &= hold["resist_margin"] >= cfg.min_resist_margin
        blocked = np.zeros(batch.B, bool)
        if obstacles is not None:  # last: it re-matches the batch against the obstacles
            blocked = self._obstacle_hits(batch, obstacles)
            valid &= ~blocked
        return {"wrist": wrist, "q": q, "energy": energy, "valid": valid, "converged": converged, "dropped": dropped,
                "obstacle": blocked, **hold,
                "collision_free": collision_free, "contacts": res["contact_links"], "depth": res["depth"], "box": res["box_points"],
                "self": res["self_pairs"], "eps": res["eps"]}


    def _hold(self, batch: Batch, odata: ObjectData, valid: np.ndarray) -> dict:
        """The hold stage (``warpgrasp.hold``) on the hypotheses ``valid`` (B,) bool: pregrasp, squeeze and
        resistance columns (the grasp's own joints and zeros elsewhere, or everywhere without ``config.hold``)."""
        cfg, hand = self.config, self.hand
        wrist, q = batch.get_state()
        B, J = q.shape
        out = {"pregrasp_pose": wrist.copy(), "pregrasp_joints": q.copy(), "squeeze_torque": np.zeros((B, J), np.float32),
               "resist_margin": np.zeros(B, np.float32), "squeeze_imbalance": np.zeros(B, np.float32),
               "squeeze_friction": np.zeros(B, np.float32),
               "opposed": np.zeros(B, bool)}
        if cfg.hold and valid.any():
            active = wp.array(valid.astype(np.int32), dtype=int, device=self.device)
            forces = batch.hold_stage.forces(odata, active)  # contacts of the collision test just run
            pre_pose, pre_q = batch.hold_stage.pregrasp(odata, active, self._open_q())
            forces.update(pregrasp_pose=pre_pose, pregrasp_joints=pre_q)
            out.update({k: np.where(valid.reshape((B,) + (1,) * (v.ndim - 1)), v, out[k]) for k, v in forces.items()})
        out["squeeze_joints"] = np.clip(q + out["squeeze_torque"] / cfg.squeeze_stiffness, hand.joint_lower,
                                        hand.joint_upper).astype(np.float32)
        return out

    def _obstacle_hits(self, batch: Batch, obstacles: ObjectData) -> np.ndarray:
        """(B,) bool: the batch's hands contain obstacle points or sink behind the obstacle surface."""
        res = batch.collision(obstacles, epsilon=False)
        return (res["box_points"] > 0) | (res["penetrating_points"] > 0)

    def collides(self, obstacles, wrist_pose: np.ndarray, joint_positions: np.ndarray) -> np.ndarray:
        """(G,) bool: grasps (G, 7) / (G, J) whose hand collides with the cloud ``obstacles`` (the test
        ``plan(..., obstacles=...)`` applies; used to drop scene grasps that hit the table or other objects)."""
        wrist_pose = np.asarray(wrist_pose, np.float32).reshape(-1, 7)
        if len(wrist_pose) == 0:
            return np.zeros(0, bool)
        q = self.hand.check_joints(np.asarray(joint_positions, np.float32).reshape(len(wrist_pose), -1))
        odata = ObjectData(obstacles, self.device, self.config.nn_max_radius, self.config.nn_exact_radius)
        out = []
        chunk = max(1, self.batch_size(len(wrist_pose)) * self.config.rolls)
        for s in range(0, len(wrist_pose), chunk):
            e = min(s + chunk, len(wrist_pose))
            batch = Batch(self.hand, self.config, e - s, self.device)
            batch.set_state(wrist_pose[s:e], q[s:e])
            out.append(self._obstacle_hits(batch, odata))
        return np.concatenate(out)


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
        import os

        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 4 << 30


def plan_grasps(hand, obj, num_starts: int = 256, seed: int = 0, config: PlannerConfig | None = None, **overrides) -> GraspSet:
    """One-call planning: ``Planner(hand, config with overrides).plan(obj, num_starts, seed)``."""
    from dataclasses import replace

    cfg = replace(config or PlannerConfig(), **overrides)
    return Planner(hand, cfg).plan(obj, num_starts=num_starts, seed=seed)
