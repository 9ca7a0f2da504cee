"""Edge and corner samples of the hand's collision shapes (warpgrasp.hand.edges)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from warpgrasp.collision_host import shape_signed_distance_np
from warpgrasp.hand import Hand
from warpgrasp.hand.edges import edge_samples, shape_features
from warpgrasp.hand.model import HandConfig


def _extra(with_edges: Hand, plain: Hand) -> np.ndarray:
    """(P,) bool samples of ``with_edges`` that ``plain`` (the same hand without edge samples) lacks."""
    d = cKDTree(plain.points.astype(np.float64)).query(with_edges.points.astype(np.float64))[0]
    return d > 1e-7


def _shape_distance(hand: Hand, k: int, pts: np.ndarray) -> np.ndarray:
    T = hand.box_T[k].astype(np.float64)
    planes = hand.hull_planes[hand.hull_start[k] : hand.hull_start[k + 1]].astype(np.float64)
    return shape_signed_distance_np(int(hand.box_kind[k]), hand.box_half[k].astype(np.float64), planes,
                                    (pts - T[:3, 3]) @ T[:3, :3])


def test_shape_features_lie_on_corners_edges_and_rims():
    half = np.array([0.01, 0.02, 0.03])
    pts, nrm = shape_features(0, half)
    assert pts.shape == (20, 3)
    at_face = np.isclose(np.abs(pts), half).sum(1)
    assert (at_face[:8] == 3).all() and (at_face[8:] == 2).all()  # corners, then edge midpoints
    np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1.0)
    assert (np.einsum("ij,ij->i", pts, nrm) > 0).all()  # outward
    pts, _ = shape_features(1, np.array([0.01, 0.01, 0.02]))
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1]), 0.01)
    np.testing.assert_allclose(np.abs(pts[:, 2]), 0.02)
    assert len(shape_features(2, half)[0]) == 0 and len(shape_features(3, half)[0]) == 0


@pytest.mark.parametrize("name", ["parallel_jaw", "barrett"])
def test_edge_samples_join_the_hand_with_no_palmar_weight(name):
    plain = Hand.load(name, HandConfig(edge_samples=0), cache=False)
    hand = Hand.load(name, HandConfig(edge_samples=64), cache=False)
    extra = _extra(hand, plain)
    assert 0 < extra.sum() <= 64 and hand.num_points == plain.num_points + extra.sum()
    assert (hand.point_weight[extra] == 0).all() and not hand.palmar[extra].any()
    assert (np.diff(hand.point_link) >= 0).all()  # grouped by link, as the link ranges of the kernels need
    assert (hand.point_body == hand.tree.link_body[hand.point_link]).all()
    # the area samples, their weights and the rest of the set-up are those of the hand without edge samples
    np.testing.assert_array_equal(hand.points[~extra], plain.points)
    np.testing.assert_array_equal(hand.point_weight[~extra], plain.point_weight)
    assert hand.d_gripper == plain.d_gripper
    np.testing.assert_array_equal(hand.approach, plain.approach)
    for p in np.flatnonzero(extra):
        body = hand.point_body[p]
        mine = np.flatnonzero(hand.box_body == body)
        dist = np.array([_shape_distance(hand, k, hand.points[p : p + 1].astype(np.float64))[0] for k in mine])
        assert np.abs(dist).min() < 1e-6  # on one of its body's shapes ...
        assert dist.min() > -5e-4 - 1e-6  # ... and inside none of the others
        others = hand.points[(hand.point_body == body) & (np.arange(hand.num_points) != p)]
        assert np.linalg.norm(others - hand.points[p], axis=1).min() >= hand.config.edge_gap - 1e-6


def test_edge_samples_farthest_first_within_budget():
    hand = Hand.load("parallel_jaw", HandConfig(edge_samples=0), cache=False)
    one, _, _ = edge_samples(hand, budget=1, min_gap=0.0)
    many, _, link = edge_samples(hand, budget=1000, min_gap=0.002)
    assert len(one) == 1 and 1 < len(many) < 1000 and len(link) == len(many)
    # the first one taken is the feature farthest from the area samples of its body
    np.testing.assert_allclose(many[0], one[0])
    assert len(edge_samples(hand, budget=0, min_gap=0.002)[0]) == 0
    assert len(edge_samples(hand, budget=1000, min_gap=1.0)[0]) == 0  # every feature is nearer than 1 m


@pytest.mark.parametrize("bad", [dict(edge_samples=-1), dict(edge_samples=2.5), dict(edge_samples=True),
                                 dict(edge_gap=-0.001), dict(edge_gap=float("nan"))])
def test_edge_sample_settings_are_checked(bad):
    with pytest.raises(ValueError, match="HandConfig.edge_"):
        HandConfig(**bad)


def test_planned_grasps_keep_their_shape_edges_out_of_the_object():
    """With edge samples the validity test sees box corners and edges: no valid grasp sinks one into the true mesh
    deeper than the penetration tolerance (plus the cloud's own error)."""
    import trimesh

    from warpgrasp.assets import ASSETS_DIR
    from warpgrasp.object import ObjectCloud
    from warpgrasp.planner import Planner, PlannerConfig

    hand = Hand.load("barrett", HandConfig(edge_samples=256), cache=False)
    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "can.obj", num_points=2048, seed=0)
    cfg = PlannerConfig(device="cpu")
    grasps = Planner(hand, cfg).plan(obj, num_starts=16, seed=0)
    assert grasps.num_valid >= 4
    extra = _extra(hand, Hand.load("barrett", HandConfig(edge_samples=0), cache=False))
    for i in np.flatnonzero(grasps.valid):
        pts, _ = hand.surface_points(grasps.wrist_pose[i : i + 1], grasps.joint_positions[i : i + 1])
        depth = trimesh.proximity.signed_distance(obj.mesh, pts[0][extra].astype(np.float64))  # > 0 inside
        assert depth.max() <= cfg.penetration_tolerance + 0.001, f"grasp {i}: an edge {1000 * depth.max():.1f} mm deep"
