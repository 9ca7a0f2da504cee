"""NumPy reference of the box tests in ``warpgrasp.kernels.collision`` (used at set-up and in tests)."""

from __future__ import annotations

import numpy as np

__all__ = ["boxes_overlap_many", "boxes_overlap_np"]

_CROSS_MIN = 1e-6  # cross products of nearly parallel edges shorter than this give no axis
_TIE = 1e-9  # margins (and cross lengths near _CROSS_MIN) this close are re-tested one pair at a time


def boxes_overlap_np(Ta: np.ndarray, ha: np.ndarray, Tb: np.ndarray, hb: np.ndarray, tol: float = 0.0) -> bool:
    """Separating-axis test of two oriented boxes, each shrunk by ``tol``: True when they intersect."""
    ha = np.maximum(np.asarray(ha, np.float64) - tol, 0.0)
    hb = np.maximum(np.asarray(hb, np.float64) - tol, 0.0)
    Ra, Rb = Ta[:3, :3], Tb[:3, :3]
    d = Tb[:3, 3] - Ta[:3, 3]
    axes = [Ra[:, i] for i in range(3)] + [Rb[:, i] for i in range(3)]
    for i in range(3):
        for j in range(3):
            c = np.cross(Ra[:, i], Rb[:, j])
            n = np.linalg.norm(c)
            if n > _CROSS_MIN:
                axes.append(c / n)
    for ax in axes:
        ra = np.sum(ha * np.abs(Ra.T @ ax))
        rb = np.sum(hb * np.abs(Rb.T @ ax))
        if abs(d @ ax) > ra + rb:
            return False
    return True


def boxes_overlap_many(Ta: np.ndarray, ha: np.ndarray, Tb: np.ndarray, hb: np.ndarray, tol: float = 0.0) -> np.ndarray:
    """:func:`boxes_overlap_np` of N box pairs at once -> (N,) bool, the same answer pair by pair.

    Args:
        Ta, Tb: (N, 4, 4) box frames; ha, hb: (N, 3) half extents [m]; tol: shrink of every box [m].

    All 15 separating axes of all pairs are tested in one pass of array arithmetic; a pair whose decision
    rests on a margin within 1e-9 of zero (touching boxes, edges within rounding of parallel) is decided by
    :func:`boxes_overlap_np` itself, so rounding differences between the two never change an answer.
    """
    Ta, Tb = np.asarray(Ta, np.float64).reshape(-1, 4, 4), np.asarray(Tb, np.float64).reshape(-1, 4, 4)
    ha_raw, hb_raw = np.asarray(ha, np.float64).reshape(-1, 3), np.asarray(hb, np.float64).reshape(-1, 3)
    n = len(Ta)
    if n == 0:
        return np.zeros(0, bool)
    ha_s, hb_s = np.maximum(ha_raw - tol, 0.0), np.maximum(hb_raw - tol, 0.0)
    Ra, Rb = Ta[:, :3, :3], Tb[:, :3, :3]
    d = Tb[:, :3, 3] - Ta[:, :3, 3]
    # (N, 3, 3) cross products of column i of Ra and column j of Rb, then (N, 15, 3) candidate axes
    ca, cb = Ra.transpose(0, 2, 1)[:, :, None, :], Rb.transpose(0, 2, 1)[:, None, :, :]
    cross = np.cross(ca, cb).reshape(n, 9, 3)
    length = np.linalg.norm(cross, axis=2)
    use = length > _CROSS_MIN
    cross = cross / np.where(use, length, 1.0)[..., None]
    axes = np.concatenate([Ra.transpose(0, 2, 1), Rb.transpose(0, 2, 1), cross], 1)
    used = np.concatenate([np.ones((n, 6), bool), use], 1)
    ra = np.sum(ha_s[:, None, :] * np.abs(np.einsum("nik,nai->nak", Ra, axes)), axis=2)
    rb = np.sum(hb_s[:, None, :] * np.abs(np.einsum("nik,nai->nak", Rb, axes)), axis=2)
    margin = np.abs(np.einsum("ni,nai->na", d, axes)) - (ra + rb)  # > 0: the axis separates the boxes
    overlap = ~np.any(used & (margin > 0), axis=1)
    tie = np.any(used & (np.abs(margin) <= _TIE), axis=1) | np.any(np.abs(length - _CROSS_MIN) <= _TIE, axis=1)
    for k in np.flatnonzero(tie):
        overlap[k] = boxes_overlap_np(Ta[k], ha_raw[k], Tb[k], hb_raw[k], tol)
    return overlap


def shape_signed_distance_np(kind: int, half: np.ndarray, planes: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Signed distance [m] of points ``p`` (n, 3) in a shape's frame to that shape, negative inside: the NumPy
    reference of ``kernels.contact.shape_signed_distance`` / ``hull_signed_distance``.

    Args:
        kind: ``Hand.box_kind`` code (0 box of half extents ``half``, 1 z-axis cylinder of radius ``half[0]`` and
            half length ``half[2]``, 2 sphere of radius ``half[0]``, 3 convex hull of ``planes``).
        half: (3,) half extents [m].
        planes: (F, 4) hull planes (n, d) with n . x + d <= 0 inside (kind 3 only): the largest plane offset, exact
            inside and where a face is nearest, a lower bound near edges and corners outside.
        p: (n, 3) points [m].

    Returns:
        (n,) float64 signed distances [m].
    """
    p = np.asarray(p, np.float64).reshape(-1, 3)
    if kind == 3:
        return (p @ planes[:, :3].T + planes[:, 3]).max(axis=1) if len(planes) else np.full(len(p), np.inf)
    if kind == 2:
        return np.linalg.norm(p, axis=1) - half[0]
    if kind == 1:
        dr = np.linalg.norm(p[:, :2], axis=1) - half[0]
        dz = np.abs(p[:, 2]) - half[2]
        return np.hypot(np.maximum(dr, 0), np.maximum(dz, 0)) + np.minimum(np.maximum(dr, dz), 0)
    q = np.abs(p) - np.asarray(half, np.float64)
    return np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)
