"""Physics validation of planned grasps in Newton: every grasp a parallel world.

Two protocols (:class:`Protocol`):

* ``paper`` (DiPGrasp): the hand is placed at the grasp with the fingers opened by ``pregrasp_open``,
  closes to the planned joints plus ``squeeze`` (object weightless meanwhile), lifts ``lift_distance``
  against gravity, holds ``hold_duration``, then feels gravity re-directed at random (seeded per grasp) for
  ``shake_duration``. Success: once closed, the object is within ``close_max_translation`` and
  ``close_max_rotation`` of its planned pose relative to the hand, and at the end of the lift, the hold and
  the shake within ``max_translation`` and ``max_rotation`` of where the closed hand held it.
* ``six-direction`` (DexGraspBench, used by BODex and Dexonomy): gravity off, the hand fixed; after
  closing, a force of ``force_per_mass`` x mass pulls the object along -x, +x, -y, +y, -z, +z of the
  object frame, each direction in its own world from the same start (as DexGraspBench resets per
  direction). Success: the closed grasp passes the same closing check as ``paper``, and every direction
  keeps the object within ``force_max_translation`` and ``force_max_rotation`` of where the closed hand
  held it.

Model. One Newton model holds one world per simulated trial (``ModelBuilder.replicate``). The hand comes from its
URDF through Newton's importer (``<mimic>`` becomes a joint-owned mimic, simulated by MuJoCo as a joint equality),
its actuated joints have PD position drives, and its root rides a translation-only D6 wrist joint whose
coordinates and velocities are prescribed every step (a kinematically driven wrist: exact, with no gain to tune,
and contacts see the true wrist velocity), its DOFs locked by a large armature (``wrist_armature_ratio``) so that
within a step the contacts cannot move the hand either. Each world is simulated in the hand frame; model gravity
is zero and gravity acts on the object as an external force, rotated into the hand frame per world (equivalent
physics, because the hand's own weight is carried by the prescribed wrist). The object is a free body. MuJoCo
collides a mesh as its convex hull, which fills a bottle's neck or a mug's inside and then overlaps a hand that
grasps there, so by default the object is first split into convex parts by CoACD (``object_collision="coacd"``,
through Newton's ``ModelBuilder.approximate_meshes``; about a second per YCB object). While the fingers close, a
fading spring-damper (``support_frequency``) holds the weightless object where the planner left it, as a table
would; no table is simulated. Finger drives are PD position drives bounded by ``joint_effort``.

In a scene (``Validator(..., scene=ValidationScene(...))``, :mod:`warpgrasp.sim.surroundings`; protocol
``paper``): gravity acts along the scene's ``-up`` and the hand lifts along ``+up`` (instead of the object
frame's z); with a table and neighbours, those are static shapes at their poses, the object starts resting on
the table under gravity (no support spring), and a grasp whose hand presses on the table or a neighbour with
more than ``max_contact_force`` or sinks into one deeper than ``max_penetration`` fails (phase ``collision``).

Solver: ``newton.solvers.SolverMuJoCo`` with MuJoCo's own contacts. On CUDA the MuJoCo Warp backend runs
all worlds of a model in one batch; on CPU the C MuJoCo backend (``use_mujoco_cpu=True``) is the default:
it simulates one world per model, so the worlds run one after another. ``bench/NOTES.md`` has the numbers.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import warp as wp
from scipy.spatial.transform import Rotation

from ..grasps import GraspSet
from ..hand.setup import ROLE_CLOSE
from ..metrics import penetration
from . import tile
from .config import Backend, Protocol, SqueezeMode, ValidationConfig
from .scene import build_template, collision_mesh
from .surroundings import SceneContacts, ValidationScene, collision_verdicts
from .worlds import WorldBatch, make_timeline

__all__ = ["Protocol", "Backend", "ValidationConfig", "ValidationResult", "Validator", "add_sim_columns", "validate",
           "sim_success_fraction"]

SIX_DIRECTIONS = ("-x", "+x", "-y", "+y", "-z", "+z")
_DIR_VECTORS = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]], np.float64)


@dataclass
class ValidationResult:
    """Per-grasp outcome of :meth:`Validator.run`, G rows in the input order.

    Attributes:
        success: (G,) bool, every phase check passed (False where not simulated).
        simulated: (G,) bool, the grasp was simulated.
        translation: (G,) float32 displacement of the object's centre of mass relative to the hand at the last
            check reached [m] (the end, or with ``stop_early`` the check that failed; largest over the six
            directions); NaN where not simulated, inf after a blow-up.
        rotation: (G,) float32 final rotation of the object relative to the hand [deg], same conventions.
        failed_phase: (G,) str, the first phase whose check failed ("start": the pregrasp penetrated deeper
            than ``max_start_penetration``; a direction such as "-x" for a force check of the six-direction
            protocols); "" on success, "not_simulated".
        phase_names: the P checked phases, in order.
        phase_translation: (G, P) float32 displacement at the end of each phase [m].
        phase_rotation: (G, P) float32 rotation at the end of each phase [deg].
        hand_coord_names: the C moving hand joints (actuated and mimic).
        final_hand_q: (G, C) float32 simulated hand joint values at the end [rad or m] (first direction
            for ``six-direction``).
        meta: protocol, config, backend, device, worlds per model and timings.
        obstacle_force: (G,) float32 largest normal force of any hand-obstacle contact (table, neighbours)
            over the simulation [N]; None without obstacles, NaN where not simulated.
        obstacle_depth: (G,) float32 largest penetration of a hand shape into an obstacle [m]; same conventions.
    """

    success: np.ndarray
    simulated: np.ndarray
    translation: np.ndarray
    rotation: np.ndarray
    failed_phase: np.ndarray
    phase_names: list
    phase_translation: np.ndarray
    phase_rotation: np.ndarray
    hand_coord_names: list
    final_hand_q: np.ndarray
    meta: dict = field(default_factory=dict)
    obstacle_force: np.ndarray | None = None
    obstacle_depth: np.ndarray | None = None

    @property
    def close_shift_mm(self) -> np.ndarray:
        """(G,) float32 how far the closing moved the object's centre of mass relative to the hand from its
        planned pose, at the ``close`` check [mm]; NaN where not simulated."""
        return (1000.0 * self.phase_translation[:, self.phase_names.index("close")]).astype(np.float32)

    @property
    def close_rot_deg(self) -> np.ndarray:
        """(G,) float32 the object's rotation relative to the hand from its planned pose at the ``close`` check
        [deg]; NaN where not simulated."""
        return self.phase_rotation[:, self.phase_names.index("close")].astype(np.float32)

    @property
    def creep_mm_s(self) -> np.ndarray:
        """(G,) float32 how fast the object creeps while it is pushed [mm/s]: the median, over consecutive
        force checks reached, of the increase in its displacement relative to the hand (largest over the
        directions, as ``phase_translation``) per second of push: a held grasp's is about 0 (0.1-0.4 mm/s, the
        median of every shared hand's), one that slides out of the hand or rolls in it shows a steady rate
        before it fails. (Sessions 13-22 saw every grasp creep at 1-10 mm/s: the unlocked wrist,
        ``ValidationConfig.wrist_armature_ratio``, ``bench/NOTES.md`` session 23.) NaN where fewer than two
        force checks were reached, and without force checks (the paper protocol, or one check per direction)."""
        cfg = self.meta.get("config", {})
        force = [i for i, n in enumerate(self.phase_names) if n == "force"]
        out = np.full(len(self.success), np.nan, np.float32)
        if len(force) < 2 or not cfg.get("force_checks"):
            return out
        dt = float(cfg["force_duration"]) / int(cfg["force_checks"])
        steps = np.diff(1000.0 * self.phase_translation[:, force], axis=1) / dt  # (G, F - 1)
        reached = np.isfinite(steps).any(axis=1)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            out[reached] = np.nanmedian(steps[reached], axis=1)
        return out

    @property
    def success_rate(self) -> float:
        """Successes over simulated grasps (0 when none was simulated)."""
        n = int(self.simulated.sum())
        return float(self.success.sum()) / n if n else 0.0

    def apply_to(self, grasps: GraspSet) -> GraspSet:
        """A copy of ``grasps`` with the ``sim_*`` columns and ``meta["validation"]`` added."""
        out = grasps.subset(np.arange(len(grasps)))
        out.extra.update(
            sim_success=self.success.copy(),
            sim_simulated=self.simulated.copy(),
            sim_translation=self.translation.copy(),
            sim_rotation=self.rotation.copy(),
            sim_failed_phase=self.failed_phase.copy(),
            sim_phase_translation=self.phase_translation.copy(),
            sim_phase_rotation=self.phase_rotation.copy(),
            sim_close_shift_mm=self.close_shift_mm,
            sim_close_rot_deg=self.close_rot_deg,
            sim_creep_mm_s=self.creep_mm_s,
        )
        if self.obstacle_force is not None:
            out.extra.update(sim_obstacle_force=self.obstacle_force.copy(),
                             sim_obstacle_depth=self.obstacle_depth.copy())
        out.meta = dict(grasps.meta)
        out.meta["validation"] = dict(self.meta, phase_names=list(self.phase_names),
                                      success_rate=self.success_rate)
        return out


OVERFLOW_GROWTHS = 3
"""Times a batch of validation worlds that overflowed MuJoCo Warp's contact or constraint capacity is simulated
again with both doubled (on CUDA the capacities are fixed per world, and what does not fit is dropped: a
finger passes through the object, or the table)."""


def _last_reached(values: np.ndarray) -> np.ndarray:
    """(G,) each row's value at its last check reached (not NaN; ``stop_early`` leaves the rest NaN)."""
    reached = ~np.isnan(values)
    last = np.where(reached.any(1), values.shape[1] - 1 - np.argmax(reached[:, ::-1], axis=1), 0)
    return values[np.arange(len(values)), last].astype(np.float32)


def _failed(trans: np.ndarray, rot: np.ndarray, timeline) -> bool:
    """Whether one world's (P,) check displacements [m] and rotations [deg] fail any of the timeline's checks."""
    lim_t = np.array([c[2] for c in timeline.checks])
    lim_r = np.array([c[3] for c in timeline.checks])
    return bool(((trans > lim_t) | (rot > lim_r)).any())


def _grasp_seed(seed: int, pose: np.ndarray, q: np.ndarray) -> int:
    h = hashlib.blake2b(np.ascontiguousarray(pose, np.float32).tobytes(), digest_size=8, key=str(seed).encode())
    h.update(np.ascontiguousarray(q, np.float32).tobytes())
    return int.from_bytes(h.digest(), "little")


def _random_directions(seed: int, poses: np.ndarray, qs: np.ndarray) -> np.ndarray:
    out = np.empty((len(poses), 3))
    for i, (p, q) in enumerate(zip(poses, qs, strict=True)):
        v = np.random.default_rng(_grasp_seed(seed, p, q)).normal(size=3)
        out[i] = v / max(np.linalg.norm(v), 1e-12)
    return out


@contextlib.contextmanager
def _backward_disabled():
    """Compile the kernels first loaded in this block without adjoints (simulation only)."""
    old = wp.config.enable_backward
    wp.config.enable_backward = False
    try:
        yield
    finally:
        wp.config.enable_backward = old


def serial_closing_joints(hand) -> np.ndarray:
    """(J,) float: for each actuated joint, how many closing joints move the fingertips it moves (the most
    over those fingertips); 1 where the hand derives no joint roles (``warpgrasp.Hand`` does)."""
    J = len(hand.joint_names)
    role, links = getattr(hand, "joint_role", None), getattr(hand, "joint_links", None)
    tips = getattr(hand, "tip_bodies", None)
    if role is None or links is None or tips is None:
        return np.ones(J, np.float32)
    tip_links = np.isin(hand.tree.link_body, tips)  # (L,) links of the fingertip bodies
    moves_tip = np.asarray(links, bool) & tip_links  # (J, L)
    closing = np.asarray(role) == ROLE_CLOSE
    out = np.ones(J, np.float32)
    for j in range(J):
        mine = np.flatnonzero(moves_tip[j])
        if len(mine):
            out[j] = max(1, int((moves_tip[:, mine] & closing[:, None]).sum(0).max()))
    return out


class Validator:
    """Simulates grasps of one hand on one object; see the module docstring for the protocols.

    Args:
        hand: object with ``name``, ``urdf_path``, ``joint_names`` (J actuated joints), ``joint_lower``,
            ``joint_upper`` and ``open_q`` ((J,) float32 [rad or m]).
        obj: :class:`warpgrasp.object.ObjectCloud`, ``trimesh.Trimesh`` or mesh path, in the object frame
            of the grasps.
        config: settings; default :class:`ValidationConfig()`.
        device: Warp device (default: Warp's current device).
        scene: :class:`~warpgrasp.sim.surroundings.ValidationScene`, the object's surroundings in its frame
            (gravity direction, table, neighbours); None: the object alone, gravity along the object's -z.

    Raises:
        ValueError: ``scene`` is not a ValidationScene, or has a table or neighbours with a protocol other than
            ``paper``; a ``squeeze_joints`` name the hand lacks.
    """

    def __init__(self, hand, obj, config: ValidationConfig | None = None, device=None,
                 scene: ValidationScene | None = None):
        self.hand = hand
        self.config = config or ValidationConfig()
        if scene is not None and not isinstance(scene, ValidationScene):
            raise ValueError(f"scene must be a warpgrasp.sim.ValidationScene or None, got {type(scene).__name__}")
        if scene is not None and scene.has_obstacles and self.config.protocol is not Protocol.PAPER:
            raise ValueError("validation in a scene with a table or neighbours runs protocol 'paper' only, got "
                             f"{self.config.protocol.value!r}")
        self.scene = scene
        self._on_table = scene is not None and scene.table_pose is not None
        self.device = wp.get_device(device)
        self.mesh = collision_mesh(obj)
        backend = self.config.backend
        if backend is Backend.AUTO:
            backend = Backend.MUJOCO_WARP if self.device.is_cuda else Backend.MUJOCO_CPU
        if backend is Backend.MUJOCO_CPU and self.device.is_cuda:
            raise ValueError(f"backend 'mujoco-cpu' needs the cpu device, got {self.device}")
        self.backend = backend
        self.open_q = np.asarray(hand.open_q, np.float32).reshape(len(hand.joint_names))
        self.lower = np.asarray(hand.joint_lower, np.float32).reshape(-1)
        self.upper = np.asarray(hand.joint_upper, np.float32).reshape(-1)
        unknown = set(self.config.squeeze_joints or ()) - set(hand.joint_names)
        if unknown:
            raise ValueError(f"ValidationConfig.squeeze_joints not joints of hand {hand.name!r}: {sorted(unknown)}")
        self.serial = serial_closing_joints(hand)
        self.arm = np.asarray(getattr(hand, "drive_arm", np.ones(len(hand.joint_names))), np.float64)
        """(J,) lever arm of each joint's drive (``Hand.drive_arm``): margins, stiffness and effort in
        rotational units carry over to prismatic joints at it."""
        self.timeline = make_timeline(self.config, on_table=self._on_table)
        self._sim = None
        self._layout = self._builder = self._world_cap = self._tiler = self._caps = None
        self.progress = None
        """Optional ``progress(done, total)`` called after every batch of worlds (worlds simulated so far, of all)."""

    # ------------------------------------------------------------------------------------------ tables
    def targets(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pre-grasp and squeeze configurations of planned joint values.

        Each joint closes along ``hand.closing_sign`` when the hand derives joint roles (its spread and locked
        joints stay), else in the direction ``sign(q - open_q)`` (joints within 1e-3 of ``open_q`` stay);
        joints not in ``squeeze_joints``, when that is given, stay too;
        the pre-grasp opens it by ``pregrasp_open`` but not past ``open_q``, the squeeze target closes it
        ``squeeze`` further, clipped to the joint limits. Both margins are per finger: a finger that n closing
        joints move in series (the Allegro's three flexions, the Barrett's one with its mimic distal) gets
        1/n of them at each joint (:func:`serial_closing_joints`), so its fingertip travels about as far; a
        prismatic joint gets them times its ``Hand.drive_arm`` [m].

        Args:
            q: (G, J) planned values in ``hand.joint_names`` order [rad or m].

        Returns:
            (q_pre, q_squeeze), both (G, J) float32.
        """
        q = np.asarray(q, np.float32)
        delta = q - self.open_q
        direction = np.where(np.abs(delta) > 1e-3, np.sign(delta), 0.0)
        role = getattr(self.hand, "joint_role", None)
        if role is not None:  # a warpgrasp.Hand: its closing joints close along their derived sign
            direction = np.where(np.asarray(role) == ROLE_CLOSE, np.asarray(self.hand.closing_sign, np.float32), 0.0)
            direction = np.broadcast_to(direction, q.shape)
        if self.config.squeeze_joints is not None:
            direction = direction * np.isin(self.hand.joint_names, list(self.config.squeeze_joints))
        elif getattr(self.hand, "spread_joint", None) is not None:
            direction = direction * ~np.asarray(self.hand.spread_joint, bool)
        share = self.serial  # a finger closed by n joints in series gets 1/n of the margin at each
        share = share / self.arm  # margins in rad: a prismatic joint moves its arm times as far [m]
        q_pre = q - direction * np.minimum(self.config.pregrasp_open / share, np.abs(delta))
        q_sq = np.clip(q + direction * self.config.squeeze / share, self.lower, self.upper)
        return q_pre.astype(np.float32), q_sq.astype(np.float32)

    def planned_targets(self, q: np.ndarray, q_pre: np.ndarray, q_squeeze: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pregrasp and squeeze of planned grasps from their own columns (:attr:`SqueezeMode.PLANNED`).

        Args:
            q: (G, J) grasp joints [rad or m].
            q_pre: (G, J) the planner's ``pregrasp_joints``.
            q_squeeze: (G, J) the planner's ``squeeze_joints``: the grasp plus the squeeze torques over the
                drive stiffness the planner assumed (``PlannerConfig.squeeze_stiffness``), the field's
                squeeze configuration.

        Returns:
            (q_pre, q_squeeze), (G, J) float32: the squeeze target is the grasp plus ``squeeze_gain`` times the
            planned deflection, clipped to the joint limits. Drives as stiff as the planner assumed (the
            ``dexgraspbench`` preset's kp 5, gain 1) then exert the planned torques; stiffer ones with an effort
            limit (``paper``: 50 N m/rad, 1 N m) exert 10x the planned torque per unit of gain, so at gain 1
            every joint whose planned torque exceeds a tenth of the largest presses at the limit and the planned
            proportions are lost (a median closing shift of 2-7 mm), at 0.1 they exert the planned torques (too
            weak against the paper protocol's gravity on the Shadow hand and the SVHs), at the default 0.3 three
            times them (``ValidationConfig.squeeze_gain``; bench/NOTES.md, session 23).
        """
        q = np.asarray(q, np.float64)
        q_sq = np.clip(q + self.config.squeeze_gain * (np.asarray(q_squeeze, np.float64) - q), self.lower, self.upper)
        return np.asarray(q_pre, np.float32), q_sq.astype(np.float32)

    def _columns(self, grasps: GraspSet, key: str = "joint_positions") -> np.ndarray:
        names = list(grasps.joint_names)
        missing = [n for n in self.hand.joint_names if n not in names]
        if missing:
            raise ValueError(f"grasps.joint_names lack joints of hand {self.hand.name!r}: {missing}")
        values = grasps.joint_positions if key == "joint_positions" else np.asarray(grasps.extra[key], np.float32)
        return values[:, [names.index(n) for n in self.hand.joint_names]]

    def closing_targets(self, grasps: GraspSet, sel: np.ndarray):
        """Closing of the selected rows ``sel`` (k,): (q_pre, q_grasp, q_squeeze) (k, J), the pregrasp's wrist
        offset (k, 3) from the grasp's in the hand frame [m], and whether they are planned ones.

        In ``planned`` mode grasps with ``pregrasp_joints`` and ``squeeze_joints`` columns use them
        (:meth:`planned_targets`), and the wrist starts at ``pregrasp_pose`` when there is one (its position;
        the validator's wrist cannot turn, so the pregrasp must share the grasp's orientation); otherwise, and
        in ``uniform`` mode, every row gets :meth:`targets` at the grasp's wrist, and the grasp table is the
        squeeze (the closing goes straight from the pregrasp to the squeeze).
        """
        q = self._columns(grasps)[sel]
        offset = np.zeros((len(sel), 3))
        planned = (self.config.squeeze_mode is SqueezeMode.PLANNED and "pregrasp_joints" in grasps.extra
                   and "squeeze_joints" in grasps.extra)
        if not planned:
            q_pre, q_sq = self.targets(q)
            return q_pre, q_sq, q_sq, offset, False
        q_pre, q_sq = self.planned_targets(q, self._columns(grasps, "pregrasp_joints")[sel],
                                           self._columns(grasps, "squeeze_joints")[sel])
        if "pregrasp_pose" in grasps.extra and len(sel):
            grasp, pre = grasps.wrist_pose[sel].astype(np.float64), np.asarray(grasps.extra["pregrasp_pose"])[sel]
            r = Rotation.from_quat(grasp[:, 3:7])
            turn = np.degrees((r.inv() * Rotation.from_quat(pre[:, 3:7])).magnitude())
            if (turn > 0.1).any():
                raise ValueError(f"pregrasp_pose must share the grasp's orientation (the validator's wrist only "
                                 f"translates); {int((turn > 0.1).sum())} grasps turn up to {turn.max():.1f} deg")
            offset = r.inv().apply(pre[:, :3] - grasp[:, :3])
        return q_pre, q, q_sq, offset, True

    def start_penetration(self, grasps: GraspSet, sel: np.ndarray, q_pre: np.ndarray, offset: np.ndarray) -> np.ndarray:
        """(k,) deepest penetration [m] of the hand at the pregrasp (joints ``q_pre`` (k, J), wrist moved by
        ``offset`` (k, 3) in the hand frame) into the object or of the object into a link
        (``warpgrasp.metrics.penetration`` on the collision mesh), for ``max_start_penetration``."""
        if not len(sel):
            return np.zeros(0)
        pose = grasps.wrist_pose[sel].astype(np.float64)
        pose[:, :3] += Rotation.from_quat(pose[:, 3:7]).apply(offset)
        return penetration((pose.astype(np.float32), q_pre), self.hand, self.mesh).depth

    # ------------------------------------------------------------------------------------------ run
    def run(self, grasps: GraspSet) -> ValidationResult:
        """Simulate the selected grasps (the valid ones unless ``simulate_invalid``).

        Args:
            grasps: G grasps of ``hand`` on ``obj``; wrist poses in the object frame.

        Returns:
            :class:`ValidationResult` with G rows in the input order.
        """
        cfg = self.config
        t_start = time.perf_counter()
        q_all = self._columns(grasps)
        sel = np.flatnonzero(np.ones(len(grasps), bool) if cfg.simulate_invalid else grasps.valid)
        q_pre, q_grasp, q_sq, approach, planned = self.closing_targets(grasps, sel)
        start_failed = np.zeros(len(sel), bool)
        if cfg.max_start_penetration is not None:  # fails before simulation, as the benchmark's first check
            start_failed = self.start_penetration(grasps, sel, q_pre, approach) > cfg.max_start_penetration
        run = ~start_failed
        if not run.any():  # nothing to simulate (no valid grasp, or every one failed the start check)
            self._build_s = self._sim_s = 0.0
            if self._layout is None:
                with _backward_disabled():
                    self._builder, self._layout = build_template(self.hand, self.mesh, cfg, self.scene)
            empty = np.zeros((0, len(self.timeline.checks)), np.float32)
            none = (np.zeros(0, np.float32), np.zeros(0, np.float32), np.zeros(0, np.int64))
            return self._collect(grasps, sel, run, 1, empty, empty, np.zeros((0, len(self._layout.hand_coord))),
                                 time.perf_counter() - t_start, planned,
                                 none if self._layout.surroundings is not None else None)
        pose = grasps.wrist_pose[sel[run]].astype(np.float64)
        rot = Rotation.from_quat(pose[:, 3:7])  # hand in object frame, (x, y, z, w)
        # object in hand frame: inverse of the wrist pose
        obj_q = np.concatenate([-rot.inv().apply(pose[:, :3]), rot.inv().as_quat()], axis=1)
        repeat = 1 if cfg.protocol is Protocol.PAPER else len(SIX_DIRECTIONS)
        world_grasp = np.repeat(np.arange(len(pose)), repeat)
        self.timeline = make_timeline(cfg, planned=planned, on_table=self._on_table)
        if self._sim is not None:
            self._sim.set_timeline(self.timeline)  # the other closing's timeline: same segments, new values

        with _backward_disabled():
            if self._layout is None:
                self._builder, self._layout = build_template(self.hand, self.mesh, cfg, self.scene)
            layout = self._layout
            mg = layout.obj_mass * cfg.gravity
            if cfg.protocol is Protocol.PAPER:
                up_obj = np.array([0.0, 0.0, 1.0]) if self.scene is None else self.scene.up
                up = rot.inv().apply(up_obj)  # the scene's up (else object-frame +z) in the hand frame
                shake = rot.inv().apply(_random_directions(cfg.seed, pose, q_all[sel[run]]))
                lift = up * cfg.lift_distance
                forces = np.stack([-up * mg, shake * mg], axis=1)  # (k, 2, 3): gravity, re-directed gravity
            else:
                lift = np.zeros((len(pose), 3))
                dirs = np.tile(_DIR_VECTORS, (len(pose), 1))  # object frame, world by world
                forces = (rot[world_grasp].inv().apply(dirs) * cfg.force_per_mass * layout.obj_mass)[:, None, :]
                forces = forces.reshape(len(pose), repeat, 1, 3)
            wq = self._simulate_all(
                WorldBatch,
                obj_q[world_grasp],
                layout.hand_coordinates(q_pre[run])[world_grasp],
                layout.hand_coordinates(q_grasp[run])[world_grasp],
                layout.hand_coordinates(q_sq[run])[world_grasp],
                lift[world_grasp],
                forces.reshape(len(world_grasp), forces.shape[-2], 3),
                approach[run][world_grasp],
                repeat,
            )
        trans_w, rot_w, final_q, contacts = wq
        return self._collect(grasps, sel, run, repeat, trans_w, rot_w, final_q, time.perf_counter() - t_start,
                             planned, contacts)

    def _simulate_all(self, batch_cls, obj_q, hand_pre, hand_grasp, hand_sq, lift, forces, approach, repeat=1):
        n = len(obj_q)
        n_checks = len(self.timeline.checks)
        trans = np.zeros((n, n_checks), np.float32)
        rots = np.zeros((n, n_checks), np.float32)
        final_q = np.zeros((n, hand_pre.shape[1]), np.float32)
        scene = self._layout.surroundings is not None
        contacts = (np.zeros(n, np.float32), np.zeros(n, np.float32), np.full(n, -1, np.int64)) if scene else None
        self._build_s = self._sim_s = 0.0
        if n == 0:
            return trans, rots, final_q, contacts
        t0 = time.perf_counter()
        worlds = self._worlds_for(n, batch_cls)
        if self._sim is None or self._sim.world_count < worlds:  # reused by later runs that fit in it
            self._new_batch(batch_cls, worlds)
        self._build_s = time.perf_counter() - t0
        w = self._sim.world_count
        skip = np.zeros(n, bool)  # worlds of a grasp that already failed in another world (C MuJoCo only)
        for start in range(0, n, w):
            idx = np.arange(start, min(start + w, n))
            if w == 1 and skip[start]:
                trans[idx], rots[idx] = np.nan, np.nan
                continue
            pad = np.concatenate([idx, np.full(w - len(idx), idx[0])])
            for growth in range(OVERFLOW_GROWTHS + 1):
                if scene:
                    self._sim.monitor.place(obj_q[pad])
                t, r, q = self._sim.simulate(obj_q[pad], hand_pre[pad], hand_grasp[pad], hand_sq[pad], lift[pad],
                                             forces[pad], approach[pad])
                over = int(self._sim.overflowed()[: len(idx)].sum())
                if not over:
                    break
                if growth == OVERFLOW_GROWTHS:
                    warnings.warn(f"{over} validation worlds overflowed MuJoCo Warp's capacities (nconmax, njmax) "
                                  f"= {self._sim.capacities()} even after {OVERFLOW_GROWTHS} doublings: their "
                                  "contacts were partly dropped; pass larger ValidationConfig.nconmax / njmax",
                                  RuntimeWarning, stacklevel=3)
                    break
                nconmax, njmax = self._sim.capacities()  # grow both and simulate this batch again
                self._caps, self._world_cap = (2 * nconmax, 2 * njmax), None  # later batches: a new memory estimate
                self._new_batch(batch_cls, w)
            trans[idx], rots[idx], final_q[idx] = t[: len(idx)], r[: len(idx)], q[: len(idx)]
            if scene:
                for column, values in zip(contacts, self._sim.monitor.read(), strict=False):
                    column[idx] = values[: len(idx)]
            if w == 1 and self.config.stop_early and repeat > 1 and _failed(t[0], r[0], self.timeline):
                first = start - start % repeat
                skip[start + 1 : first + repeat] = True
            if self.progress is not None:
                self.progress(int(idx[-1]) + 1, n)
        self._sim_s = time.perf_counter() - t0 - self._build_s
        return trans, rots, final_q, contacts

    def _new_batch(self, batch_cls, worlds: int) -> None:
        """Build the reused :class:`WorldBatch` of ``worlds`` worlds (MuJoCo Warp's capacities grown to
        ``_caps`` once a batch overflowed them)."""
        self._sim = None  # free the old model first
        self._sim = batch_cls(self._builder, self._layout, self._batch_config(), self.timeline, worlds,
                              self.device, self.backend, tiler=self._model_tiler(worlds))
        if self._layout.surroundings is not None:
            self._sim.monitor = SceneContacts(self._sim, self._layout.surroundings, self.scene)

    def _batch_config(self) -> ValidationConfig:
        if self._caps is None:
            return self.config
        return dataclasses.replace(self.config, nconmax=self._caps[0], njmax=self._caps[1])

    def _model_tiler(self, worlds: int):
        """The template's :class:`~warpgrasp.sim.tile.ModelTiler` (made once) when a model of more than 3
        worlds is due; None for smaller models and C MuJoCo. A tiler whose 3-world check fails is kept (and
        not used: the models are then finalized as before), with a warning naming what did not fit."""
        if self.backend is Backend.MUJOCO_CPU or worlds <= 3:
            return None
        if self._tiler is None:
            import newton  # heavy (seconds to import), needed by the simulation only


            self._tiler = tile.ModelTiler(self._builder, self.device,
                                          newton.solvers.SolverMuJoCo.register_custom_attributes)
            if not self._tiler.ok:
                warnings.warn(f"validation models are finalized world by world (slower): {self._tiler.reason}",
                              RuntimeWarning, stacklevel=3)
        return self._tiler

    def _worlds_for(self, n: int, batch_cls) -> int:
        """Worlds per model for n trials: the config's cap, 1 for C MuJoCo, 64 on the CPU; on CUDA up to 1,024
        without asking, beyond that a device-memory estimate (made once per Validator)."""
        if self.backend is Backend.MUJOCO_CPU:
            return 1
        if self.config.max_worlds is not None:
            return min(n, self.config.max_worlds)
        if not self.device.is_cuda:
            return min(n, 64)
        if n <= 1024:
            return n
        if self._world_cap is None:
            self._world_cap = batch_cls.max_worlds_for_memory(self._builder, self._layout, self._batch_config(),
                                                              self.timeline, self.device, self.backend,
                                                              tiler=self._model_tiler(32))
        return min(n, self._world_cap)

    def _collect(self, grasps, sel, run, repeat, trans_w, rot_w, final_q, wall, planned,
                 contacts=None) -> ValidationResult:
        """Per-grasp verdicts of the selected rows ``sel`` (k,), of which those with ``run`` (k,) were simulated
        (the rest failed the start check) from the per-world phase displacements and, in a scene, the per-world
        hand-obstacle ``contacts`` (force [N], penetration [m], first step past a limit or -1)."""
        g, tl = len(grasps), self.timeline
        names = [c[1] for c in tl.checks]
        lim_t = np.array([c[2] for c in tl.checks], np.float32)
        lim_r = np.array([c[3] for c in tl.checks], np.float32)
        skipped = np.isnan(trans_w)  # not simulated (stop_early): neither a success nor a failure
        blown = ~skipped & ~(np.isfinite(trans_w) & np.isfinite(rot_w))
        trans_w = np.where(blown, np.inf, trans_w)
        rot_w = np.where(blown, np.inf, rot_w)
        ok_w = skipped | ((trans_w <= lim_t) & (rot_w <= lim_r))  # (n_worlds, P)
        ran = sel[run]
        k, n_p, n_c = len(ran), len(names), final_q.shape[1]
        ok = ok_w.reshape(k, repeat, n_p)
        success = np.zeros(g, bool)
        success[ran] = ok.all(axis=(1, 2))
        failed = np.full(g, "not_simulated", dtype="<U24")
        failed[ran] = ""
        failed[sel[~run]] = "start"
        for i, row in enumerate(ok):
            if not row.all():
                r, p = next((r, p) for p in range(row.shape[1]) for r in range(repeat) if not row[r, p])
                failed[ran[i]] = SIX_DIRECTIONS[r] if repeat > 1 and names[p] == "force" else names[p]
        obstacle_force = obstacle_depth = None
        if contacts is not None:  # scene validation (protocol paper: one world per grasp)
            hit = collision_verdicts(contacts[2], ok[:, 0], [c[0] for c in tl.checks])
            success[ran[hit > 0]] = False
            failed[ran[hit == 2]] = "collision"
            obstacle_force = np.full(g, np.nan, np.float32)
            obstacle_depth = np.full(g, np.nan, np.float32)
            obstacle_force[ran], obstacle_depth[ran] = contacts[0], contacts[1]
        pt = np.full((g, len(names)), np.nan, np.float32)
        pr = np.full((g, len(names)), np.nan, np.float32)
        with warnings.catch_warnings():  # all-NaN columns: checks no direction reached
            warnings.simplefilter("ignore", RuntimeWarning)
            pt[ran] = np.nanmax(trans_w.reshape(k, repeat, n_p), axis=1)
            pr[ran] = np.nanmax(rot_w.reshape(k, repeat, n_p), axis=1)
        fq = np.full((g, n_c), np.nan, np.float32)
        fq[ran] = final_q.reshape(k, repeat, n_c)[:, 0]
        simulated = np.zeros(g, bool)
        simulated[sel] = True
        sim_seconds = self.timeline.seg_end[-1] * self.config.dt
        meta = {
            "protocol": self.config.protocol.value,
            "config": self.config.to_dict(),
            "backend": self.backend.value,
            "device": str(self.device),
            "worlds_per_model": int(self._sim.world_count) if self._sim is not None else 0,
            "capacities": self._sim.capacities() if self._sim is not None else None,  # MuJoCo Warp's, grown
            "simulated_seconds_per_world": float(sim_seconds),
            "wall_s": float(wall),
            "grasps_per_second": float(len(sel) / wall) if wall > 0 else 0.0,
            "closing": "planned" if planned else "uniform",
            "model_build_s": float(self._build_s),
            "simulate_s": float(self._sim_s),
            "hand": getattr(self.hand, "name", ""),
            "object_mass_kg": float(self._layout.obj_mass),
        }
        if self.scene is not None:
            meta["scene"] = {"up": self.scene.up.tolist(), "table": self.scene.table_pose is not None,
                             "obstacles": len(self.scene.obstacles),
                             "max_contact_force": float(self.scene.max_contact_force),
                             "max_penetration": float(self.scene.max_penetration)}
        return ValidationResult(success, simulated, _last_reached(pt), _last_reached(pr), failed, names, pt, pr,
                                list(self._layout.hand_coord_names), fq, meta, obstacle_force, obstacle_depth)


def validate(grasps: GraspSet, hand, obj, config: ValidationConfig | None = None, device=None,
             scene: ValidationScene | None = None) -> GraspSet:
    """Validate ``grasps`` in simulation and return a copy with ``sim_success`` and details.

    Args:
        grasps: G planned grasps (object frame).
        hand: the hand (see :class:`Validator`).
        obj: the object (see :class:`Validator`).
        config: settings; default :class:`ValidationConfig()`.
        device: Warp device.
        scene: the object's surroundings (:class:`Validator`); None: the object alone.

    Returns:
        The grasps with extra columns ``sim_success`` (G,) bool (False for grasps not simulated),
        ``sim_simulated``, ``sim_translation`` [m], ``sim_rotation`` [deg], ``sim_failed_phase``,
        ``sim_phase_translation``, ``sim_phase_rotation``, in a scene with obstacles ``sim_obstacle_force`` [N]
        and ``sim_obstacle_depth`` [m], and ``meta["validation"]``.
    """
    return Validator(hand, obj, config, device, scene=scene).run(grasps).apply_to(grasps)


def add_sim_columns(grasps: GraspSet, validated: GraspSet) -> None:
    """Scatter the ``sim_*`` columns of the validated valid subset back into all G rows of ``grasps``."""
    idx = np.flatnonzero(grasps.valid)
    for key, col in validated.extra.items():
        if not key.startswith("sim_"):
            continue
        col = np.asarray(col)
        fill = {"b": False, "f": np.nan, "i": -1, "u": 0, "U": ""}.get(col.dtype.kind)
        if fill is None:
            continue
        full = np.full((len(grasps),) + col.shape[1:], fill, dtype=col.dtype)
        full[idx] = col
        grasps.extra[key] = full
    if "validation" in validated.meta:
        grasps.meta["validation"] = validated.meta["validation"]


def sim_success_fraction(grasps: GraspSet) -> float:
    """Simulated successes over simulated grasps of a validated set (0 when none was simulated).

    Raises:
        ValueError: ``grasps`` carries no ``sim_success`` column (run :func:`validate` first).
    """
    if "sim_success" not in grasps.extra:
        raise ValueError("grasps have no sim_success column: validate them first")
    simulated = np.asarray(grasps.extra.get("sim_simulated", grasps.valid), bool)
    n = int(simulated.sum())
    return float(np.asarray(grasps.extra["sim_success"], bool)[simulated].sum()) / n if n else 0.0
