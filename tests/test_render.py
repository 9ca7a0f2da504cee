"""Tests of the headless ray-cast renderer and the pure-Python PNG writer/reader."""

import struct

import numpy as np
import pytest
import trimesh

from warpgrasp.render import annotate, arrow_mesh, read_png, render_grid, render_views, write_png

RED = (0.9, 0.15, 0.1)
BLUE = (0.1, 0.25, 0.9)
WHITE = np.array([255, 255, 255], dtype=np.uint8)


def _box(center, extents=(1.0, 1.0, 1.0)) -> trimesh.Trimesh:
    box = trimesh.creation.box(extents=extents)
    box.apply_translation(center)
    return box


def _near_hue(pixels: np.ndarray, color) -> np.ndarray:
    """Mask of lit pixels (..., 3) uint8 whose colour is a scaled copy of ``color`` (RGB in [0, 1])."""
    rgb = pixels.astype(np.float64)
    lit = rgb.max(axis=-1) > 20
    chroma = rgb / np.maximum(rgb.max(axis=-1, keepdims=True), 1.0)
    ref = np.asarray(color) / max(color)
    return lit & (np.abs(chroma - ref).max(axis=-1) < 0.08)


@pytest.mark.parametrize("shape", [(1, 1), (7, 13), (48, 64)])
def test_png_round_trip(tmp_path, shape):
    rng = np.random.default_rng(sum(shape))
    image = rng.integers(0, 256, size=(*shape, 3), dtype=np.uint8)
    path = write_png(tmp_path / "img.png", image)
    np.testing.assert_array_equal(read_png(path), image)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    length, tag = struct.unpack(">I4s", data[8:16])
    assert (length, tag) == (13, b"IHDR")
    width, height, depth, ctype = struct.unpack(">IIBB", data[16:26])
    assert (width, height, depth, ctype) == (shape[1], shape[0], 8, 2)
    assert data.endswith(b"IEND\xaeB`\x82")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["img.png"]  # no temporary file left behind


def test_png_rejects_bad_input(tmp_path):
    with pytest.raises(ValueError):
        write_png(tmp_path / "a.png", np.zeros((4, 4, 3), dtype=np.float32))
    with pytest.raises(ValueError):
        write_png(tmp_path / "b.png", np.zeros((4, 4), dtype=np.uint8))
    (tmp_path / "c.png").write_bytes(b"not a png")
    with pytest.raises(ValueError):
        read_png(tmp_path / "c.png")


@pytest.mark.parametrize("projection", ["orthographic", "perspective"])
def test_cube_centre_and_corner(projection):
    images = render_views([_box((0.0, 0.0, 0.0))], [RED], views=("front",), size=(48, 64), projection=projection)
    assert images.shape == (1, 48, 64, 3) and images.dtype == np.uint8
    image = images[0]
    assert not np.array_equal(image[24, 32], WHITE)
    assert _near_hue(image[24, 32], RED)
    for corner in (image[0, 0], image[0, -1], image[-1, 0], image[-1, -1]):
        np.testing.assert_array_equal(corner, WHITE)


def test_all_views_see_the_scene_and_shading_varies():
    images = render_views([_box((0.2, -0.1, 0.3), (1.0, 0.5, 0.3))], [RED], size=(32, 32), background=(0, 0, 0))
    assert images.shape == (4, 32, 32, 3)
    for image in images:
        assert _near_hue(image, RED).mean() > 0.2
    oblique = images[3][_near_hue(images[3], RED)]
    assert len(np.unique(oblique[:, 0])) >= 3  # three visible faces, shaded differently


def test_two_meshes_two_colours():
    meshes = [_box((-1.0, 0.0, 0.0)), (_box((1.0, 0.0, 0.0)).vertices, _box((1.0, 0.0, 0.0)).faces)]
    image = render_views(meshes, [RED, BLUE], views=("front",), size=(40, 80))[0]
    n_red, n_blue = _near_hue(image, RED).sum(), _near_hue(image, BLUE).sum()
    assert n_red > 0.1 * image[..., 0].size and n_blue > 0.1 * image[..., 0].size
    assert _near_hue(image[:, :40], RED).sum() > 0.9 * n_red  # red box on the left (x to the right in "front")
    assert _near_hue(image[:, 40:], BLUE).sum() > 0.9 * n_blue


def test_deterministic():
    cyl = trimesh.creation.cylinder(radius=0.3, height=1.0, sections=32)
    args = ([cyl, _box((0.5, 0.0, 0.0), (0.2, 0.2, 0.6))], [(0.7, 0.7, 0.7), BLUE])
    first = render_views(*args, size=(40, 40))
    np.testing.assert_array_equal(first, render_views(*args, size=(40, 40)))


def test_grid_layout():
    scenes = [([_box((0.0, 0.0, 0.0))], [RED]), ([_box((0.0, 0.0, 0.0))], [BLUE])]
    grid = render_grid(scenes, views=("front", "top", "oblique"), size=(20, 30), separator=2)
    assert grid.shape == (2 * 20 + 2, 3 * 30 + 2 * 2, 3)
    line = grid[20:22, :, :]
    assert (line == line[0, 0]).all() and not np.array_equal(line[0, 0], WHITE)
    assert _near_hue(grid[:20, :30], RED).any() and _near_hue(grid[22:, 64:], BLUE).any()


def test_bad_arguments():
    with pytest.raises(ValueError):
        render_views([], [])
    with pytest.raises(ValueError):
        render_views([_box((0, 0, 0))], [RED, BLUE])
    with pytest.raises(ValueError):
        render_views([_box((0, 0, 0))], [RED], views=("back-left",))
    with pytest.raises(ValueError):
        render_views([(np.zeros((0, 3)), np.zeros((0, 3), dtype=int))], [RED])


def test_annotate_adds_title_legend_and_labels():
    grid = np.full((2 * 40 + 2, 3 * 50 + 4, 3), 255, np.uint8)
    legend = [((1.0, 0.0, 0.0), "contacts"), ((0.0, 0.0, 1.0), "hand")]
    out = annotate(grid, "barrett on can.obj", legend, row_labels=["#1\neps 0.2", "#2"], col_labels=["a", "b", "c"],
                   tile=(40, 50))
    assert out.dtype == np.uint8 and out.shape[0] > grid.shape[0] and out.shape[1] > grid.shape[1]
    band = out[: out.shape[0] - grid.shape[0]]
    assert (band.max(axis=-1) < 80).any(), "the title is drawn"
    for color in ((255, 0, 0), (0, 0, 255)):
        assert (band == color).all(axis=-1).sum() >= 100, f"a legend swatch of {color}"
    assert (out[-grid.shape[0]:, : out.shape[1] - grid.shape[1]].max(axis=-1) < 80).any(), "row labels are drawn"
    with pytest.raises(ValueError, match="tile size"):
        annotate(grid, "t", row_labels=["x"])


def test_arrow_mesh_spans_start_to_end():
    arrow = arrow_mesh((0.0, 0.0, 0.0), (0.0, 0.1, 0.0), 0.004)
    assert arrow.bounds[0][1] == pytest.approx(0.0, abs=1e-9) and arrow.bounds[1][1] == pytest.approx(0.1)
    assert np.abs(arrow.vertices[:, [0, 2]]).max() <= 2.5 * 0.004 + 1e-9
    with pytest.raises(ValueError):
        arrow_mesh((0, 0, 0), (0, 0, 0), 0.01)
