"""E* = E_p + E_n + E_b + w_force ||Gc|| + E_b,q (+ E_obs among obstacles) of a :class:`PlanState`'s hypotheses
(``kernels.energy``): the descent's objective, the final energy of every grasp and ``Planner.energy`` /
``energy_arrays``.
"""

from __future__ import annotations

import numpy as np
import warp as wp

from ..kernels import energy as ke
from .measure import Measure, MeasureSettings
from .objects import ObjectData
from .state import HandArrays, PlanState

__all__ = ["Energy", "energy_of", "energy_params", "grasp_energies"]


def energy_params(hand, cfg) -> ke.EnergyParams:
    """The ``EnergyParams`` struct of ``cfg`` (a ``PlannerConfig`` with the hand's presets filled) for
    ``hand``; its per-object fields (``fc_inv_radius``, ``spacing``) are set by :meth:`Energy.params`."""
    ep = ke.EnergyParams()
    ep.w_point, ep.w_normal, ep.w_barrier = cfg.w_point, cfg.w_normal, cfg.w_barrier
    ep.w_force, ep.w_joint, ep.d_hat = cfg.w_force, cfg.w_joint, cfg.d_hat
    ep.barrier_floor = cfg.barrier_floor * cfg.d_hat
    ep.inv_weight_sum = float(1.0 / max(float(hand.point_weight.sum()), 1e-12))
    ep.inv_num_points = 1.0 / hand.num_points
    ep.fc_norm = int(not cfg.force_closure_squared)
    ep.fc_inv_radius = 1.0  # per object (ObjectData.r_max), set by Energy.params
    ep.fc_smooth = cfg.force_closure_smooth
    ep.spacing = 0.0  # per object, set by Energy.params
    ep.w_obstacle, ep.obstacle_d_hat = cfg.w_obstacle, cfg.obstacle_d_hat
    ep.obstacle_floor = cfg.barrier_floor * cfg.obstacle_d_hat
    ep.obstacle_spacing = 0.0  # per obstacle cloud, set by Energy.params
    return ep


class Energy:
    """E* per hypothesis into ``state.energy`` (B,), for the measure's current matches and contacts.

    Args:
        arrays: the hand's ``HandArrays``.
        params: ``EnergyParams`` (:func:`energy_params`).
        state: the ``PlanState`` evaluated.
        measure: its ``Measure`` (matches, contacts, forward kinematics).
    """

    def __init__(self, arrays: HandArrays, params: ke.EnergyParams, state: PlanState, measure: Measure):
        self.arrays, self.state, self.measure = arrays, state, measure
        self.energy_params = params
        self.J = state.q.shape[1]
        self.no_obstacles = ke.ObstacleMatches()  # on = 0: the kernels read none of it
        self.no_obstacles.on = 0

    def params(self, obj: ObjectData, obstacles: ObjectData | None = None) -> ke.EnergyParams:
        """``energy_params`` with the constants of ``obj`` (torque scale, point spacing) and of ``obstacles``
        (their point spacing) when given."""
        self.energy_params.fc_inv_radius = obj.inv_r_max
        self.energy_params.spacing = obj.spacing
        if obstacles is not None:
            self.energy_params.obstacle_spacing = obstacles.spacing
        return self.energy_params

    def obstacle_term(self, obstacles: ObjectData | None) -> ObjectData | None:
        """``obstacles`` where E* has an obstacle term (given and ``w_obstacle`` > 0), else None: the
        descent and the energy then launch nothing for them."""
        return obstacles if obstacles is not None and self.energy_params.w_obstacle > 0.0 else None

    def obstacle_matches(self, obstacles: ObjectData | None) -> ke.ObstacleMatches:
        """The kernels' ``ObstacleMatches`` of ``obstacles`` and the measure's obstacle matches
        (``Measure.match_obstacles``), or one with ``on`` = 0 for None."""
        if obstacles is None:
            return self.no_obstacles
        om = ke.ObstacleMatches()
        om.points, om.normals, om.index, om.on = obstacles.points, obstacles.normals, self.measure.obstacle_index, 1
        return om

    def evaluate(self, obj: ObjectData, active=None, obstacles: ObjectData | None = None) -> wp.array:
        """E* (B,) of ``active`` (B,) int hypotheses (the state's ``active`` if None), zero elsewhere, with
        E_obs against ``obstacles`` (matched by ``Measure.match_obstacles``) when given and weighted;
        differentiable on a ``wp.Tape`` (its forward kinematics is recorded, the matches are not)."""
        s, a, d = self.state, self.arrays, self.state.device
        active = s.active if active is None else active
        obstacles = self.obstacle_term(obstacles)
        ep = self.params(obj, obstacles)
        s.energy.zero_()
        self.measure.forward_kinematics()
        wp.launch(ke.point_energy_kernel, (s.B, self.measure.P),
                  inputs=[a.data, ep, s.body_X, obj.points, obj.normals, self.measure.nn_index, active],
                  outputs=[s.energy], device=d)
        wp.launch(ke.force_closure_kernel, s.B,
                  inputs=[a.data, ep, s.body_X, self.measure.contacts, obj.center, active],
                  outputs=[s.energy], device=d)
        wp.launch(ke.joint_barrier_kernel, (s.B, self.J),
                  inputs=[ep, s.q, a.limits.lower, a.limits.upper, a.limits.band, active],
                  outputs=[s.energy], device=d)
        if obstacles is not None:
            wp.launch(ke.obstacle_energy_kernel, (s.B, self.measure.P),
                      inputs=[a.data, ep, s.body_X, self.obstacle_matches(obstacles), active], outputs=[s.energy],
                      device=d)
        return s.energy


def energy_of(hand, config, state: PlanState) -> tuple[Energy, Measure]:
    """The ``Energy`` of ``state`` and its ``Measure``, for ``config`` (a ``PlannerConfig`` with the hand's
    presets filled): E* outside a planning pass."""
    arrays = HandArrays.build(hand, config.joint_band, state.device)
    measure = Measure(hand, arrays, MeasureSettings.from_config(config), state)
    return Energy(arrays, energy_params(hand, config), state, measure), measure


def grasp_energies(hand, config, obj: ObjectData, wrist_pose: np.ndarray, joint_positions: np.ndarray,
                   obstacles: ObjectData | None = None) -> np.ndarray:
    """E* (G,) float32 of grasps (G, 7) [m, (x, y, z, w)] / (G, J) [rad or m] on ``obj`` (and E_obs against
    ``obstacles`` when given), with fresh nearest-neighbour matches (``Planner.energy``, ``metrics.bsm``)."""
    state = PlanState.allocate(hand, len(wrist_pose), obj.device)
    state.load(wrist_pose, joint_positions)
    energy, measure = energy_of(hand, config, state)
    measure.match(obj)
    obstacles = energy.obstacle_term(obstacles)
    if obstacles is not None:
        measure.match_obstacles(obstacles)
    return energy.evaluate(obj, obstacles=obstacles).numpy().copy()
