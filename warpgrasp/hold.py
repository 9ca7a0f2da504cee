"""The planner's hold stage: contact patches, the squeeze's contact forces, the wrench-resistance test and the
pregrasp of every grasp (kernels in ``warpgrasp.kernels.hold``).

Run after the closing stage on a :class:`warpgrasp.engine.Batch` whose gaps are fresh (``Batch.gaps``):

    stage = HoldStage(batch)
    patch = stage.patches(odata, tol)                 # (B, L * M) contact points, also the epsilon's contacts
    out = stage.forces(odata, active)                 # squeeze torques, imbalance, resistance margin, opposition
    pose, q_pre = stage.pregrasp(odata, active, open_q)  # wrist backed off, each finger opened until it clears

Column names of the results are those of :class:`warpgrasp.grasps.GraspSet` (see ``HOLD_COLUMNS``).
"""

from __future__ import annotations

import numpy as np
import warp as wp

from .hand.setup import ROLE_CLOSE
from .kernels import hold as kh

__all__ = ["HoldStage", "finger_groups", "HOLD_COLUMNS"]

HOLD_COLUMNS = ("pregrasp_pose", "pregrasp_joints", "squeeze_joints", "squeeze_torque", "resist_margin",
                "squeeze_imbalance", "squeeze_friction", "opposed")
"""GraspSet columns the hold stage fills (documented in ``warpgrasp.grasps``)."""

_LOCKED_EFFORT = 1.0e6  # locked joints (a wrist above the palm) are held rigidly: they never limit a force [N m]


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


class HoldStage:
    """Buffers and launches of the hold stage for one :class:`~warpgrasp.engine.Batch`.

    Args:
        batch: the batch whose state (poses, joints, gaps) the stage reads.
    """

    def __init__(self, batch):
        self.batch = b = batch
        hand, cfg, d = batch.hand, batch.cfg, batch.device
        B, L, J = b.B, b.L, b.J
        self.M = int(cfg.patch_points)
        C = L * self.M
        links = kh.HoldLinks()
        links.link_body = wp.array(hand.tree.link_body.astype(np.int32), dtype=int, device=d)
        finger = np.asarray(hand.joint_links, bool)[np.asarray(hand.joint_role) == ROLE_CLOSE].any(0)
        links.link_finger = wp.array(finger.astype(np.int32), dtype=int, device=d)
        links.link_point_start = wp.array(np.searchsorted(hand.point_link, np.arange(L + 1)).astype(np.int32),
                                          dtype=int, device=d)
        effort = np.where(np.asarray(hand.locked_joint, bool), _LOCKED_EFFORT, cfg.joint_effort)
        links.effort = wp.array(effort.astype(np.float32), dtype=float, device=d)
        self.links = links
        self.patch = wp.full((B, C), -1, dtype=int, device=d)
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

    def patches(self, obj, tol: float, active=None) -> wp.array:
        """(B, L * M) contact points of every link whose samples lie within ``tol`` [m] of ``obj`` (an
        ``ObjectData``), from the batch's last ``gaps``; also the contacts of the device epsilon."""
        b = self.batch
        wp.launch(kh.patch_kernel, (b.B, b.L),
                  inputs=[self.links, b.point_gap, b.nn_index, b.link_gap, b.link_index, obj.points, float(tol),
                          b.cfg.patch_separation,
                          b.all_active if active is None else active],
                  outputs=[self.patch], device=b.device)
        return self.patch

    def forces(self, obj, active) -> dict:
        """Squeeze torques, squeeze imbalance, resistance margin and opposition of the grasps ``active`` (B,)
        int, from the contacts of the last :meth:`patches`, at the batch's current body poses.

        Returns:
            ``squeeze_torque`` (B, J) float32 [N m or N], ``squeeze_imbalance`` (B,) float32, ``resist_margin``
            (B,) float32, ``opposed`` (B,) bool, ``squeeze_friction`` (B,) float32, the largest |f_t| / f_n of the
            squeeze's contact forces (zeros where not active).
        """
        b, cfg = self.batch, self.batch.cfg
        p = kh.HoldParams()
        p.mu, p.kappa, p.iterations = cfg.mu, cfg.force_residual_weight, cfg.force_iterations
        p.disturbance = cfg.disturbance_per_mass * cfg.object_mass
        p.arm, p.squeeze_effort = cfg.disturbance_arm, cfg.squeeze_effort
        p.opposition_cos = float(np.cos(np.radians(cfg.opposition_angle)))
        p.tangent_weight = cfg.squeeze_friction_weight
        p.torque_scale, p.center = obj.r_max, obj.center
        b.forward_kinematics(record=False)
        wp.launch(kh.hold_kernel, b.B,
                  inputs=[b.hd, self.links, p, b.body_X, self.patch, obj.points, obj.normals, active, self.forces_buf,
                          self.prev, self.grip, self.tau, self.normal],
                  outputs=[self.squeeze, self.imbalance, self.resist, self.opposed, self.friction], device=b.device)
        return {"squeeze_torque": self.squeeze.numpy().copy(), "squeeze_imbalance": self.imbalance.numpy().copy(),
                "resist_margin": self.resist.numpy().copy(), "opposed": self.opposed.numpy().astype(bool),
                "squeeze_friction": self.friction.numpy().copy()}

    def pregrasp(self, obj, active, open_q: np.ndarray, iterations: int = 5) -> tuple[np.ndarray, np.ndarray]:
        """Pregrasps of the grasps ``active`` (B,) int: the wrist moved back along its approach axis by
        ``config.pregrasp_backoff``, and there each finger opened the least fraction of the way to ``open_q``
        (J,) at which every link it moves clears ``obj`` by ``config.pregrasp_gap``, to 1/2**(``iterations``
        - 1) of the way (bisection). The batch's wrists and joints are restored afterwards.

        Returns:
            (B, 7) float32 wrist poses and (B, J) float32 joints of the pregrasps.
        """
        b, cfg, d = self.batch, self.batch.cfg, self.batch.device
        target = float(cfg.pregrasp_gap)
        wp.copy(self.q_grasp, b.q)
        wp.copy(self.wrist_grasp, b.wrist_pos)
        wp.launch(kh.backoff_kernel, b.B, inputs=[wp.vec3(*np.asarray(b.hand.approach, np.float32)),
                  float(cfg.pregrasp_backoff), b.wrist_quat, active], outputs=[b.wrist_pos], device=d)
        b.gaps(obj, active)
        wp.launch(kh.pregrasp_start_kernel, (b.B, self.G), inputs=[self.group_links, b.link_gap, target, active],
                  outputs=[self.s_lo, self.s_hi, self.s_now], device=d)
        q_open = wp.array(np.asarray(open_q, np.float32), dtype=float, device=d)
        for _ in range(iterations):
            wp.launch(kh.pregrasp_set_kernel, (b.B, b.J), inputs=[self.joint_group, self.q_grasp, q_open, self.s_now],
                      outputs=[b.q], device=d)
            b.gaps(obj, active, closing=True)  # only the fingers move: the rest keeps its gaps of the backed-off wrist
            wp.launch(kh.pregrasp_update_kernel, (b.B, self.G), inputs=[self.group_links, b.link_gap, target, active],
                      outputs=[self.s_lo, self.s_hi, self.s_now], device=d)
        wp.launch(kh.pregrasp_set_kernel, (b.B, b.J), inputs=[self.joint_group, self.q_grasp, q_open, self.s_hi],
                  outputs=[b.q], device=d)
        wrist, q_pre = b.get_state()
        wp.copy(b.q, self.q_grasp)
        wp.copy(b.wrist_pos, self.wrist_grasp)
        return wrist, q_pre
