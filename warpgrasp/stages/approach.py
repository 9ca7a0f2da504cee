"""The approach stage: the fingers open, then every wrist moves along its approach axis until the hand touches
the object (``kernels.approach``); among obstacles it stops at them too, and fingers that touch them while the
hand does not touch the object curl (pre-shaping)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from ..hand.setup import ROLE_CLOSE
from ..kernels import approach as ka
from .measure import Measure
from .objects import ObjectData
from .state import HandArrays, PlanState

__all__ = ["Approach", "ApproachSettings", "open_clear"]

PRESHAPE_SHARE = 0.5  # one pre-shaping move closes a joint by this share of its first closing step
REOPEN_ROUNDS = 8  # among obstacles the fingers reopen in this many shares, each tested against them
OBSTACLE_ROOM = 2  # among obstacles the stage takes this many times its steps (room for pre-shaping moves)


@dataclass(frozen=True)
class ApproachSettings:
    """The ``PlannerConfig`` fields of the approach (units there): ``approach_iterations``, ``approach_step``,
    ``reopen``, ``contact_tolerance``, ``stage_overlap``, ``closing_step`` (the pre-shaping step's scale) and
    ``obstacle_d_hat`` (the clearance the reopened fingers keep from obstacles)."""

    iterations: int
    step: float
    reopen: bool
    contact_tolerance: float
    stage_overlap: float
    closing_step: float
    obstacle_d_hat: float

    @classmethod
    def from_config(cls, cfg) -> ApproachSettings:
        return cls(cfg.approach_iterations, cfg.approach_step, cfg.reopen, cfg.contact_tolerance, cfg.stage_overlap,
                   cfg.closing_step, cfg.obstacle_d_hat)


class Approach:
    """Buffers and launches of the approach stage on a :class:`PlanState` (its ``live`` hypotheses).

    Args:
        hand: the ``Hand``.
        arrays: its ``HandArrays``.
        settings: ``ApproachSettings``.
        state: the ``PlanState`` moved.
        measure: its ``Measure`` (link gaps).
        open_q: (J,) the open hand the closing joints open to first (``settings.reopen``) [rad or m].
    """

    def __init__(self, hand, arrays: HandArrays, settings: ApproachSettings, state: PlanState, measure: Measure,
                 open_q: np.ndarray):
        self.hand, self.arrays, self.settings, self.state, self.measure = hand, arrays, settings, state, measure
        self.open_q = np.asarray(open_q, np.float32)
        d, B = state.device, state.B
        self.step = wp.zeros(B, dtype=float, device=d)
        """(B,) current step along the approach axis [m]."""
        self.status = wp.zeros(B, dtype=int, device=d)
        """(B,) ``kernels.contact.CLOSE_MOVING`` until the hand touches (``CLOSE_TOUCHING``)."""
        self.last = wp.zeros(B, dtype=int, device=d)
        self.moving = wp.zeros(B, dtype=int, device=d)
        self.no_hold = wp.zeros(B, dtype=int, device=d)  # the step's hold mask without obstacles
        self.curled = None  # (B,) pre-shaping moves among obstacles, allocated on first use
        self.preshape_step = None  # (J,) the joint step of one pre-shaping move [rad or m]

    def run(self, obj: ObjectData, obstacles: ObjectData | None = None) -> np.ndarray | None:
        """Open the closing joints (``reopen``; among obstacles as far as they allow, see ``_reopen_clear``),
        then ``iterations`` approach steps from ``step`` [m].

        Returns:
            (B,) bool: the hand touches at the end; None when ``iterations`` is 0 (the stage is skipped).
        """
        cfg, s, d = self.settings, self.state, self.state.device
        if not cfg.iterations:
            return None
        if cfg.reopen and obstacles is not None:
            self._reopen_clear(obstacles)
        elif cfg.reopen:
            q = s.q.numpy()
            closes = self.hand.joint_role == ROLE_CLOSE
            q[:, closes] = self.open_q[closes]
            wp.copy(s.q, wp.array(q, dtype=float, device=d))
        if obstacles is not None and self.curled is None:
            self.curled = wp.zeros(s.B, dtype=int, device=d)
            step0 = (cfg.closing_step * (self.hand.joint_upper - self.hand.joint_lower)).astype(np.float32)
            self.preshape_step = wp.array(PRESHAPE_SHARE * step0, dtype=float, device=d)
        self.step.fill_(float(cfg.step))
        self.status.zero_()
        self.last.zero_()
        a = wp.vec3(*np.asarray(self.hand.approach, np.float32))
        # without obstacles a hypothesis that touched never moves again, so only the others are re-measured
        # (among obstacles pre-shaping can set a touching one moving again)
        moving = self.moving if obstacles is None else s.live
        for _ in range(cfg.iterations * (OBSTACLE_ROOM if obstacles is not None else 1)):
            if obstacles is None:
                wp.launch(ka.approach_moving_kernel, s.B, inputs=[s.live, self.status], outputs=[moving], device=d)
            self.measure.stage_gaps(obj, obstacles, moving)
            if obstacles is not None:
                self._preshape(moving)
                self.measure.nearer_obstacle(moving)
            hold = self.curled if obstacles is not None else self.no_hold
            wp.launch(ka.approach_step_kernel, s.B,
                      inputs=[self.measure.link_gap, a, cfg.contact_tolerance, cfg.stage_overlap, moving, hold],
                      outputs=[s.wrist_pos, s.wrist_quat, self.step, self.status, self.last], device=d)
        return self.status.numpy() == 1

    def _reopen_clear(self, obstacles: ObjectData):
        """Among obstacles the reopened fingers open only as far as the obstacles allow (``open_clear`` from the
        descent's joints towards ``open_q``). A finger beside the table keeps part of its curl, so neither the
        approach stops where open fingertips meet the table nor the closing sweeps them through it."""
        s = self.state
        q_to = wp.array(np.tile(self.open_q, (s.B, 1)), dtype=float, device=s.device)
        open_clear(self.arrays.links, s, self.measure, obstacles, q_to, self.settings.obstacle_d_hat)

    def _preshape(self, active):
        """Closing joints whose links touch an obstacle while the hand does not touch the object close by one
        pre-shaping step (``kernels.approach.preshape_step_kernel``)."""
        m, a, s = self.measure, self.arrays, self.state
        wp.launch(ka.preshape_step_kernel, s.B,
                  inputs=[a.links, m.link_gap, m.obstacle_gap, a.limits.lower, a.limits.upper,
                          self.settings.contact_tolerance, self.preshape_step, active],
                  outputs=[s.q, self.status, self.curled], device=s.device)


def open_clear(links, state: PlanState, measure: Measure, obstacles: ObjectData, q_to: wp.array, clearance: float,
               active=None, rounds: int = REOPEN_ROUNDS):
    """Open the closing joints of ``state``'s hypotheses ``active`` (B,) int (``live`` if None; ``links`` the
    hand's ``kernels.contact.HandLinks``, ``HandArrays.links``, and ``measure`` the state's) from their
    current values towards ``q_to`` (B, J) as far as ``obstacles`` allow: in ``rounds`` shares of the way, each
    joint stopping at the last share at which every link it moves kept ``clearance`` [m] (or its gap at the
    start, if smaller) from the obstacles (``kernels.approach.reopen_sweep_kernel``), so the way back to the
    start is clear of them too. The approach's reopening and the pregrasp among obstacles
    (``HoldStage.pregrasp``) use it; ``state.q`` ends at the result, the wrists are not moved."""
    s, m, d = state, measure, state.device
    active = s.live if active is None else active
    q_from = wp.clone(s.q)
    m.gaps(obstacles, active)
    start_gap = wp.clone(m.link_gap)
    J = s.q.shape[1]
    opening = wp.zeros((s.B, J), dtype=float, device=d)
    blocked = wp.zeros((s.B, J), dtype=int, device=d)
    for r in range(rounds + 1):
        # round 0 only sets the first share; round r measures share r / rounds and tries share (r + 1) / rounds
        if r:
            m.gaps(obstacles, active)
        wp.launch(ka.reopen_sweep_kernel, s.B,
                  inputs=[links, m.link_gap if r else start_gap, start_gap, q_from, q_to, float(clearance),
                          r / rounds, min(r + 1, rounds) / rounds, active],
                  outputs=[blocked, opening, s.q], device=d)
