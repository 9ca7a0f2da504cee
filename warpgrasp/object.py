"""Object point clouds: surface points and outward normals in the object frame.

An :class:`ObjectCloud` is what the planner grasps: ``points`` (N, 3) float32 [m] on the object's surface and
``normals`` (N, 3) float32 unit vectors pointing out of the object. It is built from a mesh (area-weighted surface
samples with face normals), from bare points (PCA normals over the k nearest neighbours), or from a file. Every
constructor validates its input and fails with a one-line ``ValueError`` that names the offending argument.
"""

from __future__ import annotations

import os
import warnings
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from .grasps import atomic_save_npz

__all__ = ["MIN_POINTS", "ObjectCloud", "backproject_depth", "estimate_normals", "farthest_point_indices"]

MIN_POINTS = 16
"""Fewest points an :class:`ObjectCloud` may hold."""

MAX_EXTENT_M = 2.0
"""Largest bounding-box side [m] accepted without a units warning."""

_MIN_DIAGONAL_M = 1e-4  # bounding-box diagonal below which a cloud is a single point [m]
_COLLINEAR_RTOL = 1e-5  # second / first singular value of the centred points below which they lie on a line
_MIN_NORMAL_LEN = 1e-6  # normals shorter than this cannot be normalised
_UNIT_TOL = 4 * float(np.finfo(np.float32).eps)  # normals this close to unit length are kept as given, so that
# re-wrapping a cloud's normals (subset, save and load) reproduces them bit for bit
_PCA_CHUNK = 32768  # points per batch of neighbourhood covariances (bounds memory to ~12 MB at k=16)
_POINT_CLOUD_KW = frozenset({"k", "viewpoint"})


def farthest_point_indices(points: np.ndarray, k: int, first: int = 0) -> np.ndarray:
    """Greedy farthest-point sampling: ``k`` rows of ``points`` (M, 3) spread evenly, starting at row ``first``;
    each further one is the row farthest (Euclidean, float64) from all chosen so far, the first of equals.

    The one host sampler of the project (the hand's samples and lights, ``ObjectCloud.farthest_point_sample``);
    ``kernels.sampling.farthest_point_kernel`` is its device version. O(k M) time, O(M) memory.

    Returns:
        (min(k, M),) int64 distinct row indices, in selection order.
    """
    x = np.asarray(points, np.float64)
    k = min(int(k), len(x))
    chosen = np.zeros(k, np.int64)
    if not k:
        return chosen
    chosen[0] = int(first)
    dist = np.linalg.norm(x - x[chosen[0]], axis=1)
    dist[chosen[0]] = -1.0  # never pick a row twice, even among duplicate points
    for i in range(1, k):
        chosen[i] = int(np.argmax(dist))
        dist = np.minimum(dist, np.linalg.norm(x - x[chosen[i]], axis=1))
        dist[chosen[i]] = -1.0
    return chosen


def _first_bad(bad: np.ndarray) -> tuple[int, int]:
    """Count of True rows of ``bad`` (N,) bool and the index of the first one."""
    return int(bad.sum()), int(np.flatnonzero(bad)[0])


def _check_int(name: str, value, low: int) -> int:
    """``value`` as an int, or a ValueError unless it is an integer >= ``low``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def _as_points(points, warn: bool = True) -> np.ndarray:
    """Validate ``points`` and return them as (N, 3) float32 C-contiguous [m].

    Warns (when ``warn``) if the cloud is more than ``MAX_EXTENT_M`` across: likely not in metres.
    """
    try:
        with np.errstate(over="ignore"):
            pts = np.asarray(points, dtype=np.float32)  # not ascontiguousarray yet: it makes scalars (1,)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"points must be a numeric (N, 3) array, got {type(points).__name__}: {exc}") from None
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {pts.shape}")
    pts = np.ascontiguousarray(pts)
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        count, first = _first_bad(bad)
        raise ValueError(f"points has {count} rows with NaN or inf (or beyond float32 range); first at index {first}")
    if len(pts) < MIN_POINTS:
        raise ValueError(f"needs at least {MIN_POINTS} points, got {len(pts)}")
    p64 = pts.astype(np.float64)
    diagonal = float(np.linalg.norm(p64.max(axis=0) - p64.min(axis=0)))
    if diagonal < _MIN_DIAGONAL_M:
        raise ValueError(
            f"points are degenerate: bounding-box diagonal {diagonal:.3g} m < {_MIN_DIAGONAL_M:g} m "
            f"(all {len(pts)} points coincide)"
        )
    sv = np.linalg.svd(p64 - p64.mean(axis=0), compute_uv=False)
    if sv[1] <= _COLLINEAR_RTOL * sv[0]:
        raise ValueError(
            f"points are degenerate: collinear (singular values {sv[0]:.3g}, {sv[1]:.3g}, {sv[2]:.3g}); "
            f"expected a surface or a flat plate, not a line"
        )
    extent = float((p64.max(axis=0) - p64.min(axis=0)).max())
    if warn and extent > MAX_EXTENT_M:
        warnings.warn(f"object is {extent:.1f} m across; units must be metres", UserWarning, stacklevel=4)
    return pts


def _as_normals(normals, n: int) -> np.ndarray:
    """Validate ``normals`` against ``n`` points and return them unit length, (n, 3) float32 C-contiguous."""
    try:
        nrm = np.asarray(normals, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"normals must be a numeric (N, 3) array, got {type(normals).__name__}: {exc}") from None
    if nrm.shape != (n, 3):
        raise ValueError(f"normals must have shape ({n}, 3) to match points, got {nrm.shape}")
    bad = ~np.isfinite(nrm).all(axis=1)
    if bad.any():
        count, first = _first_bad(bad)
        raise ValueError(f"normals has {count} rows with NaN or inf; first at index {first}")
    length = np.linalg.norm(nrm, axis=1)
    bad = length < _MIN_NORMAL_LEN
    if bad.any():
        count, first = _first_bad(bad)
        raise ValueError(f"normals has {count} zero-length vectors (< {_MIN_NORMAL_LEN:g}); first at index {first}")
    out = nrm.astype(np.float32)  # rows already unit in float32 are kept: normalising again can move an ulp
    drift = np.abs(np.linalg.norm(out.astype(np.float64), axis=1) - 1.0) > _UNIT_TOL
    out[drift] = nrm[drift] / length[drift, None]
    return np.ascontiguousarray(out)


def _check_mesh(mesh, name: str = "mesh") -> None:
    """Raise unless ``mesh`` is a :class:`trimesh.Trimesh` with faces and positive area; ``name`` it in errors."""
    if not isinstance(mesh, trimesh.Trimesh):
        raise TypeError(f"{name} must be a trimesh.Trimesh or None, got {type(mesh).__name__}")
    if len(mesh.faces) == 0 or len(mesh.vertices) == 0:
        raise ValueError(f"{name} is empty: {len(mesh.vertices)} vertices, {len(mesh.faces)} faces")
    area = float(mesh.area)
    if not np.isfinite(area) or area <= 0.0:
        raise ValueError(f"{name} has zero surface area (area {area:.3g} m^2 over {len(mesh.faces)} faces)")


def estimate_normals(points: np.ndarray, k: int = 16, viewpoint: np.ndarray | None = None) -> np.ndarray:
    """PCA normals: the least-variance direction of each point's ``k`` nearest neighbours.

    Args:
        points: (N, 3) float points [m].
        k: neighbours per point, the point itself included; clipped to N; at least 3.
        viewpoint: (3,) float camera position [m]. When given, normals face it, ``dot(n, viewpoint - p) > 0``
            (partial clouds seen by a camera); otherwise they face away from the centroid,
            ``dot(n, p - centroid) > 0``, which is outward for star-shaped objects.

    Returns:
        (N, 3) float32 unit normals.
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 3:
        raise ValueError(f"points must have shape (N, 3) with N >= 3, got {pts.shape}")
    k = min(_check_int("k", k, 3), len(pts))
    _, nbr = cKDTree(pts).query(pts, k=k)
    normals = np.empty_like(pts)
    for lo in range(0, len(pts), _PCA_CHUNK):
        hood = pts[nbr[lo : lo + _PCA_CHUNK]]  # (B, k, 3)
        hood = hood - hood.mean(axis=1, keepdims=True)
        cov = np.einsum("bki,bkj->bij", hood, hood)  # (B, 3, 3)
        _, vecs = np.linalg.eigh(cov)  # eigenvalues ascending; eigenvectors are the columns
        normals[lo : lo + _PCA_CHUNK] = vecs[:, :, 0]
    if viewpoint is None:
        side = np.einsum("ij,ij->i", normals, pts - pts.mean(axis=0))
    else:
        view = np.asarray(viewpoint, dtype=np.float64)
        if view.shape != (3,) or not np.isfinite(view).all():
            raise ValueError(f"viewpoint must be a finite (3,) position, got {np.asarray(viewpoint).tolist()!r}")
        side = np.einsum("ij,ij->i", normals, view - pts)
    normals[side < 0] *= -1.0
    return normals.astype(np.float32)


def _ply_header(path: Path) -> tuple[int, list[str]]:
    """Number of faces and the vertex property names declared by a PLY file's header."""
    counts: dict[str, int] = {}
    props: dict[str, list[str]] = {}
    with open(path, "rb") as f:
        if (magic := f.readline().strip()) != b"ply":
            raise ValueError(f"{path} is not a PLY file: first line {magic[:20]!r}, expected b'ply'")
        for line in f:
            tok = line.decode("ascii", "replace").split()
            if tok[:1] == ["end_header"]:
                return counts.get("face", 0), props.get("vertex", [])
            if tok[:1] == ["element"] and len(tok) > 2:
                counts[tok[1]], props[tok[1]] = int(tok[2]), []
            elif tok[:1] == ["property"] and props:
                props[list(props)[-1]].append(tok[-1])
    raise ValueError(f"PLY header of {path} has no end_header line")


_SIGNATURES = ((b"\x89PNG", "a PNG image"), (b"\xff\xd8\xff", "a JPEG image"), (b"GIF8", "a GIF image"),
               (b"%PDF", "a PDF document"), (b"PK", "a zip archive (.npz?)"), (b"\x93NUMPY", "a NumPy .npy array"),
               (b"\x1f\x8b", "a gzip archive"), (b"ply", "a PLY file"), (b"glTF", "a binary glTF (.glb) file"),
               (b"\x7fELF", "a program"))


def _looks_like(head: bytes) -> str:
    """' (it looks like a PNG image)' for a file starting with a known signature, else ''."""
    for magic, kind in _SIGNATURES:
        if head.startswith(magic):
            return f" (it looks like {kind})"
    return ""


def _read_numpy(path: Path, magic: bytes, kind: str, read):
    """``read(path)`` of a NumPy file whose first bytes must be ``magic``; a one-line ValueError naming the
    file when it is empty, of another kind, or cannot be read."""
    with open(path, "rb") as f:
        head = f.read(16)
    if not head:
        raise ValueError(f"{path} is empty (0 bytes), not a {kind} file")
    if not head.startswith(magic):
        raise ValueError(f"{path} is not a {kind} file{_looks_like(head)}")
    try:
        return read(path)
    except ValueError as exc:
        if str(path) in str(exc):
            raise
        raise ValueError(f"cannot read {path} as a {kind} file: {str(exc).splitlines()[0]}") from None
    except (OSError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise ValueError(f"cannot read {path} as a {kind} file ({type(exc).__name__}: {exc}); "
                         "is it truncated?") from None


def _read_mesh(path: Path) -> trimesh.Trimesh:
    """The mesh in ``path`` (trimesh, scenes concatenated); a one-line ValueError naming the file when it is
    empty, cannot be parsed, or holds no triangles (a file of another kind under a mesh extension)."""
    with open(path, "rb") as f:
        head = f.read(16)
    if not head:
        raise ValueError(f"{path} is empty (0 bytes), not a mesh")
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as exc:  # trimesh's loaders raise many kinds
        raise ValueError(f"{path} is not a mesh trimesh can read{_looks_like(head)}: {type(exc).__name__}: "
                         f"{str(exc).splitlines()[0] if str(exc) else ''}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0 or len(mesh.vertices) == 0:
        if _looks_like(head) or not isinstance(mesh, trimesh.Trimesh):
            raise ValueError(f"{path} is not a mesh{_looks_like(head)}: trimesh read no triangles from it")
        raise ValueError(f"mesh {path} is empty: trimesh read {len(mesh.vertices)} vertices, {len(mesh.faces)} faces")
    return mesh


def backproject_depth(depth, intrinsics, extrinsics=None, mask=None, *, max_points: int | None = 8192,
                      seed: int = 0) -> np.ndarray:
    """The points of a depth image (and an instance mask), without normals: :meth:`ObjectCloud.from_depth`'s
    back-projection (errors as there).

    Args:
        depth: (H, W) depth along the camera's optical axis [m]; non-finite or <= 0 pixels are skipped.
        intrinsics: (3, 3) pinhole matrix [px].
        extrinsics: (4, 4) camera-to-world transform (OpenCV camera axes) [m]; None = the camera frame.
        mask: (H, W) bool pixels to keep (e.g. one instance); None = all.
        max_points: at most this many points; None = every kept pixel.
        seed: seed of the subsample.

    Returns:
        (N, 3) float64 points in the world frame [m], N <= ``max_points`` (a seeded uniform subsample).
    """
    z = np.asarray(depth, dtype=np.float64)
    if z.ndim != 2 or z.size == 0:
        raise ValueError(f"depth must be an (H, W) image, got shape {z.shape}")
    K = np.asarray(intrinsics, dtype=np.float64)
    if K.shape != (3, 3) or not np.isfinite(K).all() or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ValueError(f"intrinsics must be a finite (3, 3) pinhole matrix with fx, fy > 0, got {K.tolist()!r}")
    T = np.eye(4) if extrinsics is None else np.asarray(extrinsics, dtype=np.float64)
    if T.shape != (4, 4) or not np.isfinite(T).all():
        raise ValueError(f"extrinsics must be a finite (4, 4) camera-to-world transform, got shape {T.shape}")
    if not np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-4):
        raise ValueError("extrinsics rotation is not orthonormal")
    keep = np.isfinite(z) & (z > 0)
    if mask is not None:
        m = np.asarray(mask)
        if m.shape != z.shape:
            raise ValueError(f"mask must have the depth image's shape {z.shape}, got {m.shape}")
        keep &= m.astype(bool)
    rows, cols = np.nonzero(keep)
    if len(rows) < 3:
        raise ValueError(f"depth image has {len(rows)} valid pixels in the mask; need at least 3")
    if max_points is not None and len(rows) > int(max_points):
        pick = np.sort(np.random.default_rng(seed).choice(len(rows), int(max_points), replace=False))
        rows, cols = rows[pick], cols[pick]
    d = z[rows, cols]
    cam = np.stack([(cols + 0.5 - K[0, 2]) / K[0, 0] * d, (rows + 0.5 - K[1, 2]) / K[1, 1] * d, d], 1)
    return cam @ T[:3, :3].T + T[:3, 3]


@dataclass(eq=False, repr=False)
class ObjectCloud:
    """Surface points and outward unit normals of one object, in the object frame.

    Attributes:
        points: (N, 3) float32 surface points [m], N >= ``MIN_POINTS``; not all coincident or collinear
            (flat plates are fine).
        normals: (N, 3) float32 unit normals pointing out of the object; non-unit input is normalised.
        source: where the cloud came from: a file path, ``"mesh"`` or ``"arrays"``.
        mesh: the object's mesh when built from one (for exact distance and penetration checks), else None.
            Kept by :meth:`subset` and :meth:`with_noise`, moved by :meth:`transformed`.

    Raises:
        ValueError: bad shapes, NaN or inf, fewer than ``MIN_POINTS`` points, degenerate points, zero-length
            normals, or an empty or zero-area mesh. Warns (``UserWarning``) when the cloud is more than
            ``MAX_EXTENT_M`` across, which usually means millimetres were passed for metres.
    """

    points: np.ndarray
    normals: np.ndarray
    source: str = "arrays"
    mesh: trimesh.Trimesh | None = None

    def __post_init__(self) -> None:
        self.points = _as_points(self.points)
        self.normals = _as_normals(self.normals, len(self.points))
        self.source = str(self.source)
        if self.mesh is not None:
            _check_mesh(self.mesh)

    # ----------------------------------------------------------------------------------------- constructors
    @classmethod
    def from_mesh(cls, mesh_or_path, num_points: int = 4096, seed: int = 0) -> ObjectCloud:
        """Sample the surface of a mesh evenly, area weighted, with the sampled faces' normals.

        Args:
            mesh_or_path: a :class:`trimesh.Trimesh`, a :class:`trimesh.Scene` (concatenated) or a path to
                anything trimesh loads (obj, stl, ply, glb, dae, ...), in metres.
            num_points: number of samples N, at least ``MIN_POINTS``.
            seed: sampling seed; equal seeds give equal clouds.

        Returns:
            an :class:`ObjectCloud` with ``mesh`` set. Normals are flipped if the mesh is a closed volume with
            inward winding (negative volume).
        """
        if isinstance(mesh_or_path, (str, os.PathLike)):
            path = Path(mesh_or_path)
            if not path.is_file():
                raise FileNotFoundError(f"object file not found: {path}")
            mesh, source = _read_mesh(path), str(path)
        elif isinstance(mesh_or_path, trimesh.Scene):
            mesh, source = mesh_or_path.to_mesh(), "mesh"
        else:
            mesh, source = mesh_or_path, "mesh"
        _check_mesh(mesh, "mesh" if source == "mesh" else f"mesh {source}")
        num_points = _check_int("num_points", num_points, MIN_POINTS)
        # trimesh.sample.sample_surface_even, inlined: 3N area-weighted samples thinned to a minimum spacing;
        # when thinning leaves fewer than N, the rejected samples top the cloud up (no short clouds, no log spam)
        pts, face = trimesh.sample.sample_surface(mesh, 3 * num_points, seed=seed)
        _, keep = trimesh.points.remove_close(pts, np.sqrt(mesh.area / (3 * num_points)))
        order = np.concatenate([np.flatnonzero(keep), np.flatnonzero(~keep)])[:num_points]
        pts, face = pts[order], face[order]
        normals = np.asarray(mesh.face_normals)[face]
        if mesh.is_watertight and mesh.volume < 0.0:
            normals = -normals
        return cls(points=pts, normals=normals, source=source, mesh=mesh)

    @classmethod
    def from_points(cls, points, normals=None, *, k: int = 16, viewpoint=None, source: str = "arrays") -> ObjectCloud:
        """Wrap bare points, estimating normals by PCA when none are given.

        Args:
            points: (N, 3) float points [m].
            normals: (N, 3) float outward normals, or None to estimate them (see :func:`estimate_normals`).
            k: neighbours per PCA neighbourhood.
            viewpoint: (3,) camera position [m]; estimated normals face it (partial, single-view clouds).
                Otherwise they face away from the centroid. Ignored when ``normals`` is given.
            source: provenance recorded in the cloud.

        Returns:
            an :class:`ObjectCloud` without a mesh.
        """
        pts = _as_points(points, warn=False)  # validate before PCA; the constructor warns
        if normals is None:
            normals = estimate_normals(pts, k=k, viewpoint=viewpoint)
        return cls(points=pts, normals=normals, source=source)

    @classmethod
    def from_depth(cls, depth, intrinsics, extrinsics=None, mask=None, *, k: int = 16, max_points: int | None = 8192,
                   seed: int = 0, source: str = "depth") -> ObjectCloud:
        """Back-project a depth image (and an instance mask) into a partial cloud with camera-facing normals.

        Args:
            depth: (H, W) float depth along the optical axis [m]; 0, negative or non-finite pixels are holes.
            intrinsics: (3, 3) pinhole matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] [px].
            extrinsics: (4, 4) camera-to-world transform of an OpenCV camera (x right, y down, z forward);
                None: the camera frame is the world frame.
            mask: (H, W) bool pixels to keep (an instance mask), or None for every valid pixel.
            k: neighbours per PCA normal (see :func:`estimate_normals`), oriented towards the camera centre.
            max_points: keep at most this many points (a seeded uniform subsample); None keeps all.
            seed: subsampling seed.
            source: provenance recorded in the cloud.

        Returns:
            an :class:`ObjectCloud` in the world frame, without a mesh.

        Raises:
            ValueError: bad shapes, a singular or non-finite camera, or fewer than 3 valid pixels in the mask.
        """
        pts = backproject_depth(depth, intrinsics, extrinsics, mask, max_points=max_points, seed=seed)
        viewpoint = np.zeros(3) if extrinsics is None else np.asarray(extrinsics, dtype=np.float64)[:3, 3]
        normals = estimate_normals(pts, k=k, viewpoint=viewpoint)
        return cls(points=pts, normals=normals, source=source)

    @classmethod
    def from_file(cls, path, num_points: int = 4096, seed: int = 0, **kw) -> ObjectCloud:
        """Load a cloud from a point file or sample one from a mesh file.

        Formats (by extension):
            ``.npy``: (N, 3) points or (N, 6) points and normals. ``.npz``: key ``points`` (N, 3) and optional
            ``normals`` (N, 3). ``.ply``: a mesh if it has faces, else a point cloud (normals read from
            ``nx, ny, nz`` when present). Anything else: a mesh through :meth:`from_mesh`.

        Args:
            path: file path.
            num_points: samples for mesh files.
            seed: sampling seed for mesh files.
            **kw: ``k`` and ``viewpoint`` for point files without normals (see :meth:`from_points`);
                ignored for meshes and for point files that carry normals.

        Returns:
            an :class:`ObjectCloud` whose ``source`` is ``str(path)``.

        Raises:
            FileNotFoundError: ``path`` does not exist. ValueError: bad array shapes or keys, or bad contents.
        """
        unknown = set(kw) - _POINT_CLOUD_KW
        if unknown:
            raise TypeError(f"from_file got unexpected keyword arguments {sorted(unknown)}; accepts k, viewpoint")
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"object file not found: {path}")
        ext, source = path.suffix.lower(), str(path)
        if ext == ".npy":
            arr = _read_numpy(path, b"\x93NUMPY", "NumPy .npy", lambda f: np.load(f, allow_pickle=False))
            if arr.ndim != 2 or arr.shape[1] not in (3, 6):
                raise ValueError(f"{path} must hold an (N, 3) or (N, 6) array, got shape {arr.shape}")
            normals = arr[:, 3:] if arr.shape[1] == 6 else None
            return cls.from_points(arr[:, :3], normals, source=source, **kw)
        if ext == ".npz":
            def read(f):
                with np.load(f, allow_pickle=False) as data:
                    if "points" not in data.files:
                        raise ValueError(f"{path} must have key 'points' (and optional 'normals'), got {data.files}")
                    return data["points"], data["normals"] if "normals" in data.files else None

            points, normals = _read_numpy(path, b"PK", "NumPy .npz", read)
            return cls.from_points(points, normals, source=source, **kw)
        if ext == ".ply":
            faces, vertex_props = _ply_header(path)
            if faces > 0:
                return cls.from_mesh(path, num_points=num_points, seed=seed)
            return cls._from_ply_points(path, vertex_props, **kw)
        return cls.from_mesh(path, num_points=num_points, seed=seed)

    @classmethod
    def _from_ply_points(cls, path: Path, vertex_props: list[str], **kw) -> ObjectCloud:
        """Read a face-less PLY as a point cloud, with its ``nx, ny, nz`` normals when it has them."""
        loaded = trimesh.load(path, process=False)
        points = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))))
        normals = None
        if {"nx", "ny", "nz"} <= set(vertex_props):
            try:
                raw = loaded.metadata["_ply_raw"]["vertex"]["data"]
                normals = np.column_stack([np.asarray(raw[c]).ravel() for c in ("nx", "ny", "nz")])
            except (KeyError, TypeError, AttributeError):
                warnings.warn(f"could not read nx, ny, nz from {path}; estimating PCA normals", stacklevel=3)
            if normals is not None and len(normals) != len(points):
                raise ValueError(f"{path}: {len(normals)} normals read for {len(points)} points")
        return cls.from_points(points, normals, source=str(path), **kw)

    # ------------------------------------------------------------------------------------------- properties
    def __len__(self) -> int:
        return len(self.points)

    def __repr__(self) -> str:
        mesh = "None" if self.mesh is None else f"<{len(self.mesh.faces)} faces>"
        return f"ObjectCloud(N={len(self)}, radius={self.radius:.4f} m, source={self.source!r}, mesh={mesh})"

    @property
    def centroid(self) -> np.ndarray:
        """(3,) float64 mean of the points [m]."""
        return self.points.mean(axis=0, dtype=np.float64)

    @property
    def radius(self) -> float:
        """Largest distance from the centroid to a point [m]."""
        return float(np.linalg.norm(self.points.astype(np.float64) - self.centroid, axis=1).max())

    @property
    def extent(self) -> np.ndarray:
        """(3,) float64 axis-aligned bounding-box size [m]."""
        return self.points.max(axis=0).astype(np.float64) - self.points.min(axis=0).astype(np.float64)

    # ------------------------------------------------------------------------------------------- operations
    def farthest_point_sample(self, k: int, mask: np.ndarray | None = None, seed: int = 0) -> np.ndarray:
        """Greedy farthest-point sampling: spread ``k`` points evenly over the cloud.

        The first sample is drawn at random (``seed``); each further one is the candidate farthest from all
        samples so far (:func:`farthest_point_indices`). O(k * N) time, O(N) memory.

        Args:
            k: number of samples, 1 <= k <= number of candidates.
            mask: (N,) bool, candidates to sample from (e.g. a segmented part); None for all points.
            seed: seed of the first sample.

        Returns:
            (k,) int64 distinct indices into ``points``, in selection order.
        """
        n = len(self.points)
        if mask is None:
            cand = np.arange(n)
        else:
            m = np.asarray(mask)
            if m.dtype != np.bool_ or m.shape != (n,):
                raise ValueError(f"mask must be a ({n},) bool array, got {m.dtype} array of shape {m.shape}")
            cand = np.flatnonzero(m)
        k = _check_int("k", k, 1)
        if k > len(cand):
            raise ValueError(f"k={k} exceeds the {len(cand)} candidate points")
        first = int(np.random.default_rng(seed).integers(len(cand)))
        return cand[farthest_point_indices(self.points[cand], k, first)].astype(np.int64)

    def subset(self, mask) -> ObjectCloud:
        """The points selected by ``mask``: (N,) bool or integer indices. Keeps ``source`` and ``mesh``."""
        sel = np.asarray(mask)
        if sel.dtype == np.bool_:
            if sel.shape != (len(self),):
                raise ValueError(f"mask must have shape ({len(self)},) when bool, got {sel.shape}")
        elif not np.issubdtype(sel.dtype, np.integer) or sel.ndim != 1:
            raise ValueError(f"mask must be a (N,) bool array or 1-D integer indices, got {sel.dtype} {sel.shape}")
        return type(self)(self.points[sel], self.normals[sel], source=self.source, mesh=self.mesh)

    def transformed(self, rotation, translation) -> ObjectCloud:
        """Apply ``p' = R p + t`` to points (and mesh) and ``n' = R n`` to normals.

        Args:
            rotation: (3, 3) float rotation matrix R (orthonormal, det +1, to 1e-4).
            translation: (3,) float translation t [m].
        """
        rot = np.asarray(rotation, dtype=np.float64)
        trans = np.asarray(translation, dtype=np.float64)
        if rot.shape != (3, 3) or not np.isfinite(rot).all():
            raise ValueError(f"rotation must be a finite (3, 3) matrix, got shape {rot.shape}")
        if not np.allclose(rot @ rot.T, np.eye(3), atol=1e-4) or np.linalg.det(rot) < 0:
            raise ValueError(f"rotation must be orthonormal with det +1, got det {np.linalg.det(rot):.6f}")
        if trans.shape != (3,) or not np.isfinite(trans).all():
            raise ValueError(f"translation must be a finite (3,) vector, got shape {trans.shape}")
        mesh = None
        if self.mesh is not None:
            tf = np.eye(4)
            tf[:3, :3], tf[:3, 3] = rot, trans
            mesh = self.mesh.copy()
            mesh.apply_transform(tf)
        points = self.points.astype(np.float64) @ rot.T + trans
        normals = self.normals.astype(np.float64) @ rot.T
        return type(self)(points, normals, source=self.source, mesh=mesh)

    def with_noise(self, std: float, seed: int = 0, k: int = 16) -> ObjectCloud:
        """Sensor-like copy: Gaussian noise on the points, normals re-estimated from the noisy points.

        Args:
            std: noise standard deviation per coordinate [m], >= 0.
            seed: noise seed.
            k: neighbours per PCA neighbourhood.

        Returns:
            a noisy :class:`ObjectCloud` whose PCA normals are flipped to the side of the noise-free normal of
            the same point; ``source`` and ``mesh`` are kept.
        """
        if not np.isfinite(std) or std < 0:
            raise ValueError(f"std must be a finite noise level >= 0 [m], got {std!r}")
        rng = np.random.default_rng(seed)
        noisy = self.points.astype(np.float64) + rng.normal(0.0, float(std), size=self.points.shape)
        normals = estimate_normals(noisy, k=k).astype(np.float64)
        flip = np.einsum("ij,ij->i", normals, self.normals) < 0
        normals[flip] *= -1.0
        return type(self)(noisy, normals, source=self.source, mesh=self.mesh)

    def save(self, path) -> Path:
        """Write ``points`` and ``normals`` to an ``.npz`` atomically (temp file, then rename); returns its path.

        A path without the ``.npz`` suffix gets it appended; :meth:`from_file` reads the file back.
        """
        return atomic_save_npz(path, points=self.points, normals=self.normals)
