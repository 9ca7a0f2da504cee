"""Tests of warpgrasp.metrics: the Ferrari-Canny core against an independent LP, and the hand/object wrappers on
analytic cases built from stand-in hands (sphere with 6 contacts, 2 antipodal contacts, a grasp moved away, a hand
1 cm into a box)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from warpgrasp.grasps import GraspSet
from warpgrasp.metrics import (
    ObjectSurface,
    contact_links,
    contact_wrenches,
    epsilon,
    epsilon_from_contacts,
    find_contacts,
    friction_cone_edges,
    penetration,
    wrench_space_epsilon,
)
from warpgrasp.object import ObjectCloud

AXES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)


# ------------------------------------------------------------------------ independent reference (LP)
def _ray_lp(w: np.ndarray, u0: np.ndarray) -> tuple[float, np.ndarray]:
    """Ray shooting: min t s.t. W u <= t, <u, u0> = 1. Its value is the distance rho(u0) from the origin to the
    boundary of conv(W) along u0; its solution u is the normal of the supporting hyperplane hit there."""
    m = len(w)
    res = linprog(
        c=np.r_[np.zeros(6), 1.0],
        A_ub=np.c_[w, -np.ones(m)],
        b_ub=np.zeros(m),
        A_eq=np.r_[u0, 0.0][None],
        b_eq=[1.0],
        bounds=[(None, None)] * 7,
        method="highs",
    )
    assert res.status == 0, res.message
    return float(res.x[6]), res.x[:6]


def _epsilon_lp(w: np.ndarray, seed: int = 0, samples: int = 100_000, starts: int = 30) -> float:
    """Inscribed radius of conv(W) without qhull: epsilon = min over unit u of the support max_i <u, w_i>.

    Dense sampling of u gives an upper bound; each sample is then walked to a facet by repeated ray shooting
    (shoot along u, take the hit facet's normal, repeat), each step giving an exact facet distance."""
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(samples, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    support = (u @ w.T).max(axis=1)
    best = float(support.min())
    for i in np.argsort(support)[:starts]:
        u0 = u[i]
        for _ in range(20):
            t, normal = _ray_lp(w, u0)
            dist = t / np.linalg.norm(normal)  # distance of the supporting hyperplane: >= epsilon
            best = min(best, dist)
            new = normal / np.linalg.norm(normal)
            if np.linalg.norm(new - u0) < 1e-12:
                break
            u0 = new
    return best


def _sphere_contacts(radius=0.05):
    return radius * AXES, -AXES, np.zeros(3), radius


# ------------------------------------------------------------------------------------------ pure core
def test_friction_cone_edges_are_unit_at_half_angle():
    n = np.array([[0.0, 0.0, 2.0], [1.0, 1.0, 0.0]])
    edges = friction_cone_edges(n, mu=0.5, cone_edges=8)
    assert edges.shape == (2, 8, 3)
    np.testing.assert_allclose(np.linalg.norm(edges, axis=2), 1.0, atol=1e-12)
    unit = n / np.linalg.norm(n, axis=1, keepdims=True)
    cos = np.einsum("ckj,cj->ck", edges, unit)
    np.testing.assert_allclose(np.arccos(cos), np.arctan(0.5), atol=1e-12)
    # the edges are spread evenly: their mean is along the normal
    mean = edges.mean(axis=1)
    np.testing.assert_allclose(np.cross(mean, unit), 0.0, atol=1e-12)


def test_six_symmetric_contacts_match_independent_lp():
    p, n, c, r = _sphere_contacts()
    eps = epsilon_from_contacts(p, n, c, r, mu=0.5, cone_edges=8)
    w = contact_wrenches(p, n, c, r, mu=0.5, cone_edges=8)
    ref = _epsilon_lp(w)
    assert 0.05 < eps < 1.0
    assert eps == pytest.approx(ref, abs=1e-7)
    # lower bound, also qhull-free: every ray from the origin leaves conv(W) no closer than epsilon
    rng = np.random.default_rng(1)
    for u in rng.normal(size=(50, 6)):
        assert _ray_lp(w, u / np.linalg.norm(u))[0] >= eps - 1e-9


def test_random_force_closure_grasp_matches_independent_lp():
    rng = np.random.default_rng(3)
    dirs = rng.normal(size=(5, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    p, n, c, r = 0.03 * dirs, -dirs, np.array([0.001, -0.002, 0.0]), 0.031
    eps = epsilon_from_contacts(p, n, c, r, mu=0.8, cone_edges=6)
    assert eps > 0
    assert eps == pytest.approx(_epsilon_lp(contact_wrenches(p, n, c, r, 0.8, 6)), abs=1e-7)


def test_two_antipodal_contacts_have_no_force_closure():
    p, n, c, r = _sphere_contacts()
    p, n = p[:2], n[:2]
    w = contact_wrenches(p, n, c, r)
    assert np.linalg.matrix_rank(w, tol=1e-9) == 5  # no torque about the contact axis
    assert epsilon_from_contacts(p, n, c, r) == 0.0
    assert epsilon_from_contacts(p, n, c, r, mu=2.0, cone_edges=16) == 0.0


def test_no_and_one_contact_give_zero():
    assert epsilon_from_contacts(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(3), 0.1) == 0.0
    assert epsilon_from_contacts([[0.05, 0, 0]], [[-1.0, 0, 0]], np.zeros(3), 0.05) == 0.0
    assert wrench_space_epsilon(np.eye(6)) == 0.0  # fewer than 7 wrenches


def test_origin_outside_hull_gives_zero():
    # all contacts push in +z: the net force can never point down
    p = np.array([[0.01, 0, 0], [-0.01, 0, 0], [0, 0.01, 0], [0, -0.01, 0]])
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    assert epsilon_from_contacts(p, n, np.zeros(3), 0.05) == 0.0


def test_epsilon_rigid_motion_and_scale_invariance():
    p, n, c, r = _sphere_contacts()
    p = p + 0.004 * np.random.default_rng(0).normal(size=p.shape)  # break the symmetry a little
    eps = epsilon_from_contacts(p, n, c, r)
    t = np.array([0.3, -1.2, 0.7])
    assert epsilon_from_contacts(p + t, n, c + t, r) == pytest.approx(eps, rel=1e-9)
    assert epsilon_from_contacts(3.0 * p, n, 3.0 * c, 3.0 * r) == pytest.approx(eps, rel=1e-9)
    # rotations change the arbitrary tangent frame of each cone; with many edges the cone is nearly round
    # (a polygonal cone's epsilon lies within a factor cos(pi / cone_edges) of the round cone's)
    fine = epsilon_from_contacts(p, n, c, r, cone_edges=32)
    rot = Rotation.from_euler("xyz", [0.3, -1.1, 2.0]).as_matrix()
    moved = epsilon_from_contacts(p @ rot.T + t, n @ rot.T, rot @ c + t, r, cone_edges=32)
    assert moved == pytest.approx(fine, rel=1.0 - np.cos(np.pi / 32))


def test_core_rejects_bad_input():
    p, n, c, r = _sphere_contacts()
    with pytest.raises(ValueError, match="mu"):
        friction_cone_edges(n, mu=-1.0)
    with pytest.raises(ValueError, match="cone_edges"):
        friction_cone_edges(n, mu=0.5, cone_edges=2)
    with pytest.raises(ValueError, match="normals_inward"):
        contact_wrenches(p, n[:3], c, r)
    with pytest.raises(ValueError, match="r_max"):
        contact_wrenches(p, n, c, 0.0)
    with pytest.raises(ValueError, match="center"):
        contact_wrenches(p, n, [0.0, 0.0], r)
    with pytest.raises(ValueError, match="wrenches"):
        wrench_space_epsilon(np.zeros((10, 3)))


# ------------------------------------------------------------------------------- stand-in hand, wrappers
def _rotate(quat_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    return Rotation.from_quat(quat_xyzw).apply(v)


class FakeHand:
    """Rigid links given as local surface samples (and optional local meshes); the joints do nothing."""

    def __init__(self, link_points, link_meshes=None, name="fake"):
        self.name = name
        self.link_names = [f"link{i}" for i in range(len(link_points))]
        self.joint_names = ["j0"]
        self._local = np.concatenate([np.asarray(p, np.float64).reshape(-1, 3) for p in link_points])
        self.point_link = np.concatenate([np.full(len(np.reshape(p, (-1, 3))), i) for i, p in enumerate(link_points)])
        self._meshes = link_meshes or [None] * len(link_points)

    def surface_points(self, wrist_pose, q):
        pose = np.asarray(wrist_pose, np.float64).reshape(-1, 7)
        pts = np.stack([_rotate(w[3:], self._local) + w[:3] for w in pose])
        return pts.astype(np.float32), np.zeros_like(pts, dtype=np.float32)

    def link_meshes_world(self, wrist_pose, q):
        w = np.asarray(wrist_pose, np.float64)
        tf = np.eye(4)
        tf[:3, :3], tf[:3, 3] = Rotation.from_quat(w[3:]).as_matrix(), w[:3]
        return [None if m is None else m.copy().apply_transform(tf) for m in self._meshes]


class FakeHandLinkFrames(FakeHand):
    """The same hand exposing link-frame meshes and link poses (the real Hand's faster penetration path)."""

    def __init__(self, link_points, link_meshes=None, name="fake"):
        super().__init__(link_points, link_meshes, name)
        self.link_meshes = self._meshes

    def link_meshes_world(self, wrist_pose, q):
        raise AssertionError("link-frame path expected")

    def link_transforms(self, wrist_pose, q):
        pose = np.asarray(wrist_pose, np.float64).reshape(-1, 7)
        tf = np.tile(np.eye(4), (len(pose), len(self.link_names), 1, 1))
        tf[:, :, :3, :3] = Rotation.from_quat(pose[:, 3:]).as_matrix()[:, None]
        tf[:, :, :3, 3] = pose[:, None, :3]
        return tf


def _grasps(positions, quats=None) -> GraspSet:
    positions = np.asarray(positions, np.float64).reshape(-1, 3)
    g = len(positions)
    quats = np.tile([0.0, 0.0, 0.0, 1.0], (g, 1)) if quats is None else np.asarray(quats).reshape(g, 4)
    return GraspSet(np.c_[positions, quats], ["j0"], np.zeros((g, 1)), np.zeros(g), np.ones(g, bool), positions)


@pytest.fixture(scope="module")
def sphere():
    return ObjectCloud.from_mesh(trimesh.creation.icosphere(subdivisions=5, radius=0.05), num_points=4096)


@pytest.fixture(scope="module")
def sphere_surface(sphere):
    return ObjectSurface(sphere)


def test_object_surface_of_sphere(sphere_surface):
    assert np.linalg.norm(sphere_surface.center) < 1e-6
    assert sphere_surface.r_max == pytest.approx(0.05, rel=1e-6)
    s, q, n = sphere_surface.closest(np.array([[0.06, 0, 0], [0.0, 0.0, -0.045]]))
    np.testing.assert_allclose(s, [0.01, -0.005], atol=3e-4)
    np.testing.assert_allclose(n, [[1, 0, 0], [0, 0, -1]], atol=0.03)  # facets tilt by < 2 degrees


def test_six_link_grasp_on_sphere(sphere, sphere_surface):
    hand = FakeHand([0.051 * a for a in AXES])  # one sample per link, 1 mm off the surface
    rot = Rotation.from_euler("xyz", [0.2, 0.4, -0.3])
    grasps = _grasps([[0, 0, 0], [0, 0, 0]], [[0, 0, 0, 1], rot.as_quat()])
    con = find_contacts(grasps, hand, sphere_surface)
    assert con.mask.all()
    np.testing.assert_allclose(con.distance, 0.001, atol=3e-4)
    eps = epsilon(grasps, hand, sphere_surface)
    p, n, c, r = _sphere_contacts()
    exact = [epsilon_from_contacts(p, n, c, r), epsilon_from_contacts(rot.apply(p), rot.apply(n), c, r)]
    np.testing.assert_allclose(eps, exact, rtol=0.03)  # icosphere facets tilt the normals by < 2 degrees
    # the oriented cloud alone (no mesh) gives the same grasp quality
    cloud = ObjectCloud(sphere.points, sphere.normals)
    np.testing.assert_allclose(epsilon(grasps, hand, cloud), exact, rtol=0.05)
    np.testing.assert_allclose(epsilon(grasps, hand, sphere), eps, rtol=1e-9)  # ObjectCloud or ObjectSurface


def test_two_antipodal_links_give_zero(sphere_surface):
    hand = FakeHand([0.051 * AXES[0], 0.051 * AXES[1]])
    grasps = _grasps([[0, 0, 0]])
    assert contact_links(grasps, hand, sphere_surface).all()
    assert epsilon(grasps, hand, sphere_surface)[0] == 0.0


def test_grasp_moved_5cm_away_has_no_contacts(sphere_surface):
    hand = FakeHand([0.051 * a for a in AXES])
    grasps = _grasps([[0.151, 0, 0], [0, -0.151, 0]])  # nearest link sample now 5 cm from the surface
    con = find_contacts(grasps, hand, sphere_surface)
    assert not con.mask.any()
    assert np.isnan(con.point).all()
    np.testing.assert_array_equal(epsilon(grasps, hand, sphere_surface), 0.0)
    np.testing.assert_array_equal(penetration(grasps, hand, sphere_surface).depth, 0.0)


def test_contact_tolerance_is_respected(sphere_surface):
    hand = FakeHand([0.058 * AXES[0], 0.052 * AXES[1]])  # 8 mm and 2 mm off
    mask = contact_links(_grasps([[0, 0, 0]]), hand, sphere_surface, contact_tol=0.005)
    np.testing.assert_array_equal(mask, [[False, True]])
    assert contact_links(_grasps([[0, 0, 0]]), hand, sphere_surface, contact_tol=0.01).all()


def _box_hand(watertight=True, side=0.02, link_frames=False):
    link = trimesh.creation.box(extents=[side] * 3)
    pts, _ = trimesh.sample.sample_surface_even(link, 3000, seed=0)
    if not watertight:
        link = trimesh.Trimesh(link.vertices, link.faces[:-2], process=False)  # open: one face missing
        assert not link.is_watertight
    return (FakeHandLinkFrames if link_frames else FakeHand)([pts], [link])


@pytest.fixture(scope="module")
def box():
    return ObjectCloud.from_mesh(trimesh.creation.box(extents=[0.1, 0.1, 0.1]), num_points=8192)


@pytest.mark.parametrize("link_frames", [False, True])
@pytest.mark.parametrize("watertight", [True, False])
def test_hand_1cm_into_box(box, watertight, link_frames):
    hand = _box_hand(watertight, link_frames=link_frames)
    tilt = Rotation.from_euler("z", 0.3).as_quat()  # about the box normal: depths unchanged
    grasps = _grasps([[0, 0, 0.05], [0.01, -0.02, 0.062], [0.3, 0, 0]], [tilt] * 3)  # 1 cm in, 2 mm clear, far
    pen = penetration(grasps, hand, box)
    np.testing.assert_allclose(pen.hand_in_object, [0.01, 0.0, 0.0], atol=5e-4)
    np.testing.assert_allclose(pen.object_in_hand, [0.01, 0.0, 0.0], atol=5e-4)
    np.testing.assert_allclose(pen.depth, [0.01, 0.0, 0.0], atol=5e-4)
    np.testing.assert_array_equal(contact_links(grasps, hand, box)[:, 0], [True, True, False])


def test_hand_1cm_into_box_cloud_only(box):
    cloud = ObjectCloud(box.points, box.normals)
    pen = penetration(_grasps([[0, 0, 0.05], [0.3, 0, 0]]), _box_hand(), cloud)
    np.testing.assert_allclose(pen.hand_in_object, [0.01, 0.0], atol=1e-3)
    np.testing.assert_allclose(pen.object_in_hand, [0.01, 0.0], atol=1.5e-3)


def test_wrappers_accept_pose_pairs_and_empty_sets(sphere_surface):
    hand = FakeHand([0.051 * a for a in AXES])
    pose = np.array([[0, 0, 0, 0, 0, 0, 1.0]])
    assert epsilon((pose, np.zeros((1, 1))), hand, sphere_surface)[0] > 0
    empty = (np.zeros((0, 7)), np.zeros((0, 1)))
    assert epsilon(empty, hand, sphere_surface).shape == (0,)
    assert penetration(empty, hand, sphere_surface).depth.shape == (0,)
    with pytest.raises(ValueError, match="NaN"):
        epsilon((np.full((1, 7), np.nan), np.zeros((1, 1))), hand, sphere_surface)
    with pytest.raises(ValueError, match="contact_tol"):
        contact_links((pose, np.zeros((1, 1))), hand, sphere_surface, contact_tol=-1.0)


def test_cloud_point_beside_an_edge_is_outside():
    """A point below a cloud's nearest tangent plane is inside only near that point along the surface: beside the
    edge of a partial cloud (one face of a box seen from above) it is outside, directly below it inside."""
    xy = np.stack(np.meshgrid(np.linspace(-0.05, 0.05, 51), np.linspace(-0.05, 0.05, 51)), -1).reshape(-1, 2)
    face = ObjectCloud(np.c_[xy, np.zeros(len(xy))], np.tile([0.0, 0.0, 1.0], (len(xy), 1)))
    surf = ObjectSurface(face)
    assert surf.spacing == pytest.approx(0.002, rel=1e-6)
    below = np.array([[0.0, 0.0, -0.01], [0.049, 0.0, -0.004], [0.08, 0.0, -0.01], [0.0, -0.06, -0.002]])
    s, _, _ = surf.closest(below)
    np.testing.assert_allclose(s[:2], [-0.01, -0.004], atol=1e-9)  # under the face (the second 1 mm in from the edge)
    lateral = np.array([0.03, 0.01])  # beside the edge: distance to the nearest point less a spacing
    np.testing.assert_allclose(s[2:], np.hypot(lateral, [0.01, 0.002]) - surf.spacing, atol=1e-9)
    np.testing.assert_array_equal(surf.approx_signed_distance(below, band=0.05) > 0, [False, False, True, True])
    hand = FakeHand([below[2:3], below[3:4]])  # one sample per link, beside the edge: no contact
    assert not contact_links(_grasps([[0, 0, 0]]), hand, surf, contact_tol=0.005).any()
