"""The validity test: collisions (object points inside link shapes, hand samples below the surface,
self-collision; ``kernels.collision``), contacts and force closure (the device Ferrari-Canny epsilon of the
contact patches, ``kernels.force_closure``), and the final energy.

A hypothesis is valid when it converged (or the approach and closing stages settled), was not dropped at the
start, is collision free, touches with at least ``min_contact_links`` links and (``require_force_closure``) has
an epsilon above ``min_epsilon``. Result fields are named as the :class:`warpgrasp.grasps.GraspSet` columns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from ..kernels import collision as kc
from ..kernels import force_closure as kfc
from .energy import Energy
from .measure import Measure
from .objects import ObjectData
from .state import HandArrays, PlanState

__all__ = ["Check", "CheckSettings", "CheckResult", "Collisions", "EPSILON_STARTS"]


def _epsilon_starts(count: int, seed: int) -> np.ndarray:
    """(count, 6) unit start directions of the device epsilon search: the 12 signed axes, then seeded
    random ones (fixed, so every call sees the same directions)."""
    rng = np.random.default_rng(seed)
    extra = rng.normal(size=(count - 12, 6))
    extra /= np.linalg.norm(extra, axis=1, keepdims=True)
    return np.concatenate([np.eye(6), -np.eye(6), extra]).astype(np.float32)


EPSILON_STARTS = _epsilon_starts(count=128, seed=7)  # (128, 6) start directions of the epsilon search
EPSILON_REFINE, EPSILON_ITERATIONS = 12, 30  # refined starts, subgradient steps each (see kernels.force_closure)
EPSILON_STEP0, EPSILON_DECAY = 0.3, 0.9  # first subgradient step on the 5-sphere [rad] and its decay per step
EPSILON_BETA0, EPSILON_BETA1 = 30.0, 3000.0  # inverse temperature of the smoothed max, first and last step
EPSILON_POLISH, EPSILON_PIVOTS = 6, 8  # refined directions polished onto a hull facet (and the best), most pivots each


@dataclass(frozen=True)
class CheckSettings:
    """The ``PlannerConfig`` fields of the validity test (units there)."""

    self_collision_tolerance: float
    fc_contact_tolerance: float
    contact_tolerance: float
    torsional_friction: float
    mu: float
    cone_edges: int
    min_contact_links: int
    require_force_closure: bool
    min_epsilon: float

    @classmethod
    def from_config(cls, cfg) -> CheckSettings:
        return cls(cfg.self_collision_tolerance, cfg.fc_contact_tolerance, cfg.contact_tolerance,
                   cfg.torsional_friction, cfg.mu, cfg.cone_edges, cfg.min_contact_links, cfg.require_force_closure,
                   cfg.min_epsilon)


@dataclass
class Collisions:
    """What the collision test measured, per hypothesis (host copies).

    Attributes:
        box_points: (B,) int32 object points inside the link shapes (shrunk by ``box_tolerance``).
        self_collisions: (B,) int32 overlapping link pairs (shrunk by ``self_collision_tolerance``).
        penetrating_points: (B,) int32 hand samples deeper than ``penetration_tolerance`` below the surface.
        penetration_estimate: (B,) float32 the deepest hand sample below the surface [m].
        contact_links: (B,) int32 links within ``contact_tolerance`` of the object.
        eps: (B,) float32 device epsilon of the contact patches (zeros when not measured).
        link_gap: (B, L) float32 each link's gap to the object [m].
    """

    box_points: np.ndarray
    self_collisions: np.ndarray
    penetrating_points: np.ndarray
    penetration_estimate: np.ndarray
    contact_links: np.ndarray
    eps: np.ndarray
    link_gap: np.ndarray

    @property
    def collision_free(self) -> np.ndarray:
        """(B,) bool: no object point inside a shape, no sample too deep, no self-collision."""
        return (self.box_points == 0) & (self.penetrating_points == 0) & (self.self_collisions == 0)


@dataclass
class CheckResult:
    """The validity test of the final state, per hypothesis (host arrays; GraspSet column names).

    Attributes:
        wrist_pose: (B, 7) float32 wrist poses (unit quaternions).
        joint_positions: (B, J) float32 joints [rad or m].
        energy: (B,) float32 final E* (with E_obs where the test had obstacles).
        valid: (B,) bool converged, collision free, touching, in force closure (before the hold stage's and
            the obstacles' tests).
        converged: (B,) bool the descent converged or the approach and closing settled, and not dropped.
        start_dropped: (B,) bool the start stayed in collision after every push back.
        eps, contact_links, penetration_estimate, box_points, self_collisions: as in :class:`Collisions`.
    """

    wrist_pose: np.ndarray
    joint_positions: np.ndarray
    energy: np.ndarray
    valid: np.ndarray
    converged: np.ndarray
    start_dropped: np.ndarray
    eps: np.ndarray
    contact_links: np.ndarray
    penetration_estimate: np.ndarray
    box_points: np.ndarray
    self_collisions: np.ndarray


class Check:
    """Buffers and launches of the validity test on a :class:`PlanState`.

    Args:
        hand: the ``Hand``.
        arrays: its ``HandArrays``.
        settings: ``CheckSettings``.
        state: the ``PlanState`` tested.
        measure: its ``Measure`` (gaps, collision counts, contact patches).
        energy: its ``Energy`` (the final E*).
    """

    def __init__(self, hand, arrays: HandArrays, settings: CheckSettings, state: PlanState, measure: Measure,
                 energy: Energy):
        self.hand, self.arrays, self.settings, self.state, self.measure, self.energy = (
            hand, arrays, settings, state, measure, energy)
        d, B = state.device, state.B
        self.num_pairs = len(hand.self_pairs)
        self.self_count = wp.zeros(B, dtype=int, device=d)
        self.eps = wp.zeros(B, dtype=float, device=d)
        self.num_contacts = wp.zeros(B, dtype=int, device=d)
        self.eps_scratch = wp.zeros((B, len(EPSILON_STARTS)), dtype=float, device=d)
        search = kfc.EpsilonSearch()
        search.mu, search.edges = settings.mu, settings.cone_edges
        search.starts = wp.array(EPSILON_STARTS, dtype=wp.spatial_vector, device=d)
        search.refine, search.iterations = EPSILON_REFINE, EPSILON_ITERATIONS
        search.step0, search.decay = EPSILON_STEP0, EPSILON_DECAY
        search.beta0, search.beta1 = EPSILON_BETA0, EPSILON_BETA1
        search.polish, search.pivots = EPSILON_POLISH, EPSILON_PIVOTS
        search.torsion = 0.0  # torsional_friction / r_max, set per object in collisions()
        self.eps_search = search

    def collisions(self, obj: ObjectData, epsilon: bool = True) -> Collisions:
        """Collision, contact and (with ``epsilon``) force-closure bookkeeping of every hypothesis at the current
        state against ``obj``, from fresh gaps (and, with ``epsilon``, contacts and patches)."""
        st, m, d = self.settings, self.measure, self.state.device
        m.gaps(obj, contacts=epsilon)
        self.self_count.zero_()
        if self.num_pairs:
            wp.launch(kc.self_collision_kernel, (self.state.B, self.num_pairs),
                      inputs=[self.arrays.boxes, self.state.body_X, st.self_collision_tolerance],
                      outputs=[self.self_count], device=d)
        if epsilon:
            patch = m.patches(obj, st.fc_contact_tolerance)
            self.eps_search.torsion = st.torsional_friction / obj.r_max
            wp.launch(kfc.epsilon_kernel, self.state.B,
                      inputs=[patch, obj.points, m.patch_normal, obj.center, obj.inv_r_max, self.eps_search,
                              self.state.all_active],
                      outputs=[self.eps, self.num_contacts, self.eps_scratch], device=d)
        gap = m.link_gap.numpy().copy()  # copies: on the CPU .numpy() aliases buffers the next batch reuses
        return Collisions(
            box_points=m.box_count.numpy()[:, : m.K].sum(1).astype(np.int32),
            self_collisions=self.self_count.numpy().astype(np.int32),
            penetrating_points=m.penetrating.numpy().astype(np.int32),
            penetration_estimate=m.depth.numpy().copy(),
            contact_links=(gap <= st.contact_tolerance).sum(1).astype(np.int32),
            eps=self.eps.numpy().astype(np.float32),
            link_gap=gap,
        )

    def run(self, obj: ObjectData, converged: np.ndarray, settled: np.ndarray | None,
            start_dropped: np.ndarray, obstacles: ObjectData | None = None) -> CheckResult:
        """The validity test of the final state.

        Args:
            obj: the object.
            converged: (B,) bool hypotheses whose descent converged.
            settled: (B,) bool hypotheses the approach and closing stages left at rest, or None when neither ran.
            start_dropped: (B,) bool starts dropped in collision.
            obstacles: the obstacle cloud of the energy's E_obs (None: none); the final E* includes it.
        """
        st = self.settings
        res = self.collisions(obj)  # fresh matches of every hypothesis, then contacts and force closure
        obstacles = self.energy.obstacle_term(obstacles)
        if obstacles is not None:  # at the samples the collisions just placed
            self.measure.match_obstacles(obstacles, self.state.all_active)
        energy = self.energy.evaluate(obj, self.state.all_active, obstacles).numpy().copy()
        converged = converged.copy()
        if settled is not None:  # or the stages after the descent settled
            converged |= settled
        converged &= ~start_dropped
        valid = converged & res.collision_free & (res.contact_links >= st.min_contact_links)
        if st.require_force_closure:
            valid &= res.eps > st.min_epsilon
        wrist, q = self.state.pose()
        return CheckResult(wrist, q, energy, valid, converged, start_dropped, res.eps, res.contact_links,
                           res.penetration_estimate, res.box_points, res.self_collisions)

    def obstacle_collision(self, obstacles: ObjectData | None, clearance: float = 0.0) -> np.ndarray:
        """(B,) bool: the hands contain points of ``obstacles``, sink behind their surface or (``clearance`` > 0)
        bring a link within ``clearance`` [m] of them (all False when None). Re-matches every hypothesis against
        the obstacles."""
        if obstacles is None:
            return np.zeros(self.state.B, bool)
        res = self.collisions(obstacles, epsilon=False)
        hit = (res.box_points > 0) | (res.penetrating_points > 0)
        if clearance > 0:
            hit |= res.link_gap.min(axis=1) < clearance
        return hit
