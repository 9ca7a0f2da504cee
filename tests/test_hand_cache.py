"""The on-disk cache of hand set-ups (warpgrasp.hand.cache): a cached load equals the build, entries follow
their inputs, and a corrupt, stale or unwritable entry never breaks a load."""

from __future__ import annotations

import threading

import numpy as np
import pytest
import trimesh

from warpgrasp.hand import Hand, HandConfig, setup
from warpgrasp.hand import cache as hand_cache

HEAD = '<?xml version="1.0"?>\n<robot name="t">\n'


def _gripper(folder, mesh=False):
    """A two-finger gripper of boxes (the palm a mesh file when ``mesh``)."""
    folder.mkdir(parents=True, exist_ok=True)
    if mesh:
        trimesh.creation.box(extents=(0.08, 0.04, 0.02)).export(folder / "palm.stl")
        palm = '<link name="palm"><collision><geometry><mesh filename="palm.stl"/></geometry></collision></link>\n'
    else:
        palm = '<link name="palm"><collision><geometry><box size="0.08 0.04 0.02"/></geometry></collision></link>\n'
    body = palm
    for f, x in (("l", -0.03), ("r", 0.03)):
        body += (f'<link name="{f}"><collision><origin xyz="0 0 0.025"/><geometry><box size="0.015 0.015 0.05"/>'
                 f'</geometry></collision></link>\n'
                 f'<joint name="j{f}" type="revolute"><parent link="palm"/><child link="{f}"/>'
                 f'<origin xyz="{x} 0 0.01" rpy="0 0 {0 if x < 0 else 3.14159}"/><axis xyz="0 1 0"/>'
                 f'<limit lower="-0.5" upper="1.2" effort="1" velocity="1"/></joint>\n')
    path = folder / "gripper.urdf"
    path.write_text(HEAD + body + "</robot>\n")
    return path


CONFIG = HandConfig(num_points=200)


def _assert_same(a: Hand, b: Hand):
    """Every attribute equal, arrays bit for bit with their dtype, link meshes vertex for vertex."""
    skip = {"tree", "_device_cache", "link_meshes", "name"}
    keys = set(vars(a)) - skip
    assert keys == set(vars(b)) - skip
    for k in sorted(keys):
        va, vb = getattr(a, k), getattr(b, k)
        if isinstance(va, np.ndarray):
            assert va.dtype == vb.dtype and va.shape == vb.shape and np.array_equal(va, vb), k
        else:
            assert type(va) is type(vb) and va == vb, k
    for ma, mb in zip(a.link_meshes, b.link_meshes, strict=True):
        assert (ma is None) == (mb is None)
        if ma is not None:
            for attr in ("vertices", "faces", "face_normals"):
                np.testing.assert_array_equal(getattr(ma, attr), getattr(mb, attr))


def _no_build(monkeypatch):
    """Make any set-up (not a cache read) fail."""
    def fail(*args, **kwargs):
        raise AssertionError("the hand was set up instead of read from the cache")

    monkeypatch.setattr(setup, "cavity_lights", fail)


def test_a_second_load_reads_the_entry_and_equals_the_build(tmp_path, hand_cache_dir, monkeypatch):
    urdf = _gripper(tmp_path / "hand", mesh=True)
    built = Hand.from_urdf(urdf, CONFIG)
    entries = list(hand_cache_dir.glob("*.npz"))
    assert len(entries) == 1 and entries[0].name.startswith("gripper-")
    assert (entries[0].stat().st_mode & 0o777) == 0o666 & ~_umask()
    with monkeypatch.context() as m:
        _no_build(m)
        cached = Hand.from_urdf(urdf, CONFIG, name="mine")
    assert cached.name == "mine" and cached.urdf_path == built.urdf_path
    _assert_same(built, cached)
    _assert_same(built, Hand.from_urdf(urdf, CONFIG, cache=False))


def _umask():
    import os

    mask = os.umask(0)
    os.umask(mask)
    return mask


@pytest.mark.parametrize("damage", ["truncated", "garbage", "empty", "stale key"])
def test_a_damaged_or_stale_entry_is_rebuilt(tmp_path, hand_cache_dir, damage):
    urdf = _gripper(tmp_path / "hand")
    built = Hand.from_urdf(urdf, CONFIG)
    (entry,) = hand_cache_dir.glob("*.npz")
    data = entry.read_bytes()
    if damage == "truncated":
        entry.write_bytes(data[: len(data) // 2])
    elif damage == "garbage":
        entry.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4)
    elif damage == "empty":
        entry.write_bytes(b"")
    else:  # a readable entry holding another key (e.g. written by other code under a colliding name)
        key = hand_cache.hand_key(built.tree, CONFIG)
        state = hand_cache.read(entry, key)
        assert state is not None
        assert hand_cache.write(entry, "0" * 64, state["arrays"], state["scalars"])
        assert hand_cache.read(entry, key) is None
    again = Hand.from_urdf(urdf, CONFIG)
    _assert_same(built, again)
    assert hand_cache.read(entry, hand_cache.hand_key(built.tree, CONFIG)) is not None, "the entry was rewritten"


def test_the_key_follows_urdf_meshes_settings_and_code(tmp_path, hand_cache_dir, monkeypatch):
    from warpgrasp.urdf import parse_urdf

    urdf = _gripper(tmp_path / "hand", mesh=True)
    key = hand_cache.hand_key(parse_urdf(urdf), CONFIG)
    assert key == hand_cache.hand_key(parse_urdf(urdf), HandConfig(num_points=200))
    assert key != hand_cache.hand_key(parse_urdf(urdf), HandConfig(num_points=201))
    assert key != hand_cache.hand_key(parse_urdf(urdf), HandConfig(num_points=200, approach=(0.0, 0.0, 1.0)))
    with monkeypatch.context() as m:
        m.setattr(hand_cache, "code_fingerprint", lambda: "edited set-up code")
        assert key != hand_cache.hand_key(parse_urdf(urdf), CONFIG)
    trimesh.creation.box(extents=(0.08, 0.04, 0.021)).export(urdf.parent / "palm.stl")
    mesh_key = hand_cache.hand_key(parse_urdf(urdf), CONFIG)
    assert mesh_key != key
    urdf.write_text(urdf.read_text() + "<!-- edited -->\n")
    assert hand_cache.hand_key(parse_urdf(urdf), CONFIG) not in (key, mesh_key)


def test_the_cache_can_be_switched_off(tmp_path, hand_cache_dir, monkeypatch):
    urdf = _gripper(tmp_path / "hand")
    Hand.from_urdf(urdf, CONFIG, cache=False)
    assert not hand_cache_dir.exists()
    monkeypatch.setenv("WARPGRASP_CACHE", "0")
    Hand.from_urdf(urdf, CONFIG)
    assert not hand_cache_dir.exists()
    monkeypatch.setenv("WARPGRASP_CACHE", "1")
    Hand.from_urdf(urdf, CONFIG)
    assert len(list(hand_cache_dir.glob("*.npz"))) == 1


def test_the_default_folder_is_the_user_cache(monkeypatch, tmp_path):
    monkeypatch.delenv("WARPGRASP_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert hand_cache.cache_dir() == tmp_path / "xdg" / "warpgrasp" / "hands"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert hand_cache.cache_dir() == tmp_path / "home" / ".cache" / "warpgrasp" / "hands"


def test_a_cache_folder_that_cannot_be_written_is_skipped(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("WARPGRASP_CACHE_DIR", str(blocker / "cache"))
    urdf = _gripper(tmp_path / "hand")
    hand = Hand.from_urdf(urdf, CONFIG)
    assert hand.palmar.any() and blocker.read_text() == "not a folder"


def test_concurrent_writers_leave_one_whole_entry(tmp_path, hand_cache_dir):
    urdf = _gripper(tmp_path / "hand")
    built = Hand.from_urdf(urdf, CONFIG)
    (entry,) = hand_cache_dir.glob("*.npz")
    key = hand_cache.hand_key(built.tree, CONFIG)
    arrays, scalars = built._derived_state()
    results = []
    threads = [threading.Thread(target=lambda: results.append(hand_cache.write(entry, key, arrays, scalars)))
               for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [True] * 8
    assert [p.name for p in hand_cache_dir.iterdir()] == [entry.name], "no temporary file is left"
    _assert_same(built, Hand.from_urdf(urdf, CONFIG))


def test_a_cached_bundled_hand_plans_measures_and_draws_like_the_built_one(tmp_path, hand_cache_dir, monkeypatch):
    """Everything that uses a Hand works from a cached load: the planner, the metrics (link meshes), the
    picture and the description; the plans are the same."""
    from warpgrasp import metrics
    from warpgrasp.assets import ASSETS_DIR
    from warpgrasp.object import ObjectCloud
    from warpgrasp.planner import Planner, PlannerConfig

    built = Hand.load("barrett")
    with monkeypatch.context() as m:
        _no_build(m)
        cached = Hand.load("barrett.urdf")
    assert cached.name == "barrett"
    obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "can.obj", num_points=512, seed=0)
    plans = [Planner(h, PlannerConfig(device="cpu")).plan(obj, num_starts=3, seed=0) for h in (built, cached)]
    np.testing.assert_array_equal(plans[0].wrist_pose, plans[1].wrist_pose)
    np.testing.assert_array_equal(plans[0].valid, plans[1].valid)
    pen = [metrics.penetration(p, h, obj.mesh) for p, h in zip(plans, (built, cached), strict=True)]
    np.testing.assert_array_equal(pen[0].object_in_hand, pen[1].object_in_hand)
    np.testing.assert_array_equal(pen[0].hand_in_object, pen[1].hand_in_object)
    assert cached.describe().splitlines()[1:] == built.describe().splitlines()[1:]
    assert cached.render(tmp_path / "hand.png", size=64).read_bytes()[:4] == b"\x89PNG"
