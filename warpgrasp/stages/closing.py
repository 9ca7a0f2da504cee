"""The closing stage (auto-grasp): every closing joint advances until a link it moves touches the object
(proximal joints stop, distal ones wrap; overshoots back off), coupled fingers are centred by the wrist, and
closing joints none of whose links touch go back to where they started (``kernels.closing``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from ..hand.setup import ROLE_CLOSE
from ..kernels import closing as kc
from ..kernels.contact import CLOSE_MOVING
from .measure import Measure
from .objects import ObjectData
from .state import HandArrays, PlanState

__all__ = ["Closing", "ClosingSettings", "coupled_fingers"]

CENTER_MAX_SHIFT = 0.02  # largest wrist shift of one centring step of coupled fingers [m]


def coupled_fingers(hand) -> tuple[np.ndarray, np.ndarray] | None:
    """Fingertip bodies (T,) and the links on each one's chain below the palm (T, L) when some closing joint
    moves several fingertips (a parallel jaw, a mimic-coupled gripper: the closing stage centres the wrist
    between them); None for hands whose every closing joint moves one fingertip."""
    tree, links = hand.tree, np.asarray(hand.joint_links, bool)
    tips = np.asarray(hand.tip_bodies)
    tip_link = np.isin(tree.link_body, tips)
    closes = np.asarray(hand.joint_role) == ROLE_CLOSE
    # fingertip bodies each closing joint moves (a fingertip body may carry several links)
    if not any(len(np.unique(tree.link_body[row & tip_link])) >= 2 for row in links[closes]):
        return None
    chains = np.zeros((len(tips), len(hand.link_names)), np.int32)
    for t, tip in enumerate(tips):
        body = int(tip)
        while body not in (hand.palm_body, 0, -1):
            chains[t, tree.link_body == body] = 1
            body = int(tree.body_parent[body])
    return tips.astype(np.int32), chains


@dataclass(frozen=True)
class ClosingSettings:
    """The ``PlannerConfig`` fields of the closing stage (units there): ``closing_iterations``,
    ``closing_step``, ``contact_tolerance``, ``stage_overlap``, and the validity test's
    ``penetration_tolerance`` and ``fc_contact_tolerance`` (the band of :meth:`Closing._at_rest`)."""

    iterations: int
    step: float
    contact_tolerance: float
    stage_overlap: float
    penetration_tolerance: float
    fc_contact_tolerance: float

    @classmethod
    def from_config(cls, cfg) -> ClosingSettings:
        return cls(cfg.closing_iterations, cfg.closing_step, cfg.contact_tolerance, cfg.stage_overlap,
                   cfg.penetration_tolerance, cfg.fc_contact_tolerance)


class Closing:
    """Buffers and launches of the closing stage on a :class:`PlanState` (its ``live`` hypotheses).

    Args:
        hand: the ``Hand``.
        arrays: its ``HandArrays``.
        settings: ``ClosingSettings``.
        state: the ``PlanState`` moved.
        measure: its ``Measure`` (link gaps).
    """

    def __init__(self, hand, arrays: HandArrays, settings: ClosingSettings, state: PlanState, measure: Measure):
        self.hand, self.arrays, self.settings, self.state, self.measure = hand, arrays, settings, state, measure
        d, B, J = state.device, state.B, state.q.shape[1]
        span = hand.joint_upper - hand.joint_lower
        self.step0 = (settings.step * span).astype(np.float32)  # first step of each joint (only closing joints step)
        self.step0_d = wp.array(self.step0, dtype=float, device=d)
        self.step = wp.zeros((B, J), dtype=float, device=d)
        """(B, J) current step of each joint [rad or m]."""
        self.status = wp.zeros((B, J), dtype=int, device=d)
        """(B, J) ``kernels.contact.CLOSE_MOVING``, ``CLOSE_TOUCHING`` or ``CLOSE_LIMIT`` per joint."""
        self.q_before = wp.zeros((B, J), dtype=float, device=d)
        self.q_measured = wp.zeros((B, J), dtype=float, device=d)
        """(B, J) joints at each hypothesis' last gap measurement (only the links they moved are re-measured)."""
        self.moving = wp.zeros(B, dtype=int, device=d)
        coupled = coupled_fingers(hand)
        self.coupled = None
        """``kernels.closing.CoupledFingers`` of hands whose closing joints move fingertips together, else None."""
        if coupled is not None:
            self.coupled = kc.CoupledFingers()
            self.coupled.tip_body = wp.array(coupled[0], dtype=int, device=d)
            self.coupled.tip_links = wp.array(coupled[1], dtype=int, device=d)
        links = np.asarray(hand.joint_links, bool)  # (J, L)
        self._joint_links = links
        self._joint_tips = []  # (closing joint, (T_j, L) links of each fingertip it moves) where it moves >= 2
        for j in np.flatnonzero(hand.joint_role == ROLE_CLOSE) if coupled is not None else ():
            tips = coupled[1].astype(bool) & links[j]
            tips = tips[tips.any(axis=1)]
            if len(tips) >= 2:
                self._joint_tips.append((int(j), tips))

    def run(self, obj: ObjectData, obstacles: ObjectData | None = None) -> np.ndarray | None:
        """``iterations`` auto-grasp steps (``kernels.closing.closing_step_kernel``), then closing joints none of
        whose links touch go back to where they started. With ``obstacles`` a joint also stops where a link it
        moves touches them.

        Returns:
            (B,) bool: no closing joint is still moving, or would stop at its next step (the grasp is a fixed
            point of the stage, :meth:`_at_rest`); None when ``iterations`` is 0 (the stage is skipped).
        """
        cfg, s, m, d = self.settings, self.state, self.measure, self.state.device
        if not cfg.iterations:
            return None
        hl = self.arrays.links
        wp.copy(self.q_before, s.q)
        wp.copy(self.step, wp.array(np.tile(self.step0, (s.B, 1)), dtype=float, device=d))
        self.status.zero_()
        moving = self.moving
        wp.copy(self.q_measured, s.q)
        for it in range(cfg.iterations):
            # hypotheses none of whose closing joints still moves are not re-measured, nor (after the first
            # measurement) the links no joint moved since the last one (centring moves the wrist: all)
            wp.launch(kc.closing_moving_kernel, s.B, inputs=[hl, s.live, self.status], outputs=[moving], device=d)
            self._gaps(obj, obstacles, moving, since_last=it > 0 and self.coupled is None)
            wp.launch(kc.closing_step_kernel, (s.B, s.q.shape[1]),
                      inputs=[hl, m.link_gap, self.arrays.limits.lower, self.arrays.limits.upper, cfg.contact_tolerance,
                              cfg.stage_overlap, moving],
                      outputs=[s.q, self.step, self.status], device=d)
            if self.coupled is not None:  # fingers of one joint that close against each other: centre the wrist
                wp.launch(kc.center_step_kernel, s.B,
                          inputs=[self.arrays.data, hl, self.coupled, m.link_gap, s.body_X, cfg.contact_tolerance,
                                  CENTER_MAX_SHIFT, self.step0_d, moving],
                          outputs=[s.wrist_pos, self.status, self.step], device=d)
        self._gaps(obj, obstacles, s.live, since_last=self.coupled is None)
        wp.launch(kc.closing_restore_kernel, (s.B, s.q.shape[1]),
                  inputs=[hl, m.link_gap, cfg.contact_tolerance, self.q_before, s.live],
                  outputs=[s.q], device=d)
        return self._at_rest(self.status.numpy(), m.link_gap.numpy())

    def _at_rest(self, status: np.ndarray, gap: np.ndarray) -> np.ndarray:
        """(B,) bool: the closing is at rest. A joint the loop left moving (``status`` (B, J)) counts as at rest
        when what is left of its search lies inside the validity test's own resolution: its nearest link within
        [-``penetration_tolerance``, ``fc_contact_tolerance``] of the object (``gap`` (B, L), the last
        measurement) and, for coupled fingers, every fingertip it moves within ``fc_contact_tolerance`` (the
        bracketing and the centring only move such a grasp by less than the test tells apart)."""
        cfg, hand = self.settings, self.hand
        jgap = np.where(self._joint_links[None], gap[:, None, :], np.inf).min(axis=2)  # (B, J)
        rest = (jgap >= -cfg.penetration_tolerance) & (jgap <= cfg.fc_contact_tolerance)
        for j, tips in self._joint_tips:
            tip_gap = np.where(tips[None], gap[:, None, :], np.inf).min(axis=2)  # (B, T_j)
            rest[:, j] &= (tip_gap <= cfg.fc_contact_tolerance).all(axis=1)
        still = (status == int(CLOSE_MOVING)) & (hand.joint_role == ROLE_CLOSE)[None]
        return ~(still & ~rest).any(axis=1)

    def _gaps(self, obj, obstacles, active, since_last: bool):
        """Link gaps of ``active`` (B,) int; with ``since_last`` (and no obstacles) only the links a joint moved
        since the hypothesis' last measurement are re-measured (``kernels.closing.closing_moved_kernel``)."""
        masks = None
        if since_last and obstacles is None:
            masks = self.measure.moved_masks()
            wp.launch(kc.closing_moved_kernel, self.state.B, inputs=[self.arrays.links, self.state.q, active],
                      outputs=[self.q_measured, *masks], device=self.state.device)
        elif obstacles is None:
            wp.copy(self.q_measured, self.state.q)  # a full measurement (only ``active`` rows matter next)
        self.measure.stage_gaps(obj, obstacles, active, masks=masks)
        if obstacles is not None:
            self.measure.nearer_obstacle(active)
