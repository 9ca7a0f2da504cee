"""Mirror completion of single-view clouds (warpgrasp.data.completion) on rendered table scenes of real meshes:
an analytic cylinder and a yawed box (always), the dev can (when /work/shared is there)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from conftest import SHARED
from scipy.spatial import cKDTree

from warpgrasp.data import complete_mirror, complete_view, mirror_score, view_clouds
from warpgrasp.object import ObjectCloud
from warpgrasp.render import look_at, pinhole_intrinsics, render_rgbd

SIZE = (240, 320)  # the scenes' default camera (SceneConfig.image_size, fov 55 deg)


def table_scene(mesh, azimuth_deg: float, elevation_deg: float = 45.0, distance: float = 0.5) -> dict:
    """One object on the table z = 0 (instance 1; table 0) seen by one camera: a ``load_scene``-like dict."""
    table = trimesh.creation.box(extents=(0.8, 0.8, 0.02))
    table.apply_translation((0.0, 0.0, -0.01))
    centre = np.array([0.0, 0.0, 0.04])
    az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
    eye = centre + distance * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    K, T = pinhole_intrinsics(*SIZE, 55.0), look_at(eye, centre)
    img = render_rgbd([table, mesh], [0, 1], K, T, SIZE, device="cpu")
    return {"depth": img["depth"], "instance": img["instance"], "intrinsics": K[None], "extrinsics": T[None]}


def cylinder():
    m = trimesh.creation.cylinder(radius=0.035, height=0.12, sections=64)
    m.apply_translation((0.01, -0.02, 0.06))  # standing on the table, axis at (0.01, -0.02)
    return m


def yawed_box():
    m = trimesh.creation.box(extents=(0.16, 0.06, 0.09))
    R = trimesh.transformations.rotation_matrix(np.radians(30.0), [0, 0, 1])
    R[:3, 3] = (0.0, 0.01, 0.045)
    m.apply_transform(R)
    return m


def shape_figures(mesh, cloud: ObjectCloud) -> tuple[float, float]:
    """(fraction of cloud points within 3 mm of the mesh, fraction of the mesh's surface above the table with
    a cloud point within 1 cm)."""
    _, dist, _ = trimesh.proximity.closest_point(mesh, cloud.points[::2])
    surf, _ = trimesh.sample.sample_surface_even(mesh, 2000, seed=0)
    surf = surf[surf[:, 2] > 0.002]  # the face on the table cannot be seen nor grasped
    return float(np.mean(dist < 0.003)), float(np.mean(cKDTree(cloud.points).query(surf)[0] < 0.01))


@pytest.fixture(scope="module")
def cyl_scene():
    m = cylinder()
    return m, table_scene(m, 20.0)


@pytest.mark.parametrize("make, azimuth, visible_cover, completed_cover", [
    (cylinder, 20.0, 0.65, 0.97),
    (cylinder, 200.0, 0.65, 0.97),
    (yawed_box, 20.0, 0.70, 0.95),  # one plane alone covers 0.77 here: the second (orthogonal) plane is needed
    (yawed_box, 110.0, 0.65, 0.83),
])
def test_completion_lies_on_the_true_surface_and_covers_the_hidden_side(make, azimuth, visible_cover, completed_cover):
    """The completed cloud stays on the true surface (> 95 % of its points within 3 mm) and covers clearly more
    of it than the single view (the fraction of the surface above the table with a point within 1 cm: about
    0.6 seen, > 0.83-0.97 completed)."""
    mesh = make()
    scene = table_scene(mesh, azimuth)
    part, _ = view_clouds(scene, 0, 0)
    comp, info = complete_view(scene, 0, 0)
    acc_part, cover_part = shape_figures(mesh, part)
    acc, cover = shape_figures(mesh, comp)
    assert acc_part > 0.99 and cover_part < visible_cover
    assert acc > 0.95, (acc, info)
    assert cover > completed_cover and cover > cover_part + 0.1, (cover_part, cover, info)
    assert len(comp) == info.visible_points + info.mirrored_points + info.support_points
    assert info.visible_points == len(part)
    np.testing.assert_array_equal(comp.points[: len(part)], part.points)  # the visible points first, unchanged
    assert abs(info.plane_normal[2]) < 1e-9 and abs(np.linalg.norm(info.plane_normal) - 1.0) < 1e-9  # vertical plane
    assert info.violation < 0.02 and info.mirrored_points > 0.9 * info.visible_points


def test_cylinder_plane_through_the_axis_facing_the_camera(cyl_scene):
    """For a cylinder every vertical plane through its axis is a symmetry plane; free space pins the offset to
    the axis, and the occlusion term picks the plane across the viewing direction (not the one along it,
    which would mirror the visible side onto itself). The second plane is the orthogonal one, also through
    the axis."""
    mesh, scene = cyl_scene
    axis = np.array([0.01, -0.02, 0.0])
    eye = scene["extrinsics"][0][:3, 3]
    view = axis - eye
    view[2] = 0.0
    comp, info = complete_view(scene, 0, 0, planes=1)
    n, d = info.plane_normal, info.plane_offset
    assert abs(n @ axis - d) < 0.003  # within 3 mm of the axis
    assert abs(n @ view) / np.linalg.norm(view) > np.cos(np.radians(25.0))
    assert info.second_normal is None and info.second_violation is None
    # mirrored normals stay outward (radial), and the mirrored side points lie on the hidden half
    mirror = slice(info.visible_points, info.visible_points + info.mirrored_points)
    mirrored, normals = comp.points[mirror], comp.normals[mirror]
    radial = mirrored[:, :2] - axis[:2]
    side = (np.linalg.norm(radial, axis=1) > 0.03) & (mirrored[:, 2] > 0.01) & (mirrored[:, 2] < 0.11)
    assert side.sum() > 200
    assert np.mean(np.einsum("ij,ij->i", normals[side, :2], radial[side]) > 0) > 0.98
    assert np.mean(radial[side] @ view[:2] > 0) > 0.9  # on the far side from the camera
    both, info2 = complete_view(scene, 0, 0)  # planes=2
    assert info2.plane_offset == d and info2.second_normal is not None and info2.second_violation <= 0.01
    assert abs(info2.second_normal @ n) < 1e-9 and abs(info2.second_normal @ axis - info2.second_offset) < 0.003
    first = info.visible_points + info.mirrored_points  # the first plane's cloud, extended (walls come last)
    np.testing.assert_array_equal(both.points[:first], comp.points[:first])


def test_free_space_score_rejects_wrong_planes(cyl_scene):
    """The violation score is not vacuous: the true plane (through the axis, across the view) is consistent,
    while the same orientation 3 cm towards the camera (mirror in front of the visible side) or 4 cm away
    (mirror beyond the silhouette, over the table the camera saw) and a plane beside the cylinder violate."""
    mesh, scene = cyl_scene
    part, _ = view_clouds(scene, 0, 0)
    depth, K, T, mask = scene["depth"][0], scene["intrinsics"][0], scene["extrinsics"][0], scene["instance"][0] == 1
    axis = np.array([0.01, -0.02, 0.0])
    view = axis - T[:3, 3]
    view[2] = 0.0
    n = view / np.linalg.norm(view)  # points away from the camera
    side = np.cross([0.0, 0.0, 1.0], n)
    v_true, o_true = mirror_score(part, depth, K, T, n, n @ axis, mask)
    assert v_true < 0.02 and o_true > 0.4
    for normal, offset in ((n, n @ axis - 0.03), (n, n @ axis + 0.04), (side, side @ axis + 0.06)):
        v, _ = mirror_score(part, depth, K, T, normal, offset, mask)
        assert v > 0.3, (normal, offset, v)
    v_low, _ = mirror_score(part, depth, K, T, n, n @ axis, mask, table_height=0.05)  # a table above the base
    assert v_low > 0.2


def test_completion_is_deterministic(cyl_scene):
    _, scene = cyl_scene
    a, ia = complete_view(scene, 0, 0, seed=3)
    b, ib = complete_view(scene, 0, 0, seed=3)
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.normals, b.normals)
    for field in ("plane_normal", "plane_offset", "violation", "occluded", "second_normal", "second_offset"):
        np.testing.assert_array_equal(getattr(ia, field), getattr(ib, field))
    c, _ = view_clouds(scene, 0, 0, seed=3, complete=True)  # the same completion through view_clouds
    np.testing.assert_array_equal(c.points, a.points)


def test_bad_input_is_named(cyl_scene):
    _, scene = cyl_scene
    part, _ = view_clouds(scene, 0, 0)
    depth, K, T = scene["depth"][0], scene["intrinsics"][0], scene["extrinsics"][0]
    with pytest.raises(ValueError, match="shows 0 pixels"):
        complete_view(scene, 0, 5)  # no such instance: empty mask
    few = dict(scene, instance=np.where(scene["instance"] == 1, 0, scene["instance"]))
    few["instance"][0][:1, :5] = 1  # five pixels of 'object 0'
    with pytest.raises(ValueError, match="need at least 16"):
        complete_view(few, 0, 0)
    with pytest.raises(ValueError, match="single view"):
        view_clouds(scene, [0, 0], 0, complete=True)
    with pytest.raises(ValueError, match="must be an ObjectCloud"):
        complete_mirror(part.points, depth, K, T)
    with pytest.raises(ValueError, match="depth must be an"):
        complete_mirror(part, depth[0], K, T)
    with pytest.raises(ValueError, match="intrinsics"):
        complete_mirror(part, depth, np.eye(2), T)
    with pytest.raises(ValueError, match="extrinsics"):
        complete_mirror(part, depth, K, np.eye(3))
    with pytest.raises(ValueError, match="mask must have"):
        complete_mirror(part, depth, K, T, np.ones((3, 3), bool))
    with pytest.raises(ValueError, match="table_normal"):
        complete_mirror(part, depth, K, T, table_normal=(0, 0, 0))
    with pytest.raises(ValueError, match="angle_step_deg"):
        complete_mirror(part, depth, K, T, angle_step_deg=0.0)
    with pytest.raises(ValueError, match="planes must be 1 or 2"):
        complete_mirror(part, depth, K, T, planes=3)
    with pytest.raises(ValueError, match="depth_tol must be >= 0"):
        complete_mirror(part, depth, K, T, depth_tol=-1.0)
    with pytest.raises(ValueError, match="crossing_band must be > 0"):
        complete_mirror(part, depth, K, T, crossing_band=0.0)
    with pytest.raises(ValueError, match="crossing_weight must be >= 0"):
        complete_mirror(part, depth, K, T, crossing_weight=-0.5)
    with pytest.raises(ValueError, match="support_cell must be > 0"):
        complete_mirror(part, depth, K, T, support=True, support_cell=0.0)
    with pytest.raises(ValueError, match=r"support_min_up must be in \[-1, 1\]"):
        complete_mirror(part, depth, K, T, support=True, support_min_up=1.5)
    pole = np.c_[np.tile([0.0, 5e-5], 10), np.zeros(20), np.linspace(0.0, 0.1, 20)]  # a vertical pole, 50 um thick
    with pytest.raises(ValueError, match="no horizontal extent"):
        complete_mirror(ObjectCloud(pole, np.tile([1.0, 0.0, 0.0], (20, 1))), depth, K, T)


@pytest.mark.skipif(not (SHARED / "objects" / "dev" / "ycb_002_master_chef_can.obj").is_file(),
                    reason="shared dev objects not present")
def test_dev_can_completion():
    """The YCB can (a scanned mesh, not a primitive) from a scene-like camera."""
    can = trimesh.load(SHARED / "objects" / "dev" / "ycb_002_master_chef_can.obj", force="mesh")
    can.apply_translation(-can.bounds.mean(0) + [0.0, 0.0, can.extents[2] / 2])
    scene = table_scene(can, 110.0, elevation_deg=55.0, distance=0.6)
    part, _ = view_clouds(scene, 0, 0)
    comp, info = complete_view(scene, 0, 0)
    acc_part, cover_part = shape_figures(can, part)
    acc, cover = shape_figures(can, comp)
    assert acc > 0.95 and cover > 0.8 and cover_part < 0.65, (acc, cover, cover_part, info)



@pytest.mark.skipif(not (SHARED / "objects" / "dev" / "ycb_006_mustard_bottle.obj").is_file(),
                    reason="shared dev objects not present")
def test_dev_mustard_plane_from_the_crossing_term():
    """The YCB mustard bottle, upright, from six azimuths: free space leaves many planes turned towards the
    camera unrefuted and the occlusion term alone (the default) picks planes up to 25 degrees off its symmetry
    planes (mirrored points a median 0.9-4.4 mm off the true surface, 3.8 mm over these views); the crossing
    term (visible normals perpendicular to the plane where the surface crosses it) brings them within 0.5-2.2
    mm (median 1.2 mm)."""
    bottle = trimesh.load(SHARED / "objects" / "dev" / "ycb_006_mustard_bottle.obj", force="mesh")
    bottle.apply_translation(-bottle.bounds.mean(0) + [0.0, 0.0, bottle.extents[2] / 2])
    errors = []
    for azimuth in range(0, 360, 60):
        comp, info = complete_view(table_scene(bottle, float(azimuth)), 0, 0, crossing_weight=0.5)
        _, dist, _ = trimesh.proximity.closest_point(bottle, comp.points[info.visible_points :: 3])
        errors.append(float(np.median(dist)))
    assert np.median(errors) < 0.002 and max(errors) < 0.003, np.round(1e3 * np.array(errors), 1)
    default, info = complete_view(table_scene(bottle, 120.0), 0, 0)  # the occlusion term alone: off the plane
    _, dist, _ = trimesh.proximity.closest_point(bottle, default.points[info.visible_points :: 3])
    assert np.median(dist) > 0.003, 1e3 * np.median(dist)


def test_support_walls_complete_the_sides_a_view_from_above_misses():
    """A box lying flat seen from nearly above shows its top and little of its sides, which mirroring about a
    vertical plane cannot add; the support walls (the object fills the column down to the table) do: they lie
    on the true sides, with horizontal outward normals, and cover them."""
    box = trimesh.creation.box(extents=(0.16, 0.09, 0.04))
    R = trimesh.transformations.rotation_matrix(np.radians(30.0), [0, 0, 1])
    R[:3, 3] = (0.0, 0.01, 0.02)
    box.apply_transform(R)
    scene = table_scene(box, 20.0, elevation_deg=80.0)
    surf, face = trimesh.sample.sample_surface_even(box, 3000, seed=0)
    sides = (surf[:, 2] > 0.004) & (surf[:, 2] < 0.036)

    def side_cover(cloud):
        return float(np.mean(cKDTree(cloud.points).query(surf[sides])[0] < 0.006))

    bare, info0 = complete_view(scene, 0, 0)  # support=False, the default
    comp, info = complete_view(scene, 0, 0, support=True)
    assert info0.support_points == 0 and len(bare) == info0.visible_points + info0.mirrored_points
    np.testing.assert_array_equal(comp.points[: len(bare)], bare.points)  # the walls come last
    assert side_cover(bare) < 0.6 and side_cover(comp) > 0.9, (side_cover(bare), side_cover(comp))
    walls, normals = comp.points[len(bare):], comp.normals[len(bare):]
    assert len(walls) == info.support_points > 100
    _, dist, tri = trimesh.proximity.closest_point(box, walls)
    assert np.mean(dist < 0.003) > 0.9, np.percentile(dist, [50, 90])
    np.testing.assert_allclose(normals[:, 2], 0.0, atol=1e-9)
    assert np.mean(np.einsum("ij,ij->i", normals, box.face_normals[tri]) > 0.9) > 0.85
    assert (walls[:, 2] > 0).all() and (walls[:, 2] < 0.04).all()


def test_view_obstacles_cover_the_table_behind_the_object(cyl_scene):
    """One camera sees no table behind the cylinder (its shadow) nor under it. ``view_clouds`` adds the table plane
    about the object to the obstacles (``table_plane``, default on): there the obstacles then lie within a grid step
    of every table point of the shadow, on z = 0, and no further than ``SUPPORT_RADIUS`` from the object; without
    it the shadow stays a hole."""
    from warpgrasp.data.partial import SUPPORT_RADIUS, SUPPORT_SPACING

    mesh, scene = cyl_scene
    eye = scene["extrinsics"][0][:3, 3]
    # table points in the cylinder's shadow: behind it along the camera's rays, within 6 cm of its axis
    axis = np.array([0.01, -0.02])
    away = axis - eye[:2]
    away /= np.linalg.norm(away)
    shadow = np.array([[*(axis + away * t + np.array([-away[1], away[0]]) * s), 0.0]
                       for t in np.linspace(0.045, 0.06, 4) for s in np.linspace(-0.01, 0.01, 3)])
    obj, seen = view_clouds(scene, 0, 0, table_plane=False)
    _, filled = view_clouds(scene, 0, 0)
    assert cKDTree(seen.points).query(shadow)[0].min() > 0.01  # a hole in what the camera sees
    d, idx = cKDTree(filled.points).query(shadow)
    assert d.max() <= SUPPORT_SPACING and np.abs(filled.points[idx, 2]).max() < 1e-9
    added = filled.points[len(seen.points):]
    assert len(filled.points) > len(seen.points) and np.allclose(added[:, 2], 0.0)
    assert (np.abs(added[:, :2] - obj.points.mean(0)[:2]).max(axis=1) <= SUPPORT_RADIUS + 1e-9).all()
    np.testing.assert_allclose(filled.normals[len(seen.points):], np.tile([0.0, 0.0, 1.0], (len(added), 1)))


def test_support_plane_needs_the_table_in_view_and_near_the_object(cyl_scene):
    """``support_plane`` spans the seen table's extent about the object: None when no camera pixel is table, or
    when the object's centre lies farther than ``radius`` outside that extent; ``view_clouds`` then adds nothing."""
    from warpgrasp.data.partial import support_plane

    _, scene = cyl_scene
    centre = np.array([0.01, -0.02, 0.03])
    plane = support_plane(scene, [0], centre)
    assert plane is not None and np.allclose(plane.points[:, 2], scene.get("table_height", 0.0))
    no_table = dict(scene, instance=np.where(scene["instance"] == 0, -1, scene["instance"]))
    assert support_plane(no_table, [0], centre) is None
    assert support_plane(scene, [0], centre + np.array([10.0, 0.0, 0.0]), radius=0.1) is None
