"""End to end: plan on CPU, then check every valid grasp independently with trimesh on the true mesh."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh
from conftest import SHARED_URDFS

from warpgrasp.assets import ASSETS_DIR
from warpgrasp.object import ObjectCloud
from warpgrasp.planner import Planner, PlannerConfig
from warpgrasp.stages.sampling import ISOTROPIC_OPPOSITION, Sampling, Starts


def independent_check(hand, mesh: trimesh.Trimesh, grasps, tol=0.005):
    """Per valid grasp: (links within ``tol`` of the surface, deepest hand point inside the mesh [m])."""
    links, depth = [], []
    for i in np.flatnonzero(grasps.valid):
        pts, _ = hand.surface_points(grasps.wrist_pose[i : i + 1], grasps.joint_positions[i : i + 1])
        sd = trimesh.proximity.signed_distance(mesh, pts[0].astype(np.float64))  # > 0 inside
        touching = np.abs(sd) <= tol
        links.append(len(np.unique(hand.point_link[touching])))
        depth.append(max(0.0, float(sd.max())))
    return np.array(links), np.array(depth)


@pytest.fixture(scope="module")
def can_plan(barrett):
    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "can.obj", num_points=2048, seed=0)
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    return obj, planner, planner.plan(obj, num_starts=64, seed=0)


def test_barrett_on_a_can(barrett, can_plan):
    obj, _, grasps = can_plan
    assert len(grasps) == 64
    assert grasps.valid_fraction >= 0.30, f"only {grasps.num_valid}/64 valid"
    links, depth = independent_check(barrett, obj.mesh, grasps)
    assert (links >= 2).all(), f"valid grasps touching with < 2 links: {np.flatnonzero(links < 2)}"
    assert depth.max() <= 0.002, f"deepest penetration {1000 * depth.max():.2f} mm"
    # unit quaternions, joints inside their limits, energy finite
    np.testing.assert_allclose(np.linalg.norm(grasps.wrist_pose[:, 3:], axis=1), 1.0, atol=1e-5)
    assert (grasps.joint_positions >= barrett.joint_lower - 1e-6).all()
    assert (grasps.joint_positions <= barrett.joint_upper + 1e-6).all()
    assert np.isfinite(grasps.energy).all()
    assert grasps.meta["hand_urdf_sha256"] == barrett.urdf_sha256 and grasps.meta["num_starts"] == 64


def test_same_seed_same_grasps(barrett, can_plan):
    obj, planner, first = can_plan
    again = planner.plan(obj, num_starts=64, seed=0)
    np.testing.assert_array_equal(again.wrist_pose, first.wrist_pose)
    np.testing.assert_array_equal(again.joint_positions, first.joint_positions)
    np.testing.assert_array_equal(again.valid, first.valid)
    other = planner.plan(obj, num_starts=64, seed=1)
    assert not np.array_equal(other.wrist_pose, first.wrist_pose)


def test_batches_split_and_give_the_same_result(barrett, can_plan):
    obj, planner, first = can_plan
    split = Planner(barrett, replace(planner.config, max_batch=24)).plan(obj, num_starts=64, seed=0)
    assert split.meta["batch_size"] == 24
    np.testing.assert_allclose(split.wrist_pose, first.wrist_pose, atol=1e-6)
    np.testing.assert_array_equal(split.valid, first.valid)


def test_every_hypothesis_and_the_best_of_each_start(barrett, can_plan):
    obj, planner, best = can_plan
    K = planner.config.rolls
    every = planner.plan(obj, num_starts=64, seed=0, hypotheses="all")
    assert len(every) == 64 * K and every.meta["hypotheses"] == "all"
    np.testing.assert_array_equal(every.extra["roll_hypothesis"], np.tile(np.arange(K), 64))
    np.testing.assert_array_equal(every.start_point, np.repeat(best.start_point, K, axis=0))
    # the default pick is one of each start's hypotheses: the valid one with the highest epsilon
    rows = np.arange(64) * K + best.extra["roll_hypothesis"]
    np.testing.assert_array_equal(every.wrist_pose[rows], best.wrist_pose)
    np.testing.assert_array_equal(every.valid[rows], best.valid)
    v, e = every.valid.reshape(64, K), every.extra["eps"].reshape(64, K)
    assert (best.valid == v.any(1)).all()
    assert (best.extra["eps"][best.valid] >= np.where(v, e, -1).max(1)[best.valid]).all()
    with pytest.raises(ValueError, match="hypotheses must be 'best' or 'all'"):
        planner.plan(obj, num_starts=4, hypotheses="some")


def test_mask_restricts_the_starts(barrett):
    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "box.obj", num_points=1024, seed=0)
    mask = obj.points[:, 2] > 0.02
    planner = Planner(barrett, PlannerConfig(device="cpu", outer_iterations=2))
    grasps = planner.plan(obj, num_starts=8, seed=0, mask=mask)
    assert (grasps.start_point[:, 2] > 0.02).all()


def test_energy_of_planned_grasps_matches(barrett, can_plan):
    obj, planner, grasps = can_plan
    e = planner.energy(obj, grasps.wrist_pose, grasps.joint_positions)
    np.testing.assert_allclose(e, grasps.energy, rtol=1e-4, atol=1e-7)


@pytest.mark.slow
def test_real_schunk_svh_plans_valid_grasps():
    path = SHARED_URDFS["schunk_svh"]
    if not path.is_file():
        pytest.skip(f"{path} not present")
    from warpgrasp.hand import Hand

    hand = Hand.from_urdf(path, name="schunk_svh")
    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "can.obj", num_points=2048, seed=0)
    grasps = Planner(hand, PlannerConfig(device="cpu")).plan(obj, num_starts=32, seed=0)
    assert grasps.num_valid >= 1
    links, depth = independent_check(hand, obj.mesh, grasps)
    assert (links >= 2).all() and depth.max() <= 0.002


def test_among_obstacles_every_start_gets_obstacle_rolls_hypotheses(barrett):
    """``plan(..., obstacles=)`` plans ``obstacle_rolls`` roll hypotheses per start (a kept planner with that many
    rolls, the same as a planner configured so from the start), without obstacles ``rolls``; None: ``rolls``."""
    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "box.obj", num_points=512, seed=0)
    table = ObjectCloud.from_points(np.c_[np.random.default_rng(0).uniform(-0.15, 0.15, (400, 2)),
                                          np.full(400, obj.points[:, 2].min() - 0.004)],
                                    np.tile([0.0, 0.0, 1.0], (400, 1)))
    short = dict(device="cpu", outer_iterations=2, inner_iterations=3, approach_iterations=2, closing_iterations=2)
    planner = Planner(barrett, PlannerConfig(rolls=2, obstacle_rolls=3, **short))
    free = planner.plan(obj, num_starts=4, seed=0, hypotheses="all")
    among = planner.plan(obj, num_starts=4, seed=0, obstacles=table, hypotheses="all")
    assert len(free) == 8 and len(among) == 12 and among.meta["config"]["rolls"] == 3
    assert planner.among_obstacles() is planner.among_obstacles() is not planner
    same = Planner(barrett, PlannerConfig(rolls=3, obstacle_rolls=None, **short))
    assert same.among_obstacles() is same
    np.testing.assert_array_equal(same.plan(obj, num_starts=4, seed=0, obstacles=table, hypotheses="all").wrist_pose,
                                  among.wrist_pose)
    best = planner.plan(obj, num_starts=4, seed=0, obstacles=table)
    assert len(best) == 4 and (best.extra["roll_hypothesis"] < 3).all()


def test_bad_arguments(barrett):
    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "box.obj", num_points=64, seed=0)
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    with pytest.raises(ValueError, match="num_starts must be a positive integer"):
        planner.plan(obj, num_starts=0)
    with pytest.raises(ValueError):
        planner.plan(obj, num_starts=65)  # more starts than points
    with pytest.raises(ValueError, match="PlannerConfig.decay"):
        PlannerConfig(decay=0.0)
    with pytest.raises(ValueError, match="PlannerConfig.optimizer"):
        PlannerConfig(optimizer="newton")
    with pytest.raises(ValueError, match="PlannerConfig.self_collision_tolerance"):
        PlannerConfig(self_collision_tolerance=-1e-3)
    with pytest.raises(ValueError, match="PlannerConfig.rolls must be >= 1"):
        PlannerConfig(rolls=0)
    with pytest.raises(ValueError, match="PlannerConfig.squeeze_press_weight must be positive"):
        PlannerConfig(squeeze_press_weight=0.0)
    with pytest.raises(ValueError, match="PlannerConfig.obstacle_clearance must be >= 0"):
        PlannerConfig(obstacle_clearance=-1e-3)
    with pytest.raises(ValueError, match="PlannerConfig.edge_normal_radius must be >= 0"):
        PlannerConfig(edge_normal_radius=-1e-3)
    with pytest.raises(ValueError, match="PlannerConfig.obstacle_rolls must be None or >= 1"):
        PlannerConfig(obstacle_rolls=0)
    with pytest.raises(ValueError, match="PlannerConfig.free_approach_candidates must be >= 1"):
        PlannerConfig(free_approach_candidates=0)
    for bad in (0, True, 2.0):
        with pytest.raises(ValueError, match="PlannerConfig.fit_candidates must be an integer >= 1"):
            PlannerConfig(fit_candidates=bad)
    with pytest.raises(ValueError, match="PlannerConfig.free_approach_radius must be positive"):
        PlannerConfig(free_approach_radius=0.0)
    with pytest.raises(ValueError, match="PlannerConfig.free_approach_beyond must be >= 0"):
        PlannerConfig(free_approach_beyond=-0.01)
    with pytest.raises(ValueError, match="PlannerConfig.closing_iterations must be >= 0"):
        PlannerConfig(closing_iterations=-1)
    with pytest.raises(ValueError, match=r"PlannerConfig.closing_step must be in \(0, 1\]"):
        PlannerConfig(closing_step=0.0)
    for bad in (dict(mu=-0.1), dict(cone_edges=2), dict(min_epsilon=-1.0)):
        with pytest.raises(ValueError, match="PlannerConfig needs mu >= 0, cone_edges >= 3, min_epsilon >= 0"):
            PlannerConfig(**bad)
    with pytest.raises(ValueError, match=r"joint_positions must have shape \(G, 4\)"):
        planner.energy(obj, np.zeros((2, 7)), np.zeros((2, 3)))


def test_starts_are_chosen_where_the_open_hand_fits(barrett):
    """``Sampling.fits`` on a 6 x 16 x 21 cm box (a cracker box) and the bundled parallel jaw (80 mm aperture):
    it can close across the box from the 6 cm-wide faces' normals, never from a 16 x 21 cm face's centre; the
    planner's starts then come from the faces it fits (plain farthest-point sampling puts some on the wide
    faces), and a hand that fits everywhere (the Barrett on a 5 cm box) gets the plain sample's starts."""
    from warpgrasp import Hand

    hand = Hand.load("parallel_jaw")
    half = np.array([0.03, 0.08, 0.105])
    obj = ObjectCloud.from_mesh(trimesh.creation.box(2 * half), num_points=4096, seed=0)
    planner = Planner(hand, PlannerConfig(device="cpu"))
    sampling = planner.sampling
    axis, aperture, depth, _ = sampling.reach()
    assert np.isclose(aperture, 0.08 - 2 * PlannerConfig().joint_band * 0.04, atol=1e-3) and np.isclose(depth, 0.054,
                                                                                                          atol=2e-3)
    points = np.array([[half[0], 0, 0], [0, half[1], 0], [0, 0, half[2]], [-half[0], 0.01, -0.02]])
    normals = np.sign(points) * (np.abs(points) == np.abs(points).max(axis=1, keepdims=True))
    wrist, _ = sampling.start_poses(points, normals, seed=0, obj=obj)
    odata = planner.object_data(obj)
    assert sampling.fits(odata, wrist, normals, points).tolist() == [False, True, True, False]

    def on_wide_face(p):  # within 1 cm of a 16 x 21 cm face, away from its rims
        return (np.abs(np.abs(p[:, 0]) - half[0]) < 2e-3) & (np.abs(p[:, 1]) < half[1] - 0.03) & (
            np.abs(p[:, 2]) < half[2] - 0.03)

    plain = planner._sample_starts(obj, planner.object_data(obj), 16, 0, None, None, None)
    fixed = Planner(hand, PlannerConfig(device="cpu", fit_candidates=1))
    same = fixed._sample_starts(obj, fixed.object_data(obj), 16, 0, None, None, None)
    assert on_wide_face(same.start_point).sum() >= 2 and on_wide_face(plain.start_point).sum() == 0
    C, K = len(plain.start_point), PlannerConfig().rolls
    assert sampling.fits(odata, plain.wrist_pose, plain.normal[::K], plain.start_point).all() and C == 16
    small = ObjectCloud.from_mesh(trimesh.creation.box((0.05, 0.05, 0.05)), num_points=1024, seed=0)
    a, b = (Planner(barrett, PlannerConfig(device="cpu", fit_candidates=c)) for c in (1, 4))
    sa = a._sample_starts(small, a.object_data(small), 8, 0, None, None, None)
    sb = b._sample_starts(small, b.object_data(small), 8, 0, None, None, None)
    assert np.array_equal(sa.start_point, sb.start_point) and np.array_equal(sa.wrist_pose, sb.wrist_pose)


def test_rolls_that_cannot_straddle_are_turned_beside_those_that_can(barrett):
    """``Sampling.refill_rolls`` on a 5 x 16 x 21 cm box and the parallel jaw (68 mm open aperture): from the 5 cm-wide
    top face, of the 4 rolls only the two closing across the 5 cm fit; the other two are turned to +-20 deg beside
    them about the normal (palm centre and approach kept) and then fit too (at 6 cm they would not: across the
    fingertips' width a 20 deg slant adds about 7 mm). A start where no roll fits (a wide face's centre),
    every roll fits (the Barrett on a 5 cm box), the angle is 0 or the hand has no dominant opposition stays as
    it was."""
    from warpgrasp import Hand
    from warpgrasp import transforms as tf

    hand = Hand.load("parallel_jaw")
    half = np.array([0.025, 0.08, 0.105])
    obj = ObjectCloud.from_mesh(trimesh.creation.box(2 * half), num_points=4096, seed=0)
    planner = Planner(hand, PlannerConfig(device="cpu"))
    sampling, odata, K = planner.sampling, planner.object_data(obj), PlannerConfig().rolls
    points = np.array([[0, 0, half[2]], [half[0], 0, 0]])  # the 5 x 16 cm top face's centre, a wide face's
    normals = np.sign(points) * (np.abs(points) == np.abs(points).max(axis=1, keepdims=True))
    wrist, q = sampling.start_poses(points, normals, seed=0)
    n, p = np.repeat(normals, K, axis=0), np.repeat(points, K, axis=0)
    u = tf.quat_to_matrix(wrist[::K, 3:].astype(np.float64)) @ sampling.grasp_axis()  # each start's first roll
    first = np.arctan2(np.cross(u, [1.0, 0, 0]) @ (-normals).T, u[:, 0]).diagonal()  # its turn onto x
    wrist = Sampling.turned(wrist, n, p, np.repeat(first, K))  # rolls 0, 90, 180, 270 deg from x
    starts = Starts(points, wrist, q, n, np.ones(2, bool))

    def fit(w):
        sec = sampling.cross_sections(odata, w, normals, points)
        return (sec[..., 1] - sec[..., 0]) <= sampling.reach()[1]

    before = fit(wrist)
    assert before.sum(axis=1).tolist() == [2, 0]
    new, turned = sampling.refill_rolls(odata, starts, np.deg2rad(20.0))
    assert turned == 2 and fit(new.wrist_pose)[0].all()
    assert np.array_equal(new.wrist_pose[K:], wrist[K:])  # no roll fits there: unchanged
    assert np.array_equal(new.wrist_pose[before.reshape(-1)], wrist[before.reshape(-1)])  # fitting rolls kept
    R_old, R_new = (tf.quat_to_matrix(w[:, 3:].astype(np.float64)) for w in (wrist, new.wrist_pose))
    assert np.allclose(R_new @ hand.approach, -n, atol=1e-5)  # still aimed along -normal
    centre = lambda w, R: w[:, :3] + R @ hand.palm_center  # noqa: E731
    assert np.allclose(centre(new.wrist_pose, R_new), centre(wrist, R_old), atol=1e-5)
    axis = sampling.grasp_axis()
    moved = np.flatnonzero(~before[0])  # both turned rolls lie 20 deg (mod 180) from the 5 cm direction, x
    ang = np.degrees(np.arccos(np.clip(np.abs((R_new[moved] @ axis)[:, 0]), 0, 1)))
    assert np.allclose(ang, 20.0, atol=0.5), ang
    back = Sampling.turned(Sampling.turned(wrist, n, p, np.full(2 * K, 0.3)), n, p, np.full(2 * K, -0.3))
    assert np.allclose(back[:, :3], wrist[:, :3], atol=1e-6)
    assert np.allclose(np.abs((back[:, 3:] * wrist[:, 3:]).sum(1)), 1)  # the same rotation (q or -q)
    assert sampling.refill_rolls(odata, starts, 0.0) == (starts, 0)
    # fingertips that converge about equally from every side (a claw) leave the rolls as they are
    sampling.opposition_anisotropy = lambda: 0.5 * ISOTROPIC_OPPOSITION
    assert sampling.refill_rolls(odata, starts, np.deg2rad(20.0)) == (starts, 0)
    del sampling.opposition_anisotropy
    small = ObjectCloud.from_mesh(trimesh.creation.box((0.05, 0.05, 0.05)), num_points=1024, seed=0)
    b = Planner(barrett, PlannerConfig(device="cpu"))
    sb = b._sample_starts(small, b.object_data(small), 8, 0, None, None, None)
    assert b.sampling.refill_rolls(b.object_data(small), sb, np.deg2rad(20.0))[1] == 0
    # the sampling stage hands its measured roll fits on (a plain sample, and one chosen among candidates)
    for p_, o_ in ((b, small), (planner, obj)):
        st = p_._sample_starts(o_, p_.object_data(o_), 8, 0, None, None, None)
        fits = p_.sampling.roll_fits(p_.object_data(o_), st.wrist_pose, st.normal[::K], st.start_point)
        assert st.roll_fit is not None and np.array_equal(st.roll_fit, fits)
    assert not fits.all()  # the jaw on the box: some rolls cannot straddle it
    with pytest.raises(ValueError, match=r"PlannerConfig.roll_refill must be in \[0, 180\) deg"):
        PlannerConfig(roll_refill=-1.0)


def test_cross_section_kernel_matches_the_host_reference(barrett):
    """``Sampling.cross_sections`` (the device kernel) against ``cross_sections_reference`` (k-d tree and NumPy)
    at random start points and rolls on the bundled mug, for the Barrett and the parallel jaw."""
    from warpgrasp import Hand

    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "mug.obj", num_points=2048, seed=0)
    rng = np.random.default_rng(3)
    for hand in (barrett, Hand.load("parallel_jaw")):
        planner = Planner(hand, PlannerConfig(device="cpu"))
        idx = rng.choice(len(obj.points), 24, replace=False)
        wrist, _ = planner.sampling.start_poses(obj.points[idx], obj.normals[idx], seed=int(rng.integers(99)))
        got = planner.sampling.cross_sections(planner.object_data(obj), wrist, obj.normals[idx], obj.points[idx])
        want = planner.sampling.cross_sections_reference(obj, wrist, obj.normals[idx], obj.points[idx])
        assert got.shape == want.shape == (24, PlannerConfig().rolls, 2)
        assert np.allclose(got, want, atol=2e-5), np.abs(got - want).max()
        assert (want[..., 1] - want[..., 0] > 0.01).any()  # real extents, not only empty bands


def test_graph_capture_gives_the_same_grasps(barrett, monkeypatch):
    """The captured outer iteration replays exactly what the eager loop does (on CPU, Warp captures too)."""
    from warpgrasp.stages import descent

    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "box.obj", num_points=1024, seed=0)
    cfg = PlannerConfig(device="cpu", outer_iterations=4)
    eager = Planner(barrett, replace(cfg, cuda_graph=False)).plan(obj, num_starts=6, seed=0)
    monkeypatch.setattr(descent, "GRAPH_ON_CPU", True)
    graphed = Planner(barrett, cfg).plan(obj, num_starts=6, seed=0)
    np.testing.assert_allclose(graphed.wrist_pose, eager.wrist_pose, atol=1e-6)
    np.testing.assert_allclose(graphed.joint_positions, eager.joint_positions, atol=1e-6)


def test_out_of_memory_splits_then_reports(barrett, monkeypatch):
    """A batch that cannot be allocated is halved; when one start does not fit, a clear MemoryError."""
    import warpgrasp.planner as planner_mod

    real = planner_mod.Stages
    calls = []

    limit = 3  # most hypotheses that "fit"

    def fake(hand, cfg, num, device, open_q):
        calls.append(num)
        if num > limit:
            raise RuntimeError("Failed to allocate 123 bytes on device 'cpu'")
        return real(hand, cfg, num, device, open_q)

    monkeypatch.setattr(planner_mod, "Stages", fake)
    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "box.obj", num_points=256, seed=0)
    planner = Planner(barrett, PlannerConfig(device="cpu", outer_iterations=1, max_batch=8, rolls=1))
    grasps = planner.plan(obj, num_starts=8, seed=0)
    assert len(grasps) == 8 and grasps.meta["batch_size"] == 2 and calls[:3] == [8, 4, 2]
    # with several roll hypotheses per start a batch holds whole starts: 8 starts x 2 rolls, halved to 1 start
    calls.clear()
    grasps = Planner(barrett, replace(planner.config, rolls=2)).plan(obj, num_starts=8, seed=0)
    assert len(grasps) == 8 and grasps.meta["batch_size"] == 1 and calls[:4] == [16, 8, 4, 2]
    monkeypatch.setattr(planner_mod, "Stages", lambda *a, **k: (_ for _ in ()).throw(RuntimeError("cannot allocate")))
    with pytest.raises(MemoryError, match="out of memory on cpu: one start of hand barrett needs"):
        planner.plan(obj, num_starts=8, seed=0)


@pytest.mark.slow
@pytest.mark.parametrize("folder", ["barrett", "schunk_svh", "allegro_left", "shadow_left", "dclaw"])
def test_every_shared_hand_grasps_a_sphere_in_force_closure(folder):
    """Every public hand, set up automatically: its start poses aim the palm at the object, and within 32
    starts it returns valid grasps that are in force closure by the exact host metric."""
    from conftest import SHARED_HANDS

    from warpgrasp import metrics
    from warpgrasp.hand import Hand

    if not (SHARED_HANDS / folder).is_dir():
        pytest.skip(f"{SHARED_HANDS / folder} not present")
    hand = Hand.load(str(SHARED_HANDS / folder))
    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "sphere.obj", num_points=2048, seed=0)
    planner = Planner(hand, PlannerConfig(device="cpu"))
    idx = obj.farthest_point_sample(8, seed=0)
    pose, _ = planner.start_poses(obj.points[idx], obj.normals[idx], seed=0)
    rot = np.stack([np.asarray(trimesh.transformations.quaternion_matrix(np.roll(p[3:], 1)))[:3, :3] for p in pose])
    palm = np.einsum("sij,j->si", rot, hand.palm_center) + pose[:, :3]
    aim = np.einsum("sij,j->si", rot, hand.approach)
    to_object = np.repeat(obj.points[idx], planner.config.rolls, axis=0) - palm
    assert (np.einsum("si,si->s", aim, to_object / np.linalg.norm(to_object, axis=1, keepdims=True)) > 0.99).all()
    grasps = planner.plan(obj, num_starts=32, seed=0)
    assert grasps.num_valid >= 1, folder
    valid = grasps.subset(grasps.valid)
    eps = metrics.epsilon(valid, hand, metrics.ObjectSurface(obj))
    assert (eps > 0).any() and (eps > 0).mean() >= 0.75, eps
