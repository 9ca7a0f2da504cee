"""The hold stage: the squeeze's contact forces, the wrench-resistance test and the pregrasp of every valid grasp
(kernels in ``warpgrasp.kernels.hold``), from the contact patches of the validity test (``Measure.patches``).

    stage = HoldStage(hand, arrays, HoldSettings.from_config(cfg), state, measure, open_q)
    held = stage.run(odata, valid)        # HoldResult: squeeze torques and joints, resistance margin, pregrasp
    valid &= stage.admitted(held)         # opposition and resistance requirements of the config

Field names of ``HoldResult`` are the :class:`warpgrasp.grasps.GraspSet` columns (``HOLD_COLUMNS``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import warp as wp

from ..hand.setup import ROLE_CLOSE
from ..kernels import hold as kh
from .approach import open_clear
from .measure import Measure
from .objects import ObjectData
from .state import HandArrays, PlanState

__all__ = ["HoldStage", "HoldSettings", "HoldResult", "finger_groups", "HOLD_COLUMNS"]

_LOCKED_EFFORT = 1.0e6  # locked joints (a wrist above the palm) are held rigidly: they never limit a force [N m]
PREGRASP_BISECTIONS = 5  # bisection steps of each finger's pregrasp opening (to 1/16 of the way)


def finger_groups(hand) -> tuple[np.ndarray, np.ndarray]:
    """The hand's fingers as groups of closing joints: joints that move the same fingertips form one finger.

    Returns:
        (joint_group (J,) int32, the finger of each closing joint, -1 for the others; group_links (G, L)
        int32, 1 where a joint of finger g moves the link).
    """
    links = np.asarray(hand.joint_links, bool)  # (J, L)
    tip_links = np.isin(hand.tree.link_body, hand.tip_bodies)  # (L,)
    closes = np.asarray(hand.joint_role) == ROLE_CLOSE
    keys, group = [], np.full(len(closes), -1, np.int32)
    for j in np.flatnonzero(closes):
        key = tuple(np.flatnonzero(links[j] & tip_links)) or (-1 - int(j),)  # a joint moving no fingertip: alone
        if key not in keys:
            keys.append(key)
        group[j] = keys.index(key)
    group_links = np.zeros((max(len(keys), 1), links.shape[1]), np.int32)
    for j in np.flatnonzero(group >= 0):
        group_links[group[j]] |= links[j]
    return group, group_links


@dataclass(frozen=True)
class HoldSettings:
    """The ``PlannerConfig`` fields of the hold stage (units and meaning there); ``disturbance`` is
    ``disturbance_per_mass * object_mass`` [N]."""

    enabled: bool
    mu: float
    force_residual_weight: float
    force_iterations: int
    disturbance: float
    disturbance_arm: float
    squeeze_effort: float
    opposition_angle: float
    squeeze_friction_weight: float
    squeeze_press_weight: float
    joint_effort: float
    squeeze_stiffness: float
    pregrasp_gap: float
    pregrasp_backoff: float
    require_opposition: bool
    min_resist_margin: float
    obstacle_d_hat: float

    @classmethod
    def from_config(cls, cfg) -> HoldSettings:
        return cls(cfg.hold, cfg.mu, cfg.force_residual_weight, cfg.force_iterations,
                   cfg.disturbance_per_mass * cfg.object_mass, cfg.disturbance_arm, cfg.squeeze_effort,
                   cfg.opposition_angle, cfg.squeeze_friction_weight, cfg.squeeze_press_weight, cfg.joint_effort,
                   cfg.squeeze_stiffness, cfg.pregrasp_gap, cfg.pregrasp_backoff, cfg.require_opposition,
                   cfg.min_resist_margin, cfg.obstacle_d_hat)

    def params(self, obj: ObjectData) -> kh.HoldParams:
        """The ``HoldParams`` struct of ``hold_kernel`` for ``obj`` (its radius and centre)."""
        p = kh.HoldParams()
        p.mu, p.kappa, p.iterations = self.mu, self.force_residual_weight, self.force_iterations
        p.disturbance = self.disturbance
        p.arm, p.squeeze_effort = self.disturbance_arm, self.squeeze_effort
        p.opposition_cos = float(np.cos(np.radians(self.opposition_angle)))
        p.tangent_weight = self.squeeze_friction_weight
        p.press_weight = self.squeeze_press_weight
        p.torque_scale, p.center = obj.r_max, obj.center
        return p


@dataclass
class HoldResult:
    """The hold stage's columns, per hypothesis (the grasp's own pose and joints and zeros where it did not
    run). Documented in :mod:`warpgrasp.grasps`.

    Attributes:
        pregrasp_pose: (B, 7) float32 wrist pose of the pregrasp.
        pregrasp_joints: (B, J) float32 joints of the pregrasp [rad or m].
        squeeze_joints: (B, J) float32 grasp + squeeze torque / ``squeeze_stiffness``, within the limits.
        squeeze_torque: (B, J) float32 squeeze torques [N m or N].
        resist_margin: (B,) float32 resistance margin (>= 1: the drives resist every disturbance).
        squeeze_imbalance: (B,) float32 |net wrench| / total normal force of the squeeze forces.
        squeeze_friction: (B,) float32 the largest |f_t| / f_n of the squeeze's contact forces.
        opposed: (B,) bool a finger contact's normal opposes another contact's.
    """

    pregrasp_pose: np.ndarray
    pregrasp_joints: np.ndarray
    squeeze_joints: np.ndarray
    squeeze_torque: np.ndarray
    resist_margin: np.ndarray
    squeeze_imbalance: np.ndarray
    squeeze_friction: np.ndarray
    opposed: np.ndarray

    def columns(self) -> dict:
        """The GraspSet columns by name."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


HOLD_COLUMNS = tuple(f.name for f in fields(HoldResult))
"""GraspSet columns the hold stage fills (documented in ``warpgrasp.grasps``)."""


class HoldStage:
    """Buffers and launches of the hold stage on a :class:`PlanState`.

    Args:
        hand: the ``Hand``.
        arrays: its ``HandArrays``.
        settings: ``HoldSettings``.
        state: the ``PlanState`` of the grasps (restored after the pregrasp search).
        measure: its ``Measure`` (contact patches of the last validity test, gaps of the pregrasp search).
        open_q: (J,) the open hand the pregrasp's fingers open towards [rad or m].
    """

    def __init__(self, hand, arrays: HandArrays, settings: HoldSettings, state: PlanState, measure: Measure,
                 open_q: np.ndarray):
        self.hand, self.arrays, self.settings, self.state, self.measure = hand, arrays, settings, state, measure
        self.open_q = np.asarray(open_q, np.float32)
        d, B, L, J = state.device, state.B, measure.L, state.q.shape[1]
        C = L * measure.M
        links = kh.HoldLinks()
        links.link_body = wp.array(hand.tree.link_body.astype(np.int32), dtype=int, device=d)
        finger = np.asarray(hand.joint_links, bool)[np.asarray(hand.joint_role) == ROLE_CLOSE].any(0)
        links.link_finger = wp.array(finger.astype(np.int32), dtype=int, device=d)
        links.link_point_start = wp.array(np.searchsorted(hand.point_link, np.arange(L + 1)).astype(np.int32),
                                          dtype=int, device=d)
        # a prismatic joint's drive limit in N: joint_effort [N m] at its lever arm (Hand.drive_arm)
        effort = np.where(np.asarray(hand.locked_joint, bool), _LOCKED_EFFORT, settings.joint_effort / hand.drive_arm)
        links.effort = wp.array(effort.astype(np.float32), dtype=float, device=d)
        self.links = links
        self.forces_buf = wp.zeros((B, C), dtype=wp.vec3, device=d)
        self.prev = wp.zeros((B, C), dtype=wp.vec3, device=d)
        self.grip = wp.zeros((B, C), dtype=wp.vec3, device=d)
        self.tau = wp.zeros((B, J), dtype=float, device=d)
        self.normal = wp.zeros((B, L), dtype=float, device=d)
        self.squeeze = wp.zeros((B, J), dtype=float, device=d)
        self.imbalance = wp.zeros(B, dtype=float, device=d)
        self.resist = wp.zeros(B, dtype=float, device=d)
        self.opposed = wp.zeros(B, dtype=int, device=d)
        self.friction = wp.zeros(B, dtype=float, device=d)
        group, group_links = finger_groups(hand)
        self.G = len(group_links)
        self.joint_group = wp.array(group, dtype=int, device=d)
        self.group_links = wp.array(group_links, dtype=int, device=d)
        self.s_lo = wp.zeros((B, self.G), dtype=float, device=d)
        self.s_hi = wp.zeros((B, self.G), dtype=float, device=d)
        self.s_now = wp.zeros((B, self.G), dtype=float, device=d)
        self.q_grasp = wp.zeros((B, J), dtype=float, device=d)
        self.wrist_grasp = wp.zeros(B, dtype=wp.vec3, device=d)

    def forces(self, obj: ObjectData, active) -> dict:
        """Squeeze torques, squeeze imbalance, resistance margin and opposition of the grasps ``active`` (B,)
        int, from the contacts of the last ``Measure.patches``, at the state's current body poses.

        Returns:
            ``squeeze_torque`` (B, J) float32 [N m or N], ``squeeze_imbalance`` (B,) float32, ``resist_margin``
            (B,) float32, ``opposed`` (B,) bool, ``squeeze_friction`` (B,) float32, the largest |f_t| / f_n of the
            squeeze's contact forces (zeros where not active).
        """
        s, m = self.state, self.measure
        p = self.settings.params(obj)
        m.forward_kinematics(record=False)
        wp.launch(kh.hold_kernel, s.B,
                  inputs=[self.arrays.data, self.links, p, s.body_X, m.patch, obj.points, m.patch_normal, active],
                  outputs=[self.forces_buf, self.prev, self.grip, self.tau, self.normal,  # scratch
                           self.squeeze, self.imbalance, self.resist, self.opposed, self.friction], device=s.device)
        return {"squeeze_torque": self.squeeze.numpy().copy(), "squeeze_imbalance": self.imbalance.numpy().copy(),
                "resist_margin": self.resist.numpy().copy(), "opposed": self.opposed.numpy().astype(bool),
                "squeeze_friction": self.friction.numpy().copy()}

    def pregrasp(self, obj: ObjectData, active, iterations: int = PREGRASP_BISECTIONS,
                 obstacles: ObjectData | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Pregrasps of the grasps ``active`` (B,) int: the wrist moved back along its approach axis by
        ``pregrasp_backoff``, and there each finger opened the least fraction of the way to ``open_q`` at which
        every link it moves clears ``obj`` by ``pregrasp_gap``, to 1/2**(``iterations`` - 1) of the way
        (bisection). Among ``obstacles`` each joint then opens only as far towards that as they allow
        (``approach.open_clear`` with ``obstacle_d_hat``): the pregrasp never puts a finger into the table,
        and the closing from it to the grasp does not pass through it. The state's wrists and joints are
        restored afterwards.

        Returns:
            (B, 7) float32 wrist poses and (B, J) float32 joints of the pregrasps.
        """
        st, s, m, d = self.settings, self.state, self.measure, self.state.device
        target = float(st.pregrasp_gap)
        J = s.q.shape[1]
        wp.copy(self.q_grasp, s.q)
        wp.copy(self.wrist_grasp, s.wrist_pos)
        wp.launch(kh.backoff_kernel, s.B, inputs=[wp.vec3(*np.asarray(self.hand.approach, np.float32)),
                  float(st.pregrasp_backoff), s.wrist_quat, active], outputs=[s.wrist_pos], device=d)
        m.gaps(obj, active)
        wp.launch(kh.pregrasp_start_kernel, (s.B, self.G), inputs=[self.group_links, m.link_gap, target, active],
                  outputs=[self.s_lo, self.s_hi, self.s_now], device=d)
        q_open = wp.array(self.open_q, dtype=float, device=d)
        for _ in range(iterations):
            wp.launch(kh.pregrasp_set_kernel, (s.B, J), inputs=[self.joint_group, self.q_grasp, q_open, self.s_now],
                      outputs=[s.q], device=d)
            m.gaps(obj, active, closing=True)  # only the fingers move: the rest keeps its gaps of the backed-off wrist
            wp.launch(kh.pregrasp_update_kernel, (s.B, self.G), inputs=[self.group_links, m.link_gap, target, active],
                      outputs=[self.s_lo, self.s_hi, self.s_now], device=d)
        wp.launch(kh.pregrasp_set_kernel, (s.B, J), inputs=[self.joint_group, self.q_grasp, q_open, self.s_hi],
                  outputs=[s.q], device=d)
        if obstacles is not None:
            q_to = wp.clone(s.q)
            wp.copy(s.q, self.q_grasp)
            open_clear(self.arrays.links, s, m, obstacles, q_to, st.obstacle_d_hat, active)
        wrist, q_pre = s.pose()
        wp.copy(s.q, self.q_grasp)
        wp.copy(s.wrist_pos, self.wrist_grasp)
        return wrist, q_pre

    def run(self, obj: ObjectData, valid: np.ndarray, obstacles: ObjectData | None = None) -> HoldResult:
        """The hold stage on the grasps ``valid`` (B,) bool, at the state's current poses, after the validity
        test's ``Measure.patches``: the squeeze and resistance columns and the pregrasp (among ``obstacles``
        kept out of them; the grasp's own joints and zeros elsewhere, or everywhere when ``enabled`` is off)."""
        st, hand = self.settings, self.hand
        wrist, q = self.state.pose()
        B, J = q.shape
        out = {"pregrasp_pose": wrist.copy(), "pregrasp_joints": q.copy(),
               "squeeze_torque": np.zeros((B, J), np.float32),
               "resist_margin": np.zeros(B, np.float32), "squeeze_imbalance": np.zeros(B, np.float32),
               "squeeze_friction": np.zeros(B, np.float32), "opposed": np.zeros(B, bool)}
        if st.enabled and valid.any():
            active = wp.array(valid.astype(np.int32), dtype=int, device=self.state.device)
            forces = self.forces(obj, active)  # contacts of the validity test just run
            pre_pose, pre_q = self.pregrasp(obj, active, obstacles=obstacles)
            forces.update(pregrasp_pose=pre_pose, pregrasp_joints=pre_q)
            out.update({k: np.where(valid.reshape((B,) + (1,) * (v.ndim - 1)), v, out[k]) for k, v in forces.items()})
        stiffness = st.squeeze_stiffness / hand.drive_arm**2  # (J,) [N m/rad or N/m]
        out["squeeze_joints"] = np.clip(q + out["squeeze_torque"] / stiffness, hand.joint_lower,
                                        hand.joint_upper).astype(np.float32)
        return HoldResult(**out)

    def admitted(self, held: HoldResult) -> np.ndarray:
        """(B,) bool: the grasps the config's hold requirements admit (``require_opposition``,
        ``min_resist_margin``; all when the stage is off)."""
        ok = np.ones(len(held.opposed), bool)
        if self.settings.enabled and self.settings.require_opposition:
            ok &= held.opposed
        if self.settings.enabled and self.settings.min_resist_margin > 0:
            ok &= held.resist_margin >= self.settings.min_resist_margin
        return ok
