"""NumPy rigid-transform helpers; quaternions are (x, y, z, w) as in Warp, matrices map p_a = T_a_b @ p_b."""

from __future__ import annotations

import numpy as np

__all__ = ["quat_to_matrix", "matrix_to_quat", "pose_to_matrix", "matrix_to_pose", "matrix_to_transform7",
           "axis_angle_matrix", "quat_multiply", "quat_from_axis_angle", "rotation_between"]


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """(..., 4) quaternions (x, y, z, w), normalised here -> (..., 3, 3) rotation matrices."""
    q = np.asarray(q, np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations -> (..., 4) unit quaternions (x, y, z, w) with w >= 0 (vectorised Shepperd)."""
    R = np.asarray(R, np.float64)
    shape = R.shape[:-2]
    m = R.reshape(-1, 3, 3)
    diag = np.stack([m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], 1)
    tr = diag.sum(1)
    # candidate quaternions scaled by 4*component; pick the best-conditioned one per row
    cand = np.stack([
        np.stack([m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1], 1 + tr], 1),
        np.stack([1 + 2 * diag[:, 0] - tr, m[:, 0, 1] + m[:, 1, 0], m[:, 0, 2] + m[:, 2, 0],
                  m[:, 2, 1] - m[:, 1, 2]], 1),
        np.stack([m[:, 0, 1] + m[:, 1, 0], 1 + 2 * diag[:, 1] - tr, m[:, 1, 2] + m[:, 2, 1],
                  m[:, 0, 2] - m[:, 2, 0]], 1),
        np.stack([m[:, 0, 2] + m[:, 2, 0], m[:, 1, 2] + m[:, 2, 1], 1 + 2 * diag[:, 2] - tr,
                  m[:, 1, 0] - m[:, 0, 1]], 1),
    ], 1)  # (n, 4 candidates, 4)
    pick = np.argmax(np.stack([tr, diag[:, 0], diag[:, 1], diag[:, 2]], 1), 1)
    q = cand[np.arange(len(m)), pick]
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q *= np.where(q[:, 3:] < 0, -1.0, 1.0)
    return q.reshape(*shape, 4)


def pose_to_matrix(pose: np.ndarray) -> np.ndarray:
    """(..., 7) poses [position m, quaternion (x, y, z, w)] -> (..., 4, 4) matrices."""
    pose = np.asarray(pose, np.float64)
    T = np.zeros(pose.shape[:-1] + (4, 4))
    T[..., :3, :3] = quat_to_matrix(pose[..., 3:])
    T[..., :3, 3] = pose[..., :3]
    T[..., 3, 3] = 1.0
    return T


def matrix_to_pose(T: np.ndarray) -> np.ndarray:
    """(..., 4, 4) matrices -> (..., 7) poses [position, quaternion (x, y, z, w)]."""
    T = np.asarray(T, np.float64)
    return np.concatenate([T[..., :3, 3], matrix_to_quat(T[..., :3, :3])], -1)


def matrix_to_transform7(T: np.ndarray) -> np.ndarray:
    """(..., 4, 4) matrices -> (..., 7) float32 rows in ``wp.transform`` layout."""
    return matrix_to_pose(T).astype(np.float32)


def axis_angle_matrix(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation about the unit ``axis`` (3,) by ``angle`` (G,) [rad] -> (G, 4, 4)."""
    angle = np.asarray(angle, np.float64).reshape(-1)
    a = np.asarray(axis, np.float64)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    T = np.tile(np.eye(4), (len(angle), 1, 1))
    T[:, :3, :3] = np.eye(3) + s * K + (1 - c) * (K @ K)
    return T


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (..., 4) (x, y, z, w) quaternions."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, np.float64), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, np.float64), -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz], -1)


def quat_from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(..., 3) unit axes and (...,) angles [rad] -> (..., 4) quaternions (x, y, z, w)."""
    axis = np.asarray(axis, np.float64)
    half = 0.5 * np.asarray(angle, np.float64)[..., None]
    return np.concatenate([axis * np.sin(half), np.cos(half)], -1)


_ANTIPARALLEL = 1e-6  # 1 + a.b below which the shortest-arc formula loses precision (it divides by 1 + a.b)


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotations (..., 3, 3) taking the unit vector ``a`` (3,) onto each of ``b`` (..., 3), shortest arc."""
    a = np.asarray(a, np.float64) / np.linalg.norm(a)
    b = np.asarray(b, np.float64)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    v = np.cross(a, b)
    c = b @ a
    vx = np.zeros(b.shape[:-1] + (3, 3))
    vx[..., 0, 1], vx[..., 0, 2], vx[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    vx[..., 1, 0], vx[..., 2, 0], vx[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    anti = c < -1 + _ANTIPARALLEL
    out = np.eye(3) + vx + vx @ vx / np.where(anti, 1.0, 1 + c)[..., None, None]
    if anti.any():  # b ~ -a: a half turn about an axis perpendicular to a, then the short arc from -a to b
        perp = np.cross(a, np.eye(3)[np.argmin(np.abs(a))])
        perp /= np.linalg.norm(perp)
        out[anti] = rotation_between(-a, b[anti]) @ (2 * np.outer(perp, perp) - np.eye(3))
    return out
