"""The batched optimisation engine: device buffers for B starts and the launches of one planning pass.

``ObjectData`` holds an object's cloud and hash grid on one device (built once per object). ``Batch``
allocates every buffer for B starts in ``__init__``; ``match()``, ``energy()``, ``step()`` and
``collision()`` only launch kernels. The host planner (``warpgrasp.planner``) drives them.
"""

from __future__ import annotations

import numpy as np
import warp as wp

from .kernels import collision as kc
from .kernels import contact as kt
from .kernels import descent as kd
from .kernels import energy as ke
from .kernels import force_closure as kfc
from .kernels import fk as kf
from .kernels import neighbors as kn
from .kernels import optim as ko
from .kernels import sampling as ks
from .hand.setup import ROLE_CLOSE
from .hold import HoldStage

__all__ = ["ObjectData", "Batch"]

_OPT_CODES = {"sgd": 0, "momentum": 1, "adam": 2}


def _epsilon_starts(count: int = 128, seed: int = 7) -> np.ndarray:
    """(count, 6) unit start directions of the device epsilon search: the 12 signed axes, then seeded
    random ones (fixed, so every call sees the same directions)."""
    rng = np.random.default_rng(seed)
    extra = rng.normal(size=(count - 12, 6))
    extra /= np.linalg.norm(extra, axis=1, keepdims=True)
    return np.concatenate([np.eye(6), -np.eye(6), extra]).astype(np.float32)


_EPS_STARTS = _epsilon_starts()
_EPS_REFINE, _EPS_ITERATIONS = 12, 30  # refined starts, subgradient steps each (see kernels.force_closure)
_EPS_STEP0, _EPS_DECAY = 0.3, 0.9  # first subgradient step on the 5-sphere [rad] and its decay per step
_EPS_BETA0, _EPS_BETA1 = 30.0, 3000.0  # inverse temperature of the smoothed max, first and last step
_CENTER_MAX_SHIFT = 0.02  # largest wrist shift of one centring step of coupled fingers [m]


def coupled_fingers(hand) -> tuple[np.ndarray, np.ndarray] | None:
    """Fingertip bodies (T,) and the links on each one's chain below the palm (T, L) when some closing joint
    moves several fingertips (a parallel jaw, a mimic-coupled gripper: the closing stage centres the wrist
    between them); None for hands whose every closing joint moves one fingertip."""
    tree, links = hand.tree, np.asarray(hand.joint_links, bool)
    tips = np.asarray(hand.tip_bodies)
    tip_link = np.isin(tree.link_body, tips)
    closes = np.asarray(hand.joint_role) == ROLE_CLOSE
    if not ((links[closes] & tip_link).sum(1) >= 2).any():
        return None
    chains = np.zeros((len(tips), len(hand.link_names)), np.int32)
    for t, tip in enumerate(tips):
        body = int(tip)
        while body not in (hand.palm_body, 0, -1):
            chains[t, tree.link_body == body] = 1
            body = int(tree.body_parent[body])
    return tips.astype(np.int32), chains


class ObjectData:
    """An object cloud on a device: points, normals, centre, hash grid and nearest-neighbour voxel seeds.

    Args:
        obj: a ``warpgrasp.ObjectCloud``.
        device: Warp device.
        r_max: farthest nearest-neighbour match [m].
        r_exact: matches are exact for hand points at most this far from the object [m].
        max_voxels: voxels along the longest side of the seed field.
    """

    def __init__(self, obj, device, r_max: float = 0.2, r_exact: float = 0.01, max_voxels: int = 64):
        from scipy.spatial import cKDTree

        self.device = wp.get_device(device)
        pts = np.ascontiguousarray(obj.points, np.float32)
        tree = cKDTree(pts)
        sub = pts[np.linspace(0, len(pts) - 1, min(len(pts), 2000)).astype(int)]
        dist, _ = tree.query(sub, k=2)
        self.spacing = float(np.mean(dist[:, 1]))
        """Mean distance between neighbouring object points [m]."""
        lo = pts.min(0) - r_max
        side = float((pts.max(0) - pts.min(0)).max() + 2 * r_max)
        voxel = max(side / max_voxels, 0.5 * self.spacing)
        field = kn.NeighborField()
        field.origin = wp.vec3(*lo.astype(np.float32))
        field.voxel = float(voxel)
        field.seed = _seed_field(tree, lo, pts.max(0) + r_max - lo, voxel, self.device)
        field.r_exact = float(r_exact + np.sqrt(3.0) * voxel)  # seed distance <= truth + voxel diagonal
        field.r_max = float(r_max)
        # the fine field: the object's box plus the exact band, voxels about the point spacing (at most 96 a side)
        margin = r_exact + 2.0 * self.spacing
        flo = pts.min(0) - margin
        fext = pts.max(0) + margin - flo
        fvoxel = max(float(fext.max()) / 96.0, self.spacing)
        field.fine_origin = wp.vec3(*flo.astype(np.float32))
        field.fine_voxel = float(fvoxel)
        field.fine_seed = _seed_field(tree, flo, fext, fvoxel, self.device)
        self.field = field
        self.voxel = voxel
        self.center = wp.vec3(*np.asarray(obj.centroid, np.float32))
        self.r_max = float(max(np.linalg.norm(pts - np.asarray(obj.centroid, np.float32), axis=1).max(), 1e-6))
        """Largest distance from the centre to a point, the torque scale of epsilon [m]."""
        self.points = wp.array(pts, dtype=wp.vec3, device=self.device)
        self.normals = wp.array(np.ascontiguousarray(obj.normals, np.float32), dtype=wp.vec3, device=self.device)
        self.grid_cell = float(max(voxel, 0.25 * field.r_exact))
        """Cell edge of ``grid``, the hash grid of the shape queries [m]."""
        self.grid = wp.HashGrid(128, 128, 128, device=self.device)
        self.grid.build(self.points, self.grid_cell)
        # the nearest-neighbour queries are short (most start from a fine seed): a grid of smaller cells than the
        # shape queries' (four fine voxels was fastest on the dev objects, CPU)
        self.nn_cell = float(4.0 * fvoxel)
        self.nn_grid = wp.HashGrid(128, 128, 128, device=self.device)
        self.nn_grid.build(self.points, self.nn_cell)
        self.num_points = len(pts)


def _seed_field(tree, lo: np.ndarray, extent: np.ndarray, voxel: float, device) -> wp.array:
    """(NX, NY, NZ) int: the point of ``tree`` nearest to each centre of the voxels of edge ``voxel`` [m] that
    cover the box from corner ``lo`` (3,) [m] over ``extent`` (3,) [m]."""
    dims = np.maximum(np.ceil(extent / voxel).astype(int), 1)
    centres = lo + voxel * (np.stack(np.meshgrid(*[np.arange(n) for n in dims], indexing="ij"), -1) + 0.5)
    _, seed = tree.query(centres.reshape(-1, 3))
    return wp.array(seed.reshape(*dims).astype(np.int32), dtype=int, device=device)


def farthest_point_sample(obj, odata: "ObjectData", k: int, mask=None, seed: int = 0, block_dim: int = 256) -> np.ndarray:
    """``ObjectCloud.farthest_point_sample`` on ``odata``'s device: same first sample, same result.

    Returns:
        (k,) int64 indices into ``obj.points``.
    """
    n = len(obj.points)
    cand = np.arange(n) if mask is None else np.flatnonzero(np.asarray(mask, bool))
    if mask is not None and np.asarray(mask).shape != (n,):
        raise ValueError(f"mask must be a ({n},) bool array, got shape {np.asarray(mask).shape}")
    if not 1 <= k <= len(cand):
        raise ValueError(f"k={k} exceeds the {len(cand)} candidate points")
    first = int(np.random.default_rng(seed).integers(len(cand)))
    d = odata.device
    cand_w = wp.array(cand.astype(np.int32), dtype=int, device=d)
    out = wp.zeros(k, dtype=int, device=d)
    wp.launch_tiled(ks.farthest_point_kernel, dim=[1], inputs=[odata.points, cand_w, first, int(k),
                    wp.zeros(len(cand), dtype=float, device=d)], outputs=[out], block_dim=block_dim, device=d)
    return cand[out.numpy()].astype(np.int64)


class Batch:
    """Buffers and launches for optimising B starts of one hand on one device.

    Differentiable inputs (``requires_grad``): ``wrist_pos`` (B,) vec3 [m], ``wrist_quat`` (B,) quat
    (x, y, z, w), ``wrist_dw`` (B,) vec3 rotation offset [rad] (kept at zero), ``q`` (B, J) [rad or m].
    """

    def __init__(self, hand, cfg, num: int, device):
        self.hand, self.cfg, self.B = hand, cfg, int(num)
        self.device = d = wp.get_device(device)
        self.hd, self.hb = hand.device_data(d)
        B, P, J, NB, K, L = self.B, hand.num_points, len(hand.joint_names), hand.tree.num_bodies, len(hand.box_link), len(hand.link_names)
        self.P, self.J, self.K, self.L = P, J, K, L
        self.wrist_pos = wp.zeros(B, dtype=wp.vec3, device=d, requires_grad=True)
        self.wrist_quat = wp.zeros(B, dtype=wp.quat, device=d, requires_grad=True)
        self.wrist_dw = wp.zeros(B, dtype=wp.vec3, device=d, requires_grad=True)
        self.q = wp.zeros((B, J), dtype=float, device=d, requires_grad=True)
        self.body_X = wp.zeros((B, NB), dtype=wp.transform, device=d, requires_grad=True)
        self.energy_out = wp.zeros(B, dtype=float, device=d, requires_grad=True)
        self.ones = wp.ones(B, dtype=float, device=d)
        self.points = wp.zeros((B, P), dtype=wp.vec3, device=d)
        self.normals = wp.zeros((B, P), dtype=wp.vec3, device=d)
        self.nn_index = wp.full((B, P), -1, dtype=int, device=d)
        self.nn_dist = wp.zeros((B, P), dtype=float, device=d)
        self.contacts = wp.full((B, 4), -1, dtype=int, device=d)
        self.active = wp.ones(B, dtype=int, device=d)
        self.all_active = wp.ones(B, dtype=int, device=d)
        self.live = wp.ones(B, dtype=int, device=d)  # starts not dropped at the start (the closing stage's)
        self._moving = wp.zeros(B, dtype=int, device=d)  # live starts still moving in the approach / closing stage
        # the samples and shapes a closing joint moves (the closing stage re-measures only those)
        link_closing = hand.joint_links[hand.joint_role == ROLE_CLOSE].any(0)  # (L,)
        self.point_all = wp.ones(P, dtype=int, device=d)
        self.point_closing = wp.array(link_closing[hand.point_link].astype(np.int32), dtype=int, device=d)
        self.shape_all = wp.ones(max(K, 1), dtype=int, device=d)
        self.shape_closing = wp.array((link_closing[hand.box_link] if K else np.zeros(1, bool)).astype(np.int32),
                                      dtype=int, device=d)
        self.converged = wp.zeros(B, dtype=int, device=d)
        self.energy_prev = wp.full(B, 1.0e30, dtype=float, device=d)
        self.m = wp.zeros((B, 6 + J), dtype=float, device=d)
        self.v = wp.zeros((B, 6 + J), dtype=float, device=d)
        self.step_count = wp.zeros(1, dtype=int, device=d)
        NB = hand.tree.num_bodies  # per-body energies and gradient wrenches of the analytic step
        self.body_energy = wp.zeros((B, NB), dtype=float, device=d)
        self.body_force = wp.zeros((B, NB), dtype=wp.vec3, device=d)
        self.body_torque = wp.zeros((B, NB), dtype=wp.vec3, device=d)
        self.grad_q = wp.zeros((B, J), dtype=float, device=d)
        self.hl = hand.link_data(d)
        K1 = max(K, 1)
        self.shape_gap = wp.zeros((B, K1), dtype=float, device=d)
        self.shape_index = wp.full((B, K1), -1, dtype=int, device=d)
        self.box_count = wp.zeros((B, K1), dtype=int, device=d)
        self.point_gap = wp.zeros((B, P), dtype=float, device=d)
        self.link_gap = wp.zeros((B, L), dtype=float, device=d)
        self.obstacle_gap = None  # (B, L) link gaps to an obstacle cloud, allocated on first use
        self.no_hold = wp.zeros(B, dtype=int, device=d)  # the approach's hold mask without obstacles
        self.link_index = wp.full((B, L), -1, dtype=int, device=d)
        self.sample_gap = wp.zeros((B, L), dtype=float, device=d)
        self.sample_index = wp.full((B, L), -1, dtype=int, device=d)
        self.self_count = wp.zeros(B, dtype=int, device=d)
        self.penetrating = wp.zeros(B, dtype=int, device=d)
        self.depth = wp.zeros(B, dtype=float, device=d)
        self.eps = wp.zeros(B, dtype=float, device=d)
        self.num_contacts = wp.zeros(B, dtype=int, device=d)
        self.eps_scratch = wp.zeros((B, len(_EPS_STARTS)), dtype=float, device=d)
        search = kfc.EpsilonSearch()
        search.mu, search.edges, search.starts = cfg.mu, cfg.cone_edges, wp.array(_EPS_STARTS, dtype=wp.spatial_vector, device=d)
        search.refine, search.iterations = _EPS_REFINE, _EPS_ITERATIONS
        search.step0, search.decay, search.beta0, search.beta1 = _EPS_STEP0, _EPS_DECAY, _EPS_BETA0, _EPS_BETA1
        search.torsion = 0.0  # torsional_friction / r_max, set per object in collision()
        self.eps_search = search
        self.hold_stage = HoldStage(self)
        coupled = coupled_fingers(hand)
        self.coupled = None if coupled is None else (wp.array(coupled[0], dtype=int, device=d),
                                                      wp.array(coupled[1], dtype=int, device=d))
        self.close_step = wp.zeros((B, J), dtype=float, device=d)
        self.close_state = wp.zeros((B, J), dtype=int, device=d)
        self.q_before = wp.zeros((B, J), dtype=float, device=d)
        self.approach_step = wp.zeros(B, dtype=float, device=d)
        self.approach_state = wp.zeros(B, dtype=int, device=d)
        self.approach_last = wp.zeros(B, dtype=int, device=d)
        lo, hi = hand.joint_lower, hand.joint_upper
        self.lower = wp.array(lo, dtype=float, device=d)
        self.upper = wp.array(hi, dtype=float, device=d)
        locked = np.asarray(getattr(hand, "locked_joint", np.zeros(J, bool)), bool)
        # locked joints (a wrist above the palm) are neither stepped nor held off their limits by the barrier
        self.band = wp.array(np.where(locked, 0.0, cfg.joint_band * (hi - lo)).astype(np.float32), dtype=float, device=d)
        self.joint_free = wp.array((~locked).astype(np.float32), dtype=float, device=d)
        self.close_step0 = (cfg.closing_step * (hi - lo)).astype(np.float32)  # only closing joints step
        self.close_step0_d = wp.array(self.close_step0, dtype=float, device=d)
        ep = ke.EnergyParams()
        ep.w_point, ep.w_normal, ep.w_barrier = cfg.w_point, cfg.w_normal, cfg.w_barrier
        ep.w_force, ep.w_joint, ep.d_hat = cfg.w_force, cfg.w_joint, cfg.d_hat
        ep.barrier_floor = cfg.barrier_floor * cfg.d_hat
        ep.inv_weight_sum = float(1.0 / max(float(hand.point_weight.sum()), 1e-12))
        ep.inv_num_points = 1.0 / P
        ep.fc_norm = int(not cfg.force_closure_squared)
        ep.fc_inv_radius = 1.0  # set per object (ObjectData.r_max) in energy()
        ep.fc_smooth = cfg.force_closure_smooth
        ep.spacing = 0.0  # set per object in energy()
        self.energy_params = ep
        sp = ko.StepParams()
        sp.lr_t, sp.lr_r, sp.lr_q, sp.decay = cfg.lr_t, cfg.lr_r, cfg.lr_q, cfg.decay
        sp.max_t, sp.max_r, sp.max_q = cfg.max_step_t, cfg.max_step_r, cfg.max_step_q
        sp.optimizer = _OPT_CODES[cfg.optimizer.value]
        sp.beta1, sp.beta2, sp.eps0, sp.min_steps = cfg.beta1, cfg.beta2, cfg.eps0, cfg.min_steps
        self.step_params = sp

    # ------------------------------------------------------------------ state in and out
    def set_state(self, wrist_pose: np.ndarray, q: np.ndarray, active: np.ndarray | None = None):
        """Load poses (B, 7) [m, (x, y, z, w)] and joints (B, J); reset the optimiser."""
        wp.copy(self.wrist_pos, wp.array(np.ascontiguousarray(wrist_pose[:, :3], np.float32), dtype=wp.vec3, device=self.device))
        wp.copy(self.wrist_quat, wp.array(np.ascontiguousarray(wrist_pose[:, 3:], np.float32), dtype=wp.quat, device=self.device))
        wp.copy(self.q, wp.array(np.ascontiguousarray(q, np.float32), dtype=float, device=self.device))
        self.wrist_dw.zero_()
        act = np.ones(self.B, np.int32) if active is None else np.asarray(active, np.int32)
        wp.copy(self.active, wp.array(act, dtype=int, device=self.device))
        wp.copy(self.live, self.active)
        self.converged.zero_()
        self.energy_prev.fill_(1.0e30)
        self.m.zero_()
        self.v.zero_()
        self.step_count.zero_()

    def get_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Current poses (B, 7) with unit quaternions and joints (B, J), float32."""
        quat = self.wrist_quat.numpy().copy()
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
        return np.concatenate([self.wrist_pos.numpy(), quat], 1).astype(np.float32), self.q.numpy().copy()

    # ------------------------------------------------------------------ launches
    def forward_kinematics(self, record: bool = True):
        """Body poses from the current state (recorded on an active tape when ``record``)."""
        wp.launch(kf.fk_bodies_kernel, (self.B, self.hand.tree.num_bodies),
                  inputs=[self.hd, self.wrist_pos, self.wrist_quat, self.wrist_dw, self.q],
                  outputs=[self.body_X], device=self.device, record_tape=record)

    def match(self, obj: ObjectData, active=None, contacts: bool = True, point_mask=None):
        """Re-match every hand point to its nearest object point and (``contacts``) re-pick the 4 contacts of
        the force-closure term (not taped)."""
        active = self.active if active is None else active
        self.forward_kinematics(record=False)
        wp.launch(kf.hand_points_kernel, (self.B, self.P), inputs=[self.hd, self.body_X],
                  outputs=[self.points, self.normals], device=self.device, record_tape=False)
        wp.launch(kn.nearest_neighbor_kernel, (self.B, self.P),
                  inputs=[obj.nn_grid.id, obj.field, obj.points, self.points, active,
                          self.point_all if point_mask is None else point_mask],
                  outputs=[self.nn_index, self.nn_dist], device=self.device, record_tape=False)
        if not contacts:
            return
        wp.launch(ke.select_contacts_kernel, self.B,
                  inputs=[self.hd, self.nn_dist, self.points, self.cfg.contact_fraction, active],
                  outputs=[self.contacts], device=self.device, record_tape=False)

    def _energy_params(self, obj: ObjectData):
        """``energy_params`` with the constants of ``obj`` (torque scale, point spacing)."""
        self.energy_params.fc_inv_radius = 1.0 / obj.r_max
        self.energy_params.spacing = obj.spacing
        return self.energy_params

    def energy(self, obj: ObjectData, active=None):
        """E* per start into ``energy_out`` (B,), for the current matches; differentiable on a tape."""
        active = self.active if active is None else active
        self._energy_params(obj)
        self.energy_out.zero_()
        self.forward_kinematics()
        wp.launch(ke.point_energy_kernel, (self.B, self.P),
                  inputs=[self.hd, self.energy_params, self.body_X, obj.points, obj.normals, self.nn_index, active],
                  outputs=[self.energy_out], device=self.device)
        wp.launch(ke.force_closure_kernel, self.B,
                  inputs=[self.hd, self.energy_params, self.body_X, self.contacts, obj.center, active],
                  outputs=[self.energy_out], device=self.device)
        wp.launch(ke.joint_barrier_kernel, (self.B, self.J),
                  inputs=[self.energy_params, self.q, self.lower, self.upper, self.band, active],
                  outputs=[self.energy_out], device=self.device)
        return self.energy_out

    def step(self, obj: ObjectData):
        """One gradient step of every active start: E* and its analytic gradient (``kernels.descent``, two
        launches), or with ``config.taped_descent`` the tape's forward + backward, then the update."""
        if self.cfg.taped_descent:
            return self.step_taped(obj)
        ep = self._energy_params(obj)
        d = self.device
        wp.launch(kd.body_energy_kernel, (self.B, self.hand.tree.num_bodies),
                  inputs=[self.hd, ep, self.wrist_pos, self.wrist_quat, self.wrist_dw, self.q, obj.points, obj.normals,
                          self.nn_index, self.active],
                  outputs=[self.body_X, self.body_energy, self.body_force, self.body_torque], device=d, record_tape=False)
        wp.launch(kd.descent_step_kernel, self.B,
                  inputs=[self.hd, ep, self.step_params, self.step_count, self.body_X, self.body_energy, self.body_force,
                          self.body_torque, self.contacts, obj.center, self.lower, self.upper, self.band, self.joint_free,
                          self.wrist_pos, self.wrist_quat, self.q, self.grad_q, self.m, self.v, self.energy_prev,
                          self.energy_out, self.active, self.converged], device=d, record_tape=False)
        wp.launch(ko.advance_counter_kernel, 1, inputs=[self.step_count], device=d, record_tape=False)

    def step_taped(self, obj: ObjectData):
        """One gradient step of every active start from the tape (forward + backward + update): the reference
        the analytic ``step`` is tested against."""
        tape = wp.Tape()
        with tape:
            self.energy(obj)
        tape.backward(grads={self.energy_out: self.ones})
        wp.launch(ko.step_kernel, self.B,
                  inputs=[self.step_params, self.step_count, self.energy_out, self.wrist_pos.grad,
                          self.wrist_dw.grad, self.q.grad, self.joint_free, self.lower, self.upper, self.wrist_pos,
                          self.wrist_quat, self.q, self.m, self.v, self.energy_prev, self.active, self.converged],
                  device=self.device)
        wp.launch(ko.advance_counter_kernel, 1, inputs=[self.step_count], device=self.device)
        tape.zero()

    def gaps(self, obj: ObjectData, active=None, contacts: bool = False, closing: bool = False):
        """Fresh matches and every link's gap to the object (``link_gap``, ``link_index``) at the current state
        (and with ``contacts`` the energy's 4 contacts, which only the final energy needs). With ``closing``
        only the samples and shapes of bodies a closing joint moves are re-measured (the rest kept theirs from
        the last call, and ``penetrating`` / ``depth`` count the re-measured samples only).

        Also counts, per shape, the object points deeper than ``box_tolerance`` inside it (``box_count``),
        and per start the hand samples deeper than ``penetration_tolerance`` (``penetrating``, ``depth``).
        """
        cfg, d = self.cfg, self.device
        active = self.all_active if active is None else active
        pmask = self.point_closing if closing else self.point_all
        self.match(obj, active, contacts, pmask)
        self.penetrating.zero_()
        self.depth.zero_()
        lateral = 1.5 * obj.spacing
        wp.launch(kt.point_gap_kernel, (self.B, self.P),
                  inputs=[self.points, obj.points, obj.normals, self.nn_index, lateral, cfg.penetration_tolerance, active,
                          pmask],
                  outputs=[self.point_gap, self.penetrating, self.depth], device=d)
        if self.K:
            wp.launch(kt.shape_gap_kernel, (self.B, self.K),
                      inputs=[self.hb, self.body_X, obj.grid.id, obj.points, cfg.contact_tolerance, cfg.box_tolerance,
                              active, self.shape_closing if closing else self.shape_all],
                      outputs=[self.shape_gap, self.shape_index, self.box_count], device=d)
        wp.launch(kt.link_gap_kernel, (self.B, self.L),
                  inputs=[self.hl, self.point_gap, self.nn_index, self.shape_gap, self.shape_index, active],
                  outputs=[self.link_gap, self.link_index, self.sample_gap, self.sample_index], device=d)

    def stage_gaps(self, obj: ObjectData, obstacles: ObjectData | None, active, preshape: bool = False,
                   closing: bool = False):
        """``gaps`` for the approach and closing stages: with ``obstacles``, each link's ``link_gap`` is its
        gap to the nearer of the object and the obstacle cloud (everything else keeps the object's values).

        With ``preshape`` (the approach), closing joints whose links touch an obstacle while the hand does not
        touch the object first close by one pre-shaping step (``kernels.contact.preshape_step_kernel``). With
        ``closing`` (and no obstacles) only the bodies closing joints move are re-measured (see ``gaps``)."""
        if obstacles is not None:
            if self.obstacle_gap is None:
                self.obstacle_gap = wp.zeros((self.B, self.L), dtype=float, device=self.device)
                self.curled = wp.zeros(self.B, dtype=int, device=self.device)
                self.preshape_step = wp.array(0.5 * self.close_step0, dtype=float, device=self.device)
            self.gaps(obstacles, active)
            wp.copy(self.obstacle_gap, self.link_gap)
        # the two clouds share the per-sample buffers, so only a lone object keeps its static bodies' values
        self.gaps(obj, active, closing=closing and obstacles is None)
        if obstacles is not None and preshape:
            wp.launch(kt.preshape_step_kernel, self.B,
                      inputs=[self.hl, self.link_gap, self.obstacle_gap, self.lower, self.upper, self.cfg.contact_tolerance,
                              self.preshape_step, active],
                      outputs=[self.q, self.approach_state, self.curled], device=self.device)
        if obstacles is not None:
            wp.launch(kt.min_gap_kernel, (self.B, self.L), inputs=[self.obstacle_gap, active], outputs=[self.link_gap],
                      device=self.device)

    def approach(self, obj: ObjectData, iterations: int, step: float, open_q: np.ndarray | None = None,
                 obstacles: ObjectData | None = None):
        """Open the closing joints to ``open_q`` (when given), then move every wrist along its approach axis
        until the hand touches the object (``kernels.contact.approach_step_kernel``), starting with ``step`` [m].
        With ``obstacles`` the hand also stops where it touches them."""
        cfg, d, hand = self.cfg, self.device, self.hand
        if open_q is not None:
            q = self.q.numpy()
            closes = hand.joint_role == ROLE_CLOSE
            q[:, closes] = np.asarray(open_q, np.float32)[closes]
            wp.copy(self.q, wp.array(q, dtype=float, device=d))
        self.approach_step.fill_(float(step))
        self.approach_state.zero_()
        self.approach_last.zero_()
        a = np.asarray(hand.approach, np.float32)
        # without obstacles a start that touched never moves again, so only the others are re-measured (among
        # obstacles pre-shaping can set a touching start moving again)
        moving = self._moving if obstacles is None else self.live
        for _ in range(iterations * (2 if obstacles is not None else 1)):  # room for pre-shaping moves
            if obstacles is None:
                wp.launch(kt.approach_moving_kernel, self.B, inputs=[self.live, self.approach_state], outputs=[moving],
                          device=d)
            self.stage_gaps(obj, obstacles, moving, preshape=True)
            hold = self.curled if obstacles is not None else self.no_hold
            wp.launch(kt.approach_step_kernel, self.B,
                      inputs=[self.link_gap, wp.vec3(*a), cfg.contact_tolerance, cfg.stage_overlap, moving, hold],
                      outputs=[self.wrist_pos, self.wrist_quat, self.approach_step, self.approach_state,
                               self.approach_last], device=d)

    def close(self, obj: ObjectData, iterations: int, obstacles: ObjectData | None = None):
        """The closing stage: ``iterations`` auto-grasp steps (``kernels.contact.closing_step_kernel``), then
        closing joints none of whose links touch go back to where they started. With ``obstacles`` a joint
        also stops where a link it moves touches them."""
        cfg, d = self.cfg, self.device
        wp.copy(self.q_before, self.q)
        wp.copy(self.close_step, wp.array(np.tile(self.close_step0, (self.B, 1)), dtype=float, device=d))
        self.close_state.zero_()
        moving = self._moving
        for it in range(iterations):
            # starts none of whose closing joints still moves are not re-measured, nor (after the first
            # measurement) the bodies no closing joint moves
            wp.launch(kt.closing_moving_kernel, self.B, inputs=[self.hl, self.live, self.close_state], outputs=[moving],
                      device=d)
            self.stage_gaps(obj, obstacles, moving, closing=it > 0 and self.coupled is None)  # centring moves all
            wp.launch(kt.closing_step_kernel, (self.B, self.J),
                      inputs=[self.hl, self.link_gap, self.lower, self.upper, cfg.contact_tolerance,
                              cfg.stage_overlap, moving],
                      outputs=[self.q, self.close_step, self.close_state], device=d)
            if self.coupled is not None:  # fingers of one joint that close against each other: centre the wrist
                wp.launch(kt.center_step_kernel, self.B,
                          inputs=[self.hd, self.hl, self.coupled[0], self.coupled[1], self.link_gap, self.body_X,
                                  cfg.contact_tolerance, _CENTER_MAX_SHIFT, self.close_step0_d, moving],
                          outputs=[self.wrist_pos, self.close_state, self.close_step], device=d)
        self.stage_gaps(obj, obstacles, self.live, closing=iterations > 0 and self.coupled is None)
        wp.launch(kt.closing_restore_kernel, (self.B, self.J),
                  inputs=[self.hl, self.link_gap, cfg.contact_tolerance, self.q_before, self.live],
                  outputs=[self.q], device=d)

    def settled(self, approached: bool, closed: bool) -> np.ndarray:
        """(B,) bool: the approach stage touched (when it ran) and no closing joint is still moving (when
        the closing stage ran): the grasp is a fixed point of those stages."""
        ok = np.ones(self.B, bool)
        if approached:
            ok &= self.approach_state.numpy() == 1
        if closed:
            closes = self.hand.joint_role == ROLE_CLOSE
            ok &= ~(self.close_state.numpy()[:, closes] == 0).any(1)
        return ok

    def collision(self, obj: ObjectData, epsilon: bool = True):
        """Collision, contact and (with ``epsilon``) force-closure bookkeeping of the current state (all starts)."""
        cfg, d = self.cfg, self.device
        self.gaps(obj, contacts=epsilon)
        self.self_count.zero_()
        if len(self.hand.self_pairs):
            wp.launch(kc.self_collision_kernel, (self.B, len(self.hand.self_pairs)),
                      inputs=[self.hb, self.body_X, cfg.self_collision_tolerance], outputs=[self.self_count], device=d)
        if epsilon:
            patch = self.hold_stage.patches(obj, cfg.fc_contact_tolerance)
            self.eps_search.torsion = cfg.torsional_friction / obj.r_max
            wp.launch(kfc.epsilon_kernel, self.B,
                      inputs=[patch, obj.points, obj.normals, obj.center, 1.0 / obj.r_max, self.eps_search,
                              self.all_active],
                      outputs=[self.eps, self.num_contacts, self.eps_scratch], device=d)
        gap = self.link_gap.numpy().copy()  # copies: on the CPU .numpy() aliases buffers the next chunk reuses
        return {
            "box_points": self.box_count.numpy()[:, : self.K].sum(1),
            "self_pairs": self.self_count.numpy().copy(),
            "contact_links": (gap <= cfg.contact_tolerance).sum(1),
            "penetrating_points": self.penetrating.numpy().copy(),
            "depth": self.depth.numpy().copy(),
            "eps": self.eps.numpy().copy(),
            "link_gap": gap,
        }
