"""What flows through the planning stages: the per-hypothesis state (``PlanState``) and the hand's read-only
device arrays every stage launches with (``HandArrays``).

B hypotheses, J actuated joints, NB bodies. Quaternions are (x, y, z, w), as in Warp.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from ..kernels.optim import JointLimits

__all__ = ["PlanState", "HandArrays"]

_NO_ENERGY = 1.0e30  # E* before the first descent step: any first step counts as a change


@dataclass(frozen=True)
class HandArrays:
    """A hand's read-only arrays on one device, for one config's joint-barrier band.

    Attributes:
        data: ``kernels.fk.HandData`` (kinematic tree, samples, palmar weights).
        boxes: ``kernels.collision.HandBoxes`` (collision shapes, hulls, self-collision pairs).
        links: ``kernels.contact.HandLinks`` (per-link sample and shape layout, joint roles).
        limits: ``kernels.optim.JointLimits``: (J,) limits [rad or m], joint-barrier bands (0 for locked
            joints) and 1 / 0 for the joints the optimiser moves / the locked ones (a wrist above the palm).
    """

    data: object
    boxes: object
    links: object
    limits: JointLimits

    @classmethod
    def build(cls, hand, joint_band: float, device) -> HandArrays:
        """The arrays of ``hand`` on ``device``; ``joint_band`` is the barrier width as a fraction of each range."""
        d = wp.get_device(device)
        hd, hb = hand.device_data(d)
        lo, hi = hand.joint_lower, hand.joint_upper
        locked = np.asarray(getattr(hand, "locked_joint", np.zeros(len(lo), bool)), bool)
        # locked joints (a wrist above the palm) are neither stepped nor held off their limits by the barrier
        band = np.where(locked, 0.0, joint_band * (hi - lo)).astype(np.float32)
        limits = JointLimits()
        limits.lower = wp.array(lo, dtype=float, device=d)
        limits.upper = wp.array(hi, dtype=float, device=d)
        limits.band = wp.array(band, dtype=float, device=d)
        limits.free = wp.array((~locked).astype(np.float32), dtype=float, device=d)
        return cls(hd, hb, hand.link_data(d), limits)


@dataclass
class PlanState:
    """The per-hypothesis device arrays the stages read and update (B hypotheses).

    ``wrist_pos``, ``wrist_quat``, ``wrist_dw``, ``q``, ``body_X`` and ``energy`` have ``requires_grad`` (the
    energy is differentiable in the pose and the joints); the rest are bookkeeping.
    """

    wrist_pos: wp.array
    """(B,) vec3 wrist (root link) positions [m], object frame."""
    wrist_quat: wp.array
    """(B,) quat wrist orientations (x, y, z, w), normalised where used."""
    wrist_dw: wp.array
    """(B,) vec3 world-frame rotation offsets [rad], kept at zero: the tape's handle on the rotation gradient."""
    q: wp.array
    """(B, J) float actuated joints [rad or m]."""
    body_X: wp.array
    """(B, NB) transform body poses of the last forward kinematics."""
    energy: wp.array
    """(B,) float E* of the last energy evaluation or descent step."""
    energy_prev: wp.array
    """(B,) float E* before the last descent step (its convergence test)."""
    step_count: wp.array
    """(1,) int descent steps taken (on the device, so a captured graph counts on)."""
    active: wp.array
    """(B,) int 1 for hypotheses the descent still moves (0 once converged or dropped)."""
    live: wp.array
    """(B,) int 1 for hypotheses not dropped at the start (the approach and the closing move these)."""
    all_active: wp.array
    """(B,) int ones: every hypothesis."""
    converged: wp.array
    """(B,) int 1 where the descent converged."""

    @property
    def B(self) -> int:
        """Hypotheses."""
        return self.wrist_pos.shape[0]

    @property
    def device(self):
        return self.wrist_pos.device

    @classmethod
    def allocate(cls, hand, num: int, device, **arrays) -> PlanState:
        """Zeroed state for ``num`` hypotheses of ``hand`` on ``device``; ``arrays`` (e.g. ``wrist_pos``,
        ``wrist_quat``, ``q``) take the caller's arrays instead of fresh ones (``Planner.energy_arrays``)."""
        d = wp.get_device(device)
        B, J, NB = int(num), len(hand.joint_names), hand.tree.num_bodies
        fresh = {
            "wrist_pos": lambda: wp.zeros(B, dtype=wp.vec3, device=d, requires_grad=True),
            "wrist_quat": lambda: wp.zeros(B, dtype=wp.quat, device=d, requires_grad=True),
            "wrist_dw": lambda: wp.zeros(B, dtype=wp.vec3, device=d, requires_grad=True),
            "q": lambda: wp.zeros((B, J), dtype=float, device=d, requires_grad=True),
            "body_X": lambda: wp.zeros((B, NB), dtype=wp.transform, device=d, requires_grad=True),
            "energy": lambda: wp.zeros(B, dtype=float, device=d, requires_grad=True),
            "energy_prev": lambda: wp.full(B, _NO_ENERGY, dtype=float, device=d),
            "step_count": lambda: wp.zeros(1, dtype=int, device=d),
            "active": lambda: wp.ones(B, dtype=int, device=d),
            "live": lambda: wp.ones(B, dtype=int, device=d),
            "all_active": lambda: wp.ones(B, dtype=int, device=d),
            "converged": lambda: wp.zeros(B, dtype=int, device=d),
        }
        unknown = set(arrays) - set(fresh)
        if unknown:
            raise TypeError(f"PlanState.allocate got unknown arrays {sorted(unknown)}")
        return cls(**{k: arrays[k] if k in arrays else make() for k, make in fresh.items()})

    def load(self, wrist_pose: np.ndarray, q: np.ndarray, active: np.ndarray | None = None):
        """Load poses (B, 7) [m, (x, y, z, w)] and joints (B, J); ``active`` (B,) bool (all if None) also sets
        ``live``; the descent's bookkeeping (converged, previous energy, step count) starts over."""
        d = self.device
        wp.copy(self.wrist_pos, wp.array(np.ascontiguousarray(wrist_pose[:, :3], np.float32), dtype=wp.vec3, device=d))
        wp.copy(self.wrist_quat, wp.array(np.ascontiguousarray(wrist_pose[:, 3:], np.float32), dtype=wp.quat, device=d))
        wp.copy(self.q, wp.array(np.ascontiguousarray(q, np.float32), dtype=float, device=d))
        self.wrist_dw.zero_()
        act = np.ones(self.B, np.int32) if active is None else np.asarray(active, np.int32)
        wp.copy(self.active, wp.array(act, dtype=int, device=d))
        wp.copy(self.live, self.active)
        self.converged.zero_()
        self.energy_prev.fill_(_NO_ENERGY)
        self.step_count.zero_()

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Current wrist poses (B, 7) with unit quaternions and joints (B, J), float32 host copies."""
        quat = self.wrist_quat.numpy().copy()
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
        return np.concatenate([self.wrist_pos.numpy(), quat], 1).astype(np.float32), self.q.numpy().copy()
