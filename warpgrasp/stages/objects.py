"""An object cloud on one device: points, normals, centre, hash grids and the nearest-neighbour voxel seeds
(built once per object and reused by every stage and every call)."""

from __future__ import annotations

import numpy as np
import warp as wp
from scipy.spatial import cKDTree

from ..kernels import neighbors as kn

__all__ = ["ObjectData"]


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
        # the nearest-neighbour queries are short (most start from a fine seed): a grid of its own; eight fine
        # voxels a cell beat four by 11-25 % of the CPU planning time on the dev objects (session 15; the
        # answers are exact either way, so the plans did not change)
        self.nn_cell = float(8.0 * fvoxel)
        self.nn_grid = wp.HashGrid(128, 128, 128, device=self.device)
        self.nn_grid.build(self.points, self.nn_cell)
        self.num_points = len(pts)

    @property
    def inv_r_max(self) -> float:
        """1 / ``r_max`` [1/m]: the torque scale of the energy's force-closure term and of epsilon."""
        return 1.0 / self.r_max


def _seed_field(tree, lo: np.ndarray, extent: np.ndarray, voxel: float, device) -> wp.array:
    """(NX, NY, NZ) int: the point of ``tree`` nearest to each centre of the voxels of edge ``voxel`` [m] that
    cover the box from corner ``lo`` (3,) [m] over ``extent`` (3,) [m]."""
    dims = np.maximum(np.ceil(extent / voxel).astype(int), 1)
    centres = lo + voxel * (np.stack(np.meshgrid(*[np.arange(n) for n in dims], indexing="ij"), -1) + 0.5)
    _, seed = tree.query(centres.reshape(-1, 3))
    return wp.array(seed.reshape(*dims).astype(np.int32), dtype=int, device=device)
