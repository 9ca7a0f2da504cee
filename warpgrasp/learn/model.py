"""GraspNet: a PointNet-style network that predicts one coarse grasp per query point on an object cloud.

Input: the object cloud (N points with outward normals, object frame [m]) and one start point on its surface
with its normal. The cloud is centred on its centroid and scaled by its radius inside the network; every point
gets the features (p, n, p - s) of the normalised point p, its normal n and its offset from the normalised start
point s. A shared per-point MLP (9 -> 64 -> 128 -> 256) and a max-pool give a global feature; a head MLP
(256 + 6 -> 256 -> 128 -> 9 + J) reads it with the start point and its normal.

Output, for the hand the network was built for:

* wrist position: start point + ``d_gripper`` * (3 outputs) [m] in the object frame (the cloud centroid plus
  the position relative to it), so an untrained network puts the wrist near the surface it aims at;
* wrist rotation: 6 outputs, the continuous 6-D representation (Zhou et al. 2019, the first two columns of a
  matrix, Gram-Schmidt), offset by the identity so that zero outputs give the start frame R0 that aims the
  hand's approach axis along -normal (``Planner.start_poses`` at roll 0); R = R0 @ R6 -> quaternion (x, y, z, w);
* joints: J outputs through a sigmoid into [joint_lower, joint_upper] (locked joints, lower == upper, stay put).
"""

from __future__ import annotations

import numpy as np

try:
    import torch
    from torch import nn
except ImportError as exc:  # pragma: no cover - exercised only without torch
    raise ImportError("warpgrasp.learn needs PyTorch: pip install 'warpgrasp[torch]' (or a CPU build of torch)") \
        from exc

from .. import transforms as tf

__all__ = ["GraspNet", "matrix_to_quat", "rotation_6d_to_matrix"]


def rotation_6d_to_matrix(d6: torch.Tensor) -> torch.Tensor:
    """(..., 6) first two columns (a1, a2) of a matrix -> (..., 3, 3) rotation by Gram-Schmidt (columns b1, b2, b3)."""
    a1, a2 = d6[..., :3], d6[..., 3:]  # (..., 3) each
    b1 = nn.functional.normalize(a1, dim=-1)
    b2 = nn.functional.normalize(a2 - (b1 * a2).sum(-1, keepdim=True) * b1, dim=-1)
    b3 = torch.cross(b1, b2, dim=-1)
    return torch.stack([b1, b2, b3], dim=-1)  # (..., 3, 3), columns


def matrix_to_quat(R: torch.Tensor) -> torch.Tensor:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions (x, y, z, w), differentiable everywhere.

    Shepperd's method: of the four candidate formulas the one with the largest denominator is used; the
    square roots are clamped away from zero so that the unused branches have finite gradients.
    """
    m00, m11, m22 = R[..., 0, 0], R[..., 1, 1], R[..., 2, 2]
    # 4 q_i^2 for i = w, x, y, z
    four_sq = torch.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22], -1)
    root = torch.sqrt(four_sq.clamp_min(1e-8))  # (..., 4) = 2 |q_i|
    r21, r12 = R[..., 2, 1], R[..., 1, 2]
    r02, r20 = R[..., 0, 2], R[..., 2, 0]
    r10, r01 = R[..., 1, 0], R[..., 0, 1]
    # each candidate as (w, x, y, z) * 2 root_i
    cand = torch.stack([
        torch.stack([four_sq[..., 0], r21 - r12, r02 - r20, r10 - r01], -1),
        torch.stack([r21 - r12, four_sq[..., 1], r10 + r01, r02 + r20], -1),
        torch.stack([r02 - r20, r10 + r01, four_sq[..., 2], r21 + r12], -1),
        torch.stack([r10 - r01, r20 + r02, r21 + r12, four_sq[..., 3]], -1),
    ], -2) / (2.0 * root[..., None])  # (..., 4 candidates, 4)
    best = four_sq.argmax(-1)  # (...,)
    wxyz = torch.gather(cand, -2, best[..., None, None].expand(*best.shape, 1, 4)).squeeze(-2)  # (..., 4)
    q = torch.cat([wxyz[..., 1:], wxyz[..., :1]], -1)  # (x, y, z, w)
    return nn.functional.normalize(q, dim=-1)


def _mlp(sizes: list[int], last_relu: bool) -> nn.Sequential:
    layers = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        layers.append(nn.Linear(a, b))
        if last_relu or i + 2 < len(sizes):
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class GraspNet(nn.Module):
    """Coarse grasp of one hand per (object cloud, start point); see the module docstring.

    Args:
        hand: the ``warpgrasp.Hand`` (joint limits, approach axis, ``d_gripper``).
        width: global feature size (the per-point MLP is ``9 -> width/4 -> width/2 -> width``).
        head: hidden size of the head MLP (``head -> head/2``).
    """

    def __init__(self, hand, width: int = 256, head: int = 256):
        super().__init__()
        self.hand_name = hand.name
        self.num_joints = J = len(hand.joint_names)
        self.point_mlp = _mlp([9, width // 4, width // 2, width], last_relu=True)
        self.head = _mlp([width + 6, head, head // 2, 9 + J], last_relu=False)
        nn.init.zeros_(self.head[-1].weight)  # an untrained net predicts the start frame, mid-range joints
        nn.init.zeros_(self.head[-1].bias)
        lo, hi = np.asarray(hand.joint_lower, np.float32), np.asarray(hand.joint_upper, np.float32)
        self.register_buffer("joint_lower", torch.tensor(lo))  # (J,)
        self.register_buffer("joint_upper", torch.tensor(hi))  # (J,)
        self.register_buffer("approach", torch.tensor(np.asarray(hand.approach, np.float32)))  # (3,) hand frame
        self.register_buffer("palm_center", torch.tensor(np.asarray(hand.palm_center, np.float32)))  # (3,) hand frame
        d = hand.d_gripper
        self.register_buffer("d_gripper", torch.tensor(float(d)))
        self.register_buffer("identity6", torch.tensor([1.0, 0, 0, 0, 1, 0]))

    @property
    def num_parameters(self) -> int:
        return sum(p.numel() for p in self.parameters())

    def start_frame(self, start_normal: torch.Tensor) -> torch.Tensor:
        """(B, 3) outward normals -> (B, 3, 3) R0 aiming the approach axis along -normal (no gradient)."""
        a = self.approach.detach().cpu().numpy().astype(np.float64)
        n = start_normal.detach().cpu().numpy().astype(np.float64)
        R0 = tf.rotation_between(a, -n)  # (B, 3, 3)
        return torch.as_tensor(R0, dtype=start_normal.dtype, device=start_normal.device)

    def forward(self, points: torch.Tensor, normals: torch.Tensor, start: torch.Tensor, start_normal: torch.Tensor):
        """Coarse grasps in the object frame.

        Args:
            points: (B, N, 3) object points [m] (one cloud per row; rows may repeat one object).
            normals: (B, N, 3) their outward unit normals.
            start: (B, 3) the start point on the surface [m].
            start_normal: (B, 3) its outward unit normal.

        Returns:
            wrist_pose (B, 7): position [m] and unit quaternion (x, y, z, w); joints (B, J) within the limits;
            and the rotation matrices (B, 3, 3) (for the rotation loss).
        """
        centroid = points.mean(1, keepdim=True)  # (B, 1, 3)
        scale = (points - centroid).norm(dim=-1).amax(1).clamp_min(1e-6)[:, None, None]  # (B, 1, 1) radius
        p = (points - centroid) / scale  # (B, N, 3)
        s = (start[:, None] - centroid) / scale  # (B, 1, 3)
        feat = self.point_mlp(torch.cat([p, normals, p - s], -1))  # (B, N, width)
        g = feat.amax(1)  # (B, width)
        out = self.head(torch.cat([g, s[:, 0], start_normal], -1))  # (B, 9 + J)
        R = self.start_frame(start_normal) @ rotation_6d_to_matrix(out[:, 3:9] + self.identity6)  # (B, 3, 3)
        # zero outputs: the wrist of the start pose at roll 0 (palm centre d_gripper out along the normal)
        rest = start + self.d_gripper * start_normal - (R @ self.palm_center[:, None])[..., 0]  # (B, 3)
        pos = rest + self.d_gripper * out[:, :3]  # (B, 3)
        joints = self.joint_lower + (self.joint_upper - self.joint_lower) * torch.sigmoid(out[:, 9:])  # (B, J)
        return torch.cat([pos, matrix_to_quat(R)], -1), joints, R
