"""Gaps (kernels.contact), the approach and closing stages (kernels.approach, kernels.closing) and the device
epsilon (kernels.force_closure) against NumPy / trimesh / qhull references."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
import warp as wp
from conftest import DEVICES

from warpgrasp import metrics
from warpgrasp import transforms as tf
from warpgrasp.collision_host import shape_signed_distance_np
from warpgrasp.config import EDGE_SPREAD
from warpgrasp.hand.model import HULL_PLANES, _hull_planes
from warpgrasp.kernels import contact as kt
from warpgrasp.kernels import force_closure as kfc
from warpgrasp.object import ObjectCloud
from warpgrasp.planner import Planner, PlannerConfig
from warpgrasp.stages import ObjectData
from warpgrasp.stages import check as stage_check


@wp.kernel
def _sd_kernel(kind: int, X: wp.transform, half: wp.vec3, x: wp.array[wp.vec3], out: wp.array[float]):
    i = wp.tid()
    out[i] = kt.shape_signed_distance(kind, X, half, x[i])


def _sd_reference(kind, T, half, x):
    """The host reference (``collision_host.shape_signed_distance_np``, which the host metric's shape contacts
    use) of points ``x`` (n, 3) in the world, the shape at ``T``."""
    return shape_signed_distance_np(kind, half, np.zeros((0, 4)), (x - T[:3, 3]) @ T[:3, :3])


@pytest.mark.parametrize("device", DEVICES)
@pytest.mark.parametrize("kind", [0, 1, 2])
def test_shape_signed_distance(device, kind):
    rng = np.random.default_rng(kind)
    q = rng.normal(size=4)
    T = tf.pose_to_matrix(np.concatenate([rng.uniform(-0.02, 0.02, 3), q / np.linalg.norm(q)]))
    half = {0: np.array([0.01, 0.02, 0.03]), 1: np.array([0.02, 0.02, 0.04]), 2: np.full(3, 0.03)}[kind]
    x = rng.uniform(-0.06, 0.06, (4000, 3))
    out = wp.zeros(len(x), dtype=float, device=device)
    wp.launch(_sd_kernel, len(x), inputs=[kind, wp.transform(*tf.matrix_to_transform7(T)), wp.vec3(*half),
                                          wp.array(x.astype(np.float32), dtype=wp.vec3, device=device)],
              outputs=[out], device=device)
    ref = _sd_reference(kind, T, half, x)
    np.testing.assert_allclose(out.numpy(), ref, atol=2e-6)
    assert (ref < 0).sum() > 30 and (ref > 0).sum() > 30
    # an independent check of the reference itself: trimesh's exact signed distance of the shape mesh
    mesh = (trimesh.creation.box(extents=2 * half) if kind == 0 else trimesh.creation.cylinder(
        radius=half[0], height=2 * half[2], sections=256) if kind == 1 else trimesh.creation.icosphere(5, half[0]))
    mesh.apply_transform(T)
    sd = -trimesh.proximity.signed_distance(mesh, x[:300])  # trimesh: positive inside
    np.testing.assert_allclose(ref[:300], sd, atol=2e-4)


def test_hull_planes_match_the_hull():
    """A mesh element's planes: inside points are inside every plane, and the largest offset is the exact
    signed distance inside (the depth below the nearest face)."""
    rng = np.random.default_rng(0)
    mesh = trimesh.convex.convex_hull(rng.normal(size=(60, 3)) * [0.02, 0.01, 0.03])
    planes = _hull_planes(mesh.vertices)
    assert len(planes) <= HULL_PLANES and np.allclose(np.linalg.norm(planes[:, :3], axis=1), 1)
    x = rng.uniform(-0.05, 0.05, (3000, 3))
    d = (x @ planes[:, :3].T + planes[:, 3]).max(1)
    inside = mesh.contains(x)
    assert (d[inside] <= 1e-9).all() and inside.sum() > 50
    if len(mesh.faces) // 2 <= HULL_PLANES:  # no face dropped: outside points are outside some plane
        assert (d[~inside] > -1e-9).all()
    depth = trimesh.proximity.signed_distance(mesh, x[inside][:200])
    np.testing.assert_allclose(-d[inside][:200], depth, atol=1e-6)


def test_hull_planes_of_a_rounded_hull_stay_close_to_it():
    """A rounded element (a 1 cm fingertip-like ellipsoid, 1,280 faces) keeps at most ``HULL_PLANES`` planes whose
    polytope contains the hull and reaches less than 0.8 mm outside it (0.67 mm today), measured at the polytope's
    corners (where the excess is largest) against the exact hull's planes. Keeping the largest faces instead bulged
    by millimetres, and the gap tests then found fingertips touching short of the surface."""
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    mesh = trimesh.creation.icosphere(subdivisions=3, radius=0.01)
    mesh.apply_scale([1.0, 0.8, 1.5])
    planes = _hull_planes(mesh.vertices)
    assert len(planes) <= HULL_PLANES
    assert ((mesh.vertices @ planes[:, :3].T + planes[:, 3]) <= 1e-9).all()  # conservative: the hull is inside
    exact = ConvexHull(mesh.vertices).equations
    exact = exact / np.linalg.norm(exact[:, :3], axis=1, keepdims=True)
    corners = HalfspaceIntersection(planes, np.zeros(3)).intersections
    excess = (corners @ exact[:, :3].T + exact[:, 3]).max()
    assert 0.0 < excess < 8e-4, excess


def test_hull_planes_fall_back_to_the_largest_faces(monkeypatch):
    """Where the greedy selection cannot intersect its planes (Qhull fails), the element keeps its
    ``HULL_PLANES`` largest faces, which still contain the hull."""
    from scipy.spatial import QhullError

    from warpgrasp.hand import model

    def fail(*args, **kwargs):
        raise QhullError("degenerate")

    monkeypatch.setattr(model, "HalfspaceIntersection", fail)
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=0.01)
    planes = _hull_planes(mesh.vertices)
    assert len(planes) == HULL_PLANES
    assert ((mesh.vertices @ planes[:, :3].T + planes[:, 3]) <= 1e-9).all()


@pytest.fixture(scope="module")
def sphere():
    obj = ObjectCloud.from_mesh(trimesh.creation.icosphere(subdivisions=4, radius=0.04), num_points=3000, seed=0)
    return obj


def _near_sphere(planner, obj, n, push=0.6):
    idx = obj.farthest_point_sample(n, seed=2)
    pose, q = planner.start_poses(obj.points[idx], obj.normals[idx], seed=0)
    hand = planner.hand
    pose = pose[:: planner.config.rolls].copy()
    pose[:, :3] -= push * hand.d_gripper * obj.normals[idx]
    return pose, q[: len(pose)]


@pytest.mark.parametrize("device", DEVICES)
def test_link_gaps_match_a_brute_force_reference(barrett, sphere, device):
    """Each link's gap is the smaller of its samples' (trusted) point-to-plane distances and the shapes'
    distances to the object points near them, recomputed here in NumPy."""
    planner = Planner(barrett, PlannerConfig(device=device, rolls=1))
    pose, q = _near_sphere(planner, sphere, 8, push=0.85)
    q = np.random.default_rng(1).uniform(barrett.joint_lower, 0.6 * barrett.joint_upper, q.shape).astype(np.float32)
    odata = ObjectData(sphere, device)
    stages = planner.stages(len(pose))
    stages.state.load(pose, q)
    stages.measure.gaps(odata)
    got = stages.measure.link_gap.numpy()
    cfg = planner.config
    x, _ = barrett.surface_points(pose, q, dtype=np.float64)
    frames = barrett.box_poses(pose, q)
    pts, nrm = sphere.points.astype(np.float64), sphere.normals.astype(np.float64)
    from scipy.spatial import cKDTree

    tree = cKDTree(pts)
    lateral_tol = 1.5 * odata.spacing
    for b in range(len(pose)):
        _, nn = tree.query(x[b])
        v = x[b] - pts[nn]
        s = np.einsum("ij,ij->i", v, nrm[nn])
        lat = np.sqrt(np.maximum((v * v).sum(1) - s * s, 0))
        sample = np.where((lat < lateral_tol) | ((s < 0) & (lat < 2 * lateral_tol)), s, 1e6)
        for link in range(len(barrett.link_names)):
            ref = sample[barrett.point_link == link].min() if (barrett.point_link == link).any() else 1e6
            for k in np.flatnonzero(barrett.box_link == link):
                d = _sd_reference(int(barrett.box_kind[k]), frames[b, k], barrett.box_half[k], pts)
                reach = np.linalg.norm(barrett.box_half[k]) + cfg.contact_tolerance
                near = np.linalg.norm(pts - frames[b, k][:3, 3], axis=1) <= reach
                if near.any() and d[near].min() <= cfg.contact_tolerance:
                    ref = min(ref, d[near].min())
            if ref < 0.008:  # matches are exact within nn_exact_radius (1 cm)
                assert got[b, link] == pytest.approx(ref, abs=2e-4), (b, link)
    assert (got < cfg.contact_tolerance).sum() >= 3, "nothing near the sphere: the test proves nothing"


def test_approach_then_close_touches_without_penetrating(barrett, sphere):
    """From poses pulled back from a sphere, the approach stage stops at first contact and the closing stage
    brings fingers onto the sphere; neither leaves a link deeper than the penetration tolerance."""
    cfg = PlannerConfig(device="cpu", rolls=1, approach_iterations=16, approach_step=0.01, closing_iterations=24)
    planner = Planner(barrett, cfg)
    pose, q = _near_sphere(planner, sphere, 8, push=0.3)
    odata = ObjectData(sphere, "cpu")
    stages = planner.stages(len(pose))
    measure = stages.measure
    stages.state.load(pose, q)
    measure.gaps(odata)
    assert (measure.link_gap.numpy().min(1) > cfg.contact_tolerance).all(), "the hands must start clear"
    assert stages.approach.run(odata).all()
    measure.gaps(odata)
    g = measure.link_gap.numpy().min(1)
    assert (g <= cfg.contact_tolerance).all() and (g >= -cfg.penetration_tolerance).all()
    before = (measure.link_gap.numpy() <= cfg.contact_tolerance).sum(1)
    depth_before = measure.depth.numpy().copy()
    stages.closing.run(odata)
    measure.gaps(odata)
    gap = measure.link_gap.numpy()
    assert (gap.min(1) >= -cfg.penetration_tolerance).all()
    # closing never deepens a penetration beyond the tolerance
    assert (measure.depth.numpy() <= np.maximum(depth_before, cfg.penetration_tolerance) + 1e-6).all()
    touching = (gap <= cfg.contact_tolerance).sum(1)
    assert (touching >= before).all() and (touching >= 3).mean() >= 0.75, touching
    state = stages.closing.status.numpy()[:, barrett.joint_role == 0]
    assert (state != 0).all(), "a closing joint was still moving after 24 steps"


def _contact_sets(rng, B, L, N=2000):
    pts = rng.normal(size=(N, 3))
    pts = 0.05 * pts / np.linalg.norm(pts, axis=1, keepdims=True)
    gap = np.full((B, L), 1e6, np.float32)
    idx = -np.ones((B, L), np.int32)
    for b in range(B):
        c = int(rng.integers(2, L + 1))
        if b % 2:  # half the sets clustered on one side, mostly without force closure
            centre = pts[rng.integers(N)]
            pick = np.argsort(np.linalg.norm(pts - centre, axis=1))[rng.choice(300, c, replace=False)]
        else:
            pick = rng.choice(N, c, replace=False)
        gap[b, :c], idx[b, :c] = 0.0, pick
    return pts, gap, idx


def _epsilon_search(device, torsion: float = 0.0, pivots: int | None = None, polish: int | None = None):
    c = stage_check
    search = kfc.EpsilonSearch()
    search.mu, search.edges, search.torsion = 0.5, 8, torsion
    search.starts = wp.array(c.EPSILON_STARTS, dtype=wp.spatial_vector, device=device)
    search.refine, search.iterations, search.step0, search.decay = (c.EPSILON_REFINE, c.EPSILON_ITERATIONS,
                                                                    c.EPSILON_STEP0, c.EPSILON_DECAY)
    search.beta0, search.beta1 = c.EPSILON_BETA0, c.EPSILON_BETA1
    search.pivots = c.EPSILON_PIVOTS if pivots is None else pivots
    search.polish = c.EPSILON_POLISH if polish is None else polish
    return search


def _device_epsilon(device, pts, idx, torsion: float = 0.0, polish: int | None = None):
    B = len(idx)
    out, count = wp.zeros(B, dtype=float, device=device), wp.zeros(B, dtype=int, device=device)
    wp.launch(kfc.epsilon_kernel, B, inputs=[
        wp.array(idx, dtype=int, device=device), wp.array(pts.astype(np.float32), dtype=wp.vec3, device=device),
        wp.array(np.where(np.asarray(idx)[..., None] >= 0, -pts[np.asarray(idx)] / 0.05, 0.0).astype(np.float32),
                 dtype=wp.vec3, device=device), wp.vec3(0.0, 0.0, 0.0), 1 / 0.05,  # inward normals (B, C)
        _epsilon_search(device, torsion / 0.05, polish=polish), wp.ones(B, dtype=int, device=device)],
        outputs=[out, count, wp.zeros((B, len(stage_check.EPSILON_STARTS)), dtype=float, device=device)], device=device)
    return out.numpy(), count.numpy()


@pytest.mark.parametrize("device", DEVICES)
@pytest.mark.parametrize("torsion", [0.0, 0.005])
def test_device_epsilon_matches_qhull(device, torsion):
    """The device search agrees with the exact (qhull) Ferrari-Canny epsilon on force closure, never reports
    less than the exact value, and (with its polish onto a hull facet) lands on it for almost every set; hard
    point contacts and soft fingers (torsional friction) alike."""
    rng = np.random.default_rng(0)
    B, L = 300, 7
    pts, gap, idx = _contact_sets(rng, B, L)
    eps, count = _device_epsilon(device, pts, idx, torsion)
    ref = np.array([metrics.epsilon_from_contacts(pts[idx[b][idx[b] >= 0]], -pts[idx[b][idx[b] >= 0]] / 0.05,
                                                   np.zeros(3), 0.05, 0.5, 8, torsion) for b in range(B)])
    np.testing.assert_array_equal(count, (idx >= 0).sum(1))
    fc = ref > 1e-9
    assert 0.15 < fc.mean() < 0.9, "the sets must mix grasps with and without force closure"
    assert ((eps > 1e-3) == fc).mean() >= 0.99
    assert (eps >= ref - 1e-4).all(), "the search must never go below the exact epsilon"
    ratio = eps[fc] / ref[fc]
    assert np.percentile(ratio, 98) < 1.01 and ratio.max() < 1.1, np.percentile(ratio, [50, 98, 100])
    # without the polish the subgradient search alone stops short of the exact minimum on many sets
    rough, _ = _device_epsilon(device, pts, idx, torsion, polish=0)
    assert (rough >= eps - 1e-5).all() and np.percentile(rough[fc] / ref[fc], 90) > 1.1


def test_two_soft_contacts_hold_where_two_hard_ones_do_not():
    """Two antipodal contacts (a parallel jaw's pads) cannot resist the torque about the line through them as
    point contacts; with torsional friction they are in force closure, on the device and in qhull."""
    pts = np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]])
    idx = np.array([[0, 1, -1]], np.int32)
    hard, _ = _device_epsilon("cpu", pts, idx)
    soft, _ = _device_epsilon("cpu", pts, idx, 0.01)
    ref_soft = metrics.epsilon_from_contacts(pts, -pts / 0.05, np.zeros(3), 0.05, 0.5, 8, 0.01)
    assert hard[0] == 0.0 and metrics.epsilon_from_contacts(pts, -pts / 0.05, np.zeros(3), 0.05, 0.5, 8) == 0.0
    assert ref_soft > 0.01 and soft[0] >= ref_soft - 1e-4


def _fingers(hand) -> list:
    """(L,) bool per finger: the links on the chain from the palm to each fingertip."""
    tree, out = hand.tree, []
    for tip in hand.tip_bodies:
        chain, b = [], int(tip)
        while b not in (hand.palm_body, 0):
            chain.append(b)
            b = int(tree.body_parent[b])
        out.append(np.isin(tree.link_body, chain))
    return out


@pytest.mark.parametrize("name", ["sphere", "box"])
def test_planned_grasps_close_every_finger_onto_the_object(barrett, sphere, name):
    """Designed objects: every valid grasp touches with every finger (the closing stage), penetrates the true
    mesh by at most 2 mm, and on the sphere is in force closure by the exact host metric too. (On the box the
    two metrics disagree on some grasps whose contacts sit on an edge, where the contact normal is ambiguous,
    and on an edge a finger the planner sees within 3 mm can lie 6-8 mm from the host metric's surface samples:
    there all fingers touch on at least 85 % of the valid grasps.)"""
    from warpgrasp.assets import ASSETS_DIR

    obj = sphere if name == "sphere" else ObjectCloud.from_file(ASSETS_DIR / "objects" / "box.obj", num_points=4096)
    grasps = Planner(barrett, PlannerConfig(device="cpu")).plan(obj, num_starts=16, seed=0)
    assert grasps.num_valid >= 4
    valid = grasps.subset(grasps.valid)
    surf = metrics.ObjectSurface(obj)
    touching = metrics.find_contacts(valid, barrett, surf).mask
    every = np.array([all((touching[i] & f).any() for f in _fingers(barrett)) for i in range(len(valid))])
    assert every.mean() >= (1.0 if name == "sphere" else 0.85), every
    assert (valid.extra["eps"] > PlannerConfig().min_epsilon).all()
    assert metrics.penetration(valid, barrett, surf).depth.max() <= 0.002
    cfg = PlannerConfig()  # the host metric with the planner's contact rule: patches of a few points per link
    eps = metrics.epsilon(valid, barrett, surf, patch_points=cfg.patch_points, separation=cfg.patch_separation)
    assert (eps > 0).mean() >= (0.9 if name == "sphere" else 0.5), eps


def _edge_cloud():
    """A 90 deg edge sampled every 2 mm: a top face z = 0 over x <= 0 (normal +z) and a side face x = 0 below it
    (normal +x)."""
    g = np.arange(-0.02, 0.0201, 0.002)
    top = np.stack(np.meshgrid(np.arange(-0.03, 0.0001, 0.002), g, [0.0], indexing="ij"), -1).reshape(-1, 3)
    side = np.stack(np.meshgrid([0.0], g, np.arange(-0.03, -0.0019, 0.002), indexing="ij"), -1).reshape(-1, 3)
    normals = np.vstack([np.tile([0.0, 0, 1], (len(top), 1)), np.tile([1.0, 0, 0], (len(side), 1))])
    return ObjectCloud(np.vstack([top, side]).astype(np.float32), normals.astype(np.float32))


@pytest.mark.parametrize("device", DEVICES)
def test_contact_normals_at_an_edge_follow_the_pressing_link(device):
    """``contact_normal_kernel`` against the host rule (``metrics.edge_normal``): away from the edge a contact keeps
    its point's normal; on the edge a link pressing at 45 deg sets the normal, one pressing from outside the
    edge's normal cone gets the face that opposes it best; random contacts and link normals agree with the host;
    radius 0 keeps every point's normal."""
    obj = _edge_cloud()
    odata = ObjectData(obj, device)
    surf = metrics.ObjectSurface(ObjectCloud(obj.points, obj.normals))
    pts, nrm = obj.points.astype(np.float64), obj.normals.astype(np.float64)
    edge = int(np.argmin(np.linalg.norm(pts, axis=1)))  # the point (0, 0, 0), a top-face point
    far = int(np.argmin(np.linalg.norm(pts - [-0.02, 0, 0], axis=1)))
    cases = [(far, [0.0, 0, -1]), (edge, [-1.0, 0, -1]), (edge, [0.3, 0, -1])]
    rng = np.random.default_rng(2)
    for _ in range(60):
        i = int(rng.integers(len(pts))) if rng.random() < 0.5 else edge
        cases.append((i, -nrm[i] + rng.normal(scale=0.8, size=3)))
    idx = np.array([c[0] for c in cases])
    link_n = np.array([np.asarray(c[1], float) / np.linalg.norm(c[1]) for c in cases])
    B = len(cases)
    links = kt.HandLinks()
    links.link_point_start = wp.array([0, 1], dtype=int, device=device)
    links.link_shape_start = wp.array([0, 0], dtype=int, device=device)
    links.joint_links = wp.zeros((1, 1), dtype=int, device=device)
    links.closes = wp.zeros(1, dtype=int, device=device)
    links.sign = wp.ones(1, dtype=float, device=device)

    def run(radius):
        out = wp.zeros((B, 1), dtype=wp.vec3, device=device)
        wp.launch(kt.contact_normal_kernel, (B, 1), inputs=[
            links, wp.array(idx[:, None].astype(np.int32), dtype=int, device=device),
            wp.array((pts[idx] + 0.001 * link_n)[:, None].astype(np.float32), dtype=wp.vec3, device=device),
            wp.array(link_n[:, None].astype(np.float32), dtype=wp.vec3, device=device), odata.grid.id, odata.points,
            odata.normals, radius, float(np.cos(np.radians(EDGE_SPREAD))), wp.ones(B, dtype=int, device=device)],
            outputs=[out], device=device)
        return out.numpy()[:, 0]

    got = run(0.003)
    want = np.array([metrics.edge_normal(surf, pts[i], nrm[i], n, 0.003) for i, n in zip(idx, link_n, strict=True)])
    np.testing.assert_allclose(got, want, atol=1e-5)
    np.testing.assert_allclose(got[0], [0, 0, -1], atol=1e-6)  # a face's middle: its own normal
    np.testing.assert_allclose(got[1], link_n[1], atol=1e-6)  # on the edge at 45 deg: the link's
    np.testing.assert_allclose(got[2], [0, 0, -1], atol=1e-6)  # from outside the cone: the top face
    moved = ~np.isclose(np.abs((got * -nrm[idx]).sum(1)), 1.0, atol=1e-6)
    assert 5 < moved.sum() < B  # the rule changed some normals and left others
    np.testing.assert_allclose(run(0.0), -nrm[idx], atol=1e-6)
