"""Property tests (hypothesis) over random clouds, poses, joint vectors and files.

Covers: the planner's output contract on random clouds (joints inside the limits on every row, unit
quaternions, finite energies and epsilons, validity consistent with its diagnostics) and its determinism on
the CPU; the GraspSet file round trip; the NumPy transform helpers; the ObjectCloud constructors and their
errors; hand FK on the bundled and the shared hands (host NumPy against the Warp kernel, rigid motion).

The planner properties use a short configuration and few examples (a plan of a few starts takes a second or
two on the CPU); the NumPy ones run many more. ``database=None`` everywhere: no example database is kept (only
Hypothesis's own self-ignoring ``.hypothesis/`` cache). Planner properties and the shared hands are marked
``slow`` (most of their time is loading the hands, seconds each).
"""

from __future__ import annotations

import json
import math
import re
import tempfile
from pathlib import Path

import numpy as np
import pytest
import warp as wp
from conftest import SHARED_HANDS, bundled_hand
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from warpgrasp import transforms as tf
from warpgrasp.grasps import GraspSet
from warpgrasp.kernels import fk as kf
from warpgrasp.object import MIN_POINTS, ObjectCloud
from warpgrasp.planner import Planner, PlannerConfig

FAST = settings(max_examples=60, deadline=None, database=None)
"""Pure NumPy properties: many examples."""
MEDIUM = settings(max_examples=15, deadline=None, database=None,
                  suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
"""Hand FK and file round trips: a few milliseconds to a few tens of milliseconds each."""
SLOW = settings(max_examples=5, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
"""Planner properties: seconds per example on the CPU."""

TINY = dict(device="cpu", outer_iterations=2, inner_iterations=5, start_pushback_tries=1)
"""A short descent, then the approach and closing stages in full (with fewer steps of those, no grasp is
valid and the validity properties would test nothing): most starts on a 4-10 cm ellipsoid come out valid."""

BUNDLED = ["barrett", "schunk_svh"]
SHARED = sorted(p.name for p in SHARED_HANDS.glob("*") if p.is_dir()) if SHARED_HANDS.is_dir() else []


# ------------------------------------------------------------------------------------------------ strategies
def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


quaternions = (st.tuples(*[st.floats(-1.0, 1.0)] * 4).map(np.array)
               .filter(lambda q: np.linalg.norm(q) > 1e-2).map(_unit))
"""Unit quaternions (x, y, z, w), float64, every sign and the half turns (zero w) included."""

directions = (st.tuples(*[st.floats(-1.0, 1.0)] * 3).map(np.array)
              .filter(lambda v: np.linalg.norm(v) > 1e-2).map(_unit))
"""Unit 3-vectors, float64."""

positions = st.tuples(*[st.floats(-2.0, 2.0)] * 3).map(np.array)


@st.composite
def ellipsoids(draw, n=(MIN_POINTS, 600), axes=(0.01, 0.4), offset=1.0):
    """(points (N, 3), outward unit normals (N, 3)) float64 on a random ellipsoid of random size and centre."""
    num = draw(st.integers(*n))
    semi = np.array(draw(st.tuples(*[st.floats(*axes)] * 3)))
    centre = np.array(draw(st.tuples(*[st.floats(-offset, offset)] * 3)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    u = _unit(rng.normal(size=(num, 3)))
    return centre + semi * u, _unit(u / semi)  # the gradient of sum (x / a)^2 is along x / a^2 = u / a


# ------------------------------------------------------------------------------------------------ planner
_PLANNERS: dict = {}


def _planner(hand_name: str, rolls: int) -> Planner:
    key = (hand_name, rolls)
    if key not in _PLANNERS:
        _PLANNERS[key] = Planner(bundled_hand(hand_name), PlannerConfig(rolls=rolls, **TINY))
    return _PLANNERS[key]


@pytest.mark.slow
@SLOW
@given(hand_name=st.sampled_from(BUNDLED), rolls=st.integers(1, 2),
       cloud=ellipsoids(n=(200, 600), axes=(0.02, 0.05), offset=0.5),
       num_starts=st.integers(2, 8), seed=st.integers(0, 2**31 - 1))
def test_plan_rows_are_inside_the_limits_unit_and_finite(hand_name, rolls, cloud, num_starts, seed):
    """Every row of a plan, valid or not: joints in [lower, upper], unit quaternion, finite energy, finite
    eps >= 0, start points on the cloud, and ``valid`` implies the diagnostics it is built from."""
    planner = _planner(hand_name, rolls)
    hand, cfg = planner.hand, planner.config
    obj = ObjectCloud.from_points(*cloud)
    g = planner.plan(obj, num_starts=num_starts, seed=seed)

    assert len(g) == num_starts and g.joint_names == hand.joint_names
    assert g.joint_positions.shape == (num_starts, len(hand.joint_names))
    assert (g.joint_positions >= hand.joint_lower).all() and (g.joint_positions <= hand.joint_upper).all(), (
        g.joint_positions, hand.joint_lower, hand.joint_upper)
    assert np.isfinite(g.wrist_pose).all()
    np.testing.assert_allclose(np.linalg.norm(g.wrist_pose[:, 3:].astype(np.float64), axis=1), 1.0, atol=1e-5)
    assert np.isfinite(g.energy).all(), g.energy
    eps = g.extra["eps"]
    assert eps.shape == (num_starts,) and np.isfinite(eps).all() and (eps >= 0).all(), eps
    # the start points are distinct points of the cloud
    hits = (g.start_point[:, None, :] == obj.points[None, :, :]).all(-1)
    assert (hits.sum(1) >= 1).all() and len(np.unique(g.start_point, axis=0)) == num_starts
    # valid = converged, collision free, touching with >= min_contact_links links, in force closure
    v = g.valid
    assert (g.extra["converged"][v]).all() and not g.extra["start_dropped"][v].any()
    assert (g.extra["box_points"][v] == 0).all() and (g.extra["self_collisions"][v] == 0).all()
    assert (g.extra["contact_links"][v] >= cfg.min_contact_links).all()
    assert (eps[v] > cfg.min_epsilon).all()
    assert ((g.extra["roll_hypothesis"] >= 0) & (g.extra["roll_hypothesis"] < rolls)).all()
    assert g.meta["num_starts"] == num_starts and g.meta["seed"] == seed and g.meta["valid"] == g.num_valid


def _columns(g: GraspSet) -> dict:
    cols = {k: getattr(g, k) for k in ("wrist_pose", "joint_positions", "energy", "valid", "start_point")}
    cols.update(g.extra)
    return cols


def _assert_bitwise_equal(a: dict, b: dict):
    assert sorted(a) == sorted(b)
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        assert x.dtype == y.dtype and x.shape == y.shape, (k, x.dtype, y.dtype, x.shape, y.shape)
        assert x.tobytes() == y.tobytes(), f"column {k!r} differs: {x} vs {y}"


@pytest.mark.slow
@SLOW
@given(hand_name=st.sampled_from(BUNDLED), cloud=ellipsoids(n=(200, 500), axes=(0.02, 0.05), offset=0.3),
       num_starts=st.integers(2, 4), seed=st.integers(0, 2**31 - 1))
def test_same_seed_same_grasps_bitwise_on_the_cpu(hand_name, cloud, num_starts, seed):
    """Planning twice with the same seed (same planner, then a fresh one) gives bit-identical columns."""
    planner = _planner(hand_name, 1)
    obj = ObjectCloud.from_points(*cloud)
    first = planner.plan(obj, num_starts=num_starts, seed=seed)
    again = planner.plan(obj, num_starts=num_starts, seed=seed)
    fresh = Planner(planner.hand, planner.config).plan(ObjectCloud(obj.points.copy(), obj.normals.copy()),
                                                       num_starts=num_starts, seed=seed)
    _assert_bitwise_equal(_columns(first), _columns(again))
    _assert_bitwise_equal(_columns(first), _columns(fresh))
    strip = lambda m: {k: v for k, v in m.items() if k != "timings"}  # noqa: E731
    assert strip(first.meta) == strip(again.meta) == strip(fresh.meta)


# ------------------------------------------------------------------------------------------------ GraspSet files
_XML_TEXT = st.text(st.characters(blacklist_categories=("Cs", "Cc")), max_size=12)
"""Names a URDF can hold (XML text: no control characters, no surrogates)."""

_json_scalars = (st.none() | st.booleans() | st.integers(-2**62, 2**62)
                 | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=10))
_json = st.recursive(_json_scalars, lambda kids: st.lists(kids, max_size=4)
                     | st.dictionaries(st.text(max_size=8), kids, max_size=4), max_leaves=12)
_CORE_KEYS = {"wrist_pose", "joint_names", "joint_positions", "energy", "valid", "start_point", "meta"}
_extra_names = (st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,15}", fullmatch=True)
                | st.sampled_from(["eps", "bsm", "sim_success", "eps_planner", "penetration", "file", "path", "args",
                                   "allow_pickle"])).filter(lambda k: k not in _CORE_KEYS)
_extra_dtypes = st.sampled_from([np.float32, np.float64, np.int32, np.int64, np.bool_, np.uint8])


def _f32(shape):
    return hnp.arrays(np.float32, shape, elements=st.floats(allow_nan=False, width=32))


@st.composite
def grasp_sets(draw):
    g = draw(st.integers(1, 12))
    j = draw(st.integers(1, 8))
    names = draw(st.lists(_XML_TEXT, min_size=j, max_size=j))
    extra = {}
    for name in draw(st.lists(_extra_names, max_size=4, unique=True)):
        dtype = draw(_extra_dtypes)
        shape = (g,) + tuple(draw(st.lists(st.integers(1, 3), max_size=2)))
        elements = st.floats(allow_nan=False, width=32) if dtype == np.float32 else (
            st.floats(allow_nan=False) if dtype == np.float64 else None)
        extra[name] = draw(hnp.arrays(dtype, shape, elements=elements))
    meta = draw(st.dictionaries(st.text(max_size=8), _json, max_size=5))
    return GraspSet(draw(_f32((g, 7))), names, draw(_f32((g, j))), draw(_f32((g,))),
                    draw(hnp.arrays(np.bool_, (g,))), draw(_f32((g, 3))), meta, extra)


@MEDIUM
@given(gs=grasp_sets())
def test_graspset_save_load_round_trip_is_exact(gs):
    """Every column (core and extra, dtype and shape), the joint names and the metadata come back exactly."""
    expect_cols, expect_names, expect_meta = _columns(gs), list(gs.joint_names), json.loads(json.dumps(gs.meta))
    with tempfile.TemporaryDirectory() as tmp:
        path = gs.save(Path(tmp) / "grasps.npz")
        back = GraspSet.load(path)
        assert sorted(p.name for p in Path(tmp).iterdir()) == ["grasps.npz"], "temporary file left behind"
    _assert_bitwise_equal(_columns(back), expect_cols)
    assert back.joint_names == expect_names
    assert back.meta == expect_meta
    assert len(back) == len(gs) and back.num_valid == gs.num_valid


# ------------------------------------------------------------------------------------------------ transforms
@FAST
@given(q=quaternions)
def test_quaternion_matrix_round_trip(q):
    R = tf.quat_to_matrix(q)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    back = tf.matrix_to_quat(R)
    assert back[3] >= 0 and np.linalg.norm(back) == pytest.approx(1.0, abs=1e-12)
    assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 1e-9, (q, back)  # q and -q: one rotation
    np.testing.assert_allclose(tf.quat_to_matrix(back), R, atol=1e-12)


@FAST
@given(q=quaternions, scale=st.floats(1e-3, 1e3))
def test_quat_to_matrix_ignores_the_quaternion_norm(q, scale):
    np.testing.assert_allclose(tf.quat_to_matrix(scale * q), tf.quat_to_matrix(q), atol=1e-12)


@FAST
@given(a=quaternions, b=quaternions, p=directions)
def test_quaternion_product_is_matrix_product(a, b, p):
    """R(a b) = R(a) R(b), and rotating a vector by the product is rotating by b, then by a."""
    ab = tf.quat_multiply(a, b)
    assert np.linalg.norm(ab) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(tf.quat_to_matrix(ab), tf.quat_to_matrix(a) @ tf.quat_to_matrix(b), atol=1e-12)
    np.testing.assert_allclose(tf.quat_to_matrix(ab) @ p, tf.quat_to_matrix(a) @ (tf.quat_to_matrix(b) @ p),
                               atol=1e-12)
    conj = a * np.array([-1, -1, -1, 1.0])
    np.testing.assert_allclose(tf.quat_multiply(a, conj), [0, 0, 0, 1.0], atol=1e-12)


@FAST
@given(qa=quaternions, ta=positions, qb=quaternions, tb=positions)
def test_pose_matrix_round_trip_and_composition(qa, ta, qb, tb):
    """pose -> matrix -> pose, and the pose of T_a @ T_b is (R_a t_b + t_a, q_a q_b) up to the sign of q."""
    pa, pb = np.concatenate([ta, qa]), np.concatenate([tb, qb])
    Ta, Tb = tf.pose_to_matrix(pa), tf.pose_to_matrix(pb)
    np.testing.assert_allclose(tf.pose_to_matrix(tf.matrix_to_pose(Ta)), Ta, atol=1e-12)
    assert (Ta[3] == [0, 0, 0, 1]).all()
    comp = tf.matrix_to_pose(Ta @ Tb)
    np.testing.assert_allclose(comp[:3], tf.quat_to_matrix(qa) @ tb + ta, atol=1e-12)
    qab = tf.quat_multiply(qa, qb)
    assert min(np.abs(comp[3:] - qab).max(), np.abs(comp[3:] + qab).max()) < 1e-9
    seven = tf.matrix_to_transform7(np.stack([Ta, Tb]))
    assert seven.dtype == np.float32 and seven.shape == (2, 7)
    np.testing.assert_allclose(tf.pose_to_matrix(seven), np.stack([Ta, Tb]), atol=1e-6)


@FAST
@given(axis=directions, angle=st.floats(-10.0, 10.0))
def test_axis_angle_matrix_and_quaternion_agree(axis, angle):
    R = tf.axis_angle_matrix(axis, np.array([angle]))[0]
    np.testing.assert_allclose(R[:3, :3], tf.quat_to_matrix(tf.quat_from_axis_angle(axis, angle)), atol=1e-12)
    np.testing.assert_allclose(R[:3, :3] @ axis, axis, atol=1e-12)  # the axis is fixed
    assert np.trace(R[:3, :3]) == pytest.approx(1 + 2 * math.cos(angle), abs=1e-12)
    assert (R[3] == [0, 0, 0, 1]).all() and (R[:3, 3] == 0).all()


@st.composite
def direction_pairs(draw):
    """(a, b) unit vectors; b random, equal to +-a, or within a tiny angle of +-a."""
    a = draw(directions)
    kind = draw(st.sampled_from(["random", "same", "opposite", "near"]))
    if kind == "random":
        return a, draw(directions)
    if kind != "near":
        return a, a if kind == "same" else -a
    sign = draw(st.sampled_from([1.0, -1.0]))
    tilt = draw(st.floats(1e-9, 1e-2)) * draw(directions)
    return a, _unit(sign * a + tilt)


@FAST
@given(pair=direction_pairs(), scale=st.floats(0.1, 10.0))
def test_rotation_between_maps_a_onto_b(pair, scale):
    a, b = pair
    R = tf.rotation_between(scale * a, b)
    np.testing.assert_allclose(R @ a, b, atol=1e-9)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-9)


# ------------------------------------------------------------------------------------------------ ObjectCloud
def _assert_unit(normals: np.ndarray):
    assert normals.dtype == np.float32 and np.isfinite(normals).all()
    np.testing.assert_allclose(np.linalg.norm(normals.astype(np.float64), axis=1), 1.0, atol=1e-6)


@MEDIUM
@given(cloud=ellipsoids(), stretch=st.floats(0.1, 10.0), with_normals=st.booleans())
def test_random_clouds_build_with_unit_outward_normals(cloud, stretch, with_normals):
    """Given normals are kept (normalised, any length); missing ones are estimated facing away from the
    centroid (outward on an ellipsoid)."""
    points, normals = cloud
    obj = ObjectCloud.from_points(points, stretch * normals if with_normals else None)
    assert obj.points.dtype == np.float32 and obj.points.shape == points.shape
    np.testing.assert_array_equal(obj.points, points.astype(np.float32))
    _assert_unit(obj.normals)
    if with_normals:
        np.testing.assert_allclose(obj.normals, normals, atol=1e-6)
    else:
        side = np.einsum("ij,ij->i", obj.normals.astype(np.float64), points - points.mean(0))
        assert (side >= -1e-6 * np.linalg.norm(points - points.mean(0), axis=1)).all()
    assert obj.radius > 0 and (obj.extent > 0).all() and len(obj) == len(points)


@MEDIUM
@given(cloud=ellipsoids(n=(16, 300)), stretch=st.floats(0.1, 10.0), with_normals=st.booleans())
def test_rewrapping_a_cloud_is_exact(cloud, stretch, with_normals):
    """``ObjectCloud(o.points, o.normals)`` and ``save`` then ``from_file`` reproduce ``o`` bit for bit (so a
    saved cloud plans the same grasps)."""
    points, normals = cloud
    obj = ObjectCloud.from_points(points, stretch * normals if with_normals else None)
    again = ObjectCloud(obj.points, obj.normals.astype(np.float64))
    assert again.points.tobytes() == obj.points.tobytes() and again.normals.tobytes() == obj.normals.tobytes()
    with tempfile.TemporaryDirectory() as tmp:
        back = ObjectCloud.from_file(obj.save(Path(tmp) / "cloud"))
    assert back.points.tobytes() == obj.points.tobytes() and back.normals.tobytes() == obj.normals.tobytes()


@MEDIUM
@given(cloud=ellipsoids(n=(40, 400)), as_bool=st.booleans(), keep=st.floats(0.1, 1.0), seed=st.integers(0, 2**32 - 1))
def test_subset_keeps_rows_and_unit_normals(cloud, as_bool, keep, seed):
    """A bool mask or integer indices (repeats allowed) select exactly those rows, normals bit for bit."""
    obj = ObjectCloud.from_points(*cloud)
    n, rng = len(obj), np.random.default_rng(seed)
    if as_bool:
        mask = rng.random(n) < keep
        rows = np.flatnonzero(mask)
    else:
        mask = rows = rng.integers(0, n, max(MIN_POINTS, int(keep * 2 * n)))
    assume(len(rows) >= MIN_POINTS and len(np.unique(rows)) >= 3)
    sub = obj.subset(mask)
    np.testing.assert_array_equal(sub.points, obj.points[rows])
    np.testing.assert_array_equal(sub.normals, obj.normals[rows])
    _assert_unit(sub.normals)
    assert sub.source == obj.source and len(sub) == len(rows)
    with pytest.raises(ValueError, match=rf"needs at least {MIN_POINTS} points, got {MIN_POINTS - 1}$"):
        obj.subset(rows[: MIN_POINTS - 1])


@MEDIUM
@given(cloud=ellipsoids(n=(16, 300)), q=quaternions, t=positions)
def test_transformed_moves_points_and_rotates_unit_normals(cloud, q, t):
    obj = ObjectCloud.from_points(*cloud)
    R = tf.quat_to_matrix(q)
    moved = obj.transformed(R, t)
    _assert_unit(moved.normals)
    p64 = obj.points.astype(np.float64)
    np.testing.assert_allclose(moved.points, p64 @ R.T + t, atol=1e-5)
    np.testing.assert_allclose(moved.normals, obj.normals.astype(np.float64) @ R.T, atol=1e-6)
    back = moved.transformed(R.T, -R.T @ t)
    np.testing.assert_allclose(back.points, obj.points, atol=2e-5)
    np.testing.assert_allclose(back.normals, obj.normals, atol=2e-6)
    # distances between points are kept (rigid motion)
    i = np.arange(len(obj))
    j = np.roll(i, 1)
    np.testing.assert_allclose(np.linalg.norm(moved.points[i] - moved.points[j], axis=1),
                               np.linalg.norm(p64[i] - p64[j], axis=1), atol=2e-5)


def re_shape(shape: tuple) -> str:
    """``shape`` as a regular expression matching its text."""
    return re.escape(str(tuple(shape)))


_BAD_VALUES = st.sampled_from([np.nan, np.inf, -np.inf, 1e39, -1e300])


@MEDIUM
@given(cloud=ellipsoids(n=(16, 200)), data=st.data(), bad=_BAD_VALUES, direct=st.booleans())
def test_non_finite_points_or_normals_raise_naming_the_row(cloud, data, bad, direct):
    points, normals = cloud
    n = len(points)
    rows = sorted(data.draw(st.sets(st.integers(0, n - 1), min_size=1, max_size=5), label="bad rows"))
    col = data.draw(st.integers(0, 2), label="column")
    build = (lambda p, nr: ObjectCloud(p, nr)) if direct else ObjectCloud.from_points
    if data.draw(st.booleans(), label="in points"):
        points = points.copy()
        points[rows, col] = bad
        message = rf"^points has {len(rows)} rows with NaN or inf.*first at index {rows[0]}$"
    else:
        assume(not np.isfinite(bad))  # 1e39 is a fine normal component: normals are normalised in float64
        normals = normals.copy()
        normals[rows, col] = bad
        message = rf"^normals has {len(rows)} rows with NaN or inf; first at index {rows[0]}$"
    with pytest.raises(ValueError, match=message):
        build(points, normals)


@MEDIUM
@given(cloud=ellipsoids(n=(16, 100)), data=st.data())
def test_zero_normals_raise_naming_the_row(cloud, data):
    points, normals = cloud
    rows = sorted(data.draw(st.sets(st.integers(0, len(points) - 1), min_size=1, max_size=5)))
    normals = normals.copy()
    normals[rows] = 0.0
    with pytest.raises(ValueError, match=rf"normals has {len(rows)} zero-length vectors.*first at index {rows[0]}$"):
        ObjectCloud(points, normals)


_bad_point_shapes = st.one_of(
    st.tuples(st.integers(0, 50), st.integers(0, 6).filter(lambda k: k != 3)),
    st.tuples(st.integers(0, 50)),
    st.tuples(st.integers(1, 20), st.just(3), st.integers(1, 2)),
    st.just(()),
)


@MEDIUM
@given(shape=_bad_point_shapes)
def test_wrong_point_shapes_raise(shape):
    points = np.random.default_rng(0).normal(size=shape)
    with pytest.raises(ValueError, match=r"points must have shape \(N, 3\), got " + re_shape(np.shape(points))):
        ObjectCloud.from_points(points)
    with pytest.raises(ValueError, match=r"points must have shape \(N, 3\)"):
        ObjectCloud(points, np.ones(shape))


@MEDIUM
@given(cloud=ellipsoids(n=(16, 100)), extra=st.integers(-10, 10), cols=st.integers(1, 5))
def test_wrong_normal_shapes_raise(cloud, extra, cols):
    points, _ = cloud
    n = len(points)
    assume(n + extra >= 0 and (extra, cols) != (0, 3))
    normals = np.ones((n + extra, cols))
    with pytest.raises(ValueError, match=rf"normals must have shape \({n}, 3\) to match points, got "
                       + re_shape(normals.shape)):
        ObjectCloud(points, normals)


@MEDIUM
@given(n=st.integers(0, MIN_POINTS - 1), seed=st.integers(0, 100))
def test_too_few_or_no_points_raise(n, seed):
    points = np.random.default_rng(seed).normal(size=(n, 3))
    with pytest.raises(ValueError, match=rf"needs at least {MIN_POINTS} points, got {n}$"):
        ObjectCloud.from_points(points)
    with pytest.raises(ValueError, match=rf"needs at least {MIN_POINTS} points, got {n}$"):
        ObjectCloud(points, np.ones((n, 3)))


@MEDIUM
@given(n=st.integers(MIN_POINTS, 200), centre=positions, direction=directions, length=st.floats(0.01, 1.0),
       seed=st.integers(0, 2**32 - 1))
def test_coincident_and_collinear_points_raise(n, centre, direction, length, seed):
    rng = np.random.default_rng(seed)
    coincident = centre + 1e-6 * rng.uniform(-1, 1, (n, 3))
    with pytest.raises(ValueError, match=r"points are degenerate: bounding-box diagonal"):
        ObjectCloud.from_points(coincident)
    line = centre + length * rng.uniform(-1, 1, (n, 1)) * direction
    with pytest.raises(ValueError, match=r"points are degenerate: collinear"):
        ObjectCloud.from_points(line)


@MEDIUM
@given(cloud=ellipsoids(n=(16, 100)), q=quaternions, scale=st.floats(0.5, 2.0), flip=st.booleans())
def test_transformed_rejects_improper_rotations(cloud, q, scale, flip):
    obj = ObjectCloud.from_points(*cloud)
    R = tf.quat_to_matrix(q) * scale
    if flip:
        R = R @ np.diag([1.0, 1.0, -1.0])
    assume(flip or abs(scale - 1.0) > 1e-3)
    with pytest.raises(ValueError, match=r"rotation must be orthonormal with det \+1"):
        obj.transformed(R, np.zeros(3))
    with pytest.raises(ValueError, match=r"translation must be a finite \(3,\) vector"):
        obj.transformed(tf.quat_to_matrix(q), np.array([0.0, np.nan, 0.0]) if flip else np.zeros(4))


# ------------------------------------------------------------------------------------------------ hands
_LOADED: dict = {}


def _hand(name: str):
    """A bundled hand by name, or ``shared/<folder>``: the hand of that folder of ``../shared/hands``."""
    if not name.startswith("shared/"):
        return bundled_hand(name)
    if name not in _LOADED:
        from warpgrasp.hand import Hand

        _LOADED[name] = Hand.load(str(SHARED_HANDS / name.removeprefix("shared/")))
    return _LOADED[name]


_HAND_PARAMS = [pytest.param(n, id=n) for n in BUNDLED] + [
    pytest.param(f"shared/{n}", id=f"shared-{n}", marks=pytest.mark.slow) for n in SHARED]  # loading: seconds each
if not SHARED:
    _HAND_PARAMS.append(pytest.param("shared/*", id="shared-absent",
                                     marks=pytest.mark.skip(reason=f"{SHARED_HANDS} not present")))


@st.composite
def joint_vectors(draw, hand, batch=(1, 4)):
    """(B, J) float32 joint values inside the limits, the limits themselves included."""
    b = draw(st.integers(*batch))
    j = len(hand.joint_names)
    frac = st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, 1.0]))
    u = np.array(draw(st.lists(st.lists(frac, min_size=j, max_size=j), min_size=b, max_size=b)), np.float64)
    lo, hi = hand.joint_lower.astype(np.float64), hand.joint_upper.astype(np.float64)
    q = (lo + u * (hi - lo)).astype(np.float32)
    return np.clip(q, hand.joint_lower, hand.joint_upper)


@pytest.mark.parametrize("name", _HAND_PARAMS)
@settings(MEDIUM, max_examples=10)
@given(data=st.data())
def test_random_hand_configurations_fk_host_matches_device(name, data):
    """Random joints inside the limits and random wrist poses: surface points finite, normals unit, rigid
    motion of the wrist moves every sample rigidly, and the Warp FK kernel equals ``Hand.body_transforms``."""
    hand = _hand(name)
    q = data.draw(joint_vectors(hand), label="q")
    B = len(q)
    quats = np.stack([data.draw(quaternions, label="quat") for _ in range(B)])
    pos = np.stack([data.draw(positions, label="pos") for _ in range(B)])
    pose = np.concatenate([pos, quats], 1)

    pts, nrm = hand.surface_points(pose, q)
    assert pts.shape == nrm.shape == (B, hand.num_points, 3)
    assert np.isfinite(pts).all() and np.isfinite(nrm).all()
    np.testing.assert_allclose(np.linalg.norm(nrm.astype(np.float64), axis=-1), 1.0, atol=1e-5)
    # the wrist pose acts rigidly on the samples of the hand at the same joints
    local, local_n = hand.surface_points(np.tile([0, 0, 0, 0, 0, 0, 1.0], (B, 1)), q, dtype=np.float64)
    R = tf.quat_to_matrix(quats)
    np.testing.assert_allclose(pts, np.einsum("bij,bpj->bpi", R, local) + pos[:, None], atol=1e-5)
    np.testing.assert_allclose(nrm, np.einsum("bij,bpj->bpi", R, local_n), atol=1e-5)

    device = "cpu"
    hd, _ = hand.device_data(device)
    X = wp.zeros((B, hand.tree.num_bodies), dtype=wp.transform, device=device)
    wp.launch(kf.fk_bodies_kernel, X.shape, device=device,
              inputs=[hd, wp.array(pos.astype(np.float32), dtype=wp.vec3, device=device),
                      wp.array(quats.astype(np.float32), dtype=wp.quat, device=device),
                      wp.zeros(B, dtype=wp.vec3, device=device), wp.array(q, dtype=float, device=device)],
              outputs=[X])
    ref = hand.body_transforms(pose, q)
    got = tf.pose_to_matrix(X.numpy().astype(np.float64))
    np.testing.assert_allclose(got, ref, atol=2e-5)
    dpts = wp.zeros((B, hand.num_points), dtype=wp.vec3, device=device)
    dnrm = wp.zeros((B, hand.num_points), dtype=wp.vec3, device=device)
    wp.launch(kf.hand_points_kernel, dpts.shape, inputs=[hd, X], outputs=[dpts, dnrm], device=device)
    np.testing.assert_allclose(dpts.numpy(), pts, atol=2e-5)
    np.testing.assert_allclose(dnrm.numpy(), nrm, atol=2e-5)
