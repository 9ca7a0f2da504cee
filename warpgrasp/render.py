"""Headless previews of grasp scenes: Warp ray casting to RGB arrays, titles and legends, PNG files (Pillow).

All meshes of a scene are merged into one :class:`warp.Mesh`; every pixel of every view casts one ray
(:func:`warpgrasp.kernels.render.render_kernel`) and is shaded with its hit face's mesh colour. Cameras are placed
automatically so the whole scene is framed in each view. Z is up. Named views (the direction the camera looks in):

=========== ===================================================
``front``   along +y (x to the right, z up)
``side``    along -x (y to the right, z up)
``top``     along -z (x to the right, y up)
``oblique`` from the (1, -1, 1) direction towards the centre
=========== ===================================================

A view may also be given as a 3-vector: the direction from the scene centre towards the camera.

Example::

    img = render_grid([(meshes_a, colors_a), (meshes_b, colors_b)])   # 2 rows x 4 views
    write_png("/tmp/grasps.png", img)
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import trimesh
import warp as wp
from PIL import Image, ImageDraw, ImageFont, UnidentifiedImageError

from warpgrasp.kernels import render as _kernels

from . import transforms as tf
from .grasps import atomic_write

__all__ = ["VIEWS", "render_views", "render_grid", "render_rgbd", "instance_palette", "look_at", "pinhole_intrinsics",
           "annotate", "arrow_mesh", "write_png", "read_png"]

# name -> (direction from the scene centre towards the camera, up hint)
VIEWS = {
    "front": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    "side": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "top": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    "oblique": ((1.0, -1.0, 1.0), (0.0, 0.0, 1.0)),
}
DEFAULT_VIEWS = ("front", "side", "top", "oblique")
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _mesh_arrays(mesh) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (N, 3) float64 [m], faces (F, 3) int64) of a trimesh-like object or a (vertices, faces) pair."""
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        verts, faces = mesh.vertices, mesh.faces
    else:
        verts, faces = mesh
    verts = np.asarray(verts, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if faces.size and (faces.min() < 0 or faces.max() >= len(verts)):
        raise ValueError("face indices out of range of the vertex array")
    return verts, faces


def _merge(meshes, colors) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Merge meshes into one triangle soup.

    Returns:
        vertices (N, 3) float64 [m], faces (F, 3) int32, face_mesh (F,) int32 source-mesh index of each face,
        colors (M, 3) float32 RGB in [0, 1].
    """
    meshes = list(meshes)
    if not meshes:
        raise ValueError("render needs at least one mesh")
    colors = np.clip(np.asarray(colors, dtype=np.float32).reshape(-1, 3), 0.0, 1.0)
    if len(colors) != len(meshes):
        raise ValueError(f"got {len(meshes)} meshes but {len(colors)} colours")
    verts, faces, owner, offset = [], [], [], 0
    for k, mesh in enumerate(meshes):
        v, f = _mesh_arrays(mesh)
        verts.append(v)
        faces.append(f + offset)
        owner.append(np.full(len(f), k, dtype=np.int32))
        offset += len(v)
    faces = np.concatenate(faces).astype(np.int32)
    if len(faces) == 0:
        raise ValueError("the meshes have no faces")
    return np.concatenate(verts), faces, np.concatenate(owner), colors


def _view_basis(view) -> np.ndarray:
    """Camera-to-world rotation (3, 3), columns right, up, back, of a named view or an eye direction."""
    if isinstance(view, str):
        if view not in VIEWS:
            raise ValueError(f"unknown view {view!r}; expected one of {sorted(VIEWS)} or a 3-vector")
        eye, up = VIEWS[view]
    else:
        eye, up = view, (0.0, 0.0, 1.0)
    back = np.asarray(eye, dtype=np.float64).reshape(3)
    norm = np.linalg.norm(back)
    if not norm > 0.0:
        raise ValueError(f"view direction {view!r} has zero length")
    back = back / norm
    up = np.asarray(up, dtype=np.float64)
    if abs(back @ up) > 0.999:
        up = np.array([0.0, 1.0, 0.0])
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    return np.stack([right, np.cross(back, right), back], axis=1)


def _cameras(points, views, height, width, projection, fov_deg, margin):
    """Place one camera per view so that ``points`` (N, 3) [m] are framed with a relative ``margin``.

    Orthographic cameras are fitted to the extent of the points projected on the image plane; perspective cameras
    frame the bounding sphere.

    Returns:
        origins (V, 3) [m], bases (V, 3, 3), scales (V,) (half-height [m] or tan(fov_y / 2)), max_t [m].
    """
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = 0.5 * (lo + hi)
    radius = max(float(np.linalg.norm(points - centre, axis=1).max()), 1e-6)
    tan_half = np.tan(np.radians(fov_deg) / 2.0)
    if projection == "perspective":  # distance at which the bounding sphere fits the narrower image side
        dist = radius * (1.0 + margin) / np.sin(np.arctan(tan_half * min(1.0, width / height)))
    elif projection == "orthographic":  # rays start on a plane outside the bounding sphere
        dist = 2.0 * radius
    else:
        raise ValueError(f"projection must be 'orthographic' or 'perspective', got {projection!r}")
    origins, bases, scales = [], [], []
    for view in views:
        basis = _view_basis(view)
        if projection == "perspective":
            origins.append(centre + dist * basis[:, 2])
            scales.append(tan_half)
        else:
            local = (points - centre) @ basis[:, :2]  # (N, 2) right, up coordinates
            lo2, hi2 = local.min(axis=0), local.max(axis=0)
            mid = 0.5 * (lo2 + hi2)
            half_x, half_y = 0.5 * (hi2 - lo2)
            half = max(half_y, half_x * height / width, 1e-3 * radius) * (1.0 + margin)
            origins.append(centre + basis[:, :2] @ mid + dist * basis[:, 2])
            scales.append(half)
        bases.append(basis)
    max_t = float(dist + 2.0 * radius) * 1.01
    return np.array(origins), np.array(bases), np.array(scales, dtype=np.float32), max_t


def render_views(
    meshes,
    colors,
    views=DEFAULT_VIEWS,
    size: tuple[int, int] = (320, 320),
    background=(1.0, 1.0, 1.0),
    device=None,
    *,
    projection: str = "orthographic",
    fov: float = 35.0,
    margin: float = 0.1,
    supersample: int = 1,
) -> np.ndarray:
    """Render one scene from several viewpoints.

    Args:
        meshes: list of ``trimesh.Trimesh`` (anything with ``vertices`` and ``faces``) or (vertices (N, 3) [m],
            faces (F, 3)) pairs, in the world frame.
        colors: one RGB colour in [0, 1] per mesh, (M, 3).
        views: names from :data:`VIEWS` and/or 3-vectors (direction from the scene centre towards the camera).
        size: (height, width) of each view [px].
        background: RGB in [0, 1] of pixels that hit nothing.
        device: Warp device; None for Warp's default.
        projection: ``"orthographic"`` (tight framing per view) or ``"perspective"``.
        fov: vertical field of view of the perspective camera [deg].
        margin: free border around the scene, relative to its size.
        supersample: render at this many times the resolution and average down (anti-aliasing).

    Returns:
        (V, H, W, 3) uint8 images.

    Raises:
        ValueError: no meshes, no faces, colour count mismatch, unknown view or projection.
    """
    verts, faces, face_mesh, cols = _merge(meshes, colors)
    views = list(views)
    if not views:
        raise ValueError("render needs at least one view")
    height, width = (int(s) for s in size)
    ss = int(supersample)
    if height < 1 or width < 1 or ss < 1:
        raise ValueError(f"bad size {size} or supersample {supersample}")
    origins, bases, scales, max_t = _cameras(verts, views, height, width, projection, fov, margin)
    device = wp.get_device(device)
    mesh = wp.Mesh(
        points=wp.array(verts, dtype=wp.vec3, device=device),
        indices=wp.array(faces.reshape(-1), dtype=wp.int32, device=device),
    )
    out_rgb = wp.empty((len(views), height * ss, width * ss), dtype=wp.vec3, device=device)
    wp.launch(
        _kernels.render_kernel,
        dim=out_rgb.shape,
        inputs=[
            mesh.id,
            wp.array(face_mesh, dtype=wp.int32, device=device),
            wp.array(cols, dtype=wp.vec3, device=device),
            wp.array(origins, dtype=wp.vec3, device=device),
            wp.array(bases, dtype=wp.mat33, device=device),
            wp.array(scales, dtype=wp.float32, device=device),
            int(projection == "perspective"),
            max_t,
            wp.vec3(*np.clip(np.asarray(background, dtype=np.float32).reshape(3), 0.0, 1.0)),
        ],
        outputs=[out_rgb],
        device=device,
    )
    rgb = out_rgb.numpy()
    if ss > 1:
        rgb = rgb.reshape(len(views), height, ss, width, ss, 3).mean(axis=(2, 4))
    return (np.clip(rgb, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def pinhole_intrinsics(height: int, width: int, fov_y_deg: float) -> np.ndarray:
    """(3, 3) float64 pinhole intrinsics K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] [px] of an ``height`` x
    ``width`` image with vertical field of view ``fov_y_deg`` [deg], square pixels, centred principal point."""
    if height < 1 or width < 1 or not 0.0 < fov_y_deg < 180.0:
        raise ValueError(f"bad camera: size {height}x{width}, fov {fov_y_deg} deg")
    f = 0.5 * height / np.tan(np.radians(fov_y_deg) / 2.0)
    return np.array([[f, 0.0, 0.5 * width], [0.0, f, 0.5 * height], [0.0, 0.0, 1.0]])


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """(4, 4) float64 camera-to-world transform of an OpenCV camera (x right, y down, z forward) at ``eye``
    (3,) [m] looking at ``target`` (3,) [m], image up as close to ``up`` as possible."""
    eye, target = np.asarray(eye, np.float64).reshape(3), np.asarray(target, np.float64).reshape(3)
    z = target - eye
    if not np.linalg.norm(z) > 0.0:
        raise ValueError("look_at: eye and target coincide")
    z /= np.linalg.norm(z)
    up = np.asarray(up, np.float64).reshape(3)
    if abs(z @ up) > 0.999 * np.linalg.norm(up):
        up = np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    T[:3, 3] = eye
    return T


def instance_palette(n: int) -> np.ndarray:
    """(n, 3) float RGB in [0.1, 0.9], well-separated colours for instance ids (golden-ratio hues)."""
    hue = (np.arange(n) * 0.61803398875 + 0.1) % 1.0
    return np.stack([0.5 + 0.4 * np.cos(2 * np.pi * (hue + k / 3.0)) for k in range(3)], 1)


def render_rgbd(meshes, instance_ids, intrinsics, cam_to_world, size: tuple[int, int], colors=None, device=None,
                max_depth: float = 10.0) -> dict:
    """Simulated RGB-D cameras with per-pixel instance ids (the ``kernels.render.rgbd_kernel`` ray caster).

    Args:
        meshes: list of M meshes (trimesh or (vertices, faces) pairs) in the world frame [m].
        instance_ids: (M,) int >= 0, the instance id written for each mesh's pixels.
        intrinsics: (3, 3) or (V, 3, 3) pinhole matrices [px].
        cam_to_world: (4, 4) or (V, 4, 4) OpenCV camera-to-world transforms (see :func:`look_at`).
        size: (height, width) [px].
        colors: (max id + 1, 3) RGB in [0, 1] per instance id; None: a fixed palette.
        device: Warp device.
        max_depth: farthest hit [m].

    Returns:
        dict with ``depth`` (V, H, W) float32 [m] (z along the optical axis, 0 = no hit), ``rgb`` (V, H, W, 3)
        uint8, ``instance`` (V, H, W) int32 (-1 = no hit).
    """
    ids = np.asarray(instance_ids, np.int64).reshape(-1)
    verts, faces, face_mesh, _ = _merge(meshes, np.zeros((len(ids), 3)))
    if len(ids) and ids.min() < 0:
        raise ValueError("instance ids must be >= 0")
    n_ids = int(ids.max()) + 1
    if colors is None:
        colors = instance_palette(n_ids)
    colors = np.asarray(colors, np.float32).reshape(-1, 3)
    if len(colors) < n_ids:
        raise ValueError(f"need {n_ids} instance colours, got {len(colors)}")
    Ks = np.asarray(intrinsics, np.float64).reshape(-1, 3, 3)
    Ts = np.asarray(cam_to_world, np.float64).reshape(-1, 4, 4)
    if len(Ks) == 1:
        Ks = np.repeat(Ks, len(Ts), axis=0)
    if len(Ks) != len(Ts):
        raise ValueError(f"{len(Ks)} intrinsics for {len(Ts)} cameras")

    xf = np.concatenate([Ts[:, :3, 3], tf.matrix_to_quat(Ts[:, :3, :3])], 1).astype(np.float32)
    height, width = (int(s) for s in size)
    device = wp.get_device(device)
    mesh = wp.Mesh(points=wp.array(verts, dtype=wp.vec3, device=device),
                   indices=wp.array(faces.reshape(-1), dtype=wp.int32, device=device))
    shape = (len(Ts), height, width)
    depth = wp.zeros(shape, dtype=float, device=device)
    rgb = wp.zeros(shape, dtype=wp.vec3, device=device)
    inst = wp.zeros(shape, dtype=wp.int32, device=device)
    wp.launch(_kernels.rgbd_kernel, dim=shape,
              inputs=[mesh.id, wp.array(ids[face_mesh].astype(np.int32), dtype=wp.int32, device=device),
                      wp.array(colors, dtype=wp.vec3, device=device),
                      wp.array(Ks.astype(np.float32), dtype=wp.mat33, device=device),
                      wp.array(xf, dtype=wp.transform, device=device), float(max_depth)],
              outputs=[depth, rgb, inst], device=device)
    return {"depth": depth.numpy().astype(np.float32), "instance": inst.numpy().astype(np.int32),
            "rgb": (np.clip(rgb.numpy(), 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)}


def render_grid(
    scenes,
    views=DEFAULT_VIEWS,
    size: tuple[int, int] = (320, 320),
    background=(1.0, 1.0, 1.0),
    device=None,
    *,
    separator: int = 2,
    separator_color=(0.6, 0.6, 0.6),
    **kwargs,
) -> np.ndarray:
    """Tile several scenes x views into one image: one row per scene, one column per view.

    Args:
        scenes: list of (meshes, colors) pairs, as taken by :func:`render_views`.
        views, size, background, device: as in :func:`render_views`.
        separator: width of the lines between tiles [px].
        separator_color: RGB in [0, 1] of those lines.
        **kwargs: passed on to :func:`render_views` (projection, fov, margin, supersample).

    Returns:
        (S H + (S - 1) separator, V W + (V - 1) separator, 3) uint8 image.
    """
    scenes = list(scenes)
    if not scenes:
        raise ValueError("render_grid needs at least one scene")
    views = list(views)
    height, width = (int(s) for s in size)
    sep = int(separator)
    rows, cols = len(scenes), len(views)
    line = (np.clip(np.asarray(separator_color, dtype=np.float64), 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    grid = np.empty((rows * height + (rows - 1) * sep, cols * width + (cols - 1) * sep, 3), dtype=np.uint8)
    grid[:] = line
    for r, (meshes, colors) in enumerate(scenes):
        tiles = render_views(meshes, colors, views, (height, width), background, device, **kwargs)
        for c, tile in enumerate(tiles):
            y, x = r * (height + sep), c * (width + sep)
            grid[y : y + height, x : x + width] = tile
    return grid


def _font(size: int):
    """Pillow's default font at ``size`` px (the scalable one of Pillow >= 10.1, else its bitmap font)."""
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: one bitmap size
        return ImageFont.load_default()


def annotate(image: np.ndarray, title: str, legend=(), row_labels=(), col_labels=(), tile=None,
             separator: int = 2) -> np.ndarray:
    """Add a title, a legend and row / column labels around a :func:`render_grid` image.

    Args:
        image: (H, W, 3) uint8 grid of S rows x V columns of tiles.
        title: one line above everything.
        legend: (RGB in [0, 1], text) pairs drawn as colour swatches under the title.
        row_labels: S strings (lines separated by ``\n``) drawn in a column left of each row.
        col_labels: V strings drawn above each column.
        tile: (height, width) of one tile [px]; needed for row and column labels.
        separator: width of the lines between tiles [px], as given to :func:`render_grid`.

    Returns:
        (H', W', 3) uint8: the grid with a white band above (title, legend, column labels) and, with row labels,
        one on the left.
    """
    image = np.asarray(image, np.uint8)
    big, small = _font(16), _font(12)
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))

    def text_width(text, font):
        return max((probe.textlength(line, font=font) for line in str(text).split("\n")), default=0.0)

    left = int(max((text_width(t, small) for t in row_labels), default=0.0)) + 14 if row_labels else 0
    legend_w = [int(text_width(t, small)) + 30 for _, t in legend]
    width = max(image.shape[1] + left, int(text_width(title, big)) + 16, sum(legend_w) + 16)
    lines_of_legend, x = 1 if legend else 0, 8
    for w in legend_w:  # wrap the legend onto more lines when it is wider than the picture
        if x + w > width - 8:
            lines_of_legend, x = lines_of_legend + 1, 8
        x += w
    top = 28 + 18 * lines_of_legend + (18 if col_labels else 0) + 4
    canvas = Image.new("RGB", (width, top + image.shape[0]), (255, 255, 255))
    canvas.paste(Image.fromarray(image), (left, top))
    draw = ImageDraw.Draw(canvas)
    draw.text((8, 6), title, fill=(0, 0, 0), font=big)
    x, y = 8, 30
    for (color, text), w in zip(legend, legend_w, strict=True):
        if x + w > width - 8:
            x, y = 8, y + 18
        rgb = tuple(int(round(255 * float(c))) for c in color)
        draw.rectangle((x, y + 2, x + 18, y + 14), fill=rgb, outline=(60, 60, 60))
        draw.text((x + 24, y + 1), text, fill=(0, 0, 0), font=small)
        x += w
    if (row_labels or col_labels) and tile is None:
        raise ValueError("annotate needs the tile size for row and column labels")
    for c, text in enumerate(col_labels):
        xc = left + c * (tile[1] + separator) + tile[1] / 2
        draw.text((xc - text_width(text, small) / 2, top - 18), text, fill=(60, 60, 60), font=small)
    for r, text in enumerate(row_labels):
        draw.multiline_text((6, top + r * (tile[0] + separator) + 6), str(text), fill=(0, 0, 0), font=small, spacing=3)
    return np.asarray(canvas, np.uint8)


def marker_cubes(points: np.ndarray, size: float):
    """One trimesh of small cubes (edge ``size`` [m]) centred at ``points`` (n, 3) [m]: markers for points in
    a picture."""
    cube = trimesh.creation.box(extents=[size] * 3)
    v = (np.asarray(points, np.float64)[:, None, :] + cube.vertices[None]).reshape(-1, 3)
    f = (cube.faces[None] + len(cube.vertices) * np.arange(len(points))[:, None, None]).reshape(-1, 3)
    return trimesh.Trimesh(v, f, process=False)


def arrow_mesh(start, end, radius: float):
    """A solid arrow (cylinder shaft and cone head) from ``start`` to ``end`` (3,) [m], shaft ``radius`` [m]."""
    start, end = np.asarray(start, np.float64), np.asarray(end, np.float64)
    v = end - start
    length = float(np.linalg.norm(v))
    if length <= 0:
        raise ValueError("arrow_mesh needs start != end")
    head = min(0.35 * length, 6.0 * radius)
    shaft = trimesh.creation.cylinder(radius=radius, height=length - head, sections=16)
    shaft.apply_translation((0.0, 0.0, 0.5 * (length - head)))
    cone = trimesh.creation.cone(radius=2.5 * radius, height=head, sections=16)
    cone.apply_translation((0.0, 0.0, length - head))
    arrow = trimesh.util.concatenate([shaft, cone])
    T = trimesh.geometry.align_vectors((0.0, 0.0, 1.0), v / length)
    T[:3, 3] = start
    return arrow.apply_transform(T)


def write_png(path: str | os.PathLike, image: np.ndarray) -> Path:
    """Write an RGB image as an 8-bit PNG (Pillow), atomically (temporary file and rename).

    Args:
        path: destination file.
        image: (H, W, 3) uint8.

    Returns:
        The path written.
    """
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3 or 0 in image.shape:
        raise ValueError(f"expected a non-empty (H, W, 3) uint8 image, got {image.shape} {image.dtype}")

    picture = Image.fromarray(np.ascontiguousarray(image), "RGB")
    return atomic_write(path, lambda tmp: picture.save(tmp, format="PNG", optimize=False))


def read_png(path: str | os.PathLike) -> np.ndarray:
    """Read a PNG file as RGB (Pillow).

    Returns:
        (H, W, 3) uint8.

    Raises:
        ValueError: not a PNG file, or one Pillow cannot decode.
    """
    with open(path, "rb") as f:
        if f.read(len(_PNG_SIGNATURE)) != _PNG_SIGNATURE:
            raise ValueError(f"{path} is not a PNG file")
    try:
        with Image.open(path) as picture:
            return np.asarray(picture.convert("RGB"), np.uint8).copy()
    except (UnidentifiedImageError, OSError, SyntaxError) as exc:
        raise ValueError(f"cannot read PNG {path}: {exc}") from None
