"""RGB-D rendering, depth back-projection, planning with obstacles, Newton placement and table scenes."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from warpgrasp import transforms as tf
from warpgrasp.assets import ASSETS_DIR
from warpgrasp.object import ObjectCloud
from warpgrasp.render import look_at, pinhole_intrinsics, render_rgbd

OBJ = ASSETS_DIR / "objects"


def test_look_at_is_an_opencv_camera():
    T = look_at([0.0, -1.0, 0.5], [0.0, 0.0, 0.0])
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) > 0
    z = R[:, 2]
    np.testing.assert_allclose(z, -T[:3, 3] / np.linalg.norm(T[:3, 3]), atol=1e-12)  # looks at the target
    assert R[2, 1] < 0  # image y (down) points down in the world
    with pytest.raises(ValueError, match="coincide"):
        look_at([1, 1, 1], [1, 1, 1])


def test_rgbd_depth_matches_ray_plane_reference():
    """A slab facing the camera: every hit pixel's depth is the plane's z in camera coordinates (NumPy reference),
    the instance id is the slab's, and pixels beside it see nothing."""
    slab = trimesh.creation.box(extents=(0.2, 0.1, 0.01))
    slab.apply_translation((0.0, 0.0, -0.005))  # top face z = 0
    K = pinhole_intrinsics(48, 64, 50.0)
    T = look_at([0.0, 0.0, 0.5], [0.0, 0.0, 0.0], up=(0.0, 1.0, 0.0))
    img = render_rgbd([slab], [3], K, T, (48, 64), device="cpu")
    depth, inst = img["depth"][0], img["instance"][0]
    hit = inst == 3
    assert hit.sum() > 100 and (~hit).sum() > 100 and set(np.unique(inst)) == {-1, 3}
    np.testing.assert_allclose(depth[hit], 0.5, atol=1e-4)  # the camera looks straight down at z = 0 from 0.5 m
    assert (depth[~hit] == 0).all()
    # which pixels hit: back-project each pixel centre onto z = 0 and test the slab's rectangle
    rows, cols = np.mgrid[0:48, 0:64]
    ray = np.stack([(cols + 0.5 - K[0, 2]) / K[0, 0], (rows + 0.5 - K[1, 2]) / K[1, 1], np.ones_like(rows, float)], -1)
    world = (ray * 0.5) @ T[:3, :3].T + T[:3, 3]
    inside = (np.abs(world[..., 0]) < 0.1) & (np.abs(world[..., 1]) < 0.05)
    assert (inside == hit).mean() > 0.99  # all but edge pixels
    assert img["rgb"][0][hit].mean() > img["rgb"][0][~hit].mean()  # lit object on a black background


def test_from_depth_points_on_surface_and_normals_face_camera():
    mesh = trimesh.load(OBJ / "box.obj", force="mesh")
    T = look_at([0.25, -0.3, 0.3], mesh.bounds.mean(0))
    K = pinhole_intrinsics(96, 128, 50.0)
    img = render_rgbd([mesh], [0], K, T, (96, 128), device="cpu")
    cloud = ObjectCloud.from_depth(img["depth"][0], K, T, mask=img["instance"][0] == 0)
    assert len(cloud) > 500
    _, dist, tri = trimesh.proximity.closest_point(mesh, cloud.points)
    assert np.percentile(dist, 99) < 1e-3  # on the true surface
    eye = T[:3, 3]
    assert (np.einsum("ij,ij->i", cloud.normals, eye - cloud.points) > 0).all()  # camera-facing
    face_n = mesh.face_normals[tri]
    assert np.median(np.einsum("ij,ij->i", cloud.normals, face_n)) > 0.99  # and the true outward normals
    with pytest.raises(ValueError, match="valid pixels"):
        ObjectCloud.from_depth(np.zeros((8, 8)), K)
    with pytest.raises(ValueError, match="mask must have"):
        ObjectCloud.from_depth(img["depth"][0], K, T, mask=np.ones((3, 3), bool))
    with pytest.raises(ValueError, match="intrinsics"):
        ObjectCloud.from_depth(img["depth"][0], np.eye(2))


@pytest.fixture(scope="module")
def can_planner():
    from warpgrasp import Hand, Planner, PlannerConfig

    return Planner(Hand.load("barrett"), PlannerConfig(device="cpu"))


def test_plan_with_obstacles(can_planner):
    """A wall of points through the can's middle: every free grasp hits it, and with the wall as an obstacle no
    valid grasp does; a far wall changes nothing."""
    can = ObjectCloud.from_file(OBJ / "can.obj", num_points=2048)
    free = can_planner.plan(can, num_starts=6, seed=1)
    assert free.num_valid > 0 and not free.extra["obstacle_collision"].any()
    g = np.arange(-0.3, 0.3, 0.004)
    x, y = np.meshgrid(g, g)
    wall = ObjectCloud(np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1), np.tile([0, 0, 1.0], (x.size, 1)))
    far = wall.transformed(np.eye(3), [0.0, 0.0, 5.0])
    same = can_planner.plan(can, num_starts=6, seed=1, obstacles=far)  # with obstacle_rolls rolls per start
    ref = can_planner.among_obstacles().plan(can, num_starts=6, seed=1)
    np.testing.assert_array_equal(same.valid, ref.valid)
    np.testing.assert_array_equal(same.wrist_pose, ref.wrist_pose)
    np.testing.assert_array_equal(can_planner.collides(wall, free.wrist_pose, free.joint_positions), np.ones(6, bool))
    walled = can_planner.plan(can, num_starts=6, seed=1, obstacles=wall)
    hits = walled.extra["obstacle_collision"]
    assert hits.any() and not (walled.valid & hits).any()
    assert not can_planner.collides(wall, walled.wrist_pose[walled.valid], walled.joint_positions[walled.valid]).any()
    assert not can_planner.collides(far, free.wrist_pose, free.joint_positions).any()


def test_place_objects_rest_on_the_table():
    from warpgrasp.data.scenes import SceneConfig, place_objects

    meshes = [trimesh.load(OBJ / f"{n}.obj", force="mesh") for n in ("box", "can")]
    poses, settled = place_objects(meshes, np.random.default_rng(3), SceneConfig(settle_time=1.0))
    assert settled
    for m, p in zip(meshes, poses, strict=True):
        v = m.vertices @ tf.quat_to_matrix(p[3:].astype(np.float64)).T + p[:3]
        assert -0.004 < v[:, 2].min() < 0.004  # resting on z = 0, not sunk in nor floating
    c = poses[:, :2]
    assert np.linalg.norm(c[0] - c[1]) > 0.02  # not stacked into each other


@pytest.mark.slow
def test_scenes_end_to_end(tmp_path, can_planner):
    from warpgrasp.cli import main
    from warpgrasp.data import (
        DatasetConfig,
        build_dataset,
        full_clouds,
        load_scene,
        measure,
        to_object_frame,
        view_clouds,
    )
    from warpgrasp.data.scenes import SceneConfig

    objs = tmp_path / "objects"
    objs.mkdir()
    for n in ("box", "can"):
        (objs / f"{n}.obj").write_bytes((OBJ / f"{n}.obj").read_bytes())
    build_dataset("barrett", objs, tmp_path / "ds", DatasetConfig(starts=8), progress=False)
    argv = ["scenes", "--dataset", str(tmp_path / "ds"), "--out", str(tmp_path / "sc"), "--num", "1",
            "--objects-per-scene", "2", "--cameras", "2", "--size", "96", "128", "--no-progress"]
    assert main(argv) == 0
    path = tmp_path / "sc" / "scene_0000.npz"
    mtime = path.stat().st_mtime_ns
    assert main(argv) == 0 and path.stat().st_mtime_ns == mtime  # resumed, not rebuilt
    sc = load_scene(path)
    assert sc["depth"].shape == (2, 96, 128) and sc["rgb"].shape == (2, 96, 128, 3)
    assert set(np.unique(sc["instance"])) <= {-1, 0, 1, 2} and (sc["instance"] == 0).any()
    assert sc["meta"]["settled"] and len(sc["object_names"]) == 2
    G = len(sc["grasp_wrist"])
    assert sc["grasp_q"].shape == (G, 4) and sc["grasp_object"].max(initial=0) < 2
    meshes = [trimesh.load(str(m), force="mesh") for m in sc["object_meshes"]]
    cfg = SceneConfig(objects_per_scene=2)
    from warpgrasp.data import load_dataset

    _, shards = load_dataset(tmp_path / "ds")
    for i, name in enumerate(sc["object_names"]):  # kept grasps clear the table and the neighbour; dropped ones hit
        sel = sc["grasp_object"] == i
        _, obstacles = full_clouds(meshes, sc["object_poses"], i, cfg)
        assert not can_planner.collides(obstacles, sc["grasp_wrist"][sel], sc["grasp_q"][sel]).any()
        carried = shards[str(name)].best(64)
        T = tf.pose_to_matrix(sc["object_poses"][i].astype(np.float64))
        wrist = tf.matrix_to_pose(T @ tf.pose_to_matrix(carried.wrist_pose.astype(np.float64)))
        hits = can_planner.collides(obstacles, wrist, carried.joint_positions)
        counts = sc["meta"]["objects"][i]
        assert counts["carried"] == len(carried) and counts["kept"] == int((~hits).sum()) == int(sel.sum())
    # the partial view of an object lies on its true posed surface; planning on it runs end to end
    cam = int(np.argmax([(sc["instance"][c] == 1).sum() for c in range(2)]))
    part, obstacles = view_clouds(sc, cam, 0)
    posed = meshes[0].copy()
    posed.apply_transform(tf.pose_to_matrix(sc["object_poses"][0].astype(np.float64)))
    _, dist, _ = trimesh.proximity.closest_point(posed, part.points)
    assert np.percentile(dist, 95) < 2e-3
    g = can_planner.plan(part, num_starts=4, seed=0, obstacles=obstacles)
    local = to_object_frame(g, sc["object_poses"][0])
    world = tf.pose_to_matrix(sc["object_poses"][0].astype(np.float64))
    back = world @ tf.pose_to_matrix(local.wrist_pose.astype(np.float64))
    np.testing.assert_allclose(tf.matrix_to_pose(back)[:, :3], g.wrist_pose[:, :3], atol=1e-5)
    back = world @ tf.pose_to_matrix(local.extra["pregrasp_pose"].astype(np.float64))  # the pregrasp moves along
    np.testing.assert_allclose(tf.matrix_to_pose(back)[:, :3], g.extra["pregrasp_pose"][:, :3], atol=1e-5)
    m = measure(local, can_planner.hand, meshes[0])
    assert m["starts"] == 4 and 0 <= m["valid"] <= 4 and 0.0 <= m["valid_success_fraction"] <= 1.0


def test_stage_gaps_take_the_nearer_cloud(can_planner):
    """Measure.stage_gaps + nearer_obstacle: per link, the minimum of its gaps to the object and to the obstacles
    (NumPy reference)."""
    from warpgrasp.stages import ObjectData

    can = ObjectCloud.from_file(OBJ / "can.obj", num_points=1024)
    g = can_planner.plan(can, num_starts=3, seed=2)
    floor = ObjectCloud(np.c_[np.random.default_rng(0).uniform(-0.2, 0.2, (4000, 2)), np.full(4000, -0.06)],
                        np.tile([0, 0, 1.0], (4000, 1)))
    pl, d = can_planner, can_planner.device
    od = ObjectData(can, d, pl.config.nn_max_radius, pl.config.nn_exact_radius)
    ob = ObjectData(floor, d, pl.config.nn_max_radius, pl.config.nn_exact_radius)
    stages = pl.stages(3)
    s, m = stages.state, stages.measure
    s.load(g.wrist_pose, g.joint_positions)
    m.gaps(od, s.all_active)
    to_obj = m.link_gap.numpy().copy()
    m.gaps(ob, s.all_active)
    to_floor = m.link_gap.numpy().copy()
    m.stage_gaps(od, ob, s.all_active)
    m.nearer_obstacle(s.all_active)
    np.testing.assert_array_equal(m.link_gap.numpy(), np.minimum(to_obj, to_floor))
    assert (to_floor < to_obj).any() or (to_floor > to_obj).any()  # the two clouds really differ


def test_preshape_step_matches_numpy(can_planner):
    """kernels.approach.preshape_step_kernel on random gaps against a NumPy reference: while no link touches
    the object, each closing joint with a moved link touching an obstacle closes by its step (clipped)."""
    import warp as wp

    from warpgrasp.kernels.approach import preshape_step_kernel

    hand, d, tol = can_planner.hand, "cpu", 0.003
    B, L, J = 64, len(hand.link_names), len(hand.joint_names)
    rng = np.random.default_rng(5)
    obj_gap = rng.choice([0.001, 0.05], size=(B, L), p=[0.1, 0.9]).astype(np.float32)
    obs_gap = rng.choice([0.002, 0.05], size=(B, L), p=[0.3, 0.7]).astype(np.float32)
    lo, hi = hand.joint_lower.astype(np.float32), hand.joint_upper.astype(np.float32)
    q0 = rng.uniform(lo, hi, (B, J)).astype(np.float32)
    step = (0.05 * (hi - lo)).astype(np.float32)
    state = np.ones(B, np.int32)  # CLOSE_TOUCHING
    arr = lambda a, t=float: wp.array(a, dtype=t, device=d)  # noqa: E731
    q, st, curled = arr(q0), arr(state, int), wp.zeros(B, dtype=int, device=d)
    wp.launch(preshape_step_kernel, B, inputs=[hand.link_data(d), arr(obj_gap), arr(obs_gap), arr(lo), arr(hi), tol,
                                              arr(step), wp.ones(B, dtype=int, device=d)], outputs=[q, st, curled],
                                              device=d)
    closes = hand.joint_role == 0
    moves = hand.joint_links.astype(bool)  # (J, L)
    ref = q0.copy()
    free = obj_gap.min(1) > tol
    for b in np.flatnonzero(free):
        for j in np.flatnonzero(closes):
            if obs_gap[b, moves[j]].min(initial=np.inf) <= tol:
                ref[b, j] = np.clip(q0[b, j] + hand.closing_sign[j] * step[j], lo[j], hi[j])
    np.testing.assert_allclose(q.numpy(), ref, atol=1e-7)
    moved = (np.abs(ref - q0) > 0).any(1)
    np.testing.assert_array_equal(curled.numpy(), moved.astype(np.int32))
    np.testing.assert_array_equal(st.numpy(), np.where(moved, 0, 1))  # curled hands approach again
    assert moved.any() and (~moved & free).any() and (~free).any()  # every branch exercised


def test_reopen_sweep_matches_numpy(can_planner):
    """kernels.approach.reopen_sweep_kernel, one round on random gaps, against a NumPy reference: a closing joint
    not yet blocked whose moved links came nearer to an obstacle than the clearance and than at the start is
    blocked and set back to its last clear share; the others record the current share and try the next."""
    import warp as wp

    from warpgrasp.kernels.approach import reopen_sweep_kernel

    hand, d, clear = can_planner.hand, "cpu", 0.01
    B, L, J = 64, len(hand.link_names), len(hand.joint_names)
    rng = np.random.default_rng(7)
    gap = rng.choice([0.002, 0.006, 0.05], size=(B, L), p=[0.15, 0.15, 0.7]).astype(np.float32)
    start = rng.choice([0.004, 0.05], size=(B, L), p=[0.3, 0.7]).astype(np.float32)
    lo, hi = hand.joint_lower.astype(np.float32), hand.joint_upper.astype(np.float32)
    q_desc = rng.uniform(lo, hi, (B, J)).astype(np.float32)
    q_to = rng.uniform(lo, hi, (B, J)).astype(np.float32)
    blocked0 = (rng.random((B, J)) < 0.2).astype(np.int32)
    opening0 = rng.choice([0.0, 0.25], size=(B, J)).astype(np.float32)
    now, nxt = 0.5, 0.625
    q0 = (q_desc + now * (q_to - q_desc)).astype(np.float32)
    arr = lambda a, t=float: wp.array(a, dtype=t, device=d)  # noqa: E731
    blocked, opening, q = arr(blocked0, int), arr(opening0), arr(q0)
    wp.launch(reopen_sweep_kernel, B, inputs=[hand.link_data(d), arr(gap), arr(start), arr(q_desc), arr(q_to), clear,
                                              now, nxt, wp.ones(B, dtype=int, device=d)],
              outputs=[blocked, opening, q], device=d)
    closes, moves = hand.joint_role == 0, hand.joint_links.astype(bool)
    rb, ro, rq = blocked0.copy(), opening0.copy(), q0.copy()
    for b in range(B):
        for j in np.flatnonzero(closes):
            if blocked0[b, j]:
                continue
            g, g0 = gap[b, moves[j]].min(initial=1e6), start[b, moves[j]].min(initial=1e6)
            if g < min(clear, g0):
                rb[b, j], t = 1, opening0[b, j]
            else:
                ro[b, j], t = now, nxt
            rq[b, j] = q_desc[b, j] + t * (q_to[b, j] - q_desc[b, j])
    np.testing.assert_array_equal(blocked.numpy(), rb)
    np.testing.assert_array_equal(opening.numpy(), ro)
    np.testing.assert_allclose(q.numpy(), rq, atol=1e-6)
    newly = (rb != blocked0)
    assert newly.any() and ((ro != opening0) & ~newly).any() and blocked0[:, closes].any()  # every branch


def test_reopen_among_obstacles_keeps_the_fingers_out_of_them(can_planner):
    """Among obstacles the approach reopens each finger only as far as they allow (``Approach._reopen_clear``):
    planned can grasps get a floor just under their lowest link; opening every finger fully would put a link
    into it, the sweep keeps every link above it while the fingers that stay clear open all the way."""
    from warpgrasp.hand.setup import ROLE_CLOSE
    from warpgrasp.stages import ObjectData

    can = ObjectCloud.from_file(OBJ / "can.obj", num_points=1024)
    pl, d = can_planner, can_planner.device
    hand = pl.hand
    g = pl.plan(can, num_starts=8, seed=3)
    g = g.subset(g.valid)
    assert len(g) >= 3
    od = ObjectData(can, d, pl.config.nn_max_radius, pl.config.nn_exact_radius)
    stages = pl.stages(len(g))
    s, m, ap = stages.state, stages.measure, stages.approach
    closes = hand.joint_role == ROLE_CLOSE
    q_open = g.joint_positions.copy()
    q_open[:, closes] = ap.open_q[closes]

    def lowest(q):  # (G,) lowest hand sample [m] in the object frame
        s.load(g.wrist_pose, q)
        m.match(od, s.all_active, contacts=False)
        return m.points.numpy()[:, :, 2].min(1)

    low, low_open = lowest(g.joint_positions), lowest(q_open)
    k = int(np.argmax(low - low_open))  # the grasp whose reopening reaches farthest down
    assert low[k] - low_open[k] > 0.01
    z = low[k] - 0.004
    grid = np.arange(-0.3, 0.3, 0.004)
    a, b = np.meshgrid(grid, grid)
    floor = ObjectCloud(np.c_[a.ravel(), b.ravel(), np.full(a.size, z)], np.tile([0, 0, 1.0], (a.size, 1)))
    ob = ObjectData(floor, d, pl.config.nn_max_radius, pl.config.nn_exact_radius)
    s.load(g.wrist_pose, g.joint_positions)
    ap._reopen_clear(ob)
    q = s.q.numpy().copy()
    m.gaps(ob, s.all_active)
    gap = m.link_gap.numpy()
    assert gap[k].min() > 0.0  # nothing in the floor, where opening fully would be
    assert lowest(q_open)[k] < z
    desc = g.joint_positions
    kept = np.abs(q[k] - q_open[k]) > 1e-6
    assert kept[closes].any() and (~kept[closes]).any()  # one finger held back, another fully open
    between = (q - desc) * (q_open - desc) >= -1e-7  # every joint between its descent value and open
    assert between.all()


def test_pregrasp_among_obstacles_keeps_the_fingers_out_of_them(can_planner):
    """Among obstacles the pregrasp's fingers open only as far as they allow (``HoldStage.pregrasp`` with
    ``obstacles``): a floor just under a planned can grasp's backed-off hand, above where its pregrasp's opening
    fingers reach, stays clear, and every joint ends between its grasp value and the free pregrasp's."""
    import warp as wp

    from warpgrasp.stages import ObjectData

    can = ObjectCloud.from_file(OBJ / "can.obj", num_points=1024)
    pl, d = can_planner, can_planner.device
    g = pl.plan(can, num_starts=8, seed=3)
    g = g.subset(g.valid)
    od = ObjectData(can, d, pl.config.nn_max_radius, pl.config.nn_exact_radius)
    stages = pl.stages(len(g))
    s, m = stages.state, stages.measure
    pre_pose, pre_q = g.extra["pregrasp_pose"], g.extra["pregrasp_joints"]

    def lowest(wrist, q):  # (G,) lowest hand sample [m] in the object frame
        s.load(wrist, q)
        m.match(od, s.all_active, contacts=False)
        return m.points.numpy()[:, :, 2].min(1)

    reach = lowest(pre_pose, g.joint_positions) - lowest(pre_pose, pre_q)  # how far the opening reaches down
    k = int(np.argmax(reach))
    assert reach[k] > 0.005
    z = lowest(pre_pose, g.joint_positions)[k] - 0.002
    grid = np.arange(-0.3, 0.3, 0.004)
    a, b = np.meshgrid(grid, grid)
    floor = ObjectCloud(np.c_[a.ravel(), b.ravel(), np.full(a.size, z)], np.tile([0, 0, 1.0], (a.size, 1)))
    ob = ObjectData(floor, d, pl.config.nn_max_radius, pl.config.nn_exact_radius)
    active = wp.ones(len(g), dtype=int, device=d)
    s.load(g.wrist_pose, g.joint_positions)
    free_pose, free_q = stages.hold.pregrasp(od, active)
    np.testing.assert_allclose(free_q, pre_q, atol=1e-6)  # the planner's own pregrasp, without obstacles
    s.load(g.wrist_pose, g.joint_positions)
    kept_pose, kept_q = stages.hold.pregrasp(od, active, obstacles=ob)
    np.testing.assert_allclose(kept_pose, free_pose, atol=1e-6)  # the wrist backs off as before
    assert lowest(free_pose, free_q)[k] < z < lowest(kept_pose, kept_q)[k]
    grasp = g.joint_positions
    assert ((kept_q - grasp) * (free_q - grasp) >= -1e-7).all()  # every joint between the grasp and the pregrasp
    assert np.abs(kept_q - free_q).max() > 1e-3


def test_bad_camera_and_scene_input_is_named():
    from warpgrasp.data import DatasetConfig, SceneConfig, view_clouds

    box = trimesh.creation.box(extents=(0.1, 0.1, 0.1))
    K, T = pinhole_intrinsics(8, 8, 50.0), look_at([0, 0, 1.0], [0, 0, 0])
    with pytest.raises(ValueError, match="bad camera"):
        pinhole_intrinsics(0, 8, 50.0)
    with pytest.raises(ValueError, match="bad camera"):
        pinhole_intrinsics(8, 8, 180.0)
    with pytest.raises(ValueError, match="instance ids must be >= 0"):
        render_rgbd([box], [-1], K, T, (8, 8))
    with pytest.raises(ValueError, match="need 3 instance colours"):
        render_rgbd([box], [2], K, T, (8, 8), colors=[[1, 0, 0]])
    with pytest.raises(ValueError, match="2 intrinsics for 3 cameras"):
        render_rgbd([box], [0], np.stack([K, K]), np.stack([T, T, T]), (8, 8))
    with pytest.raises(ValueError, match="starts must be >= 1"):
        DatasetConfig(starts=0)
    with pytest.raises(ValueError, match="objects_per_scene must be >= 1"):
        SceneConfig(objects_per_scene=0)
    scene = {"depth": np.ones((1, 8, 8), np.float32), "instance": np.zeros((1, 8, 8), np.int16),
             "intrinsics": K[None], "extrinsics": T[None]}
    with pytest.raises(ValueError, match="not visible from cameras"):
        view_clouds(scene, 0, 3)


def test_starts_come_from_free_approaches(can_planner):
    """A table under the can and a wall beside it. With ``free_approach`` and one candidate per start, every
    start point's approach corridor is free of them (by ``warpgrasp.freespace``, column ``start_free``); with
    the default candidates the starts whose open hand clears them at some roll come first, so fewer start
    hypotheses are dropped; without it farthest-point sampling over the whole can aims some starts through the
    table or the wall, and no more grasps are valid."""
    from warpgrasp import Planner, PlannerConfig
    from warpgrasp.freespace import free_approaches

    can = ObjectCloud.from_file(OBJ / "can.obj", num_points=2048)
    lo, hi = can.points.min(0), can.points.max(0)
    g = np.arange(-0.25, 0.25, 0.005)
    a, b = np.meshgrid(g, g)
    table = np.stack([a.ravel(), b.ravel(), np.full(a.size, lo[2] - 0.002)], 1)
    wall = np.stack([np.full(a.size, hi[0] + 0.03), a.ravel(), lo[2] + 0.25 + b.ravel()], 1)
    normals = np.concatenate([np.tile([0, 0, 1.0], (a.size, 1)), np.tile([-1.0, 0, 0], (a.size, 1))])
    obstacles = ObjectCloud(np.concatenate([table, wall]), normals)
    hand, cfg = can_planner.hand, can_planner.config
    reach = hand.d_gripper + cfg.free_approach_beyond

    def corridor_free(grasps):
        nearest = np.argmin(np.linalg.norm(can.points[None] - grasps.start_point[:, None], axis=2), axis=1)
        return free_approaches(grasps.start_point, can.normals[nearest], obstacles.points, reach=reach,
                               radius=cfg.free_approach_radius, obstacle_normals=obstacles.normals)

    one = Planner(hand, PlannerConfig(device="cpu", free_approach_candidates=1)).plan(can, 6, seed=0,
                                                                                      obstacles=obstacles)
    assert one.extra["start_free"].all() and corridor_free(one).all()
    on = can_planner.plan(can, num_starts=6, seed=0, obstacles=obstacles)
    assert on.extra["start_free"].any() and corridor_free(on)[on.extra["start_free"]].all()
    assert on.extra["start_dropped"].sum() <= one.extra["start_dropped"].sum()
    assert not can_planner.collides(obstacles, on.wrist_pose[on.valid], on.joint_positions[on.valid]).any()
    blind = Planner(hand, PlannerConfig(device="cpu", free_approach=False)).plan(can, 6, seed=0, obstacles=obstacles)
    assert not blind.extra["start_free"].all()
    assert on.num_valid >= blind.num_valid


def test_to_object_frame_moves_the_pregrasp_with_the_wrist():
    """The pregrasp pose is a pose of the same frame as the wrist: it moves with it (the validator needs the two
    to share an orientation), and the scene-frame grasps are left as they were."""
    from warpgrasp.data import to_object_frame
    from warpgrasp.grasps import GraspSet

    rng = np.random.default_rng(0)
    q = rng.normal(size=(3, 4))
    wrist = np.concatenate([rng.normal(size=(3, 3)) * 0.1, q / np.linalg.norm(q, axis=1, keepdims=True)], 1)
    pre = wrist.copy()
    pre[:, :3] -= 0.01 * tf.quat_to_matrix(wrist[:, 3:])[:, :, 2]  # backed off along the wrist's z
    g = GraspSet(wrist.astype(np.float32), ["j"], np.zeros((3, 1)), np.zeros(3), [True] * 3, np.zeros((3, 3)))
    g.extra["pregrasp_pose"] = pre.astype(np.float32)
    obj = np.array([0.2, -0.1, 0.03, 0.0, 0.0, np.sin(0.6), np.cos(0.6)])
    local = to_object_frame(g, obj)
    T = tf.pose_to_matrix(obj)
    np.testing.assert_allclose(T @ tf.pose_to_matrix(local.extra["pregrasp_pose"].astype(np.float64)),
                               tf.pose_to_matrix(pre), atol=1e-5)
    rel = np.linalg.inv(tf.pose_to_matrix(local.wrist_pose.astype(np.float64))) @ tf.pose_to_matrix(
        local.extra["pregrasp_pose"].astype(np.float64))
    np.testing.assert_allclose(rel[:, :3, :3], np.broadcast_to(np.eye(3), (3, 3, 3)), atol=1e-5)  # same orientation
    np.testing.assert_allclose(g.extra["pregrasp_pose"], pre, atol=1e-6)  # the input is unchanged
