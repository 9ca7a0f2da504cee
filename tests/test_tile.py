"""Validation models tiled from one world (warpgrasp.sim.tile) and the collision-only URDF (sim.scene).

The tiled model must be Newton's finalized model, value by value: compared here for 5 worlds (the tiler itself
checked 3) on the bundled hands, a shared public hand when ``../shared/hands`` is there, and an object that
CoACD splits into several parts. A world-dependent value the rules cannot express must switch tiling off.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import trimesh
import warp as wp

from warpgrasp.sim import ValidationConfig
from warpgrasp.sim.scene import build_template, collision_urdf
from warpgrasp.sim.tile import ModelTiler

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = {n: ROOT / "assets" / "hands" / n / f"{n}.urdf" for n in ("barrett", "schunk_svh")}
DCLAW = ROOT.parent / "shared" / "hands" / "dclaw" / "dclaw_gripper.urdf"


class _Hand:
    def __init__(self, path: Path):
        import yourdfpy

        u = yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=False)
        self.name, self.urdf_path = path.stem, path
        self.joint_names = list(u.actuated_joint_names)


def _u_shape():
    parts = [trimesh.creation.box((0.02, 0.06, 0.06), transform=trimesh.transformations.translation_matrix((x, 0, 0)))
             for x in (-0.04, 0.04)]
    parts.append(trimesh.creation.box((0.10, 0.06, 0.02),
                                      transform=trimesh.transformations.translation_matrix((0, 0, -0.04))))
    return trimesh.util.concatenate(parts)


def _register(builder):
    import newton

    newton.solvers.SolverMuJoCo.register_custom_attributes(builder)


CASES = [("barrett", BUNDLED["barrett"], "coacd"), ("schunk_svh", BUNDLED["schunk_svh"], "convex_hull"),
         ("dclaw", DCLAW, "convex_hull")]


@pytest.mark.parametrize("name,urdf,collision", CASES, ids=[c[0] for c in CASES])
def test_tiled_model_equals_finalized(name, urdf, collision):
    if not urdf.is_file():
        pytest.skip(f"hand URDF missing: {urdf}")
    mesh = _u_shape() if collision == "coacd" else trimesh.creation.icosphere(2, radius=0.03)
    builder, layout = build_template(_Hand(urdf), mesh, ValidationConfig(object_collision=collision))
    tiler = ModelTiler(builder, "cpu", _register)
    assert tiler.ok, tiler.reason
    tiler.verify(5)  # raises on the first value that differs
    tiled, ref = tiler.model(5), tiler.finalized(5)
    assert tiled.world_count == 5 and tiled.body_count == ref.body_count and tiled.shape_count == ref.shape_count
    np.testing.assert_array_equal(tiled.shape_body.numpy(), ref.shape_body.numpy())
    np.testing.assert_array_equal(tiled.joint_q_start.numpy(), ref.joint_q_start.numpy())
    assert tiled.body_shapes == ref.body_shapes
    if collision == "coacd":
        assert sum(b == layout.obj_body for b in builder.shape_body) >= 3  # several convex parts, all tiled


class _WorldDependentTiler(ModelTiler):
    """Finalizes models with one value that is not one world's block repeated (the square of the count)."""

    def finalized(self, w):
        import warp as wp

        m = super().finalized(w)
        mass = m.body_mass.numpy()
        mass[0] = float(w * w)
        m.body_mass = wp.array(mass, dtype=wp.float32, device=m.device)
        return m


def test_tiling_is_refused_when_a_value_does_not_tile():
    builder, _ = build_template(_Hand(BUNDLED["barrett"]), trimesh.creation.box((0.05, 0.05, 0.05)),
                                ValidationConfig(object_collision="convex_hull"))
    tiler = _WorldDependentTiler(builder, "cpu", _register)
    assert not tiler.ok
    assert "body_mass" in tiler.reason


def test_collision_urdf_keeps_collisions_only(tmp_path):
    """No <visual> left, every <collision> kept, mesh paths absolute files; the template then has exactly the
    URDF's collision shapes (plus the object's)."""
    src = BUNDLED["schunk_svh"]
    out = collision_urdf(src, tmp_path)
    root, orig = ET.parse(out).getroot(), ET.parse(src).getroot()
    assert not list(root.iter("visual"))
    assert len(list(root.iter("collision"))) == len(list(orig.iter("collision"))) > 0
    for mesh in root.iter("mesh"):
        p = Path(mesh.get("filename"))
        assert p.is_absolute() and p.is_file(), p
    builder, layout = build_template(_Hand(src), trimesh.creation.box((0.05, 0.05, 0.05)),
                                     ValidationConfig(object_collision="convex_hull"))
    hand_shapes = sum(1 for b in builder.shape_body if b != layout.obj_body)
    assert hand_shapes == len(list(orig.iter("collision")))


def test_collision_urdf_names_a_malformed_file(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ValueError, match="not a readable URDF"):
        collision_urdf(bad, tmp_path)


class _BrokenTiler(ModelTiler):
    """A rule inference that meets a structure it cannot handle and raises (as a new Newton release might)."""

    def _infer(self, v1, v2, v3, path):
        raise TypeError("unexpected structure")


def test_an_unexpected_error_switches_tiling_off_with_a_warning(monkeypatch):
    """Validation does not fail when the tiler does: the tiler reports not ok with the error, and the
    Validator warns (naming it) and hands that tiler on, which WorldBatch then does not use."""
    from warpgrasp.sim import Validator
    from warpgrasp.sim import tile as tile_module

    builder, _ = build_template(_Hand(BUNDLED["barrett"]), trimesh.creation.box((0.05, 0.05, 0.05)),
                                ValidationConfig(object_collision="convex_hull"))
    broken = _BrokenTiler(builder, "cpu", _register)
    assert not broken.ok and "TypeError: unexpected structure" in broken.reason
    monkeypatch.setattr(tile_module, "ModelTiler", _BrokenTiler)
    hand = _Hand(BUNDLED["barrett"])
    hand.joint_lower = hand.joint_upper = hand.open_q = np.zeros(len(hand.joint_names), np.float32)
    v = Validator(hand, trimesh.creation.box((0.05, 0.05, 0.05)),
                  ValidationConfig(backend="mujoco-warp", object_collision="convex_hull"), device="cpu")
    v._builder = builder
    assert v._model_tiler(3) is None  # small models are finalized without a tiler
    with pytest.warns(RuntimeWarning, match="finalized world by world.*unexpected structure"):
        tiler = v._model_tiler(8)
    assert tiler is not None and not tiler.ok


def test_bvh_index_lists_compare_as_sets():
    """On CUDA Newton lists the BVH's enabled shapes in the order its atomic adds hand out slots, so the tiled and
    the finalized model's lists may be permutations of each other (the tiler then fell back to finalizing world by
    world); a permutation passes, another set does not."""
    from warpgrasp.sim import tile

    a = wp.array(np.array([0, 1, 2, 5, 7], np.uint32), dtype=wp.uint32, device="cpu")
    b = wp.array(np.array([5, 0, 7, 2, 1], np.uint32), dtype=wp.uint32, device="cpu")
    c = wp.array(np.array([5, 0, 7, 2, 3], np.uint32), dtype=wp.uint32, device="cpu")
    tile._compare_bvh_value(a, b, "model.bvh_shape_enabled")
    tile._compare_bvh_value(3, 3, "model.bvh_shape_count_enabled")
    with pytest.raises(tile._Mismatch, match="index list differs"):
        tile._compare_bvh_value(a, c, "model.bvh_shape_enabled")
    with pytest.raises(tile._Mismatch, match="differs"):
        tile._compare_bvh_value(3, 4, "model.bvh_shape_count_enabled")
