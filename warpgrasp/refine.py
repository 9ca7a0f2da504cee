"""Pose refinement (DiPGrasp Sec. V-C): descend E* from given grasps instead of sampled starts.

    planner = Planner(Hand.load("barrett"), PlannerConfig(device="cpu"))
    refined = planner.refine(obj, coarse_pose, coarse_q, steps=10)          # NumPy in, GraspSet out
    out = planner.refine_arrays(obj, pos, quat, q, steps=3)                  # Warp arrays, on a wp.Tape

``refine`` runs the stages of ``Planner.plan`` (``warpgrasp.stages``) from the given grasps instead of sampled
starts: the descent (the configured optimiser, step bounds and convergence test, nearest neighbours re-matched
every ``inner_iterations`` steps), then the approach and closing stages, the validity test and the hold stage,
one hypothesis per grasp (no rolls), in chunks.

``refine_arrays`` unrolls ``steps`` plain gradient steps on Warp arrays so that the refined grasp is a
differentiable function of the initial pose, the joints and the object points. A step's adjoint needs the
Hessian of E*, which a ``wp.Tape`` cannot give by double backward; each step is recorded as one custom
function (``Tape.record_func``) whose backward takes the Hessian-vector product from a central difference of
two tape gradients (see ``_Unroll``). Matches are piecewise constant and are held fixed between re-matches.
"""

from __future__ import annotations

import contextlib
import copy
import time
from dataclasses import dataclass

import numpy as np
import warp as wp
from scipy.spatial import cKDTree
from warp._src.context import runtime

from . import transforms as tf
from .grasps import GraspSet
from .kernels import refine as kr
from .kernels.optim import JointLimits
from .stages import ObjectData, PlanState, settled

__all__ = ["refine", "refine_arrays", "energy_arrays", "RefinedArrays"]


# ---------------------------------------------------------------------------------------------- NumPy API
def refine(planner, obj, wrist_pose: np.ndarray, joint_positions: np.ndarray, steps: int | None = None,
           closing: bool = True, obstacles=None) -> GraspSet:
    """Refine given grasps by the planner's descent on E*, then (``closing``) its approach and closing stages.

    Args:
        planner: a ``warpgrasp.Planner`` (its config sets the energy, optimiser, stages and validity test).
        obj: the ``ObjectCloud``, in the frame of the grasps.
        wrist_pose: (G, 7) wrist positions [m] and quaternions (x, y, z, w), normalised here.
        joint_positions: (G, J) joints [rad or m]; values outside the limits are clipped onto them.
        steps: gradient steps; None = ``outer_iterations * inner_iterations`` (as ``plan``); 0 = no descent.
        closing: run the approach stage and the closing stage after the descent (when the config has them).
        obstacles: an ``ObjectCloud`` of everything else (a table, neighbours), used as by ``plan``: the
            energy's obstacle barrier, the approach and closing stop at it, column ``obstacle_collision``.

    Returns:
        A GraspSet with one row per input grasp and the columns of ``plan`` (``start_point`` is the object
        point nearest each initial palm centre), plus ``energy_initial`` (G,) E* of the input grasps
        (``obstacle_collision`` only with obstacles).
    """
    cfg = planner.config
    steps = cfg.outer_iterations * cfg.inner_iterations if steps is None else steps
    if not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ValueError(f"steps must be a non-negative integer, got {steps!r}")
    wrist, q = _check_grasps(planner.hand, wrist_pose, joint_positions)
    t0 = time.perf_counter()
    odata = planner.object_data(obj)
    among = None if obstacles is None or len(obstacles) == 0 else planner.cloud_data(obstacles)
    G = len(wrist)
    # as many hypotheses per batch as plan's batches hold (batch_size counts starts of `rolls` hypotheses)
    chunk, stages = planner.allocate(min(G, planner.batch_size(G) * cfg.rolls))
    rows, e0 = [], []
    for s in range(0, G, chunk):
        e = min(s + chunk, G)
        stages = stages if stages.B == e - s else planner.stages(e - s)
        stages.state.load(wrist[s:e], q[s:e])
        stages.measure.match(odata)
        if stages.energy.obstacle_term(among) is not None:
            stages.measure.match_obstacles(among)
        e0.append(stages.energy.evaluate(odata, obstacles=among).numpy().copy())
        converged = stages.descent.run(odata, int(steps), obstacles=among)
        touching = stages.approach.run(odata, among) if closing else None
        closed = stages.closing.run(odata, among) if closing else None
        rows.append(stages.test(odata, converged, settled(touching, closed), np.zeros(e - s, bool), among))
        if planner.progress is not None:
            planner.progress(e, G)
    cat = {k: np.concatenate([r[k] for r in rows]) for k in rows[0]}
    meta = {
        "hand": planner.hand.name, "hand_urdf": str(planner.hand.urdf_path),
        "hand_urdf_sha256": planner.hand.urdf_sha256, "object": getattr(obj, "source", "arrays"),
        "object_points": int(len(obj)), "num_starts": G, "refine_steps": int(steps), "closing": bool(closing),
        "device": str(planner.device), "batch_size": int(chunk), "config": cfg.to_dict(),
        "timings": {"total_s": time.perf_counter() - t0}, "valid": int(cat["valid"].sum()),
    }
    extra = {k: cat[k] for k in ("eps", "converged", "contact_links", "penetration_estimate", "box_points",
                                 "self_collisions")}
    extra["energy_initial"] = np.concatenate(e0).astype(np.float32)
    if among is not None:
        extra["obstacle_collision"] = cat["obstacle_collision"]
    return GraspSet(cat["wrist_pose"], planner.hand.joint_names, cat["joint_positions"], cat["energy"], cat["valid"],
                    _aim_points(planner.hand, obj, wrist), meta, extra=extra)


def _check_grasps(hand, wrist_pose, joint_positions) -> tuple[np.ndarray, np.ndarray]:
    """(G, 7) float32 poses with unit quaternions and (G, J) joints clipped onto the limits; ValueError on
    wrong shapes, NaN/inf or zero quaternions."""
    wrist = np.asarray(wrist_pose, np.float32)
    if wrist.ndim != 2 or wrist.shape[1] != 7 or len(wrist) == 0:
        raise ValueError(f"wrist_pose must have shape (G, 7) with G >= 1, got {wrist.shape}")
    if not np.isfinite(wrist).all():
        raise ValueError("wrist_pose contains NaN or inf")
    norm = np.linalg.norm(wrist[:, 3:], axis=1, keepdims=True)
    if (norm < 1e-6).any():
        raise ValueError(f"wrist_pose rows {np.flatnonzero(norm[:, 0] < 1e-6)[:5].tolist()} have a zero quaternion")
    q = hand.check_joints(joint_positions)
    if len(q) != len(wrist):
        raise ValueError(f"joint_positions has {len(q)} rows, wrist_pose {len(wrist)}")
    wrist = np.concatenate([wrist[:, :3], wrist[:, 3:] / norm], 1)
    return np.ascontiguousarray(wrist), np.clip(q, hand.joint_lower, hand.joint_upper).astype(np.float32)


def _aim_points(hand, obj, wrist: np.ndarray) -> np.ndarray:
    """(G, 3) object point nearest each wrist pose's palm centre [m]."""
    palm = wrist[:, :3] + tf.quat_to_matrix(wrist[:, 3:].astype(np.float64)) @ hand.palm_center
    _, idx = cKDTree(obj.points).query(palm)
    return obj.points[idx].astype(np.float32)


# ---------------------------------------------------------------------------------------------- Warp API
@dataclass
class RefinedArrays:
    """The refined grasps of ``refine_arrays``: fresh arrays on the planner's device with requires_grad (the
    input arrays themselves after 0 steps).

    Attributes:
        wrist_pos: (B,) vec3 wrist positions [m].
        wrist_quat: (B,) quat unit wrist orientations (x, y, z, w).
        joint_q: (B, J) float joints [rad or m].
        energy: (B,) float E* of the refined grasps, matched afresh at them (recorded on the tape).
    """

    wrist_pos: wp.array
    wrist_quat: wp.array
    joint_q: wp.array
    energy: wp.array


def refine_arrays(planner, obj, wrist_pos: wp.array, wrist_quat: wp.array, joint_q: wp.array, steps: int = 10,
                  obj_points: wp.array | None = None, obj_normals: wp.array | None = None,
                  rematch_every: int | None = None, fd_step: float = 1e-3) -> RefinedArrays:
    """``steps`` plain gradient steps of E* on Warp arrays, recordable on an enclosing ``wp.Tape``.

    Step k: t += b(-a_t g_t), R <- rot(b(-a_r g_w)) R, q <- clip(q + b(-a_q g_q), limits), with
    a = (lr_t, lr_r, lr_q) decay^k of the config, b(v) = v / sqrt(1 + |v|^2 / m^2) a smooth bound by the
    config's ``max_step_*`` (v itself for small steps; not a clip) and rot(w) = normalize((w / 2, 1)), the
    exponential map to second order. Plain gradient descent: no momentum or Adam whatever ``optimizer``
    says, and no convergence test, so the unroll is one smooth map between re-matches. Nearest neighbours
    and the 4 contacts are re-matched every ``rematch_every`` steps outside the tape and are constant in
    between.

    Gradients reach ``wrist_pos``, ``wrist_quat``, ``joint_q``, ``obj_points`` and ``obj_normals`` (those
    with ``requires_grad``) when ``tape.backward`` runs. Each step's adjoint v -> v - a H v takes H v from
    the central difference (g(x + s v') - g(x - s v')) / 2s of two tape gradients, s |v'| = ``fd_step``.

    Args:
        planner: a ``warpgrasp.Planner``.
        obj: the ``ObjectCloud`` (its hash grid, voxel seeds and centre are used).
        wrist_pos: (B,) vec3 wrist positions [m], on the planner's device.
        wrist_quat: (B,) quat wrist orientations (x, y, z, w), any norm (normalised inside).
        joint_q: (B, J) float32 joints [rad or m].
        steps: gradient steps (>= 0).
        obj_points, obj_normals: optional (N,) vec3 arrays that replace the cloud's points and unit normals in
            the energy (same N); matches are found in them with the cloud's voxel seeds, so they should stay
            within a few mm of the cloud (to move the whole object rigidly, move the hand instead). The force
            closure torque is taken about the cloud's centre, held constant.
        rematch_every: steps between re-matches; None = ``config.inner_iterations``.
        fd_step: length of the Hessian probe in state units (m, rad) (1e-3: the float32 gradients' rounding
            over the probe stays below the curvature error for the bundled hands; see tests/test_refine.py).

    Returns:
        RefinedArrays with the refined state and its E*.
    """
    cfg = planner.config
    B, J = _check_arrays(planner, wrist_pos, wrist_quat, joint_q)
    if not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ValueError(f"steps must be a non-negative integer, got {steps!r}")
    rematch = cfg.inner_iterations if rematch_every is None else int(rematch_every)
    if rematch < 1 or not fd_step > 0:
        raise ValueError(f"rematch_every must be >= 1 and fd_step > 0, got {rematch_every!r}, {fd_step!r}")
    odata = planner.object_data(obj)
    adj_view = _object_view(odata, obj_points, obj_normals)
    with _suspended_tape() as tape:
        fwd_view = _object_view(odata, _no_grad(obj_points), _no_grad(obj_normals))
        unroll = _Unroll(planner, B, J, fwd_view, adj_view, rematch, float(fd_step))
        state = unroll.forward((wrist_pos, wrist_quat, joint_q), int(steps), tape)
    energy = _energy(planner, adj_view, *state, B)
    return RefinedArrays(*state, energy)


def energy_arrays(planner, obj, wrist_pos: wp.array, wrist_quat: wp.array, joint_q: wp.array,
                  obj_points: wp.array | None = None, obj_normals: wp.array | None = None) -> wp.array:
    """E* (B,) of Warp arrays, like ``Planner.energy_arrays``, with optional differentiable object points and
    normals (N,) vec3 (see ``refine_arrays``); recordable on a ``wp.Tape``."""
    B, _ = _check_arrays(planner, wrist_pos, wrist_quat, joint_q)
    return _energy(planner, _object_view(planner.object_data(obj), obj_points, obj_normals), wrist_pos, wrist_quat,
                   joint_q, B)


def _energy(planner, view, pos, quat, q, B) -> wp.array:
    state = PlanState.allocate(planner.hand, B, planner.device, wrist_pos=pos, wrist_quat=quat, q=q)
    energy, measure = planner.energy_of(state)
    measure.match(view)  # not taped: matches are piecewise constant
    return energy.evaluate(view)


class _Unroll:
    """The k-step unroll: per step the state x_k, its gradient g_k and the matches in force.

    Backward of step k (x_{k+1} = U(x_k, g(x_k))), given v = dL/dx_{k+1}:
    the adjoint of ``refine_update_kernel`` gives U_x^T v and a = U_g^T v; then, as g = grad_theta E(x (+) theta)
    at theta = 0 with (+) the step's own retraction (t + theta_t, exp(theta_w) R, q + theta_q),
    g_x^T a = grad_x [d/ds E(x (+) s a)] = d/ds grad_x E(x (+) s a), by the central difference over s = +-h/|a|
    of two tape gradients (each taken at the shifted state, with the energy's adjoint seeded +-1/2s). The
    same two passes give g_P^T a for the object points and normals.
    """

    def __init__(self, planner, B, J, fwd_view, adj_view, rematch, fd_step):
        cfg = planner.config
        self.planner, self.B, self.J, self.h = planner, B, J, fd_step
        self.fwd_view, self.adj_view, self.rematch = fwd_view, adj_view, rematch
        self.state = PlanState.allocate(planner.hand, B, planner.device)
        self.energy, self.measure = planner.energy_of(self.state)
        self.arrays = self.measure.arrays
        self.lr = np.array([cfg.lr_t, cfg.lr_r, cfg.lr_q], np.float64)
        self.decay = cfg.decay
        self.bound = wp.vec3(cfg.max_step_t, cfg.max_step_r, cfg.max_step_q)
        self.ones = wp.ones(B, dtype=float, device=planner.device)
        self.seed = wp.zeros(B, dtype=float, device=planner.device)
        self.states, self.grads, self.matches = [], [], []

    def _new_state(self):
        d = self.planner.device
        return (wp.zeros(self.B, dtype=wp.vec3, device=d, requires_grad=True),
                wp.zeros(self.B, dtype=wp.quat, device=d, requires_grad=True),
                wp.zeros((self.B, self.J), dtype=float, device=d, requires_grad=True))

    def _lr(self, k: int) -> wp.vec3:
        return wp.vec3(*(self.lr * self.decay**k).astype(np.float32))

    def _tape_gradient(self, view, seed):
        """Backward of E* at the unroll's state into its state gradients (zeroed first)."""
        b = self.state
        for a in (b.wrist_pos, b.wrist_quat, b.wrist_dw, b.q, b.body_X):
            a.grad.zero_()
        inner = wp.Tape()
        with inner:
            self.energy.evaluate(view, b.all_active)
        inner.backward(grads={b.energy: seed})

    def forward(self, x0, steps: int, tape):
        b, m, ha, d = self.state, self.measure, self.arrays, self.planner.device
        x = x0
        for k in range(steps):
            wp.launch(kr.load_state_kernel, self.B, inputs=list(x),
                      outputs=[b.wrist_pos, b.wrist_quat, b.wrist_dw, b.q], device=d)
            if k % self.rematch == 0:
                m.match(self.fwd_view, b.all_active)
                if tape is not None:
                    self.matches.append((wp.clone(m.nn_index), wp.clone(m.contacts)))
            self._tape_gradient(self.fwd_view, self.ones)
            g = (b.wrist_pos.grad, b.wrist_dw.grad, b.q.grad)
            if tape is not None:
                g = tuple(wp.clone(a) for a in g)
            nxt = self._new_state()
            wp.launch(kr.refine_update_kernel, self.B, inputs=[*x, *g, self._lr(k), self.bound, ha.limits],
                      outputs=list(nxt), device=d)
            if tape is not None:
                self.states.append(x)
                self.grads.append(g)
                tape.record_func(backward=lambda k=k: self._backward(k),
                                 arrays=[a for a in (*x, *nxt) if a.grad is not None])
            x = nxt
        if tape is not None and steps:
            self.states.append(x)
        return x

    def _backward(self, k: int):
        b, m, ha, d, B, J = self.state, self.measure, self.arrays, self.planner.device, self.B, self.J
        x, nxt, g = self.states[k], self.states[k + 1], self.grads[k]
        with _suspended_tape():
            adj_g = (wp.zeros(B, dtype=wp.vec3, device=d), wp.zeros(B, dtype=wp.vec3, device=d),
                     wp.zeros((B, J), dtype=float, device=d))
            wp.launch(kr.refine_update_kernel, B, inputs=[*x, *g, self._lr(k), self.bound, ha.limits],
                      outputs=list(nxt), adj_inputs=[*(a.grad for a in x), *adj_g, wp.vec3(), wp.vec3(), JointLimits()],
                      adj_outputs=[a.grad for a in nxt], adjoint=True, device=d)
            nn, contacts = self.matches[k // self.rematch]
            wp.copy(m.nn_index, nn)
            wp.copy(m.contacts, contacts)
            acc = self._new_state()  # sum of both sides' state gradients
            for sign in (1.0, -1.0):
                wp.launch(kr.fd_offset_kernel, B, inputs=[*x, *adj_g, self.h, sign],
                          outputs=[b.wrist_pos, b.wrist_quat, b.wrist_dw, b.q, self.seed], device=d)
                self._tape_gradient(self.adj_view, self.seed)
                wp.launch(kr.add_state_kernel, B, inputs=[b.wrist_pos.grad, b.wrist_quat.grad, b.q.grad],
                          outputs=list(acc), device=d)
            if any(a.grad is not None for a in x):  # a user array without requires_grad gets a throwaway buffer
                spare = self._new_state()
                out = [a.grad if a.grad is not None else s for a, s in zip(x, spare, strict=True)]
                wp.launch(kr.add_state_kernel, B, inputs=list(acc), outputs=out, device=d)


# ---------------------------------------------------------------------------------------------- helpers
@contextlib.contextmanager
def _suspended_tape():
    """Pause the active ``wp.Tape`` (yielding it, or None) so launches run unrecorded and inner tapes can be
    entered; the idiom of ``warp.fem.linalg.array_axpy``."""
    tape, runtime.tape = runtime.tape, None
    try:
        yield tape
    finally:
        runtime.tape = tape


def _no_grad(a: wp.array | None) -> wp.array | None:
    """A gradient-free copy of ``a`` (values only), or None."""
    if a is None:
        return None
    out = wp.empty(a.shape, dtype=a.dtype, device=a.device)
    wp.launch(kr.copy_vec3_kernel, a.shape[0], inputs=[a], outputs=[out], device=a.device)
    return out


def _object_view(odata: ObjectData, points: wp.array | None, normals: wp.array | None) -> ObjectData:
    """``odata`` with its points and/or normals replaced by (N,) vec3 arrays (hash grid rebuilt on new points)."""
    if points is None and normals is None:
        return odata
    view = copy.copy(odata)
    for name, a in (("obj_points", points), ("obj_normals", normals)):
        if a is None:
            continue
        if a.dtype != wp.vec3 or a.ndim != 1 or a.shape[0] != odata.num_points:
            raise ValueError(f"{name} must be a ({odata.num_points},) vec3 array, got shape {a.shape} of {a.dtype}")
        if a.device != odata.device:
            raise ValueError(f"{name} is on {a.device}, the planner on {odata.device}")
        if not np.isfinite(a.numpy()).all():
            raise ValueError(f"{name} contains NaN or inf")
    if normals is not None:
        view.normals = normals
    if points is not None:
        view.points = points
        view.grid = wp.HashGrid(128, 128, 128, device=odata.device)
        view.grid.build(points, odata.grid_cell)
        view.nn_grid = wp.HashGrid(128, 128, 128, device=odata.device)
        view.nn_grid.build(points, odata.nn_cell)
    return view


def _check_arrays(planner, pos, quat, q) -> tuple[int, int]:
    """(B, J) of wrist/joint Warp arrays; ValueError on wrong types, shapes, devices or NaN/inf values."""
    J = len(planner.hand.joint_names)
    for name, a, dtype in (("wrist_pos", pos, wp.vec3), ("wrist_quat", quat, wp.quat), ("joint_q", q, wp.float32)):
        if not isinstance(a, wp.array) or a.dtype != dtype:
            raise ValueError(f"{name} must be a wp.array of {dtype.__name__}, got {type(a).__name__}"
                             f"{'' if not isinstance(a, wp.array) else ' of ' + str(a.dtype.__name__)}")
        if a.device != planner.device:
            raise ValueError(f"{name} is on {a.device}, the planner on {planner.device}")
    B = pos.shape[0]
    if pos.ndim != 1 or quat.shape != (B,) or q.shape != (B, J) or B == 0:
        raise ValueError(f"expected wrist_pos (B,), wrist_quat (B,), joint_q (B, {J}) with B >= 1; got {pos.shape}, "
                         f"{quat.shape}, {q.shape}")
    for name, a in (("wrist_pos", pos), ("wrist_quat", quat), ("joint_q", q)):
        if not np.isfinite(a.numpy()).all():
            raise ValueError(f"{name} contains NaN or inf")
    if (np.linalg.norm(quat.numpy(), axis=1) < 1e-6).any():
        raise ValueError("wrist_quat has a zero quaternion")
    return B, J
