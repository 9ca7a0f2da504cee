"""Automatic hand set-up (warpgrasp.hand.setup): each derivation on hands written here with known answers,
and on every public hand in ../shared/hands (skipped when absent), against the facts its SOURCE.md states."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SHARED_HANDS

from warpgrasp.hand import ROLE_CLOSE, ROLE_LOCKED, ROLE_SPREAD, Hand, HandConfig, setup

HEAD = '<?xml version="1.0"?>\n<robot name="t">\n'


def _box(name, size, xyz="0 0 0"):
    return (f'<link name="{name}"><collision><origin xyz="{xyz}"/><geometry><box size="{size}"/></geometry>'
            f'</collision></link>\n')


def _joint(name, parent, child, xyz, axis, lower=0.0, upper=1.5, jtype="revolute", rpy="0 0 0"):
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>'
            f'<limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint>\n')


def _write(tmp_path, body, name="h.urdf"):
    p = tmp_path / name
    p.write_text(HEAD + body + "</robot>\n")
    return p


def _arm_hand(tmp_path):
    """A dummy root, a forearm and a wrist joint above a palm facing +x; two fingers along +z that flex
    about y, one with its axis negated (so it closes with the opposite sign)."""
    body = ('<link name="world"/>\n' + _box("forearm", "0.04 0.04 0.2", "0 0 0.1")
            + _box("palm", "0.02 0.08 0.08", "0 0 0.04"))
    body += '<joint name="fix" type="fixed"><parent link="world"/><child link="forearm"/></joint>\n'
    body += _joint("wrist", "forearm", "palm", "0 0 0.2", "0 1 0", -0.5, 0.5)
    for f, (y, sign) in enumerate(((0.025, 1), (-0.025, -1))):
        body += _box(f"p{f}", "0.015 0.015 0.05", "0 0 0.025") + _box(f"d{f}", "0.015 0.015 0.04", "0 0 0.02")
        lo, hi = (-0.2, 1.5) if sign > 0 else (-1.5, 0.2)
        body += _joint(f"f{f}_1", "palm", f"p{f}", f"0 {y} 0.08", f"0 {sign} 0", lo, hi)
        body += _joint(f"f{f}_2", f"p{f}", f"d{f}", "0 0 0.05", f"0 {sign} 0", lo, hi)
    return Hand.from_urdf(_write(tmp_path, body), HandConfig(num_points=600))


def test_palm_wrist_and_fingertips_of_a_hand_on_an_arm(tmp_path):
    hand = _arm_hand(tmp_path)
    tree = hand.tree
    assert sorted(tree.body_names[b] for b in hand.tip_bodies) == ["d0", "d1"]
    assert tree.body_names[hand.palm_body] == "palm"
    assert hand.joint_role[hand.joint_names.index("wrist")] == ROLE_LOCKED
    assert hand.locked_joint.tolist() == [n == "wrist" for n in hand.joint_names]
    assert hand.approach @ np.array([1.0, 0, 0]) > 0.95, hand.approach  # the fingers flex towards +x
    # the forearm is sampled sparsely (arm_point_share) and is never palmar
    arm = ~hand.in_hand
    assert arm.any() and not (hand.palmar & arm).any()
    assert arm.mean() < 0.5


def test_flexion_signs_follow_the_geometry(tmp_path):
    hand = _arm_hand(tmp_path)
    for name in ("f0_1", "f0_2", "f1_1", "f1_2"):
        j = hand.joint_names.index(name)
        assert hand.joint_role[j] == ROLE_CLOSE, name
        assert hand.closing_sign[j] == (1.0 if name.startswith("f0") else -1.0), name
    # closing along the derived signs moves every fingertip towards the palm's front (+x)
    tips = hand.leaf_body[hand.point_body]
    x_open = hand.surface_points(np.array([[0, 0, 0, 0, 0, 0, 1.0]]), hand.open_q[None])[0][0][tips]
    x_shut = hand.surface_points(np.array([[0, 0, 0, 0, 0, 0, 1.0]]), hand.closed_q[None])[0][0][tips]
    assert x_shut[:, 0].mean() > x_open[:, 0].mean() + 0.02


def _claw(tmp_path):
    """A round base facing +z and three fingers 120 degrees apart: a tangential swing joint (spread) and a
    flexion joint whose axis is negated on the second finger."""
    body = ('<link name="base"><collision><geometry><cylinder radius="0.06" length="0.02"/></geometry>'
            '</collision></link>\n')
    for f in range(3):
        a = 2 * np.pi * f / 3
        c, s = np.cos(a), np.sin(a)
        sign = -1 if f == 1 else 1
        body += _box(f"k{f}", "0.02 0.02 0.02") + _box(f"l{f}", "0.02 0.02 0.08", "0 0 0.04")
        # swing about the radial axis (the tip moves tangentially), flexion about the tangential axis
        body += _joint(f"swing{f}", "base", f"k{f}", f"{0.05 * c} {0.05 * s} 0.02", f"{c} {s} 0", -0.5, 0.5)
        body += _joint(f"flex{f}", f"k{f}", f"l{f}", "0 0 0.01", f"{-s * sign} {c * sign} 0", -1.5, 1.5)
    return Hand.from_urdf(_write(tmp_path, body, "claw.urdf"), HandConfig(num_points=600))


def test_claw_spread_and_flexion(tmp_path):
    hand = _claw(tmp_path)
    assert hand.approach @ np.array([0, 0, 1.0]) > 0.95
    for f in range(3):
        assert hand.joint_role[hand.joint_names.index(f"swing{f}")] == ROLE_SPREAD
        j = hand.joint_names.index(f"flex{f}")
        assert hand.joint_role[j] == ROLE_CLOSE
        # a positive rotation about (-s, c, 0) tilts a +z finger outwards (+radial), so -1 closes it
        assert hand.closing_sign[j] == (1.0 if f == 1 else -1.0), f
    # symmetric ranges: the open hand is the URDF zero (fingers straight up) splayed 0.3 of the way to the
    # opening limit; spread joints stay at zero
    for f in range(3):
        j = hand.joint_names.index(f"flex{f}")
        assert hand.open_q[j] == pytest.approx(-0.3 * 1.5 * hand.closing_sign[j], abs=1e-6)
        assert hand.open_q[hand.joint_names.index(f"swing{f}")] == 0.0


def test_parallel_gripper_whose_zero_is_shut(tmp_path):
    """Prismatic jaws that meet at 0 and open to 4 cm: they close with sign -1 and open at the limit."""
    body = (_box("hand", "0.1 0.03 0.03") + _box("left", "0.01 0.02 0.05", "0 0 0.025")
            + _box("right", "0.01 0.02 0.05", "0 0 0.025"))
    body += _joint("jl", "hand", "left", "-0.006 0 0.015", "-1 0 0", 0.0, 0.04, "prismatic")
    body += _joint("jr", "hand", "right", "0.006 0 0.015", "1 0 0", 0.0, 0.04, "prismatic")
    hand = Hand.from_urdf(_write(tmp_path, body, "gripper.urdf"), HandConfig(num_points=400))
    assert hand.approach @ np.array([0, 0, 1.0]) > 0.9
    for n in ("jl", "jr"):
        j = hand.joint_names.index(n)
        assert hand.joint_role[j] == ROLE_CLOSE and hand.closing_sign[j] == -1.0
        assert hand.open_q[j] == pytest.approx(0.04) and hand.closed_q[j] == pytest.approx(0.0)


def test_overrides(tmp_path):
    path = _write(tmp_path, _box("palm", "0.08 0.08 0.02") + _box("f", "0.02 0.02 0.06", "0 0 0.03")
                  + _joint("j", "palm", "f", "0.03 0 0.01", "0 1 0") + _box("g", "0.02 0.02 0.06", "0 0 0.03")
                  + _joint("k", "palm", "g", "-0.03 0 0.01", "0 1 0"))
    hand = Hand.from_urdf(path, HandConfig(num_points=300, approach=(0, 0, 2.0), closing={"j": -1},
                                           spread_joints=("k",), d_gripper=0.2))
    np.testing.assert_allclose(hand.approach, [0, 0, 1.0])
    assert hand.closing_sign[0] == -1 and hand.joint_role[0] == ROLE_CLOSE
    assert hand.joint_role[1] == ROLE_SPREAD and hand.d_gripper == 0.2
    locked = Hand.from_urdf(path, HandConfig(num_points=300, joint_values={"k": 0.5}))
    assert locked.joint_role[1] == ROLE_LOCKED and locked.open_q[1] == pytest.approx(0.5)
    with pytest.raises(ValueError, match="no actuated joint"):
        Hand.from_urdf(path, HandConfig(num_points=300, closing={"nope": 1}))
    with pytest.raises(ValueError, match="HandConfig.closing"):
        HandConfig(closing={"j": 2})
    with pytest.raises(ValueError, match="no link"):
        Hand.from_urdf(path, HandConfig(num_points=300, palm_link="nope"))


def test_bad_set_up_input(tmp_path):
    """Each new way to get the set-up wrong names the problem."""
    with pytest.raises(ValueError, match="HandConfig.approach must be a non-zero 3-vector"):
        HandConfig(approach=(0, 0, 0))
    with pytest.raises(ValueError, match="HandConfig.approach must be a non-zero 3-vector"):
        HandConfig(approach=(1, 0))
    for bad in (0.0, -0.05, float("nan")):
        with pytest.raises(ValueError, match="HandConfig.prismatic_arm must be a positive length"):
            HandConfig(prismatic_arm=bad)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ValueError, match="must hold exactly one .urdf, found"):
        Hand.load(str(empty))
    two = tmp_path / "two"
    two.mkdir()
    for n in ("a.urdf", "b.urdf"):
        (two / n).write_text("<robot name='x'/>")
    with pytest.raises(ValueError, match=r"found \['a.urdf', 'b.urdf'\]"):
        Hand.load(str(two))


def test_serial_closing_joints(tmp_path):
    """The validator's per-finger squeeze share: two closing joints move each fingertip of the arm hand."""
    from warpgrasp.sim import serial_closing_joints

    hand = _arm_hand(tmp_path)
    share = dict(zip(hand.joint_names, serial_closing_joints(hand), strict=True))
    assert all(share[n] == 2 for n in ("f0_1", "f0_2", "f1_1", "f1_2"))

    class Duck:  # a hand without derived roles gets the whole margin at every joint
        joint_names = ["a", "b"]

    np.testing.assert_array_equal(serial_closing_joints(Duck()), [1.0, 1.0])


def test_flat_faces_and_dominant_normal():
    rng = np.random.default_rng(0)
    top = np.tile([0, 0, 1.0], (60, 1)) + 0.05 * rng.normal(size=(60, 3))
    side = np.tile([1.0, 0, 0], (25, 1)) + 0.05 * rng.normal(size=(25, 3))
    n = np.concatenate([top, side])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    a = setup.dominant_normal(n, np.ones(len(n)))
    assert a @ [0, 0, 1.0] > 0.99  # the flank does not tilt it (the plain mean is 20 degrees off)
    faces = setup.flat_faces(n, np.ones(len(n)))
    assert len(faces) == 2 and faces[0][1] == pytest.approx(60) and faces[1][0] @ [1.0, 0, 0] > 0.99


def test_closing_half_follows_the_range():
    lo, hi = np.array([0.0, -0.2, -1.5, -1.0]), np.array([2.0, 1.6, 1.5, 0.1])
    a, b = setup.closing_half(lo, hi)
    np.testing.assert_allclose(a, [1.0, 0.7, -1.5, -1.0])
    np.testing.assert_allclose(b, [2.0, 1.6, 1.5, -0.45])


# --------------------------------------------------------------------------------------- public hands
PUBLIC = {
    # folder: (URDF, palm link, approach in the root frame (SOURCE.md), locked joints)
    "barrett": ("bh282.urdf", "bh_base_link", (0, 0, 1), ()),
    "schunk_svh": ("svh_right.urdf", "right_hand_e1", (0, 1, 0), ()),
    "allegro_left": ("allegro_hand_description_left.urdf", "base_link", (1, 0, 0), ()),
    "shadow_left": ("shadow_hand_left.urdf", "palm", (1, 0, 0), ("WRJ1", "WRJ2")),
    "dclaw": ("dclaw_gripper.urdf", "base_link", (0, 0, 1), ()),
}
_LOADED = {}


def public_hand(folder):
    path = SHARED_HANDS / folder / PUBLIC[folder][0]
    if not path.is_file():
        pytest.skip(f"{path} not present")
    if folder not in _LOADED:
        _LOADED[folder] = Hand.from_urdf(path)
    return _LOADED[folder]


@pytest.mark.parametrize("folder", sorted(PUBLIC))
def test_public_hand_palm_and_approach(folder):
    hand = public_hand(folder)
    _, palm, approach, locked = PUBLIC[folder]
    assert palm in {hand.link_names[i] for i in np.flatnonzero(hand.tree.link_body == hand.palm_body)}
    cos = hand.approach @ np.asarray(approach, float) / np.linalg.norm(approach)
    assert cos > 0.9, (folder, hand.approach)  # within 25 degrees of the documented palm direction
    assert sorted(n for n, lk in zip(hand.joint_names, hand.locked_joint, strict=True) if lk) == sorted(locked)
    # a real palmar map: a share of the hand, fingertips weighted 1, the palm's face included, arm excluded
    assert 0.1 < hand.palmar[hand.in_hand].mean() < 0.7
    assert np.sum(hand.palmar & (hand.point_body == hand.palm_body)) >= 15
    tips = hand.leaf_body[hand.point_body]
    assert set(np.unique(hand.point_weight[hand.palmar & tips])) == {1.0}
    assert (hand.point_weight[~hand.palmar] == 0).all()
    assert 0.05 < hand.d_gripper < 0.3
    # the open hand is inside the limits and closing moves the fingertips towards the palm axis
    assert (hand.open_q >= hand.joint_lower - 1e-6).all() and (hand.open_q <= hand.joint_upper + 1e-6).all()
    pose = np.array([[0, 0, 0, 0, 0, 0, 1.0]])
    x_open = hand.surface_points(pose, hand.open_q[None])[0][0][tips]
    x_shut = hand.surface_points(pose, hand.light_q[None])[0][0][tips]
    radial = lambda x: np.linalg.norm(np.cross(x - hand.palm_center, hand.approach), axis=1).mean()  # noqa: E731
    assert radial(x_shut) < radial(x_open)


def test_public_hand_joint_roles():
    """The roles and signs SOURCE.md documents: spread joints, and the D'Claw's per-finger sign quirks."""
    barrett = public_hand("barrett")
    role = dict(zip(barrett.joint_names, barrett.joint_role, strict=True))
    assert role["bh_j11_joint"] == ROLE_SPREAD and {role[f"bh_j{f}2_joint"] for f in "123"} == {ROLE_CLOSE}
    allegro = public_hand("allegro_left")
    role = dict(zip(allegro.joint_names, allegro.joint_role, strict=True))
    assert all(role[f"joint_{j}.0"] == ROLE_SPREAD for j in (0, 4, 8))
    assert all(role[f"joint_{j}.0"] == ROLE_CLOSE for j in (1, 2, 3, 5, 6, 7, 9, 10, 11, 12, 14, 15))
    dclaw = public_hand("dclaw")
    sign = dict(zip(dclaw.joint_names, dclaw.closing_sign, strict=True))
    role = dict(zip(dclaw.joint_names, dclaw.joint_role, strict=True))
    # SOURCE.md: a positive joint_fi_1 closes fingers 2 and 3 but opens finger 1; a positive joint_fi_2
    # closes fingers 1 and 3 but opens finger 2
    assert [sign[f"joint_f{i}_1"] for i in (1, 2, 3)] == [-1, 1, 1]
    assert [sign[f"joint_f{i}_2"] for i in (1, 2, 3)] == [1, -1, 1]
    assert all(role[f"joint_f{i}_0"] == ROLE_SPREAD for i in (1, 2, 3))
    shadow = public_hand("shadow_left")
    role = dict(zip(shadow.joint_names, shadow.joint_role, strict=True))
    assert all(role[f"{f}J4"] == ROLE_SPREAD for f in ("FF", "MF", "RF", "LF"))
    assert all(role[f"{f}J{k}"] == ROLE_CLOSE for f in ("FF", "MF", "RF", "LF") for k in (1, 2, 3))


def test_describe_and_render(tmp_path):
    hand = public_hand("dclaw")
    text = hand.describe()
    for name in hand.joint_names:
        assert name in text
    assert "closes" in text and "spread" in text and "approach" in text
    from warpgrasp.render import read_png

    img = read_png(hand.render(tmp_path / "claw.png", size=96))
    assert img.shape[0] > 3 * 96 + 4 and img.shape[1] > 4 * 96 + 6  # the grid with a title, legend and labels
    assert (img < 200).any(axis=-1).mean() > 0.05  # the hand is drawn, not a blank canvas
    assert ((img[..., 0] > 180) & (img[..., 1] < 80)).any()  # palmar samples in red
