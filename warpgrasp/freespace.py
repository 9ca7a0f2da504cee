"""Which start points have a free approach among obstacles (kernel: ``warpgrasp.kernels.freespace``).

    free = free_approaches(points, normals, obstacles, reach=0.2, radius=0.03, plane=(origin, up), device="cpu")
"""

from __future__ import annotations

import numpy as np
import warp as wp

from .kernels import freespace as kf

__all__ = ["free_approaches"]

_LIFT = 0.005  # the corridor starts this far off the surface [m]: the object's own neighbourhood is not an obstacle


def free_approaches(points, normals, obstacles=None, reach: float = 0.2, radius: float = 0.03, plane=None,
                    device="cpu", cell: float | None = None, obstacle_normals=None) -> np.ndarray:
    """(S,) bool: start points whose approach corridor is free.

    The corridor of start s is a cylinder of ``radius`` around the line from ``points[s] + 5 mm normals[s]`` to
    ``points[s] + reach normals[s]`` (the way the open hand comes in from ``d_gripper``); it is free when no
    obstacle point lies inside, its start is not behind the surface of the obstacle point nearest to it (within
    ``radius``; with ``obstacle_normals``), and, with ``plane``, its lowest point lies above the plane.

    Args:
        points: (S, 3) start points [m]. normals: (S, 3) their outward normals.
        obstacles: (N, 3) obstacle points [m] (the scene minus the object), or None.
        obstacle_normals: (N, 3) their outward normals, or None (no behind test).
        reach: corridor length from the surface [m] (``d_gripper`` plus the hand behind the palm).
        radius: corridor radius [m].
        plane: None or (point (3,), normal (3,)) of a support plane, the normal towards the free side.
        device: Warp device. cell: hash-grid cell [m] (default ``radius``).

    Returns:
        (S,) bool.
    """
    points = np.ascontiguousarray(points, np.float32).reshape(-1, 3)
    normals = np.ascontiguousarray(normals, np.float32).reshape(-1, 3)
    if normals.shape != points.shape:
        raise ValueError(f"normals must have shape {points.shape}, got {normals.shape}")
    if not (reach > _LIFT and radius > 0):
        raise ValueError(f"free_approaches needs reach > {_LIFT} m and radius > 0, got {reach}, {radius}")
    d = wp.get_device(device)
    obs = np.zeros((0, 3), np.float32)
    if obstacles is not None:
        obs = np.ascontiguousarray(obstacles, np.float32).reshape(-1, 3)
    obs_n = np.zeros_like(obs) if obstacle_normals is None else np.ascontiguousarray(obstacle_normals, np.float32)
    if obs_n.shape != obs.shape:
        raise ValueError(f"obstacle_normals must have shape {obs.shape}, got {obs_n.shape}")
    grid = wp.HashGrid(64, 64, 64, device=d)
    obs_w = wp.array(obs if len(obs) else np.zeros((1, 3), np.float32), dtype=wp.vec3, device=d)
    grid.build(obs_w, float(cell or radius))
    origin, up = (np.zeros(3), np.zeros(3)) if plane is None else (np.asarray(plane[0], np.float64),
                                                                     np.asarray(plane[1], np.float64))
    if plane is not None:
        up = up / max(np.linalg.norm(up), 1e-12)
    out = wp.zeros(len(points), dtype=int, device=d)
    wp.launch(kf.free_approach_kernel, len(points),
              inputs=[wp.array(points, dtype=wp.vec3, device=d), wp.array(normals, dtype=wp.vec3, device=d), grid.id,
                      obs_w if len(obs) else obs_w[:0],
                      wp.array(obs_n if len(obs) else np.zeros((1, 3), np.float32), dtype=wp.vec3, device=d),
                      _LIFT, float(reach), float(radius),
                      wp.vec3(*origin.astype(np.float32)), wp.vec3(*up.astype(np.float32))],
              outputs=[out], device=d)
    return out.numpy().astype(bool)
