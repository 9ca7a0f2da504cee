"""A plain PyTorch DiPGrasp planner, built the way the paper's authors built theirs: the speed baseline.

Same algorithm, energy, starts and iteration counts as ``warpgrasp.Planner``, written as ordinary batched
PyTorch on one device ("cpu" or "cuda"), float32:

* nearest neighbours are dense: ``torch.cdist`` of every hand point against every object point, then
  ``min`` (matches farther than ``nn_max_radius`` are dropped, as in warpgrasp);
* the 4 force-closure contacts mirror ``select_contacts_kernel``: a 24-step bisection for the distance of the
  nearest ``contact_fraction`` of palmar points, then farthest-point sampling among them from the nearest one;
* forward kinematics walks the hand's bodies in order with (R, t) pairs; the wrist rotation is
  ``(I + [dw]x) R0`` with a zero tangent vector ``dw`` (the same first-order map as ``wrist_transform``);
* gradients by autograd, ``torch.autograd.grad(E.sum(), [t, dw, q])``;
* the update is ``step_kernel``'s: SGD (or momentum / Adam) with ``decay**k``, per-step clipping, the
  rotation ``quat <- exp(-lr_r * scale * g_w) * quat``, joints clamped to their limits and the convergence
  test ``|E - E_prev| < eps0`` after ``min_steps`` steps (step counter shared by the batch);
* starts are processed in batches of ``batch_size`` (256, as in the reference code), ``outer_iterations`` x
  ``inner_iterations`` steps, stopping a batch early once every start has converged.

Differences from warpgrasp, all on purpose:

* no collision tests (start push-back, box containment, penetration, self-collision): the benchmark compares
  optimisation speed, so ``plan`` returns the final poses, energies (fresh matches) and convergence flags only.
  Starts are the raw ``Planner.start_poses``; pass ``starts=warp_starts(...)`` for warpgrasp's pushed-back
  starts when an exactly equal optimisation problem is wanted;
* warpgrasp's nearest neighbour is exact within ``r_exact`` (3 cm plus a voxel diagonal) and a voxel-seed
  approximation beyond; the dense ``cdist`` match is exact everywhere;
* matching is done for every start of a batch (warpgrasp skips converged ones; they are frozen either way).

The GPU benchmark (``bench/plan_speed.py``) imports :class:`TorchPlanner`. ``python bench/torch_reference.py
--device cpu --quick`` prints the energy agreement with warpgrasp and a small timing.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from warpgrasp.config import Optimizer, PlannerConfig  # noqa: E402

__all__ = ["TorchPlanner", "warp_starts"]

_BISECTION_STEPS = 24  # as select_contacts_kernel


def _spacing(points: np.ndarray) -> float:
    """Mean distance between neighbouring object points [m], as ``warpgrasp.stages.ObjectData.spacing``."""
    from scipy.spatial import cKDTree

    sub = points[np.linspace(0, len(points) - 1, min(len(points), 2000)).astype(int)]
    dist, _ = cKDTree(points).query(sub, k=2)
    return float(np.mean(dist[:, 1]))


def _barrier(d, dhat, d0):
    """IPC barrier with its quadratic continuation below ``d0`` (kernels/math.py ``ipc_barrier``)."""
    dhat = torch.as_tensor(dhat, dtype=d.dtype, device=d.device)
    d0 = torch.as_tensor(d0, dtype=d.dtype, device=d.device)
    dc = torch.maximum(d, d0)  # keeps log() finite in the branch torch.where does not select
    raw = -((dc - dhat) ** 2) * torch.log(dc / dhat)
    r = d0 - dhat
    lg = torch.log(d0 / dhat)
    g = -2.0 * r * lg - r * r / d0
    h = -2.0 * lg - 4.0 * r / d0 + r * r / (d0 * d0)
    x = d - d0
    quad = -(r * r) * lg + g * x + 0.5 * h * x * x
    return torch.where(d >= dhat, torch.zeros_like(d), torch.where(d > d0, raw, quad))


def _quat_to_matrix(quat):
    """(B, 4) unit (x, y, z, w) -> (B, 3, 3)."""
    x, y, z, w = quat.unbind(-1)
    return torch.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
        2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
        2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y),
    ], -1).reshape(*quat.shape[:-1], 3, 3)


def _quat_mul(a, b):
    """Hamilton product of (B, 4) (x, y, z, w) quaternions."""
    ax, ay, az, aw = a.unbind(-1)
    bx, by, bz, bw = b.unbind(-1)
    return torch.stack([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ], -1)


def _skew(v):
    """(B, 3) -> (B, 3, 3) cross-product matrices."""
    z = torch.zeros_like(v[:, 0])
    x, y, w = v.unbind(-1)
    return torch.stack([z, -w, y, w, z, -x, -y, x, z], -1).reshape(-1, 3, 3)


def _clip_norm(v, m):
    n = v.norm(dim=-1, keepdim=True)
    return torch.where(n > m, v * (m / n.clamp_min(1e-30)), v)


class TorchPlanner:
    """DiPGrasp planning in plain PyTorch (see the module docstring).

    Args:
        hand: a ``warpgrasp.Hand``.
        config: a ``PlannerConfig``; ``None`` fields take the hand's presets (``device`` is ignored).
        device: torch device, e.g. "cpu", "cuda", "cuda:0".
        batch_size: starts optimised at once.
    """

    def __init__(self, hand, config: PlannerConfig | None = None, device="cpu", batch_size: int = 256):
        from warpgrasp.planner import Planner

        self.hand = hand
        self.config = cfg = (config or PlannerConfig()).for_hand(hand.name)
        self.device = dev = torch.device(device)
        self.batch_size = int(batch_size)
        # start poses are NumPy only; the warp planner is built on the CPU just to reuse start_poses()
        self._starts = Planner(hand, replace(cfg, device="cpu", max_batch=None, rolls=1))
        tree = hand.tree
        f32 = dict(dtype=torch.float32, device=dev)
        X_p = np.asarray(tree.body_X_p, np.float64)
        self.R_p = torch.tensor(X_p[:, :3, :3], **f32)
        self.t_p = torch.tensor(X_p[:, :3, 3], **f32)
        self.body_parent = [int(p) for p in tree.body_parent]
        self.body_type = [int(t) for t in tree.body_type]
        self.body_dof = [int(d) for d in tree.body_dof]
        self.body_mult = [float(m) for m in tree.body_mult]
        self.body_offset = [float(o) for o in tree.body_offset]
        axis = np.asarray(tree.body_axis, np.float64)
        self.body_axis = torch.tensor(axis, **f32)
        K = np.zeros((len(axis), 3, 3))
        K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
        K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = axis[:, 2], -axis[:, 1], axis[:, 0]
        self.axis_K = torch.tensor(K, **f32)
        self.axis_K2 = torch.tensor(K @ K, **f32)
        self.eye = torch.eye(3, **f32)
        self.points = torch.tensor(np.asarray(hand.points, np.float32), **f32)
        self.normals = torch.tensor(np.asarray(hand.normals, np.float32), **f32)
        self.point_body = torch.tensor(np.asarray(hand.point_body, np.int64), device=dev)
        w = np.asarray(hand.point_weight, np.float32)
        self.weight = torch.tensor(w, **f32)
        self.palmar = self.weight > 0
        self.num_palmar = int((w > 0).sum())
        self.want = max(int(np.float32(cfg.contact_fraction) * np.float32(self.num_palmar)), 4)
        self.inv_weight_sum = float(1.0 / max(float(w.sum()), 1e-12))
        self.P = len(w)
        lo, hi = np.asarray(hand.joint_lower, np.float32), np.asarray(hand.joint_upper, np.float32)
        self.lower, self.upper = torch.tensor(lo, **f32), torch.tensor(hi, **f32)
        self.band = torch.tensor((cfg.joint_band * (hi - lo)).astype(np.float32), **f32)
        self.J = len(lo)
        self._obj = None

    # ------------------------------------------------------------------ public API
    def energy(self, obj, wrist_pose: np.ndarray, q: np.ndarray, matches=None) -> np.ndarray:
        """E* (G,) float32 at the given poses (G, 7) / joints (G, J) with fresh dense nearest-neighbour matches.

        ``matches``: optional ``(nn_index (G, P), contacts (G, 4))`` int arrays (-1 = none) used instead of
        matching, e.g. warpgrasp's ``Batch.nn_index`` / ``Batch.contacts``, to compare the energy alone.
        """
        o = self._object(obj)
        pose = torch.tensor(np.asarray(wrist_pose, np.float32).reshape(-1, 7), device=self.device)
        qq = torch.tensor(np.asarray(q, np.float32).reshape(len(pose), self.J), device=self.device)
        out = []
        with torch.no_grad():
            for s in range(0, len(pose), self.batch_size):
                e = slice(s, s + self.batch_size)
                pos, quat = pose[e, :3], pose[e, 3:]
                dw = torch.zeros_like(pos)
                if matches is None:
                    nn, contacts = self._match(o, *self._surface(pos, quat, dw, qq[e]))
                else:
                    nn = torch.as_tensor(np.asarray(matches[0])[e], dtype=torch.int64, device=self.device)
                    contacts = torch.as_tensor(np.asarray(matches[1])[e], dtype=torch.int64, device=self.device)
                out.append(self._energy(o, pos, quat, dw, qq[e], nn, contacts))
        return torch.cat(out).cpu().numpy().astype(np.float32)

    def match(self, obj, wrist_pose: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Dense matches at the given poses: nn index (G, P) (-1 beyond nn_max_radius), distance (G, P), contacts
        (G, 4)."""
        o = self._object(obj)
        pose = torch.tensor(np.asarray(wrist_pose, np.float32).reshape(-1, 7), device=self.device)
        qq = torch.tensor(np.asarray(q, np.float32).reshape(len(pose), self.J), device=self.device)
        with torch.no_grad():
            x, _ = self._surface(pose[:, :3], pose[:, 3:], torch.zeros_like(pose[:, :3]), qq)
            nn, contacts, d = self._match(o, x, None, return_dist=True)
        return nn.cpu().numpy(), d.cpu().numpy(), contacts.cpu().numpy()

    def start_poses(self, obj, num_starts: int, seed: int = 0):
        """warpgrasp's starts: farthest-point-sampled surface points, ``Planner.start_poses`` (same seed)."""
        idx = obj.farthest_point_sample(int(num_starts), seed=seed)
        return self._starts.start_poses(obj.points[idx], obj.normals[idx], seed)

    def plan(self, obj, num_starts: int, seed: int = 0, starts=None) -> dict:
        """Optimise ``num_starts`` starts (warpgrasp's, same seed) in batches of ``batch_size``.

        Args:
            obj: a ``warpgrasp.ObjectCloud``.
            num_starts: number of starts.
            seed: farthest-point-sampling and roll seed (as ``warpgrasp.Planner.plan``).
            starts: optional ``(wrist (S, 7), q (S, J))`` or ``(wrist, q, active (S,) bool)`` instead of the
                raw start poses (see :func:`warp_starts`); inactive starts are not optimised.

        Returns:
            dict with ``wrist_pose`` (S, 7) float32 (unit quaternions), ``q`` (S, J), ``energy`` (S,) (E* with
            fresh matches at the final poses), ``converged`` (S,) bool, ``seconds`` (wall time of the whole
            call, device synchronised) and ``optimisation_seconds`` (the batches' loops alone).
        """
        t0 = time.perf_counter()
        o = self._object(obj)
        if starts is None:
            wrist, q0 = self.start_poses(obj, num_starts, seed)
            active0 = np.ones(len(wrist), bool)
        else:
            wrist, q0 = np.asarray(starts[0], np.float32), np.asarray(starts[1], np.float32)
            active0 = np.ones(len(wrist), bool) if len(starts) < 3 else np.asarray(starts[2], bool)
        out = {k: [] for k in ("wrist_pose", "q", "energy", "converged")}
        t_opt = 0.0
        for s in range(0, len(wrist), self.batch_size):
            e = slice(s, s + self.batch_size)
            ta = time.perf_counter()
            res = self._optimise_batch(o, wrist[e], q0[e], active0[e])
            self._sync()
            t_opt += time.perf_counter() - ta
            for k, v in res.items():
                out[k].append(v)
        self._sync()
        cat = {k: np.concatenate(v) for k, v in out.items()}
        cat["seconds"] = time.perf_counter() - t0
        cat["optimisation_seconds"] = t_opt
        return cat

    # ------------------------------------------------------------------ internals
    def _sync(self):
        if self.device.type == "cuda":
            torch.cuda.synchronize(self.device)

    def _object(self, obj):
        if self._obj is None or self._obj[0] is not obj:
            f32 = dict(dtype=torch.float32, device=self.device)
            self._obj = (obj, {
                "points": torch.tensor(np.asarray(obj.points, np.float32), **f32),
                "normals": torch.tensor(np.asarray(obj.normals, np.float32), **f32),
                "center": torch.tensor(np.asarray(obj.centroid, np.float32), **f32),
                "spacing": _spacing(np.asarray(obj.points, np.float32)),
            })
        return self._obj[1]

    def _fk(self, pos, quat, dw, q):
        """Body rotations (B, NB, 3, 3) and positions (B, NB, 3) in the object frame."""
        R0 = _quat_to_matrix(quat / quat.norm(dim=-1, keepdim=True))
        Rs = [R0 + _skew(dw) @ R0]  # exp(dw) R0 to first order: exact value at dw = 0, exact gradient
        ts = [pos]
        for b in range(1, len(self.body_parent)):
            par = self.body_parent[b]
            Rb = Rs[par] @ self.R_p[b]
            tb = ts[par] + (Rs[par] @ self.t_p[b, :, None])[..., 0]
            dof = self.body_dof[b]
            v = (self.body_mult[b] * q[:, dof] + self.body_offset[b]) if dof >= 0 else torch.zeros_like(pos[:, 0])
            if self.body_type[b] == 1:  # revolute: Rodrigues about the unit axis
                M = (self.eye + torch.sin(v)[:, None, None] * self.axis_K[b]
                     + (1.0 - torch.cos(v))[:, None, None] * self.axis_K2[b])
                Rs.append(Rb @ M)
                ts.append(tb)
            elif self.body_type[b] == 2:  # prismatic
                Rs.append(Rb.expand(len(pos), 3, 3))
                ts.append(tb + (Rb @ (v[:, None] * self.body_axis[b])[..., None])[..., 0])
            else:
                Rs.append(Rb.expand(len(pos), 3, 3))
                ts.append(tb)
        return torch.stack(Rs, 1), torch.stack(ts, 1)

    def _surface(self, pos, quat, dw, q):
        """Hand points and normals (B, P, 3) in the object frame."""
        R, t = self._fk(pos, quat, dw, q)
        Rp, tp = R[:, self.point_body], t[:, self.point_body]  # (B, P, 3, 3), (B, P, 3)
        x = (Rp @ self.points[None, :, :, None])[..., 0] + tp
        n = (Rp @ self.normals[None, :, :, None])[..., 0]
        return x, n

    def _match(self, o, x, _normals=None, return_dist=False):
        """Dense nearest neighbours (cdist + min) and the 4 contacts of every start (no autograd)."""
        B = len(x)
        D = torch.cdist(x, o["points"][None].expand(B, -1, -1))  # (B, P, N)
        _, nn = D.min(-1)
        del D
        d = (x - o["points"][nn]).norm(dim=-1)  # exact distance of the match (cdist's mm path is approximate)
        r_max = float(self.config.nn_max_radius)
        far = d > r_max
        nn = torch.where(far, torch.full_like(nn, -1), nn)
        d = torch.where(far, torch.full_like(d, r_max), d)
        contacts = self._select_contacts(d, x)
        return (nn, contacts, d) if return_dist else (nn, contacts)

    def _select_contacts(self, d, x):
        """select_contacts_kernel: bisection on the nearest ``contact_fraction`` of palmar points, then FPS."""
        B = len(d)
        if self.num_palmar == 0:
            return torch.full((B, 4), -1, dtype=torch.int64, device=d.device)
        pal = self.palmar[None]
        nearest = torch.where(pal, d, torch.full_like(d, float("inf"))).argmin(1)
        hi = torch.where(pal, d, torch.zeros_like(d)).max(1).values
        lo = torch.zeros_like(hi)
        for _ in range(_BISECTION_STEPS):
            mid = 0.5 * (lo + hi)
            count = (pal & (d <= mid[:, None])).sum(1)
            ok = count >= self.want
            hi = torch.where(ok, mid, hi)
            lo = torch.where(ok, lo, mid)
        cand = pal & (d <= hi[:, None])
        chosen = [nearest]
        dmin = torch.full_like(d, float("inf"))
        rows = torch.arange(B, device=d.device)
        for _ in range(3):
            last = x[rows, chosen[-1]]  # (B, 3)
            dmin = torch.minimum(dmin, ((x - last[:, None]) ** 2).sum(-1))
            chosen.append(torch.where(cand, dmin, torch.full_like(dmin, -float("inf"))).argmax(1))
        return torch.stack(chosen, 1)

    def _energy(self, o, pos, quat, dw, q, nn, contacts):
        """E* (B,) for given matches; differentiable in pos, dw and q."""
        cfg = self.config
        x, n = self._surface(pos, quat, dw, q)
        ok = (nn >= 0).to(x.dtype)
        i = nn.clamp_min(0)
        y, ny = o["points"][i], o["normals"][i]
        v = x - y
        s = (v * ny).sum(-1)
        c = (n * ny).sum(-1) + 1.0
        e = ((self.weight * (cfg.w_point * s * s + cfg.w_normal * c * c)) * ok).sum(1) * self.inv_weight_sum
        # the barrier sees |v| behind the plane but farther beside the match than below it (beside an edge or a
        # rim, outside the object; kernels/energy.py barrier_distance)
        vv = (v * v).sum(-1)
        lateral = (vv - s * s).clamp_min(0.0).sqrt()
        sb = torch.where((s < 0) & (lateral > o["spacing"] - s), (vv + 1e-12).sqrt(), s)
        e = e + cfg.w_barrier * (_barrier(sb, cfg.d_hat, cfg.barrier_floor * cfg.d_hat) * ok).sum(1) / self.P
        # force closure: net wrench of unit normal forces at the (up to) 4 contacts
        rows = torch.arange(len(x), device=x.device)[:, None]
        cm = (contacts >= 0).to(x.dtype)[..., None]
        ci = contacts.clamp_min(0)
        xc, nc = x[rows, ci], n[rows, ci]  # (B, 4, 3)
        f = (nc * cm).sum(1)
        t = (torch.cross(xc - o["center"], nc, dim=-1) * cm).sum(1)
        e = e + cfg.w_force * ((f * f).sum(-1) + (t * t).sum(-1)) * (cm.sum((1, 2)) > 0).to(x.dtype)
        # joint-limit barrier
        h = self.band
        jb = _barrier(q - self.lower, h, 0.01 * h) + _barrier(self.upper - q, h, 0.01 * h)
        jb = torch.where(h > 0, jb, torch.zeros_like(jb))
        return e + cfg.w_joint * jb.sum(1)

    def _optimise_batch(self, o, wrist, q0, active0):
        cfg = self.config
        dev = self.device
        B = len(wrist)
        pos = torch.tensor(wrist[:, :3], dtype=torch.float32, device=dev)
        quat = torch.tensor(wrist[:, 3:], dtype=torch.float32, device=dev)
        q = torch.tensor(q0, dtype=torch.float32, device=dev)
        active = torch.tensor(active0, dtype=torch.bool, device=dev)
        converged = torch.zeros(B, dtype=torch.bool, device=dev)
        e_prev = torch.full((B,), 1.0e30, dtype=torch.float32, device=dev)
        opt = Optimizer(cfg.optimizer)
        m = torch.zeros(B, 6 + self.J, dtype=torch.float32, device=dev)
        v = torch.zeros_like(m)
        k = 0
        for _outer in range(cfg.outer_iterations):
            with torch.no_grad():
                nn, contacts = self._match(o, *self._surface(pos, quat, torch.zeros_like(pos), q))
            for _inner in range(cfg.inner_iterations):
                t_ = pos.clone().requires_grad_(True)
                dw = torch.zeros_like(pos, requires_grad=True)
                q_ = q.clone().requires_grad_(True)
                E = self._energy(o, t_, quat, dw, q_, nn, contacts)
                g_t, g_w, g_q = torch.autograd.grad(E.sum(), [t_, dw, q_])
                with torch.no_grad():
                    E = E.detach()
                    done = active & (k >= cfg.min_steps) & ((E - e_prev).abs() < cfg.eps0)
                    converged |= done
                    active &= ~done
                    upd = active
                    e_prev = torch.where(upd, E, e_prev)
                    scale = cfg.decay ** k
                    g = torch.cat([g_t, g_w, g_q], 1)
                    if opt == Optimizer.MOMENTUM:
                        m = torch.where(upd[:, None], cfg.beta1 * m + g, m)
                        g = m
                    elif opt == Optimizer.ADAM:
                        m = torch.where(upd[:, None], cfg.beta1 * m + (1 - cfg.beta1) * g, m)
                        v = torch.where(upd[:, None], cfg.beta2 * v + (1 - cfg.beta2) * g * g, v)
                        g = (m / (1 - cfg.beta1 ** (k + 1))) / ((v / (1 - cfg.beta2 ** (k + 1))).sqrt() + 1e-8)
                    dt = _clip_norm(-cfg.lr_t * scale * g[:, :3], cfg.max_step_t)
                    dr = _clip_norm(-cfg.lr_r * scale * g[:, 3:6], cfg.max_step_r)
                    dq = (-cfg.lr_q * scale * g[:, 6:]).clamp(-cfg.max_step_q, cfg.max_step_q)
                    pos = torch.where(upd[:, None], pos + dt, pos)
                    angle = dr.norm(dim=-1, keepdim=True)
                    half = 0.5 * angle
                    rq = torch.cat([dr / angle.clamp_min(1e-30) * torch.sin(half), torch.cos(half)], 1)
                    qn = _quat_mul(rq, quat / quat.norm(dim=-1, keepdim=True))
                    qn = qn / qn.norm(dim=-1, keepdim=True)
                    quat = torch.where((upd & (angle[:, 0] > 0))[:, None], qn, quat)
                    q = torch.where(upd[:, None], torch.minimum(torch.maximum(q + dq, self.lower), self.upper), q)
                k += 1
            if not bool(active.any()):
                break
        with torch.no_grad():
            dw = torch.zeros_like(pos)
            nn, contacts = self._match(o, *self._surface(pos, quat, dw, q))
            energy = self._energy(o, pos, quat, dw, q, nn, contacts)
        quat = quat / quat.norm(dim=-1, keepdim=True)
        return {
            "wrist_pose": torch.cat([pos, quat], 1).cpu().numpy().astype(np.float32),
            "q": q.cpu().numpy().astype(np.float32),
            "energy": energy.cpu().numpy().astype(np.float32),
            "converged": converged.cpu().numpy(),
        }


def warp_starts(hand, obj, num_starts: int, seed: int = 0, config: PlannerConfig | None = None):
    """warpgrasp's starts after its start-collision push-back: ``(wrist (S, 7), q (S, J), active (S,) bool)``.

    Runs warpgrasp (Warp, on ``config.device``) for the push-back; pass the result as ``TorchPlanner.plan(...,
    starts=...)`` so both planners optimise exactly the same problem (dropped starts are inactive).
    """
    from dataclasses import replace

    from warpgrasp.planner import Planner

    planner = Planner(hand, replace(config or PlannerConfig(), rolls=1))  # one start pose per point, as the paper
    odata = planner.object_data(obj)
    idx = obj.farthest_point_sample(int(num_starts), seed=seed)
    wrist, q = planner.start_poses(obj.points[idx], obj.normals[idx], seed)
    stages = planner.stages(len(idx))
    dropped = planner.sampling.place(stages.state, stages.check, odata, wrist, q, obj.normals[idx])
    w_, q_ = stages.state.pose()
    return w_, q_, ~dropped


def _near_poses(planner, obj, n: int, seed: int = 1):
    """Starts moved towards the object so that the hand lies within a few cm of it (random joints)."""
    hand = planner.hand
    rng = np.random.default_rng(seed)
    idx = obj.farthest_point_sample(n, seed=seed)
    pose, q = planner.start_poses(obj.points[idx], obj.normals[idx], seed=seed + 2)
    pose, q = pose[:: planner.config.rolls].copy(), q[:: planner.config.rolls]  # the first roll of each point
    pose[:, :3] -= 0.6 * hand.d_gripper * obj.normals[idx]
    q = rng.uniform(hand.joint_lower + 0.02, hand.joint_upper - 0.02, q.shape).astype(np.float32)
    return pose, q


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--device", default="cpu", help="torch device (cpu, cuda)")
    ap.add_argument("--hand", default="barrett")
    ap.add_argument("--object", default=str(ROOT / "assets" / "objects" / "can.obj"))
    ap.add_argument("--points", type=int, default=2048)
    ap.add_argument("--starts", type=int, default=64)
    ap.add_argument("--quick", action="store_true", help="8 starts, 3 outer iterations, 1024 object points")
    args = ap.parse_args(argv)

    import warp as wp

    wp.config.quiet = True
    from warpgrasp.hand import Hand
    from warpgrasp.object import ObjectCloud
    from warpgrasp.planner import Planner

    n_points, n_starts, cfg = args.points, args.starts, PlannerConfig(device="cpu" if args.device == "cpu" else "cuda")
    if args.quick:
        n_points, n_starts, cfg = 1024, 8, replace(cfg, outer_iterations=3)
    hand = Hand.load(args.hand)
    obj = ObjectCloud.from_file(args.object, num_points=n_points)
    ref = TorchPlanner(hand, cfg, device=args.device)
    wpl = Planner(hand, cfg)

    from warpgrasp.stages import ObjectData

    pose, q = _near_poses(wpl, obj, 8)
    stages = wpl.stages(len(pose))
    stages.state.load(pose, q)
    stages.measure.match(wpl.object_data(obj))
    e_w = wpl.energy(obj, pose, q)
    e_f = ref.energy(obj, pose, q, matches=(stages.measure.nn_index.numpy(), stages.measure.contacts.numpy()))
    exact = ObjectData(obj, wpl.device, cfg.nn_max_radius, r_exact=1.0)  # exact NN for every hand point
    stages.measure.match(exact)
    e_x = stages.energy.evaluate(exact).numpy()
    e_t = ref.energy(obj, pose, q)
    print(f"E* at 8 near-surface poses (warpgrasp {np.array2string(e_w, precision=4)}), max |relative difference|:")
    print(f"  warpgrasp's own matches forced       {np.max(np.abs(e_f / e_w - 1)):.2e}")
    print(f"  dense cdist vs exact warpgrasp NN    {np.max(np.abs(e_t / e_x - 1)):.2e}")
    print(f"  dense cdist vs default warpgrasp NN  {np.max(np.abs(e_t / e_w - 1)):.2e} "
          f"(warpgrasp's NN is approximate beyond ~{wpl.object_data(obj).field.r_exact * 100:.1f} cm)")

    wpl.plan(obj, 2, seed=0)  # compile / warm up both
    ref.plan(obj, 2, seed=0)
    t0 = time.perf_counter()
    g = wpl.plan(obj, n_starts, seed=0)
    t_w = time.perf_counter() - t0
    r = ref.plan(obj, n_starts, seed=0)
    print(f"plan {n_starts} starts, {cfg.outer_iterations} x {cfg.inner_iterations} steps, {len(obj)} object points, "
          f"{args.device}:")
    print(f"  warpgrasp {t_w:.3f} s (optimisation {g.meta['timings']['optimisation_s']:.3f} s), "
          f"median E* {np.median(g.energy):.4g}, converged {int(g.extra['converged'].sum())}")
    print(f"  torch     {r['seconds']:.3f} s (optimisation {r['optimisation_seconds']:.3f} s), "
          f"median E* {np.median(r['energy']):.4g}, converged {int(r['converged'].sum())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
