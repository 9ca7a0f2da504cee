"""Training GraspNet on planner-made grasps, alone or jointly with the planner's E* (DiPGrasp Sec. V-C).

    samples = samples_from_dataset("ds/")            # or GraspSamples.from_grasps({name: (obj, grasps)})
    net = GraspNet(hand)
    history = train(net, samples, TrainConfig(epochs=60, joint_epochs=20, seed=0), planner=planner)
    wrist_pose, joints = predict(net, obj, obj.points[idx], obj.normals[idx])

Targets are the valid grasps of a dataset, each with the start point it was planned from (``GraspSet.start_point``)
and that point's normal. The supervised loss compares the predicted wrist position (over ``d_gripper``, squared),
rotation (squared Frobenius distance of the matrices) and joints (over their ranges, squared). Joint training
adds ``energy_weight`` * mean E* of the predicted grasps (``warpgrasp.torch.energy``: the planner's own energy,
its gradient through the Warp tape) for the last ``joint_epochs`` epochs; the paper trains the network alone
first, since E* has few good basins to pull early, poor predictions into.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from .. import torch as wgt  # the PyTorch bridge (optional torch, as this subpackage)
from .. import transforms as tf
from ..data import load_dataset
from ..object import ObjectCloud
from .model import GraspNet, torch  # noqa: F401  (torch: the lazily checked import of model)

__all__ = ["GraspSamples", "TrainConfig", "predict", "samples_from_dataset", "supervised_loss", "train"]


@dataclass
class GraspSamples:
    """Training targets: valid grasps with the start point and normal each was planned from.

    Attributes:
        names: object names, length O.
        objects: the ``ObjectCloud`` of each object (the cloud the grasps were planned on), length O.
        object_index: (M,) int object of each sample.
        start: (M, 3) float32 start points [m], object frame.
        start_normal: (M, 3) float32 their outward unit normals.
        wrist_pose: (M, 7) float32 target wrist poses [m, (x, y, z, w)].
        joints: (M, J) float32 target joints [rad or m].
    """

    names: list[str]
    objects: list
    object_index: np.ndarray
    start: np.ndarray
    start_normal: np.ndarray
    wrist_pose: np.ndarray
    joints: np.ndarray
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.object_index)

    @classmethod
    def from_grasps(cls, grasps: dict, valid_only: bool = True) -> GraspSamples:
        """Samples from ``{name: (ObjectCloud, GraspSet)}``; the start normal is the normal of the cloud point
        nearest each ``start_point`` (the start points are cloud points). ValueError when no sample is left."""
        names, objs, cols = [], [], {k: [] for k in ("object_index", "start", "start_normal", "wrist_pose", "joints")}
        for name, (obj, gs) in grasps.items():
            keep = np.asarray(gs.valid, bool) if valid_only else np.ones(len(gs), bool)
            if not keep.any():
                continue
            dist, idx = cKDTree(obj.points).query(gs.start_point[keep])
            if dist.max() > 1e-4:
                raise ValueError(f"{name}: start points up to {dist.max():.2e} m from the cloud; "
                                 "was the dataset planned on another sampling of the mesh?")
            cols["object_index"].append(np.full(int(keep.sum()), len(objs)))
            cols["start"].append(gs.start_point[keep])
            cols["start_normal"].append(obj.normals[idx])
            cols["wrist_pose"].append(gs.wrist_pose[keep])
            cols["joints"].append(gs.joint_positions[keep])
            names.append(str(name))
            objs.append(obj)
        if not objs:
            raise ValueError("no valid grasps to train on")
        cat = {k: np.concatenate(v) for k, v in cols.items()}
        return cls(names, objs, cat["object_index"].astype(np.int64), *(cat[k].astype(np.float32) for k in
                   ("start", "start_normal", "wrist_pose", "joints")))


def samples_from_dataset(folder, objects=None, valid_only: bool = True) -> GraspSamples:
    """Samples of a ``warpgrasp.data`` dataset folder (only ``objects``, names, if given). Each object's cloud
    is re-sampled from its mesh with the dataset's ``object_points`` and ``seed``, as the dataset run did."""
    index, shards = load_dataset(folder)
    s = index["settings"]
    pick = sorted(shards) if objects is None else [o for o in objects if o in shards]
    grasps = {}
    for name in pick:
        mesh = index["objects"][name]["mesh"]
        obj = ObjectCloud.from_mesh(mesh, num_points=int(s["object_points"]), seed=int(s["seed"]))
        grasps[name] = (obj, shards[name])
    out = GraspSamples.from_grasps(grasps, valid_only)
    out.meta = {"dataset": str(Path(folder)), "settings_sha256": index.get("settings_sha256")}
    return out


@dataclass
class TrainConfig:
    """Training settings."""

    epochs: int = 60
    """Epochs in all (each visits every sample once)."""
    joint_epochs: int = 0
    """The last epochs that add ``energy_weight`` * E* (0: supervised alone); needs a planner."""
    energy_weight: float = 10.0
    """lambda of loss = supervised + lambda * mean E*; E* of planned grasps is ~3e-3, of poor ones ~1e-2 and more."""
    lr: float = 1e-3
    """Adam learning rate."""
    batch_size: int = 32
    """Samples per step (each step takes samples of one object)."""
    num_points: int = 512
    """Cloud points fed to the network per step (a fresh random subset of the object's cloud)."""
    weight_position: float = 1.0
    weight_rotation: float = 1.0
    weight_joints: float = 1.0
    seed: int = 0
    """Seeds the network initialisation (when ``train`` builds it), the shuffling and the point subsets."""

    def __post_init__(self):
        if not 0 <= self.joint_epochs <= self.epochs:
            raise ValueError(f"TrainConfig.joint_epochs must be in [0, epochs={self.epochs}], got {self.joint_epochs}")


def supervised_loss(net: GraspNet, pose, joints, R, target_pose, target_joints, target_R, cfg: TrainConfig):
    """(loss, parts): weighted sum of position (over d_gripper), rotation and joint (over range) mean squared errors."""
    pos = ((pose[:, :3] - target_pose[:, :3]) / net.d_gripper).pow(2).sum(-1).mean()
    rot = (R - target_R).pow(2).sum((-1, -2)).mean()
    span = (net.joint_upper - net.joint_lower).clamp_min(1e-6)
    jnt = ((joints - target_joints) / span).pow(2).mean(-1).mean()
    loss = cfg.weight_position * pos + cfg.weight_rotation * rot + cfg.weight_joints * jnt
    return loss, {"position": float(pos.detach()), "rotation": float(rot.detach()), "joints": float(jnt.detach())}


def _cloud(obj, n: int, gen: torch.Generator, device) -> tuple[torch.Tensor, torch.Tensor]:
    """(1, n, 3) points and normals: a random subset of ``obj`` (all of it, with repeats, when smaller)."""
    N = len(obj)
    idx = torch.randperm(N, generator=gen)[:n] if N >= n else torch.randint(N, (n,), generator=gen)
    idx = idx.numpy()
    return (torch.as_tensor(obj.points[idx], device=device)[None],
            torch.as_tensor(obj.normals[idx], device=device)[None])


def train(net: GraspNet, samples: GraspSamples, config: TrainConfig | None = None, planner=None,
          log=None) -> list[dict]:
    """Train ``net`` in place on ``samples``; the last ``config.joint_epochs`` epochs add lambda * E*.

    Args:
        net: the network (on the planner's device for joint training).
        samples: targets.
        config: settings (``TrainConfig()`` if None).
        planner: a ``warpgrasp.Planner`` of the same hand (joint training only).
        log: optional callable ``log(epoch_record)``.

    Returns:
        one record per epoch: ``epoch``, ``mode`` ("supervised" | "joint"), mean ``supervised`` loss and its
        parts, mean ``energy`` E* of the predictions (joint epochs), ``seconds``.
    """
    cfg = config or TrainConfig()
    if cfg.joint_epochs and planner is None:
        raise ValueError("joint training (TrainConfig.joint_epochs > 0) needs a planner")
    if planner is not None and planner.hand.name != net.hand_name:
        raise ValueError(f"planner is for hand {planner.hand.name!r}, the network for {net.hand_name!r}")
    device = next(net.parameters()).device
    gen = torch.Generator().manual_seed(int(cfg.seed))
    as_t = lambda a: torch.as_tensor(np.ascontiguousarray(a), dtype=torch.float32, device=device)  # noqa: E731
    start, normal, pose_t, q_t = (as_t(a) for a in (samples.start, samples.start_normal, samples.wrist_pose,
                                                    samples.joints))
    R_t = as_t(tf.quat_to_matrix(samples.wrist_pose[:, 3:].astype(np.float64)))  # (M, 3, 3)
    by_object = [np.flatnonzero(samples.object_index == o) for o in range(len(samples.objects))]
    opt = torch.optim.Adam(net.parameters(), lr=cfg.lr)
    history = []
    net.train()
    for epoch in range(cfg.epochs):
        joint = epoch >= cfg.epochs - cfg.joint_epochs
        tic = time.perf_counter()
        batches = []
        for o, idx in enumerate(by_object):
            perm = idx[torch.randperm(len(idx), generator=gen).numpy()]
            batches += [(o, perm[s:s + cfg.batch_size]) for s in range(0, len(perm), cfg.batch_size)]
        order = torch.randperm(len(batches), generator=gen).numpy()
        sums, count = {"supervised": 0.0, "position": 0.0, "rotation": 0.0, "joints": 0.0, "energy": 0.0}, 0
        for b in order:
            o, idx = batches[b]
            pts, nrm = _cloud(samples.objects[o], cfg.num_points, gen, device)
            i = torch.as_tensor(idx, device=device)
            pose, q, R = net(pts.expand(len(idx), -1, -1), nrm.expand(len(idx), -1, -1), start[i], normal[i])
            loss, parts = supervised_loss(net, pose, q, R, pose_t[i], q_t[i], R_t[i], cfg)
            sums["supervised"] += float(loss.detach()) * len(idx)
            if joint:
                e = wgt.energy(planner, samples.objects[o], pose, q)  # (B,) E*, gradient through the Warp tape
                loss = loss + cfg.energy_weight * e.mean()
                sums["energy"] += float(e.detach().sum())
            for k, v in parts.items():
                sums[k] += v * len(idx)
            count += len(idx)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
        rec = {"epoch": epoch, "mode": "joint" if joint else "supervised",
               **{k: v / max(count, 1) for k, v in sums.items() if k != "energy" or joint},
               "seconds": time.perf_counter() - tic}
        if not all(math.isfinite(v) for v in rec.values() if isinstance(v, float)):
            raise FloatingPointError(f"non-finite loss at epoch {epoch}: {rec}")
        history.append(rec)
        if log is not None:
            log(rec)
    net.eval()
    return history


@torch.no_grad()
def predict(net: GraspNet, obj, start_points, start_normals, num_points: int = 512, seed: int = 0):
    """Coarse grasps (G, 7) float32 [m, (x, y, z, w)] and (G, J) float32 for ``start_points`` (G, 3) with outward
    ``start_normals`` (G, 3) on ``obj``; the network sees a seeded random subset of ``num_points`` cloud points."""
    device = next(net.parameters()).device
    gen = torch.Generator().manual_seed(int(seed))
    pts, nrm = _cloud(obj, num_points, gen, device)
    s = torch.as_tensor(np.asarray(start_points, np.float32).reshape(-1, 3), device=device)
    n = torch.as_tensor(np.asarray(start_normals, np.float32).reshape(-1, 3), device=device)
    was = net.training
    net.eval()
    pose, q, _ = net(pts.expand(len(s), -1, -1), nrm.expand(len(s), -1, -1), s, n)
    net.train(was)
    return pose.cpu().numpy().astype(np.float32), q.cpu().numpy().astype(np.float32)


def config_dict(cfg: TrainConfig) -> dict:
    """The settings as a JSON-ready dict."""
    return asdict(cfg)
