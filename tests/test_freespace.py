"""Free approach corridors (``warpgrasp.freespace``) against a NumPy reference."""

import numpy as np
import pytest

from warpgrasp.freespace import free_approaches


def _reference(points, normals, obstacles, reach, radius, plane):
    out = np.ones(len(points), bool)
    for s, (p, n) in enumerate(zip(points, normals, strict=True)):
        n = n / np.linalg.norm(n)
        a, b = p + 0.005 * n, p + reach * n
        if plane is not None:
            o, up = plane
            sin = np.sqrt(max(1 - (n @ up) ** 2, 0))
            if min((a - o) @ up, (b - o) @ up) - radius * sin < 0:
                out[s] = False
                continue
        v = obstacles - a
        t = v @ n
        inside = (t >= 0) & (t <= reach - 0.005) & (np.linalg.norm(v - np.outer(t, n), axis=1) < radius)
        out[s] = not inside.any()
    return out


def test_free_approaches_match_a_numpy_reference():
    """Random starts, obstacle points and a table plane: the device verdicts equal the reference's, and both
    obstacles and the plane block some starts."""
    rng = np.random.default_rng(0)
    points = rng.uniform(-0.05, 0.05, (300, 3))
    normals = rng.normal(size=(300, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    obstacles = rng.uniform(-0.3, 0.3, (400, 3))
    plane = (np.array([0.0, 0.0, -0.06]), np.array([0.0, 0.0, 1.0]))
    got = free_approaches(points, normals, obstacles, reach=0.15, radius=0.03, plane=plane)
    ref = _reference(points, normals, obstacles, 0.15, 0.03, plane)
    np.testing.assert_array_equal(got, ref)
    assert 0.1 < got.mean() < 0.9
    assert free_approaches(points, normals, None, 0.15, 0.03).all()
    assert (free_approaches(points, normals, None, 0.15, 0.03, plane) >= got).all()


def test_free_approaches_reject_bad_input():
    with pytest.raises(ValueError, match="normals must have shape"):
        free_approaches(np.zeros((3, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="reach"):
        free_approaches(np.zeros((3, 3)), np.ones((3, 3)), reach=0.001)
