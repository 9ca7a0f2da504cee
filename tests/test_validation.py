"""Tests of warpgrasp.sim on the CPU (C MuJoCo backend, a few worlds, shortened phases).

The designed grasp: the bundled Barrett hand, palm up, under a 10 x 6 x 5 cm box 2 mm above the palm, the three fingers
closed to where they first touch the box (found here by forward kinematics with
yourdfpy, independently of Newton). Variants: the same grasp with the hand 5 cm further away, and the hand
1 m away (the object has no hand). Durations are shortened (``FAST``); a full-length run is marked slow.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import trimesh
import warp as wp

from warpgrasp.grasps import GraspSet
from warpgrasp.kernels.validation import support_wrench
from warpgrasp.sim import ValidationConfig, Validator, sim_success_fraction, validate

ASSETS = Path(__file__).resolve().parents[1] / "assets"
BARRETT = ASSETS / "hands" / "barrett" / "barrett.urdf"
BOX_EXTENTS = (0.10, 0.06, 0.05)  # x (along the finger rows), y (between the finger sides), z (off the palm) [m]
FLEXION = ("bh_j12_joint", "bh_j22_joint", "bh_j32_joint")
FAST = dict(close_duration=0.3, settle_duration=0.1, lift_distance=0.1, lift_duration=0.4, hold_duration=0.5,
            shake_duration=0.3, force_duration=0.4)

pytestmark = pytest.mark.skipif(not BARRETT.is_file(), reason=f"bundled Barrett URDF missing: {BARRETT}")


@dataclasses.dataclass
class StandInHand:
    """The hand attributes the Validator uses, read from a URDF with yourdfpy."""

    name: str
    urdf_path: Path
    joint_names: list
    joint_lower: np.ndarray
    joint_upper: np.ndarray
    open_q: np.ndarray


def _stand_in(path: Path) -> StandInHand:
    import yourdfpy

    u = yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=False)
    names = list(u.actuated_joint_names)
    lo = np.array([u.joint_map[n].limit.lower for n in names], np.float32)
    hi = np.array([u.joint_map[n].limit.upper for n in names], np.float32)
    return StandInHand("barrett", path, names, lo, hi, np.clip(np.zeros_like(lo), lo, hi))


def _box_sdf(p: np.ndarray, half: np.ndarray) -> np.ndarray:
    d = np.abs(p) - half
    return np.linalg.norm(np.maximum(d, 0.0), axis=1) + np.minimum(d.max(axis=1), 0.0)


def _design_box_grasp(path: Path):
    """Wrist height and per-finger contact flexion for the box, by forward kinematics of the collision geometry."""
    import yourdfpy

    u = yourdfpy.URDF.load(str(path), build_collision_scene_graph=True, load_collision_meshes=True)
    names, scene = u.actuated_joint_names, u.collision_scene

    def points(cfg, links=None):
        u.update_cfg(cfg)
        out = []
        for node in scene.graph.nodes_geometry:
            T, geom = scene.graph[node]
            link = scene.graph.transforms.parents[node]
            if links is None or link in links:
                m = scene.geometry[geom]
                out.append(trimesh.transform_points(np.vstack([m.vertices, m.triangles_center]), T))
        return np.concatenate(out)

    finger_links = {n: set() for n in FLEXION}
    for n in FLEXION:  # the flexion joint's child and everything below it
        stack = [u.joint_map[n].child]
        while stack:
            link = stack.pop()
            finger_links[n].add(link)
            stack += [j.child for j in u.robot.joints if j.parent == link]
    zero = np.zeros(len(names))
    fingers = set().union(*finger_links.values())
    palm_links = {l.name for l in u.robot.links} - fingers
    half = np.array(BOX_EXTENTS) / 2
    palm = points(zero, palm_links)
    under = palm[(np.abs(palm[:, 0]) < half[0]) & (np.abs(palm[:, 1]) < half[1])]  # palm geometry below the box
    center_z = under[:, 2].max() + 0.002 + half[2]  # box 2 mm above the palm
    q = zero.copy()
    for n in FLEXION:
        for value in np.arange(0.0, 2.44, 0.005):
            cfg = zero.copy()
            cfg[names.index(n)] = value
            if _box_sdf(points(cfg, finger_links[n]) - [0, 0, center_z], half).min() <= 0.0:
                q[names.index(n)] = value
                break
        else:
            raise AssertionError(f"finger {n} never reaches the box")
    return center_z, q.astype(np.float32)


@pytest.fixture(scope="module")
def designed():
    """Hand, box and grasps: [good, 5 cm away, 1 m away (no hand), good but marked invalid]."""
    hand = _stand_in(BARRETT)
    center_z, q = _design_box_grasp(BARRETT)
    box = trimesh.creation.box(BOX_EXTENTS)
    z = np.array([-center_z, -center_z - 0.05, -center_z - 1.0, -center_z])
    pose = np.zeros((4, 7), np.float32)
    pose[:, 2], pose[:, 6] = z, 1.0
    grasps = GraspSet(pose, hand.joint_names, np.tile(q, (4, 1)), np.zeros(4), [True, True, True, False],
                      np.zeros((4, 3)), meta={"hand": "barrett"})
    return hand, box, grasps


@pytest.fixture(scope="module")
def paper(designed):
    hand, box, grasps = designed
    validator = Validator(hand, box, ValidationConfig(**FAST), device="cpu")
    return validator, validator.run(grasps)


def test_designed_grasp_holds_under_paper_protocol(paper):
    _, r = paper
    assert r.phase_names == ["close", "lift", "hold", "shake"]
    assert r.success[0], (r.failed_phase[0], r.phase_translation[0], r.phase_rotation[0])
    assert r.translation[0] < 0.02 and r.rotation[0] < 15.0


def test_hand_moved_away_fails(paper):
    _, r = paper
    assert not r.success[1] and r.failed_phase[1] != ""
    assert r.translation[1] > 0.02 or r.rotation[1] > 15.0


def test_object_without_hand_falls(paper):
    _, r = paper
    assert not r.success[2] and r.failed_phase[2] == "lift"
    assert r.phase_translation[2, 0] < 1e-3, "the support let the weightless object drift while closing"
    # it falls under gravity while the hand rises: far more than the 2 cm tolerance after 0.4 s
    assert r.phase_translation[2, 1] > 0.3
    assert r.phase_translation[2, 0] < 1e-3  # and did not move while weightless during the close


def test_invalid_grasps_are_not_simulated(designed, paper):
    _, _, grasps = designed
    _, r = paper
    assert r.simulated.tolist() == [True, True, True, False]
    assert not r.success[3] and r.failed_phase[3] == "not_simulated" and np.isnan(r.translation[3])


def test_world_isolation_shuffle(designed, paper):
    _, _, grasps = designed
    validator, r = paper
    perm = np.array([2, 0, 3, 1])
    shuffled = validator.run(grasps.subset(perm))
    np.testing.assert_array_equal(shuffled.success, r.success[perm])
    np.testing.assert_array_equal(shuffled.failed_phase, r.failed_phase[perm])
    np.testing.assert_allclose(shuffled.phase_translation, r.phase_translation[perm], atol=1e-5)


def test_mimic_joints_move_coupled(designed, paper):
    hand, _, grasps = designed
    validator, r = paper
    lay = validator._layout
    names = r.hand_coord_names
    followers = [i for i in range(len(names)) if lay.hand_driven[i] == 0]
    assert {names[i] for i in followers} == {"bh_j13_joint", "bh_j23_joint", "bh_j33_joint", "bh_j21_joint"}
    q = r.final_hand_q[0]
    for i in followers:
        leader = names.index(hand.joint_names[lay.actuated_index[i]])
        offset, mult = lay.mimic_coeffs[i]
        assert mult == pytest.approx(0.3442622950819672 if names[i] != "bh_j21_joint" else 1.0, rel=1e-6)
        assert q[i] == pytest.approx(offset + mult * q[leader], abs=0.02), names[i]
    assert min(q[names.index(n)] for n in ("bh_j13_joint", "bh_j23_joint", "bh_j33_joint")) > 0.3  # they closed


def test_six_direction_protocol(designed):
    hand, box, grasps = designed
    cfg = ValidationConfig(protocol="six-direction", **FAST)
    r = Validator(hand, box, cfg, device="cpu").run(grasps.subset([0, 1, 2]))
    assert r.phase_names == ["close", "force"]
    assert r.success[0], (r.failed_phase[0], r.phase_translation[0], r.phase_rotation[0])
    assert r.translation[0] < 0.05 and r.rotation[0] < 15.0
    # no hand: the first direction (-x) pushes the object away
    assert not r.success[2] and r.failed_phase[2] == "-x" and r.translation[2] > 0.5
    # 5 cm away, the closing fingers drag the weightless object toward the palm: it moves far more than the
    # designed grasp's object (whether it then holds within 5 cm depends on the closing dynamics)
    assert r.phase_translation[1, 0] > r.phase_translation[0, 0] + 0.01


def test_validate_writes_graspset_columns(designed, tmp_path):
    hand, box, grasps = designed
    g = grasps.subset([3])  # invalid: nothing is simulated, so this runs no physics
    out = validate(g, hand, box, ValidationConfig(**FAST), device="cpu")
    assert out.extra["sim_success"].dtype == bool and out.extra["sim_success"].tolist() == [False]
    assert out.meta["validation"]["protocol"] == "paper"
    loaded = GraspSet.load(out.save(tmp_path / "val.npz"))
    assert loaded.extra["sim_failed_phase"].tolist() == ["not_simulated"]
    assert loaded.meta["validation"]["config"]["mu"] == 0.5
    assert sim_success_fraction(loaded) == 0.0


def test_cli_validate(designed, tmp_path, capsys):
    from warpgrasp.sim.cli import main

    _, box, grasps = designed
    src = grasps.subset([3]).save(tmp_path / "grasps.npz")  # one invalid grasp: the CLI path without physics
    box.export(tmp_path / "box.obj")
    rc = main(["validate", str(src), "--hand", str(BARRETT), "--object", str(tmp_path / "box.obj"), "--device", "cpu",
               "--out", str(tmp_path / "out.npz"), "--set", "dt=0.004", "--set", "object_collision=convex_hull"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "success rate" in out and "grasps simulated per second" in out
    loaded = GraspSet.load(tmp_path / "out.npz")
    assert loaded.extra["sim_success"].tolist() == [False] and loaded.meta["validation"]["protocol"] == "paper"
    assert loaded.meta["validation"]["config"]["dt"] == 0.004
    assert loaded.meta["validation"]["config"]["object_collision"] == "convex_hull"
    capsys.readouterr()
    assert main(["validate", str(src), "--hand", str(BARRETT), "--object", str(tmp_path / "box.obj"),
                 "--out", str(tmp_path / "o2.npz"), "--set", "no_such_field=1"]) == 2
    assert "no_such_field" in capsys.readouterr().err


def test_config_rejects_bad_values():
    with pytest.raises(ValueError, match="dt"):
        ValidationConfig(dt=0.0)
    with pytest.raises(ValueError):
        ValidationConfig(protocol="shake-it")
    with pytest.raises(ValueError, match="object_mass"):
        ValidationConfig(object_mass=-1.0)
    for bad in (dict(joint_effort=0.0), dict(object_collision="sdf"), dict(coacd_threshold=0.0),
                dict(object_hull_vertices=3), dict(hand_hull_vertices=3), dict(hand_hull_vertices=64.0),
                dict(support_frequency=-1.0), dict(close_max_translation=0.0),
                dict(wrist_armature_ratio=-1.0), dict(squeeze_gain=-0.1)):
        with pytest.raises(ValueError, match=next(iter(bad))):
            ValidationConfig(**bad)


def test_validator_rejects_unknown_squeeze_joint(designed):
    hand, box, _ = designed
    with pytest.raises(ValueError, match="squeeze_joints"):
        Validator(hand, box, ValidationConfig(squeeze_joints=("no_such_joint",)), device="cpu")


def test_targets_open_and_squeeze(designed):
    hand, box, _ = designed
    v = Validator(hand, box, ValidationConfig(pregrasp_open=0.1, squeeze=0.2), device="cpu")
    q = np.zeros((1, len(hand.joint_names)), np.float32)
    q[0, hand.joint_names.index("bh_j12_joint")] = 1.0
    q[0, hand.joint_names.index("bh_j22_joint")] = 0.05  # closer to open than pregrasp_open
    q[0, hand.joint_names.index("bh_j32_joint")] = 2.4  # near the 2.44 limit
    pre, sq = v.targets(q)
    j = hand.joint_names.index
    assert pre[0, j("bh_j12_joint")] == pytest.approx(0.9) and sq[0, j("bh_j12_joint")] == pytest.approx(1.2)
    assert pre[0, j("bh_j22_joint")] == pytest.approx(0.0)
    assert sq[0, j("bh_j32_joint")] == pytest.approx(2.44)
    assert pre[0, j("bh_j11_joint")] == 0.0 and sq[0, j("bh_j11_joint")] == 0.0  # at open: untouched
    only = Validator(hand, box, ValidationConfig(squeeze=0.2, squeeze_joints=("bh_j12_joint",)), device="cpu")
    pre, sq = only.targets(q)
    assert sq[0, j("bh_j12_joint")] == pytest.approx(1.2) and sq[0, j("bh_j32_joint")] == pytest.approx(2.4)


@pytest.mark.slow
def test_full_length_paper_protocol(designed):
    hand, box, grasps = designed
    r = Validator(hand, box, ValidationConfig(), device="cpu").run(grasps.subset([0, 1]))
    assert r.success.tolist() == [True, False], (r.failed_phase, r.phase_translation, r.phase_rotation)


@pytest.mark.slow
def test_mujoco_warp_backend_matches(designed, paper):
    """The same protocol code on MuJoCo Warp (all worlds in one model: the CUDA path, here on the CPU), with
    world isolation inside one model (shuffled batch) and automatic splitting into models of 2 worlds. The
    4-world model is tiled from one world (warpgrasp.sim.tile), the 2-world ones are finalized by Newton."""
    hand, box, grasps = designed
    _, ref = paper
    cfg = dict(backend="mujoco-warp", simulate_invalid=True, **FAST)  # all 4 grasps: a 4-world model
    whole = Validator(hand, box, ValidationConfig(**cfg), device="cpu")
    r = whole.run(grasps)
    assert r.meta["worlds_per_model"] == 4 and whole._tiler is not None and whole._tiler.ok, whole._tiler.reason
    np.testing.assert_array_equal(r.success[:3], ref.success[:3])
    assert r.success[3] == r.success[0]  # grasp 3 is grasp 0 marked invalid
    perm = np.array([2, 0, 3, 1])
    split = Validator(hand, box, ValidationConfig(max_worlds=2, **cfg), device="cpu")
    shuffled = split.run(grasps.subset(perm))
    assert shuffled.meta["worlds_per_model"] == 2 and split._tiler is None
    np.testing.assert_array_equal(shuffled.success, r.success[perm])
    np.testing.assert_allclose(shuffled.phase_translation, r.phase_translation[perm], atol=1e-4)


def test_eval_validate_flag_adds_sim_success_fraction(tmp_path):
    """`warpgrasp eval --validate` simulates the valid grasps and reports sim_success_fraction."""
    import json

    from warpgrasp.assets import ASSETS_DIR
    from warpgrasp.cli import main

    out = tmp_path / "report.json"
    code = main(["eval", "--hand", "barrett", "--objects", str(ASSETS_DIR / "objects" / "sphere.obj"), "--starts", "4",
                 "--device", "cpu", "--num-points", "512", "--no-png", "--validate", "--out", str(out)])
    assert code == 0
    report = json.loads(out.read_text())
    assert "sim_success_fraction" in json.dumps(report)


def test_spread_joints_are_not_squeezed():
    """A hand that flags spread-like joints (warpgrasp.Hand.spread_joint) keeps them at their planned value."""
    from warpgrasp.hand import Hand

    hand = Hand.load("barrett")
    v = Validator(hand, trimesh.creation.box((0.05, 0.05, 0.05)), ValidationConfig(), device="cpu")
    q = np.array([hand.open_q + 0.5])
    q = np.clip(q, hand.joint_lower, hand.joint_upper)
    pre, sq = v.targets(q)
    spread = hand.spread_joint
    assert spread.any() and not spread.all()
    np.testing.assert_allclose(sq[0, spread], q[0, spread])
    assert (np.abs(sq[0, ~spread] - q[0, ~spread]) > 0.1).all()


@pytest.mark.parametrize("hand_name, starts", [("barrett", 6), ("schunk_svh", 8)])
def test_planned_grasps_survive_the_lift(hand_name, starts):
    """Planned grasps of both bundled hands on a sphere hold through the full paper protocol. Barrett: the
    lift used to fling them (the wrist's PD target stayed at rest and its damping braked the prescribed
    motion). SVH: the free object used to be pushed off while the fingers closed (no support, unbounded
    drives, soft contacts; bench/NOTES.md)."""
    from warpgrasp.assets import ASSETS_DIR
    from warpgrasp.hand import Hand
    from warpgrasp.object import ObjectCloud
    from warpgrasp.planner import Planner, PlannerConfig

    hand = Hand.load(hand_name)
    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "sphere.obj", num_points=1024, seed=0)
    grasps = Planner(hand, PlannerConfig(device="cpu")).plan(obj, num_starts=starts, seed=0)
    assert grasps.num_valid >= 3
    r = Validator(hand, obj, ValidationConfig(), device="cpu").run(grasps)
    assert r.simulated.sum() == grasps.num_valid
    assert r.success.sum() >= max(2, grasps.num_valid // 2), r.failed_phase[r.simulated]


@wp.kernel
def _support_wrench_kernel(
    X: wp.array[wp.transform], v: wp.array[wp.spatial_vector], X_rest: wp.array[wp.transform], com: wp.vec3,
    mass: float, inertia: wp.mat33, kp: float, kd: float, out: wp.array[wp.spatial_vector],
):
    i = wp.tid()
    out[i] = support_wrench(X[i], v[i], X_rest[i], com, mass, inertia, kp, kd)


def test_support_wrench_matches_numpy():
    """The closing support: force m(-kp dx - kd v) at the COM, torque I_w(-kp theta - kd w), theta the rotation
    vector of R R_rest^T (shortest way round)."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(0)
    n = 64
    rest = Rotation.random(n, random_state=1)
    rot = Rotation.from_rotvec(rng.normal(size=(n, 3)) * 0.8) * rest
    p_rest, p = rng.normal(size=(n, 3)) * 0.05, rng.normal(size=(n, 3)) * 0.05
    vel = rng.normal(size=(n, 6))
    com, mass, kp, kd = np.array([0.01, -0.02, 0.03]), 0.4, 900.0, 60.0
    A = rng.normal(size=(3, 3))
    inertia = A @ A.T * 1e-3 + np.eye(3) * 1e-3
    tf7 = lambda pos, r: np.concatenate([pos, r.as_quat()], axis=1).astype(np.float32)  # noqa: E731
    out = wp.zeros(n, dtype=wp.spatial_vector, device="cpu")
    wp.launch(_support_wrench_kernel, n, inputs=[
        wp.array(tf7(p, rot), dtype=wp.transform, device="cpu"),
        wp.array(vel.astype(np.float32), dtype=wp.spatial_vector, device="cpu"),
        wp.array(tf7(p_rest, rest), dtype=wp.transform, device="cpu"), wp.vec3(*com), mass,
        wp.mat33(*inertia.ravel()), kp, kd], outputs=[out], device="cpu")
    got = out.numpy()
    dx = (rot.apply(com) + p) - (rest.apply(com) + p_rest)
    theta = (rot * rest.inv()).as_rotvec()  # |theta| <= pi
    R = rot.as_matrix()
    I_w = R @ inertia @ R.transpose(0, 2, 1)
    force = mass * (-kp * dx - kd * vel[:, :3])
    torque = np.einsum("nij,nj->ni", I_w, -kp * theta - kd * vel[:, 3:])
    np.testing.assert_allclose(got[:, :3], force, rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(got[:, 3:], torque, rtol=1e-3, atol=1e-5)


def test_nonconvex_object_is_decomposed_and_effort_reaches_mujoco(designed):
    """A U-shaped object becomes several convex parts (CoACD) whose union stays close to it; with
    ``convex_hull`` it is one hull. The finger drives' effort bound reaches MuJoCo as actuator force range."""
    from warpgrasp.sim.scene import build_template

    hand = designed[0]
    parts = [trimesh.creation.box((0.02, 0.06, 0.06), transform=trimesh.transformations.translation_matrix((x, 0, 0)))
             for x in (-0.04, 0.04)]
    parts.append(trimesh.creation.box((0.10, 0.06, 0.02),
                                      transform=trimesh.transformations.translation_matrix((0, 0, -0.04))))
    u_shape = trimesh.boolean.union(parts, engine="manifold") if trimesh.boolean.engines_available else None
    if u_shape is None or not u_shape.is_watertight:
        u_shape = trimesh.util.concatenate(parts)
    counts = {}
    for mode in ("coacd", "convex_hull"):
        cfg = ValidationConfig(object_collision=mode, joint_effort=0.7, **FAST)
        builder, layout = build_template(hand, u_shape, cfg)
        shapes = [s for s in range(len(builder.shape_body)) if builder.shape_body[s] == layout.obj_body]
        counts[mode] = len(shapes)
        if mode == "coacd":
            parts = [builder.shape_source[s] for s in shapes]
            volume = sum(trimesh.Trimesh(p.vertices, p.indices.reshape(-1, 3)).convex_hull.volume for p in parts)
            assert volume < 1.3 * u_shape.volume, (volume, u_shape.volume)  # the hull would be 0.10 x 0.06 x 0.06
    assert counts["convex_hull"] == 1 and counts["coacd"] >= 3, counts
    v = Validator(hand, u_shape, ValidationConfig(joint_effort=0.7, **FAST), device="cpu")
    grasps = designed[2].subset(np.array([2]))  # hand far away: only the model matters
    v.run(grasps)
    mj = v._sim.solver.mj_model
    bounded = mj.jnt_actfrclimited.astype(bool) & np.isclose(mj.jnt_actfrcrange, [-0.7, 0.7]).all(axis=1)
    assert bounded.sum() == len(hand.joint_names), mj.jnt_actfrcrange  # every finger drive, not the wrist


def test_prismatic_drives_act_like_a_fingertip_at_the_lever_arm():
    """The bundled parallel jaw's prismatic finger gets the rotational drive settings converted at its
    ``Hand.drive_arm``: stiffness, damping and armature over arm**2, effort over arm (in N, as MuJoCo's force
    range), and the uniform margins times arm; a revolute hand keeps them as given."""
    from warpgrasp import Hand
    from warpgrasp.sim.scene import build_template

    hand = Hand.load("parallel_jaw")
    arm = hand.config.prismatic_arm
    assert hand.joint_prismatic.tolist() == [True] and np.allclose(hand.drive_arm, [arm])
    cfg = ValidationConfig(joint_ke=5.0, joint_kd=0.1, joint_effort=0.7, joint_armature=0.01, **FAST)
    builder, layout = build_template(hand, trimesh.creation.box((0.03, 0.03, 0.03)), cfg)
    label = [lab.rsplit("/", 1)[-1] for lab in builder.joint_label]
    lead, follow = (builder.joint_qd_start[label.index(n)] for n in ("pj_finger_joint1", "pj_finger_joint2"))
    assert np.isclose(builder.joint_target_ke[lead], 5.0 / arm**2)
    assert np.isclose(builder.joint_target_kd[lead], 0.1 / arm**2)
    assert np.isclose(builder.joint_effort_limit[lead], 0.7 / arm)
    assert np.isclose(builder.joint_armature[lead], 0.01 / arm**2) and np.isclose(builder.joint_armature[follow],
                                                                                  0.01 / arm**2)
    v = Validator(hand, trimesh.creation.box((0.03, 0.03, 0.03)), ValidationConfig(**FAST), device="cpu")
    q = np.array([[0.03]], np.float32)
    q_pre, q_sq = v.targets(q)
    c = v.config
    opened = np.minimum(c.pregrasp_open * arm, np.abs(q - v.open_q))  # 5 mm, not 0.1 m
    assert np.allclose(q_pre, q - hand.closing_sign * opened, atol=1e-6) and np.all(q_pre > q)
    assert np.allclose(q_sq, np.clip(q + hand.closing_sign * c.squeeze * arm, v.lower, v.upper), atol=1e-6)
    barrett = Hand.load("barrett")
    assert not barrett.joint_prismatic.any() and np.all(barrett.drive_arm == 1.0)


def test_numpy_color_groups_match_warps():
    """The NumPy grouping used where Warp has no CPU backend equals ``wp.utils.graph_coloring_get_groups``."""
    from warpgrasp.sim.worlds import _group_colors

    colors = wp.array(np.random.default_rng(0).integers(0, 5, 200).astype(np.int32), dtype=wp.int32, device="cpu")
    want = wp.utils.graph_coloring_get_groups(colors, 5)
    got = _group_colors(colors, 5)
    assert len(got) == len(want) == 5
    for a, b in zip(got, want, strict=True):
        np.testing.assert_array_equal(a, b)
    assert all(isinstance(g, wp.array) for g in _group_colors(colors, 5, return_wp_array=True))


@pytest.mark.slow
def test_overflowed_capacities_grow_and_rerun(designed, paper, monkeypatch):
    """MuJoCo Warp's per-world contact and constraint-row capacities are fixed, and what overflows them is dropped
    (on CUDA the table scenes overflowed 1,489 rows). A batch that overflowed is simulated again with both
    doubled until it fits, and gives the verdicts of C MuJoCo (which grows its own); where the doublings run out
    the validator says so."""
    import warpgrasp.sim.validator as vmod

    hand, box, grasps = designed
    _, ref = paper
    cfg = ValidationConfig(backend="mujoco-warp", nconmax=1, njmax=3, **FAST)
    monkeypatch.setattr(vmod, "OVERFLOW_GROWTHS", 0)
    with pytest.warns(RuntimeWarning, match="overflowed MuJoCo Warp's capacities"):
        Validator(hand, box, cfg, device="cpu").run(grasps.subset([0, 1]))
    monkeypatch.setattr(vmod, "OVERFLOW_GROWTHS", 8)
    grown = Validator(hand, box, cfg, device="cpu")
    r = grown.run(grasps.subset([0, 1]))
    assert grown._caps is not None and grown._sim.capacities()[1] >= 2 * 3
    assert not grown._sim.overflowed().any()
    np.testing.assert_array_equal(r.success, ref.success[:2])


def test_creep_rate_from_the_force_checks():
    """``ValidationResult.creep_mm_s``: the median over consecutive force checks of the displacement increase per
    second of push (not counting the step from the closing to the first check), over the checks a grasp reached;
    NaN with fewer than two force checks reached or without force checks."""
    from warpgrasp.sim.validator import ValidationResult

    names = ["close", "force", "force", "force", "force"]
    t = np.array([[0.001, 0.002, 0.003, 0.004, 0.0050],  # 1 mm per 0.2 s check: 5 mm/s
                  [0.002, 0.010, 0.011, 0.013, 0.200],  # 1, 2, 187 mm per check: median 2 mm -> 10 mm/s
                  [0.001, 0.002, 0.004, np.nan, np.nan],  # failed early: one step of 2 mm -> 10 mm/s
                  [0.001, 0.003, np.nan, np.nan, np.nan],  # one force check only
                  [np.nan] * 5], np.float32)  # not simulated
    g = len(t)
    r = ValidationResult(np.zeros(g, bool), np.ones(g, bool), t[:, -1], np.zeros(g), np.full(g, ""), names, t,
                         np.zeros_like(t), [], np.zeros((g, 0)),
                         meta={"config": {"force_duration": 0.8, "force_checks": 4}})
    steps = np.diff(1000 * t[:, 1:].astype(np.float64), axis=1) / 0.2
    expected = [np.median(steps[0]), np.median(steps[1]), steps[2, 0], np.nan, np.nan]
    np.testing.assert_allclose(r.creep_mm_s, expected, rtol=1e-4)
    np.testing.assert_allclose(r.creep_mm_s[:3], [5.0, 10.0, 10.0], rtol=1e-3)
    paper = dataclasses.replace(r, phase_names=["close", "lift", "hold", "shake", "end"])
    assert np.isnan(paper.creep_mm_s).all()


def test_a_held_object_does_not_creep_through_the_prescribed_wrist(designed):
    """The protocol resets the wrist's position and velocity before every step; within a step MuJoCo moved it as a
    body of the hand's own mass, so under a steady push the contacts carried the hand along and the reset then
    left the object sliding through the grasp at a steady rate. The wrist's DOFs are locked by an armature of
    ``wrist_armature_ratio`` times the hand's and the object's mass (read back from MuJoCo here): the designed box
    grasp under a 4 N push stays put, and without the lock it creeps. The preset's finger joints get an armature
    of 0.001 kg m^2 (``ValidationConfig.joint_armature``)."""
    hand, box, grasps = designed
    good = grasps.subset(np.array([0]))
    common = dict(squeeze_mode="uniform", max_start_penetration=None, stop_early=False, force_per_mass=40.0,
                  force_duration=0.8, force_checks=4, object_contact_timeconst=0.05)
    locked = Validator(hand, box, ValidationConfig.preset("dexgraspbench", **common), device="cpu")
    held = locked.run(good)
    model = locked._sim.solver.mj_model
    masses = float(model.body_mass.sum())  # the hand's links and the object
    wrist = locked._layout.wrist_dof
    np.testing.assert_allclose(model.dof_armature[wrist : wrist + 3], 1.0e4 * masses, rtol=1e-5)
    np.testing.assert_allclose(model.dof_armature[locked._layout.hand_coord], 0.001)  # damped kp 5 / kd 0.1 drives
    free = validate(good, hand, box, ValidationConfig.preset("dexgraspbench", wrist_armature_ratio=0.0, **common),
                    device="cpu")
    assert held.success[0] and abs(held.creep_mm_s[0]) < 0.2, (held.creep_mm_s, held.phase_translation)
    assert free.extra["sim_creep_mm_s"][0] > 1.0, free.extra["sim_phase_translation"]


def test_planned_squeeze_is_scaled_by_the_gain_and_clipped(designed):
    """``planned_targets``: squeeze target = grasp + ``squeeze_gain`` x the planned deflection, within the joint
    limits; the pregrasp as planned. ``dexgraspbench`` drives to the squeeze as returned (gain 1), the project's
    stiff-drive protocols at 0.3 of it (10x stiffer drives than the planner assumed)."""
    hand, box, _ = designed
    assert ValidationConfig().squeeze_gain == 0.3 and ValidationConfig.preset("dexgraspbench").squeeze_gain == 1.0
    rng = np.random.default_rng(3)
    lo, hi = hand.joint_lower.astype(np.float64), hand.joint_upper.astype(np.float64)
    q = lo + (hi - lo) * rng.uniform(0.2, 0.8, (5, len(lo)))
    q_sq = q + rng.normal(0.0, 0.5, q.shape)  # some deflections reach past the limits
    q_pre = q - 0.1
    for gain in (0.3, 1.0, 2.0):
        val = Validator(hand, box, ValidationConfig(squeeze_gain=gain), device="cpu")
        pre, sq = val.planned_targets(q, q_pre, q_sq)
        np.testing.assert_allclose(pre, q_pre, rtol=1e-6)
        np.testing.assert_allclose(sq, np.clip(q + gain * (q_sq - q), lo, hi), rtol=1e-5, atol=1e-6)


def test_hand_link_meshes_collide_as_their_full_hull(tmp_path):
    """MuJoCo collides a hand link mesh as its convex hull with at most ``hand_hull_vertices`` vertices: by
    default the whole hull (a 642-vertex sphere keeps all 642), so the simulated finger is the planned one;
    Newton's own default, 64, keeps a subset, whose faces lie inside the sphere. The object's hulls keep 64
    (``object_hull_vertices``) except in ``dexgraspbench``, which leaves MuJoCo's no-limit default."""
    import newton

    from warpgrasp.sim.scene import build_template

    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.01)  # every vertex on the hull
    sphere.export(tmp_path / "tip.obj")
    (tmp_path / "one_finger.urdf").write_text(f"""<robot name="one_finger">
  <link name="palm"><inertial><mass value="0.2"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial><collision><geometry><box size="0.04 0.04 0.01"/></geometry></collision></link>
  <link name="tip"><inertial><mass value="0.02"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/>
    </inertial><collision><geometry><mesh filename="{tmp_path / 'tip.obj'}"/></geometry></collision></link>
  <joint name="flex" type="revolute"><parent link="palm"/><child link="tip"/><origin xyz="0 0 0.03"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
</robot>""")
    hand = _stand_in(tmp_path / "one_finger.urdf")
    ball = trimesh.creation.icosphere(subdivisions=2, radius=0.03)  # the object: 162 vertices, all on the hull
    got = {}
    for name, cfg in (("default", ValidationConfig(object_collision="convex_hull")),
                      ("capped", ValidationConfig(object_collision="convex_hull", hand_hull_vertices=64)),
                      ("dexgraspbench", ValidationConfig.preset("dexgraspbench", object_collision="convex_hull"))):
        builder, _ = build_template(hand, ball, cfg)
        mj = newton.solvers.SolverMuJoCo(builder.finalize(device="cpu"), use_mujoco_cpu=True).mj_model
        hull = {int(n): int(mj.mesh_graph[mj.mesh_graphadr[m]]) for m, n in enumerate(mj.mesh_vertnum)}
        got[name] = (hull[len(sphere.vertices)], hull[len(ball.vertices)])  # (hand link, object)
    assert got == {"default": (642, 64), "capped": (64, 64), "dexgraspbench": (642, 162)}, got
