"""NumPy reference of the box tests in ``warpgrasp.kernels.collision`` (used at set-up and in tests)."""

from __future__ import annotations

import numpy as np

__all__ = ["boxes_overlap_np"]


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
            if n > 1e-6:
                axes.append(c / n)
    for ax in axes:
        ra = np.sum(ha * np.abs(Ra.T @ ax))
        rb = np.sum(hb * np.abs(Rb.T @ ax))
        if abs(d @ ax) > ra + rb:
            return False
    return True
