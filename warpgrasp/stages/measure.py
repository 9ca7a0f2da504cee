"""The hand-object measurement every stage shares: forward kinematics, nearest-neighbour matches, the energy's
four contacts, every link's gap to the object (``kernels.contact``) and the contact patches.

``Measure`` owns the match and gap buffers of B hypotheses and fills them from a :class:`PlanState`; the stages
read them (the descent its matches and contacts, the approach and closing the link gaps, the check the
collision counts, the hold stage the patches). Nothing here is differentiated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from ..config import EDGE_SPREAD, LATERAL_SPACINGS
from ..hand.setup import ROLE_CLOSE
from ..kernels import contact as kt
from ..kernels import energy as ke
from ..kernels import fk as kf
from ..kernels import neighbors as kn
from .objects import ObjectData
from .state import HandArrays, PlanState

__all__ = ["Measure", "MeasureSettings"]

EDGE_COS = float(np.cos(np.radians(EDGE_SPREAD)))  # a contact is at an edge past this normal spread


@dataclass(frozen=True)
class MeasureSettings:
    """The ``PlannerConfig`` fields the measurement uses (units there)."""

    contact_fraction: float
    penetration_tolerance: float
    contact_tolerance: float
    box_tolerance: float
    patch_points: int
    patch_separation: float
    edge_normal_radius: float

    @classmethod
    def from_config(cls, cfg) -> MeasureSettings:
        return cls(cfg.contact_fraction, cfg.penetration_tolerance, cfg.contact_tolerance, cfg.box_tolerance,
                   int(cfg.patch_points), cfg.patch_separation, cfg.edge_normal_radius)


class Measure:
    """Match and gap buffers of B hypotheses, and the launches that fill them.

    Args:
        hand: the ``Hand``.
        arrays: its ``HandArrays`` on the state's device.
        settings: ``MeasureSettings``.
        state: the ``PlanState`` measured.
    """

    def __init__(self, hand, arrays: HandArrays, settings: MeasureSettings, state: PlanState):
        self.hand, self.arrays, self.settings, self.state = hand, arrays, settings, state
        self.device = d = state.device
        B, P, K, L = state.B, hand.num_points, len(hand.box_link), len(hand.link_names)
        self.B, self.P, self.K, self.L = B, P, K, L
        self.points = wp.zeros((B, P), dtype=wp.vec3, device=d)
        """(B, P) hand samples in the object frame [m]."""
        self.normals = wp.zeros((B, P), dtype=wp.vec3, device=d)
        self.nn_index = wp.full((B, P), -1, dtype=int, device=d)
        """(B, P) object point matched to each sample, -1 = none."""
        self.nn_dist = wp.zeros((B, P), dtype=float, device=d)
        self.contacts = wp.full((B, 4), -1, dtype=int, device=d)
        """(B, 4) samples of the energy's force-closure term."""
        # the samples and shapes a closing joint moves (the closing stage re-measures only those)
        link_closing = hand.joint_links[hand.joint_role == ROLE_CLOSE].any(0)  # (L,)
        K1 = max(K, 1)
        # (1, P) and (1, K) masks shared by every hypothesis; ``moved_masks`` gives per-hypothesis (B, P), (B, K)
        self.point_all = wp.ones((1, P), dtype=int, device=d)
        self.point_closing = wp.array(link_closing[hand.point_link][None].astype(np.int32), dtype=int, device=d)
        self.shape_all = wp.ones((1, K1), dtype=int, device=d)
        self.shape_closing = wp.array((link_closing[hand.box_link] if K else np.zeros(1, bool))[None].astype(np.int32),
                                      dtype=int, device=d)
        self.point_moved = None  # (B, P) and (B, K) per-hypothesis masks, allocated on first use
        self.shape_moved = None
        self.shape_gap = wp.zeros((B, K1), dtype=float, device=d)
        self.shape_index = wp.full((B, K1), -1, dtype=int, device=d)
        self.box_count = wp.zeros((B, K1), dtype=int, device=d)
        """(B, K) object points deeper than ``box_tolerance`` inside each shape."""
        self.point_gap = wp.zeros((B, P), dtype=float, device=d)
        self.link_gap = wp.zeros((B, L), dtype=float, device=d)
        """(B, L) each link's gap to the object [m] (to the nearer cloud among obstacles)."""
        self.link_index = wp.full((B, L), -1, dtype=int, device=d)
        self.sample_gap = wp.zeros((B, L), dtype=float, device=d)
        self.sample_index = wp.full((B, L), -1, dtype=int, device=d)
        self.penetrating = wp.zeros(B, dtype=int, device=d)
        """(B,) hand samples deeper than ``penetration_tolerance`` below the surface."""
        self.depth = wp.zeros(B, dtype=float, device=d)
        """(B,) the deepest sample below the surface [m]."""
        self.obstacle_gap = None  # (B, L) link gaps to an obstacle cloud, allocated on first use
        self.obstacle_index = None
        """(B, P) obstacle point matched to each sample (the energy's E_obs), -1 = none; allocated on first use."""
        self.obstacle_dist = None  # (B, P) its distance [m]
        self.M = int(settings.patch_points)
        self.patch = wp.full((B, L * self.M), -1, dtype=int, device=d)
        """(B, L * M) object point of each link's contact points (the last ``patches``), -1 = none."""
        self.patch_normal = wp.zeros((B, L * self.M), dtype=wp.vec3, device=d)
        """(B, L * M) inward unit normal of each contact point (the last ``patches``), 0 where none."""

    def forward_kinematics(self, record: bool = True):
        """Body poses of the state (recorded on an active tape when ``record``)."""
        s = self.state
        wp.launch(kf.fk_bodies_kernel, (self.B, self.hand.tree.num_bodies),
                  inputs=[self.arrays.data, s.wrist_pos, s.wrist_quat, s.wrist_dw, s.q],
                  outputs=[s.body_X], device=self.device, record_tape=record)

    def match(self, obj: ObjectData, active=None, contacts: bool = True, point_mask=None):
        """Re-match every hand sample to its nearest object point and (``contacts``) re-pick the 4 contacts of
        the force-closure term, for ``active`` (B,) int (the state's ``active`` if None); not taped."""
        active = self.state.active if active is None else active
        self.forward_kinematics(record=False)
        wp.launch(kf.hand_points_kernel, (self.B, self.P), inputs=[self.arrays.data, self.state.body_X],
                  outputs=[self.points, self.normals], device=self.device, record_tape=False)
        wp.launch(kn.nearest_neighbor_kernel, (self.B, self.P),
                  inputs=[obj.nn_grid.id, obj.field, obj.points, self.points, active,
                          self.point_all if point_mask is None else point_mask],
                  outputs=[self.nn_index, self.nn_dist], device=self.device, record_tape=False)
        if not contacts:
            return
        wp.launch(ke.select_contacts_kernel, self.B,
                  inputs=[self.arrays.data, self.nn_dist, self.points, self.settings.contact_fraction, active],
                  outputs=[self.contacts], device=self.device, record_tape=False)

    def match_obstacles(self, obstacles: ObjectData, active=None):
        """Match every hand sample, at its position of the last :meth:`match`, to its nearest point of
        ``obstacles`` (``obstacle_index``) for ``active`` (B,) int (the state's ``active`` if None): the matches
        of the energy's obstacle barrier, piecewise constant like the object's; not taped."""
        if self.obstacle_index is None:
            self.obstacle_index = wp.full((self.B, self.P), -1, dtype=int, device=self.device)
            self.obstacle_dist = wp.zeros((self.B, self.P), dtype=float, device=self.device)
        wp.launch(kn.nearest_neighbor_kernel, (self.B, self.P),
                  inputs=[obstacles.nn_grid.id, obstacles.field, obstacles.points, self.points,
                          self.state.active if active is None else active, self.point_all],
                  outputs=[self.obstacle_index, self.obstacle_dist], device=self.device, record_tape=False)

    def moved_masks(self) -> tuple[wp.array, wp.array]:
        """The (B, P) sample and (B, K) shape masks that :meth:`gaps` takes as ``masks`` (allocated on first
        use; ``kernels.closing.closing_moved_kernel`` fills them)."""
        if self.point_moved is None:
            self.point_moved = wp.zeros((self.B, self.P), dtype=int, device=self.device)
            self.shape_moved = wp.zeros((self.B, max(self.K, 1)), dtype=int, device=self.device)
        return self.point_moved, self.shape_moved

    def gaps(self, obj: ObjectData, active=None, contacts: bool = False, closing: bool = False, masks=None):
        """Fresh matches and every link's gap to ``obj`` (``link_gap``, ``link_index``) for ``active`` (B,) int
        (all if None), and with ``contacts`` the energy's 4 contacts. With ``closing`` only the samples and
        shapes of bodies a closing joint moves are re-measured, with ``masks`` ((B, P) samples, (B, K) shapes
        int, :meth:`moved_masks`) only those of each hypothesis marked there (the rest keep theirs from the
        last call, and ``penetrating`` / ``depth`` count the re-measured samples only).

        Also counts, per shape, the object points deeper than ``box_tolerance`` inside it (``box_count``),
        and per hypothesis the samples deeper than ``penetration_tolerance`` (``penetrating``, ``depth``).
        """
        st, d, a = self.settings, self.device, self.arrays
        active = self.state.all_active if active is None else active
        if masks is not None:
            pmask, smask = masks
        else:
            pmask = self.point_closing if closing else self.point_all
            smask = self.shape_closing if closing else self.shape_all
        self.match(obj, active, contacts, pmask)
        self.penetrating.zero_()
        self.depth.zero_()
        lateral = LATERAL_SPACINGS * obj.spacing
        wp.launch(kt.point_gap_kernel, (self.B, self.P),
                  inputs=[self.points, obj.points, obj.normals, self.nn_index, lateral, st.penetration_tolerance,
                          active, pmask],
                  outputs=[self.point_gap, self.penetrating, self.depth], device=d)
        if self.K:
            wp.launch(kt.shape_gap_kernel, (self.B, self.K),
                      inputs=[a.boxes, self.state.body_X, obj.grid.id, obj.points, st.contact_tolerance,
                              st.box_tolerance, active, smask],
                      outputs=[self.shape_gap, self.shape_index, self.box_count], device=d)
        wp.launch(kt.link_gap_kernel, (self.B, self.L),
                  inputs=[a.links, self.point_gap, self.nn_index, self.shape_gap, self.shape_index, active],
                  outputs=[self.link_gap, self.link_index, self.sample_gap, self.sample_index], device=d)

    def stage_gaps(self, obj: ObjectData, obstacles: ObjectData | None, active, masks=None):
        """``gaps`` for the approach and closing stages. With ``obstacles`` the links' gaps to them go to
        ``obstacle_gap`` first and ``link_gap`` then holds the object's (``nearer_obstacle`` takes the nearer
        of the two); with ``masks`` (and no obstacles) only the samples and shapes they mark are re-measured."""
        if obstacles is not None:
            if self.obstacle_gap is None:
                self.obstacle_gap = wp.zeros((self.B, self.L), dtype=float, device=self.device)
            self.gaps(obstacles, active)
            wp.copy(self.obstacle_gap, self.link_gap)
        # the two clouds share the per-sample buffers, so only a lone object keeps its unmasked values
        self.gaps(obj, active, masks=masks if obstacles is None else None)

    def nearer_obstacle(self, active):
        """Per link of ``active`` (B,) int, ``link_gap`` becomes the gap to the nearer of the object and the
        obstacles (after a ``stage_gaps`` with obstacles)."""
        wp.launch(kt.min_gap_kernel, (self.B, self.L), inputs=[self.obstacle_gap, active], outputs=[self.link_gap],
                  device=self.device)

    def patches(self, obj: ObjectData, tol: float, active=None) -> wp.array:
        """(B, L * M) contact points of every link whose samples lie within ``tol`` [m] of ``obj``, from the last
        ``gaps``: the contacts of the device epsilon and of the hold stage's forces; their inward normals go to
        ``patch_normal`` (``kernels.contact.contact_normal_kernel``, ``edge_normal_radius``)."""
        wp.launch(kt.patch_kernel, (self.B, self.L),
                  inputs=[self.arrays.links, self.point_gap, self.nn_index, self.link_gap, self.link_index, obj.points,
                          float(tol), self.settings.patch_separation,
                          self.state.all_active if active is None else active],
                  outputs=[self.patch], device=self.device)
        wp.launch(kt.contact_normal_kernel, (self.B, self.L * self.M),
                  inputs=[self.arrays.links, self.patch, self.points, self.normals, obj.grid.id, obj.points,
                          obj.normals, self.settings.edge_normal_radius, EDGE_COS,
                          self.state.all_active if active is None else active],
                  outputs=[self.patch_normal], device=self.device)
        return self.patch
