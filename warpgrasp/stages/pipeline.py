"""Every stage of one planning pass over B hypotheses on one device, sharing one ``PlanState`` and one
``Measure``; each stage allocates only its own buffers. ``Planner.plan`` and ``refine`` run them in order:

    sampling -> descent -> approach -> closing -> check (collision, force closure) -> hold
"""

from __future__ import annotations

import numpy as np
import warp as wp

from .approach import Approach, ApproachSettings
from .check import Check, CheckSettings
from .closing import Closing, ClosingSettings
from .descent import Descent, DescentSettings
from .energy import Energy, energy_params
from .hold import HoldSettings, HoldStage
from .measure import Measure, MeasureSettings
from .objects import ObjectData
from .state import HandArrays, PlanState

__all__ = ["Stages"]


class Stages:
    """The state and stages of B hypotheses of one hand on one device.

    Args:
        hand: the ``Hand``.
        config: a ``PlannerConfig`` with the hand's presets filled (``PlannerConfig.for_hand``).
        num: hypotheses B.
        device: Warp device.
        open_q: (J,) the starts' open hand (``Sampling.open_q``, inside the joint band) [rad or m]: the approach
            reopens to it and the pregrasp opens towards it when ``config.reopen_full`` is off, else both use the
            hand's own open pose (``Hand.open_q``).

    Attributes:
        state, measure, energy, descent, approach, closing, check, hold: the ``PlanState``, its ``Measure``
            and ``Energy``, and the stages.
    """

    def __init__(self, hand, config, num: int, device, open_q: np.ndarray):
        arrays = HandArrays.build(hand, config.joint_band, device)
        if config.reopen_full:  # the geometric stages are not bound to the descent's joint band
            open_q = np.asarray(hand.open_q, np.float32)
        self.B = int(num)
        self.state = state = PlanState.allocate(hand, num, device)
        self.measure = measure = Measure(hand, arrays, MeasureSettings.from_config(config), state)
        self.energy = energy = Energy(arrays, energy_params(hand, config), state, measure)
        self.descent = Descent(arrays, DescentSettings.from_config(config), state, measure, energy)
        self.approach = Approach(hand, arrays, ApproachSettings.from_config(config), state, measure, open_q)
        self.closing = Closing(hand, arrays, ClosingSettings.from_config(config), state, measure)
        self.check = Check(hand, arrays, CheckSettings.from_config(config), state, measure, energy)
        self.hold = HoldStage(hand, arrays, HoldSettings.from_config(config), state, measure, open_q)
        self.obstacle_clearance = float(config.obstacle_clearance)

    def test(self, obj: ObjectData, converged: np.ndarray, settled_mask: np.ndarray | None, start_dropped: np.ndarray,
             obstacles: ObjectData | None = None) -> dict:
        """The last stages of a pass, after the descent, approach and closing: the validity test (``check``),
        the hold stage on the valid hypotheses and, with ``obstacles``, the obstacle test (and the final E*'s
        obstacle barrier).

        Returns:
            The GraspSet columns of every hypothesis by name (``CheckResult`` and ``HoldResult`` fields and
            ``obstacle_collision``); ``valid`` also requires the hold stage's admission and no obstacle hit.
        """
        checked = self.check.run(obj, converged, settled_mask, start_dropped, obstacles)
        held = self.hold.run(obj, checked.valid, obstacles)
        clear = self.obstacle_clearance
        blocked = self.check.obstacle_collision(obstacles, clear)  # last: it re-matches against the obstacles
        if obstacles is not None and clear > 0:  # and at the squeeze, where fingers that touch nothing close to
            blocked |= self._at_joints(held.squeeze_joints,  # the grasp's own joints where the hold stage did not run
                                       lambda: self.check.obstacle_collision(obstacles, clear))
        valid = checked.valid & self.hold.admitted(held) & ~blocked
        return {**vars(checked), "valid": valid, "obstacle_collision": blocked, **held.columns()}

    def _at_joints(self, q: np.ndarray, test):
        """``test()`` with the state's joints set to ``q`` (B, J), then the joints (and bodies) restored."""
        d = self.state.device
        saved = wp.clone(self.state.q)
        wp.copy(self.state.q, wp.array(np.ascontiguousarray(q, np.float32), dtype=float, device=d))
        try:
            return test()
        finally:
            wp.copy(self.state.q, saved)
            self.measure.forward_kinematics(record=False)


def settled(touching: np.ndarray | None, closed: np.ndarray | None) -> np.ndarray | None:
    """(B,) bool the hypotheses the approach (``touching``) and the closing (``closed``) stages left at rest, of
    those stages that ran (None where skipped); None when neither ran."""
    ran = [x for x in (touching, closed) if x is not None]
    if not ran:
        return None
    out = ran[0].copy()
    for x in ran[1:]:
        out &= x
    return out
