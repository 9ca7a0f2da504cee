"""Stepping of one Newton model of validation worlds (used by :mod:`warpgrasp.sim`).

A :class:`WorldBatch` owns the replicated model, the MuJoCo solver, two states and the per-world drive
tables. :meth:`WorldBatch.simulate` loads new worlds into it (the model and solver are reused from batch
to batch), runs the shared timeline and reads the object pose relative to the hand at every phase check:
the first check ("close") against the planned pose, every later one against the pose the closed hand holds.
On CUDA two steps (state 0 -> 1 -> 0) are captured in one graph and replayed.
"""

from __future__ import annotations

import gc
from dataclasses import dataclass

import numpy as np
import warp as wp
from scipy.spatial.transform import Rotation

from ..kernels import validation as kv
from .config import Backend, Protocol
from .tile import finalized_model

__all__ = ["WorldBatch", "Timeline", "make_timeline"]


def _group_colors(node_colors, color_count: int, return_wp_array: bool = False, device="cpu"):
    """``wp.utils.graph_coloring_get_groups`` in NumPy: the node ids of each colour, in node order."""
    colors = node_colors.numpy()
    groups = tuple(np.flatnonzero(colors == c).astype(np.int32) for c in range(int(color_count)))
    return tuple(wp.array(g, dtype=wp.int32, device=device) for g in groups) if return_wp_array else groups


def _numpy_color_groups_without_cpu():
    """Warp builds without the CPU backend (GPU-only wheels) cannot launch the two CPU kernels with which
    ``wp.utils.graph_coloring_get_groups`` groups the colouring Newton's MuJoCo solver makes of the collision
    shapes of a model with many of them (an object of many convex parts); there that function becomes the same
    grouping in NumPy. Nothing changes where the CPU backend is available."""
    if not wp.is_cpu_available() and wp.utils.graph_coloring_get_groups is not _group_colors:
        wp.utils.graph_coloring_get_groups = _group_colors


@dataclass
class Timeline:
    """Segments shared by all worlds, and the phase checks at segment ends (steps are even)."""

    seg_end: np.ndarray  # (K,) int32
    seg_q: np.ndarray  # (K, 2) float32 finger blend: 0 = pregrasp, 1 = grasp, 2 = squeeze
    seg_lift: np.ndarray  # (K, 2) float32 lift fraction
    seg_force: np.ndarray  # (K,) int32 force column or -1
    seg_support: np.ndarray  # (K, 2) float32 strength of the object's support (1 = full, 0 = none)
    checks: list  # (step, phase name, max translation [m], max rotation [deg])
    seg_stairs: np.ndarray = None  # (K,) int32 finger targets in this many stairs, 0 = a smooth ramp
    from_initial: bool = False  # every check measures from the planned pose (else later ones from the closed grasp)

    def __post_init__(self):
        if self.seg_stairs is None:
            self.seg_stairs = np.zeros(len(self.seg_end), np.int32)


def _steps(duration: float, dt: float) -> int:
    n = int(round(duration / dt))
    return max(2, n + (n % 2))


def make_timeline(cfg, planned: bool = False, on_table: bool = False) -> Timeline:
    """Segments and checks of ``cfg.protocol`` (a :class:`~warpgrasp.sim.validator.ValidationConfig`).

    Force columns: protocol ``paper`` 0 = gravity, 1 = re-directed gravity; ``six-direction`` and
    ``dexgraspbench`` 0 = the world's test force. Finger blend 0 = pregrasp, 1 = grasp, 2 = squeeze: with
    ``planned`` targets the closing passes through the grasp (0 -> 2), with uniform ones it goes straight from
    the pregrasp to the squeeze (0 -> 1, the validator then loads the squeeze as the grasp table too). The
    object's support (``support_frequency``) is on while the fingers close and fades out over the settle
    segment. ``dexgraspbench`` closes in two segments (pregrasp -> grasp, grasp -> squeeze, each half of
    ``close_duration``, in ``target_stairs`` stairs), has no settle and no support, and measures every check
    from the object's pose before closing. A force segment carries ``force_checks`` checks. ``on_table``
    (protocol ``paper`` in a scene with a table, :mod:`warpgrasp.sim.surroundings`): gravity (column 0) acts
    from the start and there is no support spring; the table carries the object until the lift.
    """
    if on_table and cfg.protocol is not Protocol.PAPER:
        raise ValueError(f"validation on a table runs protocol 'paper' only, got {cfg.protocol.value!r}")
    segs = []  # (steps, q0, q1, lift0, lift1, force, support0, support1, check, stairs)
    close = (cfg.close_max_translation, cfg.close_max_rotation)
    on = 1.0 if cfg.support_frequency > 0 else 0.0
    full = 2 if planned else 1
    stairs = int(cfg.target_stairs)
    if cfg.protocol is Protocol.DEXGRASPBENCH:
        half = 0.5 * cfg.close_duration
        segs.append((_steps(half, cfg.dt), 0, 1, 0, 0, -1, 0, 0, None, stairs))
        segs.append((_steps(half, cfg.dt), 1, full, 0, 0, -1, 0, 0, ("close", *close), stairs))
    elif on_table:
        segs.append((_steps(cfg.close_duration, cfg.dt), 0, full, 0, 0, 0, 0, 0, None, stairs))
        segs.append((_steps(cfg.settle_duration, cfg.dt), full, full, 0, 0, 0, 0, 0, ("close", *close), 0))
    else:
        segs.append((_steps(cfg.close_duration, cfg.dt), 0, full, 0, 0, -1, on, on, None, stairs))
        segs.append((_steps(cfg.settle_duration, cfg.dt), full, full, 0, 0, -1, on, 0, ("close", *close), 0))
    if cfg.protocol is Protocol.PAPER:
        lim = (cfg.max_translation, cfg.max_rotation)
        segs.append((_steps(cfg.lift_duration, cfg.dt), full, full, 0, 1, 0, 0, 0, ("lift", *lim), 0))
        segs.append((_steps(cfg.hold_duration, cfg.dt), full, full, 1, 1, 0, 0, 0, ("hold", *lim), 0))
        segs.append((_steps(cfg.shake_duration, cfg.dt), full, full, 1, 1, 1, 0, 0, ("shake", *lim), 0))
    else:
        lim = (cfg.force_max_translation, cfg.force_max_rotation)
        part = cfg.force_duration / cfg.force_checks
        for _ in range(cfg.force_checks):
            segs.append((_steps(part, cfg.dt), full, full, 0, 0, 0, 0, 0, ("force", *lim), 0))
    ends = np.cumsum([s[0] for s in segs]).astype(np.int32)
    checks = [(int(e), *s[8]) for e, s in zip(ends, segs, strict=True) if s[8] is not None]
    return Timeline(ends, np.array([s[1:3] for s in segs], np.float32), np.array([s[3:5] for s in segs], np.float32),
                    np.array([s[5] for s in segs], np.int32), np.array([s[6:8] for s in segs], np.float32), checks,
                    np.array([s[9] for s in segs], np.int32), cfg.protocol is Protocol.DEXGRASPBENCH)


def _relative(root_q: np.ndarray, obj_q: np.ndarray):
    """Pose of the object in the hand root frame from (W, 7) body poses (position, quaternion x y z w)."""
    r_root = Rotation.from_quat(root_q[:, 3:7])
    r_obj = Rotation.from_quat(obj_q[:, 3:7])
    return r_root.inv().apply(obj_q[:, :3] - root_q[:, :3]), r_root.inv() * r_obj


def _capacity_bits(solver) -> int:
    """The overflow bits of capacities that ``nconmax`` and ``njmax`` size: constraint rows (and the sparse
    Jacobian's non-zeros sized from them), contacts of the broad and narrow phase and of Newton's conversion.
    The others (solver or line-search iteration limits, CCD and EPA buffers) say nothing a larger capacity
    changes."""
    t, b = solver._mujoco_warp.OverflowType, type(solver).OverflowBits  # the solver's MuJoCo Warp module
    return int(t.NEFC | t.NJMAX_NNZ | t.BROADPHASE | t.NARROWPHASE) | int(b.SOLVER_NCONMAX) | int(b.CONTACT_PIPELINE)


class WorldBatch:
    """``world_count`` validation worlds in one Newton model on one device.

    Args:
        builder: one-world ``newton.ModelBuilder`` from :func:`warpgrasp.sim.scene.build_template`.
        layout: its :class:`~warpgrasp.sim.scene.SceneLayout`.
        cfg: the :class:`~warpgrasp.sim.validator.ValidationConfig`.
        timeline: the protocol's segments and checks.
        world_count: worlds in the model.
        device: a ``warp.context.Device``.
        backend: :class:`~warpgrasp.sim.validator.Backend` (``MUJOCO_CPU`` needs ``world_count == 1``).
        tiler: a :class:`~warpgrasp.sim.tile.ModelTiler` of ``builder`` on ``device``; when it is ``ok`` the
            model is tiled from it instead of replicated and finalized (the same model, see
            :mod:`warpgrasp.sim.tile`; :class:`~warpgrasp.sim.validator.Validator` passes one for more than 3
            worlds).
    """

    def __init__(self, builder, layout, cfg, timeline, world_count: int, device, backend, tiler=None):
        import newton  # heavy (seconds to import), needed by the simulation only

        self.layout, self.cfg, self.timeline, self.device = layout, cfg, timeline, device
        self.world_count = int(world_count)
        use_cpu = backend is Backend.MUJOCO_CPU
        if use_cpu and self.world_count != 1:
            raise ValueError(f"backend 'mujoco-cpu' simulates one world per model, got world_count={world_count}")
        if tiler is not None and tiler.ok:
            self.model = tiler.model(self.world_count)
        else:
            self.model = finalized_model(builder, self.world_count, device,
                                         newton.solvers.SolverMuJoCo.register_custom_attributes)
        self.coords = self.model.joint_coord_count // self.world_count
        self.dofs = self.model.joint_dof_count // self.world_count
        self.bodies = self.model.body_count // self.world_count
        _numpy_color_groups_without_cpu()
        self.solver = newton.solvers.SolverMuJoCo(
            self.model,
            use_mujoco_cpu=use_cpu,
            use_mujoco_contacts=True,
            solver="newton",
            integrator="implicitfast",
            cone=cfg.cone,
            impratio=cfg.impratio,
            iterations=cfg.iterations,
            ls_iterations=cfg.ls_iterations,
            enable_multiccd=cfg.multiccd,
            **({} if use_cpu else dict(nconmax=cfg.nconmax, njmax=cfg.njmax)),
        )
        # MuJoCo Warp's fixed per-world capacities (contacts, constraint rows) drop what does not fit: their
        # overflow bits are collected over every step so the validator can grow them and rerun the batch
        self.observables = self.overflow = None
        if not use_cpu:
            self.observables = self.solver.observables({self.solver.ObservableKind.OVERFLOW})
            self.overflow = wp.zeros(self.world_count, dtype=wp.int32, device=device)
            self._capacity_bits = _capacity_bits(self.solver)
        if cfg.noslip_iterations:  # Newton's constructor has no argument for it: set MuJoCo's option on both models
            self.solver.mj_model.opt.noslip_iterations = int(cfg.noslip_iterations)
            if getattr(self.solver, "mjw_model", None) is not None:
                self.solver.mjw_model.opt.noslip_iterations = int(cfg.noslip_iterations)
        self.states = [self.model.state(), self.model.state()]
        self.control = self.model.control()
        w, c = self.world_count, len(layout.hand_coord)
        arr = lambda a, dtype: wp.array(np.ascontiguousarray(a), dtype=dtype, device=device)  # noqa: E731
        self.step = wp.zeros(1, dtype=wp.int32, device=device)
        tl = kv.Timeline()
        tl.seg_end, tl.seg_q = arr(timeline.seg_end, wp.int32), arr(timeline.seg_q, wp.float32)
        tl.seg_stairs, tl.seg_lift = arr(timeline.seg_stairs, wp.int32), arr(timeline.seg_lift, wp.float32)
        tl.seg_force, tl.seg_support = arr(timeline.seg_force, wp.int32), arr(timeline.seg_support, wp.float32)
        self.timeline_data = tl
        tables = kv.WorldTables()
        tables.q_pre = wp.zeros((w, c), dtype=wp.float32, device=device)
        tables.q_grasp = wp.zeros((w, c), dtype=wp.float32, device=device)
        tables.q_squeeze = wp.zeros((w, c), dtype=wp.float32, device=device)
        tables.lift = wp.zeros(w, dtype=wp.vec3, device=device)
        tables.approach = wp.zeros(w, dtype=wp.vec3, device=device)
        n_force = int(timeline.seg_force.max()) + 1
        tables.force = wp.zeros((w, max(n_force, 1)), dtype=wp.vec3, device=device)
        tables.obj_start = wp.zeros(w, dtype=wp.transform, device=device)
        self.tables = tables
        omega = 2.0 * np.pi * float(cfg.support_frequency)  # critically damped, per unit mass / inertia
        wl = kv.WorldLayout()
        wl.hand_coord, wl.hand_driven = arr(layout.hand_coord, wp.int32), arr(layout.hand_driven, wp.int32)
        wl.wrist_coord, wl.wrist_dof = int(layout.wrist_coord), int(layout.wrist_dof)
        wl.coords_per_world, wl.dofs_per_world = int(self.coords), int(self.dofs)
        wl.obj_body, wl.bodies_per_world = int(layout.obj_body), int(self.bodies)
        wl.obj_com, wl.obj_mass = wp.vec3(*layout.obj_com.tolist()), float(layout.obj_mass)
        wl.obj_inertia = wp.mat33(*self.model.body_inertia.numpy()[layout.obj_body].ravel().tolist())
        wl.support_kp, wl.support_kd, wl.dt = float(omega * omega), float(2.0 * omega), float(cfg.dt)
        self.world_layout = wl
        self._graph = None
        self.monitor = None
        """Optional :class:`~warpgrasp.sim.surroundings.SceneContacts` (set before the first simulate): reset with
        every new batch of worlds, called after every solver step (inside the CUDA graph: kernel launches only)."""
        # initial joint state template: the model defaults (hand at its URDF zero, object at the origin)
        self._q0 = self.model.joint_q.numpy().reshape(w, self.coords)

    @staticmethod
    def max_worlds_for_memory(builder, layout, cfg, timeline, device, backend, probe: int = 32,
                              fraction: float = 0.6, tiler=None) -> int:
        """Worlds that fit in ``fraction`` of the free memory of a CUDA ``device``, from a probe model."""
        free0 = device.free_memory
        probe_batch = WorldBatch(builder, layout, cfg, timeline, probe, device, backend, tiler=tiler)
        per_world = max((free0 - device.free_memory) / probe, 1.0)
        del probe_batch
        gc.collect()
        # from the free memory before the probe: Warp's memory pool may keep the probe's blocks reserved
        return max(1, int(fraction * free0 / per_world))

    def capacities(self) -> tuple[int, int] | None:
        """MuJoCo Warp's contact and constraint-row capacities per world (``nconmax``, ``njmax``) as the solver
        sized them; None for C MuJoCo (it grows its own)."""
        data = getattr(self.solver, "mjw_data", None)
        if self.overflow is None or data is None:
            return None
        return int(data.naconmax) // self.world_count, int(data.njmax)

    def overflowed(self) -> np.ndarray:
        """(W,) bool: worlds of the last :meth:`simulate` in which MuJoCo Warp dropped contacts or constraint
        rows (a capacity overflowed at some step); all False for C MuJoCo."""
        if self.overflow is None:
            return np.zeros(self.world_count, bool)
        return (self.overflow.numpy() & self._capacity_bits) != 0

    def set_timeline(self, timeline: Timeline):
        """Replace the timeline's values on the device (a captured graph keeps its arrays). The segments and
        checks must be those of the current one, only the finger blends and stairs may differ (the planned and
        the uniform closing of one protocol)."""
        old = self.timeline
        if not (np.array_equal(old.seg_end, timeline.seg_end) and old.checks == timeline.checks):
            raise ValueError("set_timeline: the new timeline has other segments or checks; build a new WorldBatch")
        self.timeline_data.seg_q.assign(np.ascontiguousarray(timeline.seg_q, np.float32))
        self.timeline_data.seg_stairs.assign(np.ascontiguousarray(timeline.seg_stairs, np.int32))
        self.timeline = timeline

    # -------------------------------------------------------------------------------------------------
    def _launch_step(self, state_in, state_out):
        wp.launch(
            kv.drive_worlds_kernel,
            dim=self.world_count,
            inputs=[self.step, self.timeline_data, self.tables, self.world_layout, state_in.body_q, state_in.body_qd],
            outputs=[self.control.joint_target_q, self.control.joint_target_qd, state_in.joint_q, state_in.joint_qd,
                     state_in.body_f],
            device=self.device,
        )
        self.solver.step(state_in, state_out, self.control, None, self.cfg.dt, observables=self.observables)
        if self.overflow is not None:
            wp.launch(kv.accumulate_overflow_kernel, dim=self.world_count, inputs=[self.observables.overflow],
                      outputs=[self.overflow], device=self.device)
        if self.monitor is not None:
            self.monitor.after_step()
        wp.launch(kv.advance_step_kernel, dim=1, outputs=[self.step], device=self.device)

    def _two_steps(self):
        self._launch_step(self.states[0], self.states[1])
        self._launch_step(self.states[1], self.states[0])

    def _run_to(self, n_from: int, n_to: int):
        pairs = (n_to - n_from) // 2
        if self.device.is_cuda:
            if self._graph is None:
                with wp.ScopedCapture(device=self.device) as capture:
                    self._two_steps()
                self._graph = capture.graph
                pairs -= 1  # the capture above does not run; count it as launched below
                wp.capture_launch(self._graph)
            for _ in range(pairs):
                wp.capture_launch(self._graph)
        else:
            for _ in range(pairs):
                self._two_steps()

    def simulate(self, obj_q, hand_pre, hand_grasp, hand_sq, lift, forces, approach=None):
        """Run the timeline on ``world_count`` new worlds.

        Args:
            obj_q: (W, 7) object pose in the hand frame (position [m], quaternion x y z w).
            hand_pre: (W, C) pregrasp hand coordinates [rad or m] (mimic followers included), where the
                hand starts.
            hand_grasp: (W, C) grasp targets [rad or m] (blend 1 of the timeline).
            hand_sq: (W, C) squeeze targets [rad or m] (blend 2).
            lift: (W, 3) wrist lift displacement in the hand frame [m].
            forces: (W, F, 3) external forces on the object [N], columns as the timeline's ``seg_force``.
            approach: (W, 3) wrist displacement of the pregrasp from the grasp, hand frame [m] (None: zero):
                the wrist starts there and reaches the grasp's as the finger blend reaches 1.

        Returns:
            (translation (W, P) [m], rotation (W, P) [deg], final hand coordinates (W, C)), NaN for checks not
            simulated (``stop_early``: every world had failed an earlier one); column 0 (close)
            is measured from the planned object pose, the others from the pose at the end of closing (or,
            with the timeline's ``from_initial``, from the planned pose as well).
        """
        import newton  # heavy (seconds to import), needed by the simulation only

        lay, w = self.layout, self.world_count
        q = self._q0.copy()
        q[:, lay.hand_coord] = hand_pre
        q[:, lay.obj_coord : lay.obj_coord + 7] = obj_q
        approach = np.zeros((w, 3)) if approach is None else np.asarray(approach, np.float64)
        q[:, lay.wrist_coord : lay.wrist_coord + 3] = approach
        state = self.states[0]
        state.joint_q.assign(q.reshape(-1).astype(np.float32))
        state.joint_qd.zero_()
        newton.eval_fk(self.model, state.joint_q, state.joint_qd, state)  # body poses of the new worlds
        state.body_f.zero_()
        self.states[1].body_f.zero_()
        target = self.control.joint_target_q.numpy().reshape(w, self.coords)
        target[:, lay.hand_coord] = hand_pre
        self.control.joint_target_q.assign(target.reshape(-1))
        tb = self.tables
        tb.q_pre.assign(np.asarray(hand_pre, np.float32))
        tb.q_grasp.assign(np.asarray(hand_grasp, np.float32))
        tb.q_squeeze.assign(np.asarray(hand_sq, np.float32))
        tb.lift.assign(np.asarray(lift, np.float32))
        tb.approach.assign(approach.astype(np.float32))
        tb.force.assign(np.asarray(forces, np.float32).reshape(w, -1, 3))
        tb.obj_start.assign(np.asarray(obj_q, np.float32))
        self.step.zero_()
        self.solver.reset(state, flags=0)  # clear MuJoCo's warm start and applied forces only
        if self.overflow is not None:
            self.overflow.zero_()
        if self.monitor is not None:
            self.monitor.reset()

        ref_p = obj_q[:, :3]

        ref_r = Rotation.from_quat(obj_q[:, 3:7])
        ref_com = ref_r.apply(lay.obj_com) + ref_p
        trans = np.zeros((w, len(self.timeline.checks)), np.float32)
        rots = np.zeros_like(trans)
        n = 0
        alive = np.ones(w, bool)
        for i, (step, _name, _t, _r) in enumerate(self.timeline.checks):
            self._run_to(n, step)
            n = step
            body_q = self.states[0].body_q.numpy().reshape(w, self.bodies, 7).astype(np.float64)
            root, obj = body_q[:, lay.root_body], body_q[:, lay.obj_body]
            finite = np.isfinite(root).all(axis=1) & np.isfinite(obj).all(axis=1)
            root[~finite], obj[~finite] = [0, 0, 0, 0, 0, 0, 1], [1e3, 0, 0, 0, 0, 0, 1]
            p, r = _relative(root, obj)
            com = r.apply(lay.obj_com) + p
            trans[:, i] = np.where(finite, np.linalg.norm(com - ref_com, axis=1), np.inf)
            rots[:, i] = np.where(finite, np.degrees((ref_r.inv() * r).magnitude()), np.inf)
            if i == 0 and not self.timeline.from_initial:  # the closed grasp is the reference of every later check
                ref_com, ref_r = com, r
            alive &= (trans[:, i] <= _t) & (rots[:, i] <= _r)
            if self.cfg.stop_early and not alive.any():  # every world failed: the rest is not simulated
                trans[:, i + 1 :] = np.nan
                rots[:, i + 1 :] = np.nan
                break
        final_q = self.states[0].joint_q.numpy().reshape(w, self.coords)[:, lay.hand_coord]
        return trans, rots, final_q
