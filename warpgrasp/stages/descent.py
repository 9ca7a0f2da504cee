"""The descent stage (Algorithm 1 of DiPGrasp): windows of gradient steps of E* on (R, t, q), the nearest
neighbours and contacts re-matched before each window; a hypothesis stops once |dE*| < eps0. Among obstacles
E* has the obstacle barrier E_obs, whose matches are re-made with the object's.

Each step is the analytic gradient of ``kernels.descent`` (two launches) or, with ``taped``, the tape's
forward and backward (``kernels.optim.step_kernel``), then the configured update rule. On CUDA one window is
captured as a graph and replayed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from ..kernels import descent as kd
from ..kernels import optim as ko
from .energy import Energy
from .measure import Measure
from .objects import ObjectData
from .state import HandArrays, PlanState

__all__ = ["Descent", "DescentSettings"]

GRAPH_ON_CPU = False  # tests set this to exercise graph capture on the CPU device
_OPT_CODES = {"sgd": ko.OPT_SGD, "momentum": ko.OPT_MOMENTUM, "adam": ko.OPT_ADAM}  # Optimizer -> kernel code


@dataclass(frozen=True)
class DescentSettings:
    """The ``PlannerConfig`` fields of the descent (units and meaning there)."""

    outer_iterations: int
    inner_iterations: int
    check_every: int
    cuda_graph: bool
    taped: bool
    lr_t: float
    lr_r: float
    lr_q: float
    decay: float
    max_step_t: float
    max_step_r: float
    max_step_q: float
    optimizer: str
    beta1: float
    beta2: float
    eps0: float
    min_steps: int

    @classmethod
    def from_config(cls, cfg) -> DescentSettings:
        return cls(cfg.outer_iterations, cfg.inner_iterations, cfg.check_every, cfg.cuda_graph, cfg.taped_descent,
                   cfg.lr_t, cfg.lr_r, cfg.lr_q, cfg.decay, cfg.max_step_t, cfg.max_step_r, cfg.max_step_q,
                   cfg.optimizer.value, cfg.beta1, cfg.beta2, cfg.eps0, cfg.min_steps)

    @property
    def steps(self) -> int:
        """Gradient steps of one planning call: ``outer_iterations`` windows of ``inner_iterations``."""
        return self.outer_iterations * self.inner_iterations

    def step_params(self) -> ko.StepParams:
        """The update rule's ``StepParams`` struct."""
        sp = ko.StepParams()
        sp.lr_t, sp.lr_r, sp.lr_q, sp.decay = self.lr_t, self.lr_r, self.lr_q, self.decay
        sp.max_t, sp.max_r, sp.max_q = self.max_step_t, self.max_step_r, self.max_step_q
        sp.optimizer = _OPT_CODES[self.optimizer]
        sp.beta1, sp.beta2, sp.eps0, sp.min_steps = self.beta1, self.beta2, self.eps0, self.min_steps
        return sp


class Descent:
    """Gradient steps of E* on a :class:`PlanState` (its ``active`` hypotheses).

    Args:
        arrays: the hand's ``HandArrays``.
        settings: ``DescentSettings``.
        state: the ``PlanState`` moved.
        measure: its ``Measure`` (matches and contacts of each window).
        energy: its ``Energy`` (the taped step's objective and parameters).
    """

    def __init__(self, arrays: HandArrays, settings: DescentSettings, state: PlanState, measure: Measure,
                 energy: Energy):
        self.arrays, self.settings, self.state, self.measure, self.energy = arrays, settings, state, measure, energy
        self.step_params = settings.step_params()
        d, B, J, NB = state.device, state.B, state.q.shape[1], state.body_X.shape[1]
        self.m = wp.zeros((B, 6 + J), dtype=float, device=d)
        """(B, 6 + J) optimiser first moments."""
        self.v = wp.zeros((B, 6 + J), dtype=float, device=d)
        """(B, 6 + J) optimiser second moments."""
        self.body_energy = wp.zeros((B, NB), dtype=float, device=d)
        """(B, NB) per-body energies of the analytic step."""
        self.body_force = wp.zeros((B, NB), dtype=wp.vec3, device=d)
        """(B, NB) per-body gradient forces."""
        self.body_torque = wp.zeros((B, NB), dtype=wp.vec3, device=d)
        """(B, NB) per-body gradient torques about the origin."""
        self.grad_q = wp.zeros((B, J), dtype=float, device=d)
        self.ones = wp.ones(B, dtype=float, device=d)
        """(B,) the taped step's energy adjoint."""

    def step(self, obj: ObjectData, obstacles: ObjectData | None = None):
        """One gradient step of every active hypothesis: E* and its analytic gradient (``kernels.descent``, two
        launches), or with ``taped`` the tape's forward + backward, then the update. With ``obstacles`` (matched
        by ``Measure.match_obstacles``) E* has the obstacle barrier where ``w_obstacle`` > 0."""
        if self.settings.taped:
            return self.step_taped(obj, obstacles)
        s, a, d = self.state, self.arrays, self.state.device
        obstacles = self.energy.obstacle_term(obstacles)
        ep = self.energy.params(obj, obstacles)
        wp.launch(kd.body_energy_kernel, (s.B, s.body_X.shape[1]),
                  inputs=[a.data, ep, s.wrist_pos, s.wrist_quat, s.wrist_dw, s.q, obj.points, obj.normals,
                          self.measure.nn_index, self.energy.obstacle_matches(obstacles), s.active],
                  outputs=[s.body_X, self.body_energy, self.body_force, self.body_torque], device=d, record_tape=False)
        wp.launch(kd.descent_step_kernel, s.B,
                  inputs=[a.data, ep, self.step_params, a.limits, s.step_count, s.body_X, self.body_energy,
                          self.measure.contacts, obj.center],
                  outputs=[self.body_force, self.body_torque, s.wrist_pos, s.wrist_quat, s.q, self.grad_q, self.m,
                           self.v, s.energy_prev, s.energy, s.active, s.converged], device=d, record_tape=False)
        wp.launch(ko.advance_counter_kernel, 1, inputs=[s.step_count], device=d, record_tape=False)

    def step_taped(self, obj: ObjectData, obstacles: ObjectData | None = None):
        """One gradient step of every active hypothesis from the tape (forward + backward + update): the
        reference the analytic ``step`` is tested against."""
        s, a, d = self.state, self.arrays, self.state.device
        tape = wp.Tape()
        with tape:
            self.energy.evaluate(obj, obstacles=obstacles)
        tape.backward(grads={s.energy: self.ones})
        wp.launch(ko.step_kernel, s.B,
                  inputs=[self.step_params, a.limits, s.step_count, s.energy, s.wrist_pos.grad, s.wrist_dw.grad,
                          s.q.grad],
                  outputs=[s.wrist_pos, s.wrist_quat, s.q, self.m, self.v, s.energy_prev, s.active, s.converged],
                  device=d)
        wp.launch(ko.advance_counter_kernel, 1, inputs=[s.step_count], device=d)
        tape.zero()

    def _window(self, obj: ObjectData, steps: int, obstacles: ObjectData | None):
        self.measure.match(obj)
        if obstacles is not None:
            self.measure.match_obstacles(obstacles)
        for _ in range(steps):
            self.step(obj, obstacles)

    def run(self, obj: ObjectData, steps: int, report=None, obstacles: ObjectData | None = None) -> np.ndarray:
        """``steps`` gradient steps from fresh optimiser moments, in windows of ``inner_iterations`` (each after
        a re-match; the last one shorter when ``steps`` is not a multiple), stopping early once no hypothesis
        is active (checked every ``check_every`` windows and after the last full one, when ``report(fraction)``
        is called too). On CUDA (or with ``GRAPH_ON_CPU``) and ``cuda_graph`` one window is captured and replayed.
        With ``obstacles`` (and ``w_obstacle`` > 0) E* has the obstacle barrier, its matches re-made with the
        object's before each window.

        Returns:
            (B,) bool: the hypotheses that converged.
        """
        cfg, d = self.settings, self.state.device
        obstacles = self.energy.obstacle_term(obstacles)
        self.m.zero_()
        self.v.zero_()
        window = cfg.inner_iterations
        full, rest = divmod(int(steps), window)
        graph = None
        for w in range(full):
            if graph is not None:
                wp.capture_launch(graph)
            else:
                self._window(obj, window, obstacles)  # eager the first time: loads every module before any capture
                if cfg.cuda_graph and (d.is_cuda or GRAPH_ON_CPU) and w + 1 < full:
                    with wp.ScopedCapture(device=d) as capture:
                        self._window(obj, window, obstacles)
                    graph = capture.graph
                    continue  # the capture recorded but did not run window w + 1
            last = w + 1 == full
            if (w + 1) % cfg.check_every and not last:
                continue
            done = not self.state.active.numpy().any()
            if report is not None:
                report(1.0 if done else (w + 1) / full)
            if done:
                return self.state.converged.numpy().astype(bool)
        if rest:
            self._window(obj, rest, obstacles)
        return self.state.converged.numpy().astype(bool)
