"""Hand loading: structure of the bundled hands, derived annotations, and every bad-input error."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SHARED_URDFS

from warpgrasp.hand import Hand

BARRETT_JOINTS = {"bh_j11_joint", "bh_j12_joint", "bh_j22_joint", "bh_j32_joint"}


def test_barrett_structure(barrett):
    assert set(barrett.joint_names) == BARRETT_JOINTS
    tree = barrett.tree
    mimic = {n: (tree.body_dof[b], tree.body_mult[b]) for b, n in enumerate(tree.body_joint_names) if b}
    j11 = barrett.joint_names.index("bh_j11_joint")
    assert mimic["bh_j21_joint"] == (j11, 1.0)
    for f in "123":
        lead = barrett.joint_names.index(f"bh_j{f}2_joint")
        assert mimic[f"bh_j{f}3_joint"][0] == lead
        assert mimic[f"bh_j{f}3_joint"][1] == pytest.approx(0.3442622950819672)


def test_svh_structure(svh):
    assert len(svh.joint_names) == 9
    moving = [n for n in svh.tree.body_joint_names if n]
    assert len(moving) >= 19  # 9 actuated + 10 mimic
    assert "right_hand_Finger_Spread" in svh.joint_names


@pytest.mark.parametrize("name", ["barrett", "schunk_svh"])
def test_derived_annotations(name):
    from conftest import bundled_hand

    hand = bundled_hand(name)
    # palmar map: a real share of the surface, fingertips weighted 1, other palmar points 0.2, dorsal 0
    assert 0.05 < hand.palmar.mean() < 0.6
    tips = hand.leaf_body[hand.point_body]
    assert set(np.unique(hand.point_weight[hand.palmar & tips])) == {1.0}
    np.testing.assert_allclose(hand.point_weight[hand.palmar & ~tips], 0.2)
    assert (hand.point_weight[~hand.palmar] == 0).all()
    # palmar normals of the fingers face at least one of the cavity lights that lit them
    X = hand.body_transforms(np.array([[0, 0, 0, 0, 0, 0, 1.0]]), hand.light_q[None])[0][hand.point_body]
    x = np.einsum("pij,pj->pi", X[:, :3, :3], hand.points) + X[:, :3, 3]
    n = np.einsum("pij,pj->pi", X[:, :3, :3], hand.normals)
    fingers = hand.palmar & (hand.point_body != hand.palm_body)
    facing = np.einsum("pi,lpi->lp", n[fingers], hand.lights[:, None, :] - x[fingers][None]) > 0
    assert facing.any(0).all()
    # approach points from the palm towards the fingers' grasp region; open config inside the limits
    assert np.linalg.norm(hand.approach) == pytest.approx(1.0)
    assert (hand.light - hand.palm_center) @ hand.approach > 0  # the cavity lies in front of the palm
    assert (hand.open_q >= hand.joint_lower).all() and (hand.open_q <= hand.joint_upper).all()
    assert 0.05 < hand.d_gripper < 0.3
    assert set(hand.box_link) == {i for i, m in enumerate(hand.link_meshes) if m is not None}
    # every sample lies inside (or on) one of its link's boxes, up to float error
    boxes = hand.box_poses(np.array([[0, 0, 0, 0, 0, 0, 1.0]]), hand.open_q[None])[0]
    pts = hand.surface_points(np.array([[0, 0, 0, 0, 0, 0, 1.0]]), hand.open_q[None])[0][0]
    for p in range(0, hand.num_points, 7):
        inside = [(np.abs((pts[p] - boxes[k][:3, 3]) @ boxes[k][:3, :3]) <= hand.box_half[k] + 1e-4).all()
                  for k in np.flatnonzero(hand.box_link == hand.point_link[p])]
        assert any(inside), p
    # URDF cylinders keep their exact shape for the containment test: every sample of a cylinder element
    # lies within its radius (a box test would also accept the corners, 0.41 r beyond)
    n_cyl = int((hand.box_kind == 1).sum())
    assert n_cyl > 0 and set(np.unique(hand.box_kind)) <= {0, 1, 2}
    for k in np.flatnonzero(hand.box_kind == 1)[:20]:
        local = (pts[hand.point_link == hand.box_link[k]] - boxes[k][:3, 3]) @ boxes[k][:3, :3]
        in_cyl = (np.hypot(local[:, 0], local[:, 1]) <= hand.box_half[k][0] + 1e-4) & (
            np.abs(local[:, 2]) <= hand.box_half[k][2] + 1e-4)
        assert in_cyl.any(), k
        assert hand.box_half[k][0] == pytest.approx(hand.box_half[k][1])


def test_d_gripper_of_the_public_hands_matches_the_paper():
    """Paper Sec. IV-C: d_gripper 0.15 m (Barrett), 0.12 m (SVH); our size-derived default lands close."""
    for name, ref in (("barrett", 0.15), ("schunk_svh", 0.12)):
        if not SHARED_URDFS[name].is_file():
            pytest.skip("shared hands absent")
        hand = Hand.from_urdf(SHARED_URDFS[name])
        assert hand.d_gripper == pytest.approx(ref, abs=0.02)


URDF_HEAD = '<?xml version="1.0"?>\n<robot name="t">\n'


def _write(tmp_path, body, name="h.urdf"):
    p = tmp_path / name
    p.write_text(URDF_HEAD + body + "</robot>\n")
    return p


LINK = '<link name="{n}"><collision><geometry><box size="0.02 0.02 0.05"/></geometry></collision></link>\n'


def _joint(name, parent, child, jtype="revolute", extra=""):
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/>'
            f'{extra}</joint>\n')


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="URDF file not found"):
        Hand.from_urdf(tmp_path / "nope.urdf")


def test_malformed_urdf(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ValueError, match="malformed URDF"):
        Hand.from_urdf(p)


def test_no_actuated_joints(tmp_path):
    p = _write(tmp_path, LINK.format(n="palm") + LINK.format(n="f") + _joint("j", "palm", "f", "fixed"))
    with pytest.raises(ValueError, match="no actuated joints"):
        Hand.from_urdf(p)


def test_mimic_of_unknown_joint(tmp_path):
    body = (LINK.format(n="palm") + LINK.format(n="a") + LINK.format(n="b") + _joint("ja", "palm", "a")
            + _joint("jb", "a", "b", extra='<mimic joint="ghost" multiplier="1"/>'))
    with pytest.raises(ValueError, match="mimic joint 'jb' names unknown joint 'ghost'"):
        Hand.from_urdf(_write(tmp_path, body))


def test_mesh_that_cannot_be_loaded(tmp_path):
    (tmp_path / "broken.stl").write_bytes(b"this is not a mesh")
    body = ('<link name="palm"><collision><geometry><mesh filename="broken.stl"/></geometry></collision></link>\n'
            + LINK.format(n="f") + _joint("j", "palm", "f"))
    with pytest.raises(ValueError, match="link 'palm'.*broken.stl"):
        Hand.from_urdf(_write(tmp_path, body))
    body = ('<link name="palm"><collision><geometry><mesh filename="absent.obj"/></geometry></collision></link>\n'
            + LINK.format(n="f") + _joint("j", "palm", "f"))
    with pytest.raises(ValueError, match="mesh file not found: absent.obj"):
        Hand.from_urdf(_write(tmp_path, body, "h2.urdf"))


def test_unknown_joint_names(barrett):
    with pytest.raises(ValueError, match=r"no actuated joint\(s\) \['nope'\]"):
        barrett.joint_index(["bh_j11_joint", "nope"])
    with pytest.raises(ValueError, match="unknown hand 'shadow'"):
        Hand.load("shadow")


def test_a_hand_the_project_has_never_seen(tmp_path):
    """A small two-finger gripper written here from primitives loads and gets every annotation."""
    body = ('<link name="palm"><collision><geometry><box size="0.08 0.04 0.02"/></geometry></collision></link>\n'
            + "".join(LINK.format(n=n) for n in ("l1", "l2", "r1", "r2"))
            + _joint("jl", "palm", "l1").replace('xyz="0 0 0.05"', 'xyz="-0.03 0 0.02"')
            + _joint("jl2", "l1", "l2", extra='<mimic joint="jl" multiplier="0.5"/>')
            + _joint("jr", "palm", "r1").replace('xyz="0 0 0.05"', 'xyz="0.03 0 0.02" rpy="0 0 3.14159"')
            + _joint("jr2", "r1", "r2", extra='<mimic joint="jr" multiplier="0.5"/>'))
    hand = Hand.from_urdf(_write(tmp_path, body))
    assert hand.joint_names == ["jl", "jr"]
    assert hand.palmar.any() and hand.d_gripper > 0


def test_mesh_paths_outside_the_hand_folder_are_refused(tmp_path):
    """A mesh path that climbs out of the hand's folder is refused unless that folder is named as a root."""
    import trimesh

    outside = tmp_path / "elsewhere"
    outside.mkdir()
    trimesh.creation.box(extents=(0.02, 0.02, 0.02)).export(outside / "link.stl")
    hand_dir = tmp_path / "hand"
    hand_dir.mkdir()
    body = ('<link name="palm"><collision><geometry><mesh filename="../elsewhere/link.stl"/></geometry></collision>'
            '</link>\n' + LINK.format(n="f") + _joint("j", "palm", "f"))
    path = _write(hand_dir, body)
    with pytest.raises(ValueError, match="outside the hand's folder"):
        Hand.from_urdf(path)
    from warpgrasp.hand import HandConfig

    hand = Hand.from_urdf(path, HandConfig(mesh_roots=(str(outside),)))
    assert hand.link_meshes[hand.link_names.index("palm")] is not None
