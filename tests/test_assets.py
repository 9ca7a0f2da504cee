"""Bundled assets: warpgrasp's own hand URDFs (Barrett BH8-282, Schunk SVH) and test objects."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yourdfpy

REPO = Path(__file__).resolve().parents[1]
ASSETS = REPO / "assets"
# In CI the public reference hands lie beside the checkout (../shared/hands); absent elsewhere -> skip.
SHARED_HANDS = REPO.parent / "shared" / "hands"

HANDS = {
    "barrett": {
        "ours": ASSETS / "hands" / "barrett" / "barrett.urdf",
        "public": SHARED_HANDS / "barrett" / "bh282.urdf",
        "root": "bh_base_link",
        "n_links": 10,
        "n_joints": 9,
        # yourdfpy's actuated order = file order, which follows the public URDF
        "actuated": ["bh_j32_joint", "bh_j11_joint", "bh_j12_joint", "bh_j22_joint"],
        "mimic": {
            "bh_j21_joint": ("bh_j11_joint", 1.0),
            "bh_j13_joint": ("bh_j12_joint", 0.3442622950819672),
            "bh_j23_joint": ("bh_j22_joint", 0.3442622950819672),
            "bh_j33_joint": ("bh_j32_joint", 0.3442622950819672),
        },
        "fixed": {"bh_j31_joint"},
        "n_geometry_links": 10,
    },
    "schunk_svh": {
        "ours": ASSETS / "hands" / "schunk_svh" / "schunk_svh.urdf",
        "public": SHARED_HANDS / "schunk_svh" / "svh_right.urdf",
        "root": "right_hand_base_link",
        "n_links": 31,
        "n_joints": 30,
        "actuated": [  # the SVH driver's channel order (= the public file's order)
            "right_hand_Thumb_Flexion",
            "right_hand_Thumb_Opposition",
            "right_hand_Index_Finger_Distal",
            "right_hand_Index_Finger_Proximal",
            "right_hand_Middle_Finger_Proximal",
            "right_hand_Middle_Finger_Distal",
            "right_hand_Ring_Finger",
            "right_hand_Pinky",
            "right_hand_Finger_Spread",
        ],
        "mimic": {
            "right_hand_j3": ("right_hand_Thumb_Flexion", 1.01511),
            "right_hand_j4": ("right_hand_Thumb_Flexion", 1.44889),
            "right_hand_j14": ("right_hand_Index_Finger_Distal", 1.0450),
            "right_hand_j15": ("right_hand_Middle_Finger_Distal", 1.0454),
            "right_hand_j12": ("right_hand_Ring_Finger", 1.3588),
            "right_hand_j16": ("right_hand_Ring_Finger", 1.42093),
            "right_hand_j13": ("right_hand_Pinky", 1.3588),
            "right_hand_j17": ("right_hand_Pinky", 1.42307),
            "right_hand_index_spread": ("right_hand_Finger_Spread", 0.5),
            "right_hand_ring_spread": ("right_hand_Finger_Spread", 0.5),
        },
        "fixed": {
            "right_hand_Thumb_Helper", "right_hand_f1", "right_hand_f2", "right_hand_f3", "right_hand_f4",
            "right_hand_j5", "right_hand_f5", "right_hand_f6", "right_hand_f7", "right_hand_f8",
            "right_hand_middle_spread_dummy",
        },
        "n_geometry_links": 23,
    },
}

OBJECTS = ["box", "can", "sphere", "bottle", "mug"]


@pytest.fixture(scope="module", params=sorted(HANDS))
def hand(request):
    spec = HANDS[request.param]
    return request.param, spec, yourdfpy.URDF.load(str(spec["ours"]))


def test_urdf_structure(hand):
    name, spec, urdf = hand
    assert urdf.base_link == spec["root"]
    assert len(urdf.robot.links) == spec["n_links"]
    assert len(urdf.robot.joints) == spec["n_joints"]
    assert urdf.actuated_joint_names == spec["actuated"]
    mimic = {j.name: (j.mimic.joint, j.mimic.multiplier, j.mimic.offset or 0.0) for j in urdf.robot.joints if j.mimic}
    assert set(mimic) == set(spec["mimic"])
    for jn, (ref, mult) in spec["mimic"].items():
        assert mimic[jn][0] == ref and mimic[jn][1] == pytest.approx(mult, abs=1e-12) and mimic[jn][2] == 0.0
    assert {j.name for j in urdf.robot.joints if j.type == "fixed"} == spec["fixed"]
    movable = {j.name for j in urdf.robot.joints if j.type != "fixed"}
    assert movable == set(spec["actuated"]) | set(spec["mimic"])
    for j in urdf.robot.joints:
        if j.type != "fixed":
            assert j.type == "revolute" and j.limit.lower < j.limit.upper
            assert j.limit.effort > 0 and j.limit.velocity > 0 and j.dynamics is not None


def test_urdf_geometry_is_our_primitives(hand):
    name, spec, urdf = hand
    root = ET.parse(spec["ours"]).getroot()
    assert root.find(".//mesh") is None, "our URDFs must not reference any mesh"
    n_geom = 0
    for link in root.findall("link"):
        col, vis = link.findall("collision"), link.findall("visual")
        assert len(col) == len(vis)
        for c in col + vis:
            assert c.find("geometry")[0].tag in ("box", "cylinder", "sphere")
        n_geom += bool(col)
        inertial = link.find("inertial")
        assert inertial is not None, link.get("name")
        m = float(inertial.find("mass").get("value"))
        i = inertial.find("inertia").attrib
        inertia = np.array([[float(i["ixx"]), float(i["ixy"]), float(i["ixz"])],
                            [float(i["ixy"]), float(i["iyy"]), float(i["iyz"])],
                            [float(i["ixz"]), float(i["iyz"]), float(i["izz"])]])
        ev = np.linalg.eigvalsh(inertia)
        assert m > 0 and ev.min() > 0 and ev.max() < 0.05, link.get("name")
        assert ev[0] + ev[1] >= ev[2] * (1 - 1e-3), link.get("name")  # triangle inequality
    assert n_geom == spec["n_geometry_links"]
    # the whole hand fits in a 0.5 m box in the zero pose
    pts = []
    for link in urdf.robot.links:
        T = urdf.get_transform(link.name, urdf.base_link)
        for c in link.collisions:
            pts.append((T @ c.origin)[:3, 3])
    pts = np.array(pts)
    assert np.ptp(pts, axis=0).max() < 0.5


def _public_or_skip(spec):
    if not spec["public"].exists():
        pytest.skip(f"public reference URDF not available: {spec['public']}")
    return yourdfpy.URDF.load(str(spec["public"]), load_meshes=False, build_collision_scene_graph=False)


def test_kinematics_equal_public(hand):
    name, spec, urdf = hand
    pub = _public_or_skip(spec)
    assert sorted(urdf.link_map) == sorted(pub.link_map)
    assert sorted(urdf.joint_map) == sorted(pub.joint_map)
    assert urdf.actuated_joint_names == pub.actuated_joint_names
    for jn, j in pub.joint_map.items():
        o = urdf.joint_map[jn]
        assert (o.parent, o.child, o.type) == (j.parent, j.child, j.type)
        np.testing.assert_allclose(o.origin, j.origin, atol=1e-12)
        if j.type != "fixed":
            np.testing.assert_allclose(o.axis, j.axis, atol=1e-12)
            assert (o.limit.lower, o.limit.upper) == pytest.approx((j.limit.lower, j.limit.upper), abs=1e-12)
            assert (o.mimic is None) == (j.mimic is None)
    rng = np.random.default_rng(0)
    names = urdf.actuated_joint_names
    lo = np.array([urdf.joint_map[n].limit.lower for n in names])
    hi = np.array([urdf.joint_map[n].limit.upper for n in names])
    for _ in range(10):
        cfg = dict(zip(names, lo + (hi - lo) * rng.random(len(names)), strict=True))
        urdf.update_cfg(cfg)
        pub.update_cfg(cfg)
        for ln in pub.link_map:
            np.testing.assert_allclose(urdf.get_transform(ln, urdf.base_link), pub.get_transform(ln, pub.base_link),
                                       atol=1e-6, err_msg=f"{name}: {ln}")


def test_newton_import_mimic(hand):
    newton = pytest.importorskip("newton")
    name, spec, _ = hand
    builder = newton.ModelBuilder()
    builder.add_urdf(str(spec["ours"]), floating=False)
    labels = [lab.split("/")[-1] for lab in builder.joint_label]
    mimic = {
        labels[i]: (labels[ref], float(builder.joint_mimic_coeffs[i][1]), float(builder.joint_mimic_coeffs[i][0]))
        for i, ref in enumerate(builder.joint_mimic_joint)
        if ref >= 0
    }
    assert set(mimic) == set(spec["mimic"])
    for jn, (ref, mult) in spec["mimic"].items():
        assert mimic[jn][0] == ref
        assert mimic[jn][1] == pytest.approx(mult, rel=1e-6) and mimic[jn][2] == 0.0
    assert builder.shape_count > 0


@pytest.mark.parametrize("name", OBJECTS)
def test_object_mesh(name):
    path = ASSETS / "objects" / f"{name}.obj"
    assert path.stat().st_size < 300 * 1024
    mesh = trimesh.load(str(path), force="mesh")
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume
    assert mesh.volume > 0
    assert mesh.extents.max() < 0.25 and mesh.extents.min() > 0.02
    assert np.linalg.norm(mesh.center_mass) < 1e-3  # centred on its centre of mass
    lo, hi = mesh.bounds[:, 2]
    assert lo < 0 < hi


def test_objects_complete():
    found = sorted(p.stem for p in (ASSETS / "objects").glob("*.obj"))
    assert found == sorted(OBJECTS)
