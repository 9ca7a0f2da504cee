"""Validation in a scene (warpgrasp.sim.surroundings): the object on a table among static neighbours, the hand
closing on it, lifting it off the table, and failing when it hits the table or a neighbour.

The designed Barrett grasp of ``test_validation`` (palm under a 10 x 6 x 5 cm box, fingers on its +-y faces)
with the box lying on its +x face on a table (up = -x of the object frame), so the hand stays clear of the
table; variants put the table through the palm or a neighbour where the fingers close. C MuJoCo, short
phases (one or two grasps per model).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from test_validation import BARRETT, BOX_EXTENTS, _design_box_grasp, _stand_in

from warpgrasp import transforms as tf
from warpgrasp.grasps import GraspSet
from warpgrasp.sim import ValidationConfig, ValidationScene, Validator, validate
from warpgrasp.sim.surroundings import collision_verdicts
from warpgrasp.sim.worlds import make_timeline

SHORT = dict(close_duration=0.2, settle_duration=0.1, lift_distance=0.1, lift_duration=0.3, hold_duration=0.2,
             shake_duration=0.0)
UP = np.array([-1.0, 0.0, 0.0])  # the box lies on its +x face
# a 10 x 4 x 5 cm box 2 mm beside the +y face, where fingers close
_NEIGHBOUR = (trimesh.creation.box((0.10, 0.04, 0.05)), np.array([0.0, BOX_EXTENTS[1] / 2 + 0.022, 0.0, 0, 0, 0, 1.0]))

pytestmark = pytest.mark.skipif(not BARRETT.is_file(), reason=f"bundled Barrett URDF missing: {BARRETT}")


def _table_under(up: np.ndarray, top: float) -> np.ndarray:
    """(7,) table-top pose in the object frame: normal ``up``, top face at signed height ``top`` along it."""
    T = np.eye(4)
    T[:3, :3] = tf.rotation_between(np.array([0.0, 0.0, 1.0]), up)
    T[:3, 3] = up * top
    return tf.matrix_to_pose(T)


@pytest.fixture(scope="module")
def designed():
    hand = _stand_in(BARRETT)
    center_z, q = _design_box_grasp(BARRETT)
    pose = np.array([[0.0, 0.0, -center_z, 0.0, 0.0, 0.0, 1.0]], np.float32)
    grasp = GraspSet(pose, hand.joint_names, q[None], np.zeros(1), [True], np.zeros((1, 3)), meta={"hand": "barrett"})
    return hand, trimesh.creation.box(BOX_EXTENTS), grasp, center_z


@pytest.fixture(scope="module")
def on_table(designed):
    hand, box, grasp, _ = designed
    scene = ValidationScene(table_pose=_table_under(UP, -BOX_EXTENTS[0] / 2))
    validator = Validator(hand, box, ValidationConfig(**SHORT), device="cpu", scene=scene)
    return validator, validator.run(grasp)


def test_grasp_on_the_table_holds_and_lifts_it_off(on_table):
    validator, r = on_table
    assert r.phase_names == ["close", "lift", "hold", "shake"]  # the shake is 2 steps long here
    assert r.success[0], (r.failed_phase, r.phase_translation, r.obstacle_force, r.obstacle_depth)
    assert r.obstacle_force[0] <= 1.0 and r.obstacle_depth[0] <= 0.01
    # the object left the table: 10 cm up (along -x of the object frame = the hand's -x here, wrist unturned)
    obj = validator._sim.states[0].body_q.numpy()[validator._layout.obj_body]
    assert obj[0] < -0.09, obj
    assert r.meta["scene"]["table"] and r.meta["scene"]["obstacles"] == 0
    # on the table, gravity acts from the start and no support spring holds the object
    tl = validator.timeline
    assert tl.seg_force[0] == 0 and (tl.seg_support == 0).all()


def test_obstacles_stand_at_their_object_frame_pose_in_the_hand_frame(designed, on_table):
    """The table box's transform in the simulated (hand) frame is the inverse wrist pose times its object-frame
    pose, in Newton's model and in the C MuJoCo model the solver steps."""
    _, _, grasp, _ = designed
    validator, _ = on_table
    mon = validator._sim.monitor
    lay = validator._layout.surroundings
    want = np.linalg.inv(tf.pose_to_matrix(grasp.wrist_pose[0].astype(np.float64))) @ lay.poses[0]
    got = tf.pose_to_matrix(validator._sim.model.shape_transform.numpy()[lay.shapes[0]].astype(np.float64))
    np.testing.assert_allclose(got, want, atol=1e-5)
    mj = validator._sim.solver.mj_model
    np.testing.assert_allclose(mj.geom_pos[mon.geoms[0]], want[:3, 3], atol=1e-5)
    assert mon.role[mon.geoms[0]] == 2 and (mon.role == 1).sum() >= 10  # the hand's geoms


def test_hand_through_the_table_fails_in_phase_collision(designed):
    """A table whose top lies 2 cm below the object: the palm under the object sinks into it."""
    hand, box, grasp, _ = designed
    scene = ValidationScene(table_pose=_table_under(np.array([0.0, 0.0, 1.0]), -BOX_EXTENTS[2] / 2 - 0.02))
    out = validate(grasp, hand, box, ValidationConfig(**SHORT), device="cpu", scene=scene)
    assert out.extra["sim_failed_phase"].tolist() == ["collision"], out.extra["sim_failed_phase"]
    assert not out.extra["sim_success"][0]
    assert out.extra["sim_obstacle_force"][0] > 1.0 or out.extra["sim_obstacle_depth"][0] > 0.01


def test_neighbour_where_the_fingers_close_fails(designed):
    """A static neighbour box against the +y face, where fingers close: the hand presses on it. A second grasp
    1 m away touches nothing: the object stays on the table as the hand rises (phase lift)."""
    hand, box, grasp, _ = designed
    pair = grasp.subset([0, 0])
    pair.wrist_pose[1, 2] -= 1.0  # the second hand 1 m away
    scene = ValidationScene(table_pose=_table_under(UP, -BOX_EXTENTS[0] / 2), obstacles=(_NEIGHBOUR,))
    r = Validator(hand, box, ValidationConfig(**SHORT), device="cpu", scene=scene).run(pair)
    assert r.failed_phase.tolist() == ["collision", "lift"], (r.failed_phase, r.obstacle_force, r.obstacle_depth)
    assert r.obstacle_force[0] > 1.0 or r.obstacle_depth[0] > 0.01
    assert r.obstacle_force[1] == 0.0


def test_alone_keeps_the_gravity_direction(designed):
    """``ValidationScene.alone()``: the same pose against gravity, no table (the support spring while closing)."""
    hand, box, grasp, _ = designed
    alone = ValidationScene(table_pose=_table_under(UP, -0.05)).alone()
    assert not alone.has_obstacles and np.allclose(alone.up, UP)
    v = Validator(hand, box, ValidationConfig(**SHORT), device="cpu", scene=alone)
    r = v.run(grasp)
    assert r.success[0] and r.obstacle_force is None and "sim_obstacle_force" not in r.apply_to(grasp).extra
    assert v.timeline.seg_force[0] == -1 and v.timeline.seg_support[0, 0] == 1.0


def test_collision_verdicts_order_the_hit_and_the_checks():
    ok = np.array([[True, True], [True, False], [True, False], [False, True], [True, True]])
    first = np.array([-1, 50, 150, 120, 10])
    # checks end at steps 100 (close) and 200 (lift)
    np.testing.assert_array_equal(collision_verdicts(first, ok, [100, 200]), [0, 2, 2, 1, 2])
    assert collision_verdicts(np.zeros(0), np.zeros((0, 2), bool), [100, 200]).shape == (0,)


def test_from_scene_maps_the_table_and_neighbours_into_the_object_frame():
    a = trimesh.creation.box((0.05, 0.05, 0.05))
    b = trimesh.creation.box((0.04, 0.04, 0.08))
    T = np.eye(4)
    T[:3, :3] = R = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # object 0 lies on its side
    T[:3, 3] = (0.1, 0.0, 0.025)
    p0 = tf.matrix_to_pose(T)
    p1 = np.array([-0.1, 0.05, 0.04, 0.0, 0.0, 0.0, 1.0])
    scene = {"object_poses": np.stack([p0, p1]).astype(np.float32), "meshes": [a, b], "table_height": 0.0}
    vs = ValidationScene.from_scene(scene, 0, max_contact_force=2.0)
    np.testing.assert_allclose(vs.up, R.T @ [0, 0, 1], atol=1e-6)  # scene +z in the object's frame
    T0 = tf.pose_to_matrix(p0)
    top = T0 @ tf.pose_to_matrix(vs.table_pose)  # the table-top frame back in the scene: z = 0, normal +z
    np.testing.assert_allclose(top[:3, 3], [0, 0, 0], atol=1e-6)
    np.testing.assert_allclose(top[:3, 2], [0, 0, 1], atol=1e-6)
    (mesh, pose), = vs.obstacles
    assert mesh is b and vs.max_contact_force == 2.0
    np.testing.assert_allclose(T0 @ tf.pose_to_matrix(pose), tf.pose_to_matrix(p1), atol=1e-6)
    bare = ValidationScene.from_scene(scene, 1, table=False, neighbours=False)
    assert not bare.has_obstacles and np.allclose(bare.up, [0, 0, 1])
    with pytest.raises(ValueError, match="object_index 2 out of range"):
        ValidationScene.from_scene(scene, 2)


def test_bad_scene_input_is_named(designed):
    hand, box, _, _ = designed
    with pytest.raises(ValueError, match="needs `up`"):
        ValidationScene()
    with pytest.raises(ValueError, match="up must be a finite non-zero"):
        ValidationScene(up=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="up must be the table normal"):
        ValidationScene(up=[1.0, 0.0, 0.0], table_pose=[0, 0, 0, 0, 0, 0, 1])
    with pytest.raises(ValueError, match="table_pose must be a finite"):
        ValidationScene(table_pose=[0, 0, 0])
    with pytest.raises(ValueError, match=r"obstacles\[0\] must be a \(mesh, pose\) pair"):
        ValidationScene(up=[0, 0, 1], obstacles=(box,))
    with pytest.raises(ValueError, match="max_contact_force"):
        ValidationScene(up=[0, 0, 1], max_contact_force=0.0)
    with pytest.raises(ValueError, match="table_half_size"):
        ValidationScene(up=[0, 0, 1], table_half_size=(0.4, -1.0))
    scene = ValidationScene(table_pose=[0, 0, -0.03, 0, 0, 0, 1])
    with pytest.raises(ValueError, match="protocol 'paper' only"):
        Validator(hand, box, ValidationConfig(protocol="six-direction"), device="cpu", scene=scene)
    with pytest.raises(ValueError, match="protocol 'paper' only"):
        make_timeline(ValidationConfig(protocol="dexgraspbench"), on_table=True)
    with pytest.raises(ValueError, match="ValidationScene or None"):
        Validator(hand, box, device="cpu", scene={"up": [0, 0, 1]})


@pytest.mark.slow
def test_scene_validation_on_mujoco_warp(designed):
    """MuJoCo Warp, all worlds in one model (the CUDA path; on the CPU device without CUDA): per-world obstacle
    poses and the contact kernel. The designed grasp against a neighbour fails in phase collision; in the other
    world the hand is 1 m away, so nothing touches it and the object stays on the table (phase lift). About a
    minute on a 2-core CPU with a cold kernel cache, under 10 s warm."""
    import warp as wp

    hand, box, grasp, _ = designed
    pair = grasp.subset([0, 0])
    pair.wrist_pose[1, 2] -= 1.0  # the second hand 1 m away
    scene = ValidationScene(table_pose=_table_under(UP, -BOX_EXTENTS[0] / 2), obstacles=(_NEIGHBOUR,))
    cfg = ValidationConfig(backend="mujoco-warp", **SHORT)
    device = "cuda:0" if wp.is_cuda_available() else "cpu"
    r = Validator(hand, box, cfg, device=device, scene=scene).run(pair)
    assert r.meta["worlds_per_model"] == 2
    assert r.failed_phase.tolist() == ["collision", "lift"], (r.failed_phase, r.obstacle_force, r.obstacle_depth)
    assert r.obstacle_force[1] == 0.0 and r.obstacle_depth[1] <= 0.0
