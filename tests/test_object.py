"""Tests of warpgrasp.object.ObjectCloud: construction, normals, FPS, file round trips and input checks."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh

from warpgrasp.object import MIN_POINTS, ObjectCloud, estimate_normals


def _sphere_points(n: int = 2000, radius: float = 0.05, seed: int = 0) -> np.ndarray:
    """(n, 3) float64 uniform points on a sphere about the origin [m]."""
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return radius * v / np.linalg.norm(v, axis=1, keepdims=True)


def _rotation(seed: int = 0) -> np.ndarray:
    """(3, 3) random proper rotation."""
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _write_ply_ascii(path, points, normals=None) -> None:
    props = ["x", "y", "z"] + (["nx", "ny", "nz"] if normals is not None else [])
    rows = points if normals is None else np.hstack([points, normals])
    with open(path, "w") as f:
        f.write(f"ply\nformat ascii 1.0\ncomment by hand\nelement vertex {len(points)}\n")
        f.writelines(f"property float {p}\n" for p in props)
        f.write("end_header\n")
        np.savetxt(f, rows, fmt="%.9g")


# ------------------------------------------------------------------------------------------------- from_mesh
@pytest.mark.parametrize(
    "mesh",
    [trimesh.creation.box(extents=(0.08, 0.05, 0.03)), trimesh.creation.cylinder(radius=0.03, height=0.1)],
    ids=["box", "cylinder"],
)
def test_from_mesh_points_on_surface_with_face_normals(mesh):
    cloud = ObjectCloud.from_mesh(mesh, num_points=1024, seed=3)
    assert len(cloud) == 1024 and cloud.mesh is mesh and cloud.source == "mesh"
    assert cloud.points.dtype == np.float32 and cloud.points.flags.c_contiguous
    closest, dist, face = trimesh.proximity.closest_point(mesh, cloud.points)
    assert dist.max() < 1e-6
    # normals are those of the faces the points lie on (faces sharing a plane have equal normals)
    assert np.einsum("ij,ij->i", cloud.normals, mesh.face_normals[face]).min() > 1 - 1e-5
    # outward: a small step along the normal leaves the solid, a step against it enters
    assert not mesh.contains(cloud.points + 1e-3 * cloud.normals).any()
    assert mesh.contains(cloud.points - 1e-3 * cloud.normals).all()


def test_from_mesh_is_deterministic_and_flips_inverted_mesh():
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.04)
    a = ObjectCloud.from_mesh(mesh, num_points=512, seed=7)
    b = ObjectCloud.from_mesh(mesh, num_points=512, seed=7)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.normals, b.normals)
    inverted = mesh.copy()
    inverted.invert()
    c = ObjectCloud.from_mesh(inverted, num_points=512, seed=7)
    assert (np.einsum("ij,ij->i", c.normals, c.points) > 0).all()


# ---------------------------------------------------------------------------------------------- PCA normals
def test_pca_normals_on_sphere_are_true_and_outward():
    pts = _sphere_points(3000)
    cloud = ObjectCloud.from_points(pts, k=16)
    true = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    dots = np.einsum("ij,ij->i", cloud.normals, true)
    assert dots.mean() > 0.99 and dots.min() > 0
    assert np.allclose(np.linalg.norm(cloud.normals, axis=1), 1, atol=1e-6)


def test_pca_normals_face_viewpoint_on_half_sphere():
    pts = _sphere_points(3000)
    pts = pts[pts[:, 2] > 0.01] + np.array([0.3, -0.2, 0.1])  # camera-facing cap, shifted off the origin
    viewpoint = np.array([0.3, -0.2, 1.0])
    normals = ObjectCloud.from_points(pts, viewpoint=viewpoint).normals
    assert (np.einsum("ij,ij->i", normals, viewpoint - pts) > 0).all()
    true = (pts - [0.3, -0.2, 0.1]) / 0.05
    assert np.einsum("ij,ij->i", normals, true).mean() > 0.99


def test_estimate_normals_rejects_bad_arguments():
    with pytest.raises(ValueError, match="k must be an integer >= 3"):
        estimate_normals(_sphere_points(100), k=2)
    with pytest.raises(ValueError, match="viewpoint must be a finite"):
        estimate_normals(_sphere_points(100), viewpoint=[0, 1])


# ----------------------------------------------------------------------------------------------------- FPS
def test_fps_distinct_deterministic_and_covering():
    cloud = ObjectCloud.from_mesh(trimesh.creation.box(extents=(0.1, 0.06, 0.02)), num_points=4000, seed=0)
    idx = cloud.farthest_point_sample(64, seed=5)
    assert idx.dtype == np.int64 and idx.shape == (64,) and len(np.unique(idx)) == 64
    assert np.array_equal(idx, cloud.farthest_point_sample(64, seed=5))
    assert not np.array_equal(idx, cloud.farthest_point_sample(64, seed=6))

    def coverage(sel):
        return np.linalg.norm(cloud.points[:, None] - cloud.points[sel][None], axis=2).min(axis=1).max()

    rng = np.random.default_rng(0)
    best_random = min(coverage(rng.choice(len(cloud), 128, replace=False)) for _ in range(10))
    assert coverage(cloud.farthest_point_sample(128, seed=5)) < 0.7 * best_random  # ~0.55 of the median


def test_fps_respects_mask_and_bounds():
    cloud = ObjectCloud.from_points(_sphere_points(1000))
    mask = cloud.points[:, 0] > 0.02
    idx = cloud.farthest_point_sample(30, mask=mask, seed=1)
    assert mask[idx].all() and len(np.unique(idx)) == 30
    all_of_them = cloud.farthest_point_sample(int(mask.sum()), mask=mask)
    assert set(all_of_them.tolist()) == set(np.flatnonzero(mask).tolist())
    with pytest.raises(ValueError, match=f"k={mask.sum() + 1} exceeds the {mask.sum()} candidate points"):
        cloud.farthest_point_sample(int(mask.sum()) + 1, mask=mask)
    with pytest.raises(ValueError, match="mask must be a \\(1000,\\) bool array"):
        cloud.farthest_point_sample(3, mask=np.ones(999, bool))
    with pytest.raises(ValueError, match="k must be an integer >= 1, got 0"):
        cloud.farthest_point_sample(0)


def test_fps_distinct_among_duplicate_points():
    pts = np.repeat(_sphere_points(20), 3, axis=0)
    idx = ObjectCloud.from_points(pts).farthest_point_sample(len(pts))
    assert len(np.unique(idx)) == len(pts)


# ---------------------------------------------------------------------------------------------- file I/O
def test_from_file_npy_and_npz_round_trips(tmp_path):
    src = ObjectCloud.from_mesh(trimesh.creation.box(extents=(0.05, 0.05, 0.05)), num_points=256)
    np.save(tmp_path / "c6.npy", np.hstack([src.points, src.normals]))
    c6 = ObjectCloud.from_file(tmp_path / "c6.npy")
    assert np.array_equal(c6.points, src.points) and np.allclose(c6.normals, src.normals, atol=1e-6)
    assert c6.source == str(tmp_path / "c6.npy") and c6.mesh is None

    np.save(tmp_path / "c3.npy", src.points)
    c3 = ObjectCloud.from_file(tmp_path / "c3.npy", k=12)
    assert np.array_equal(c3.points, src.points) and c3.normals.shape == (256, 3)

    saved = src.save(tmp_path / "sub" / "cloud.npz")
    back = ObjectCloud.from_file(saved)
    assert np.array_equal(back.points, src.points) and np.array_equal(back.normals, src.normals)
    assert not list((tmp_path / "sub").glob("*.tmp*"))
    np.savez(tmp_path / "nonormals.npz", points=src.points)
    assert ObjectCloud.from_file(tmp_path / "nonormals.npz").normals.shape == (256, 3)

    np.save(tmp_path / "bad.npy", np.zeros((20, 4)))
    with pytest.raises(ValueError, match=r"must hold an \(N, 3\) or \(N, 6\) array, got shape \(20, 4\)"):
        ObjectCloud.from_file(tmp_path / "bad.npy")
    np.savez(tmp_path / "bad.npz", pts=src.points)
    with pytest.raises(ValueError, match="must have key 'points'"):
        ObjectCloud.from_file(tmp_path / "bad.npz")
    with pytest.raises(TypeError, match="unexpected keyword arguments \\['radius'\\]"):
        ObjectCloud.from_file(saved, radius=1)


def test_from_file_ply_point_clouds(tmp_path):
    pts = _sphere_points(500)
    normals = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    _write_ply_ascii(tmp_path / "with_n.ply", pts, normals)
    c = ObjectCloud.from_file(tmp_path / "with_n.ply")
    assert np.allclose(c.points, pts, atol=1e-7) and np.allclose(c.normals, normals, atol=1e-6)

    _write_ply_ascii(tmp_path / "no_n.ply", pts)
    c = ObjectCloud.from_file(tmp_path / "no_n.ply")
    assert np.allclose(c.points, pts, atol=1e-7) and np.einsum("ij,ij->i", c.normals, normals).mean() > 0.99

    trimesh.PointCloud(pts).export(tmp_path / "binary.ply")  # binary, written by trimesh
    c = ObjectCloud.from_file(tmp_path / "binary.ply")
    assert np.allclose(c.points, pts, atol=1e-7) and c.mesh is None

    # binary little-endian with normals, colours and an empty face element, written by hand
    rec = np.zeros(len(pts), dtype=[(n, "<f4") for n in ("x", "y", "z", "nx", "ny", "nz")] + [("red", "u1")])
    for i, name in enumerate("xyz"):
        rec[name], rec["n" + name] = pts[:, i], normals[:, i]
    header = (
        f"ply\nformat binary_little_endian 1.0\nelement vertex {len(pts)}\n"
        + "".join(f"property float {n}\n" for n in ("x", "y", "z", "nx", "ny", "nz"))
        + "property uchar red\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n"
    )
    (tmp_path / "binary_n.ply").write_bytes(header.encode() + rec.tobytes())
    c = ObjectCloud.from_file(tmp_path / "binary_n.ply", k=8)
    assert np.allclose(c.points, pts, atol=1e-7) and np.allclose(c.normals, normals, atol=1e-6)

    (tmp_path / "fake.ply").write_text("solid nothing\n")
    with pytest.raises(ValueError, match="is not a PLY file"):
        ObjectCloud.from_file(tmp_path / "fake.ply")


@pytest.mark.parametrize("ext", ["obj", "ply", "stl"])
def test_from_file_mesh(tmp_path, ext):
    mesh = trimesh.creation.box(extents=(0.06, 0.04, 0.02))
    path = tmp_path / f"box.{ext}"
    mesh.export(path)
    c = ObjectCloud.from_file(path, num_points=300, seed=2)
    assert len(c) == 300 and c.mesh is not None and c.source == str(path)
    assert trimesh.proximity.closest_point(c.mesh, c.points)[1].max() < 1e-6
    assert np.allclose(c.extent, [0.06, 0.04, 0.02], atol=5e-3)


def test_from_mesh_accepts_scene_and_rejects_bad_num_points():
    scene = trimesh.Scene([trimesh.creation.box(extents=(0.05, 0.05, 0.05))])
    assert len(ObjectCloud.from_mesh(scene, num_points=64)) == 64
    with pytest.raises(ValueError, match=f"num_points must be an integer >= {MIN_POINTS}, got 8"):
        ObjectCloud.from_mesh(trimesh.creation.box(), num_points=8)


def test_missing_file_and_empty_mesh(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.obj"):
        ObjectCloud.from_file(tmp_path / "nope.obj")
    with pytest.raises(FileNotFoundError, match="nope.stl"):
        ObjectCloud.from_mesh(tmp_path / "nope.stl")
    with pytest.raises(ValueError, match="mesh is empty: 0 vertices, 0 faces"):
        ObjectCloud.from_mesh(trimesh.Trimesh())
    (tmp_path / "empty.obj").write_text("v 0 0 0\nv 1 0 0\n")
    with pytest.raises(ValueError, match="mesh .*empty.obj is empty"):
        ObjectCloud.from_file(tmp_path / "empty.obj")
    flat = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, 0], [2, 0, 0]], faces=[[0, 1, 2]], process=False)
    with pytest.raises(ValueError, match="mesh has zero surface area"):
        ObjectCloud.from_mesh(flat)


# ---------------------------------------------------------------------------------------------- bad inputs
def _ok(n: int = 64):
    pts = _sphere_points(n)
    return pts, pts / np.linalg.norm(pts, axis=1, keepdims=True)


def test_bad_points_raise():
    pts, nrm = _ok()
    nan = pts.copy()
    nan[[5, 9]] = np.nan
    with pytest.raises(ValueError, match="points has 2 rows with NaN or inf.*first at index 5"):
        ObjectCloud(nan, nrm)
    with pytest.raises(ValueError, match=r"points must have shape \(N, 3\), got \(64, 2\)"):
        ObjectCloud(pts[:, :2], nrm)
    with pytest.raises(ValueError, match=r"points must have shape \(N, 3\), got \(192,\)"):
        ObjectCloud.from_points(pts.ravel())
    with pytest.raises(ValueError, match=f"needs at least {MIN_POINTS} points, got 5"):
        ObjectCloud(pts[:5], nrm[:5])
    line = np.linspace(0, 1, 40)[:, None] * np.array([[0.1, 0.02, -0.03]]) + [1.0, 2.0, 3.0]
    with pytest.raises(ValueError, match="collinear"):
        ObjectCloud.from_points(line)
    with pytest.raises(ValueError, match="collinear"):
        ObjectCloud(line, np.tile([0.0, 0.0, 1.0], (40, 1)))
    with pytest.raises(ValueError, match="all 30 points coincide"):
        ObjectCloud(np.tile([0.1, 0.2, 0.3], (30, 1)), np.tile([0.0, 0.0, 1.0], (30, 1)))
    with pytest.raises(ValueError, match="points must be a numeric"):
        ObjectCloud.from_points([["a", "b", "c"]] * 20)


def test_bad_normals_raise_and_nonunit_are_normalised():
    pts, nrm = _ok()
    inf = nrm.copy()
    inf[7, 1] = np.inf
    with pytest.raises(ValueError, match="normals has 1 rows with NaN or inf; first at index 7"):
        ObjectCloud(pts, inf)
    zero = nrm.copy()
    zero[[3, 4, 40]] = 0.0
    with pytest.raises(ValueError, match="normals has 3 zero-length vectors.*first at index 3"):
        ObjectCloud(pts, zero)
    with pytest.raises(ValueError, match=r"normals must have shape \(64, 3\) to match points, got \(63, 3\)"):
        ObjectCloud(pts, nrm[:-1])
    scaled = ObjectCloud(pts, nrm * np.linspace(0.5, 3.0, 64)[:, None])
    assert np.allclose(scaled.normals, nrm, atol=1e-6)


def test_flat_plate_allowed_and_large_object_warns():
    xy = np.random.default_rng(0).uniform(-0.05, 0.05, size=(200, 2))
    plate = ObjectCloud.from_points(np.column_stack([xy, np.zeros(200)]), viewpoint=[0, 0, 1])
    assert np.allclose(plate.normals, [0, 0, 1], atol=1e-5)
    with pytest.warns(UserWarning, match=r"object is \d+\.\d m across; units must be metres"):
        ObjectCloud.from_points(_sphere_points(200, radius=50.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ObjectCloud.from_points(_sphere_points(200))


# ---------------------------------------------------------------------------------------------- operations
def test_properties_subset_and_transformed():
    mesh = trimesh.creation.box(extents=(0.1, 0.04, 0.02))
    cloud = ObjectCloud.from_mesh(mesh, num_points=2000)
    assert np.allclose(cloud.extent, [0.1, 0.04, 0.02], atol=3e-3)
    assert np.allclose(cloud.centroid, 0, atol=3e-3)
    assert cloud.radius == pytest.approx(np.linalg.norm([0.05, 0.02, 0.01]), abs=2e-3)

    half = cloud.subset(cloud.points[:, 0] > 0)
    assert (half.points[:, 0] > 0).all() and half.mesh is mesh and len(half) < len(cloud)
    assert np.array_equal(cloud.subset(np.arange(20)).points, cloud.points[:20])

    rot, t = _rotation(1), np.array([0.3, -0.1, 0.5])
    moved = cloud.transformed(rot, t)
    assert np.allclose(moved.points, cloud.points @ rot.T + t, atol=1e-6)
    assert np.allclose(moved.normals, cloud.normals @ rot.T, atol=1e-6)
    assert trimesh.proximity.closest_point(moved.mesh, moved.points)[1].max() < 1e-5
    assert np.allclose(cloud.mesh.vertices, mesh.vertices)  # the original is untouched
    with pytest.raises(ValueError, match="rotation must be orthonormal"):
        cloud.transformed(2 * np.eye(3), t)
    with pytest.raises(ValueError, match="translation must be a finite"):
        cloud.transformed(rot, [1, 2])


def test_with_noise_keeps_normals_consistent():
    cloud = ObjectCloud.from_points(_sphere_points(3000), source="sphere")
    noisy = cloud.with_noise(5e-4, seed=2)
    assert noisy.source == "sphere" and noisy.mesh is None
    offset = noisy.points - cloud.points
    assert 3e-4 < offset.std() < 7e-4
    assert (np.einsum("ij,ij->i", noisy.normals, cloud.normals) > 0).all()
    assert np.einsum("ij,ij->i", noisy.normals, cloud.normals).mean() > 0.9
    assert np.array_equal(noisy.points, cloud.with_noise(5e-4, seed=2).points)
    with pytest.raises(ValueError, match="std must be a finite noise level"):
        cloud.with_noise(-1.0)

    mesh_cloud = ObjectCloud.from_mesh(trimesh.creation.box(extents=(0.05, 0.05, 0.05)), num_points=500)
    assert mesh_cloud.with_noise(1e-4).mesh is mesh_cloud.mesh


@pytest.mark.parametrize("name, content, message", [
    ("empty.npy", b"", "empty.npy is empty (0 bytes), not a NumPy .npy file"),
    ("empty.npz", b"", "empty.npz is empty (0 bytes), not a NumPy .npz file"),
    ("picture.npy", b"\x89PNG\r\n\x1a\n" + bytes(64),
     "picture.npy is not a NumPy .npy file (it looks like a PNG image)"),
    ("picture.npz", b"\x89PNG\r\n\x1a\n" + bytes(64),
     "picture.npz is not a NumPy .npz file (it looks like a PNG image)"),
    ("picture.obj", b"\x89PNG\r\n\x1a\n" + bytes(64), "picture.obj is not a mesh (it looks like a PNG image)"),
    ("empty.stl", b"", "empty.stl is empty (0 bytes), not a mesh"),
    ("truncated.npz", b"PK\x03\x04" + bytes(20), "truncated.npz as a NumPy .npz file"),
])
def test_files_of_the_wrong_kind_name_the_file(tmp_path, name, content, message):
    """Empty files, images under a cloud or mesh extension and truncated archives: one line naming the file."""
    (tmp_path / name).write_bytes(content)
    with pytest.raises(ValueError) as exc:
        ObjectCloud.from_file(tmp_path / name)
    assert message in str(exc.value) and str(tmp_path) in str(exc.value)
    assert "\n" not in str(exc.value) and "allow_pickle" not in str(exc.value)


def test_a_truncated_npy_names_the_file(tmp_path):
    np.save(tmp_path / "cloud.npy", np.random.default_rng(0).normal(size=(100, 3)))
    data = (tmp_path / "cloud.npy").read_bytes()
    (tmp_path / "cloud.npy").write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"cannot read .*cloud\.npy as a NumPy \.npy file"):
        ObjectCloud.from_file(tmp_path / "cloud.npy")
