"""Free approach corridors (``warpgrasp.freespace``) against a NumPy reference."""

import numpy as np
import pytest

from warpgrasp.freespace import free_approaches


def _reference(points, normals, obstacles, reach, radius, plane, obstacle_normals=None):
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
        if obstacle_normals is not None and len(obstacles):
            d = np.linalg.norm(v, axis=1)
            k = int(np.argmin(d))  # the obstacle point nearest to the corridor's start: is the start behind it?
            if d[k] < radius and v[k] @ obstacle_normals[k] > 0:
                out[s] = False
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
    onormals = rng.normal(size=(400, 3))
    onormals /= np.linalg.norm(onormals, axis=1, keepdims=True)
    with_n = free_approaches(points, normals, obstacles, reach=0.15, radius=0.03, plane=plane,
                             obstacle_normals=onormals)
    np.testing.assert_array_equal(with_n, _reference(points, normals, obstacles, 0.15, 0.03, plane, onormals))
    assert (with_n <= got).all() and with_n.sum() < got.sum()  # the behind test only removes starts
    assert (free_approaches(points, normals, None, 0.15, 0.03, plane) >= got).all()


def test_free_approaches_reject_bad_input():
    with pytest.raises(ValueError, match="normals must have shape"):
        free_approaches(np.zeros((3, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="reach"):
        free_approaches(np.zeros((3, 3)), np.ones((3, 3)), reach=0.001)


def test_a_start_under_a_table_of_points_is_blocked():
    """An object point resting 1 mm into a table of points (normals up), its normal down: the corridor starts
    below the table and misses its points, but its start lies behind them; a point on the top is free."""
    g = np.arange(-0.2, 0.2, 0.005)
    x, y = np.meshgrid(g, g)
    table = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    up = np.tile([0.0, 0.0, 1.0], (len(table), 1))
    points = np.array([[0.0, 0.0, -0.001], [0.0, 0.0, 0.08]])
    normals = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(free_approaches(points, normals, table, 0.2, 0.015), [True, True])  # no normals
    np.testing.assert_array_equal(free_approaches(points, normals, table, 0.2, 0.015, obstacle_normals=up),
                                  [False, True])
    with pytest.raises(ValueError, match="obstacle_normals must have shape"):
        free_approaches(points, normals, table, 0.2, 0.015, obstacle_normals=up[:3])
