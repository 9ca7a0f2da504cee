"""Ray-cast shading kernel for headless previews of grasp scenes.

One thread per pixel of every view: build the camera ray, find the closest hit on the merged scene mesh with
``wp.mesh_query_ray`` and shade it (Lambert with a headlight, a camera-fixed key light and ambient). The host side
(camera placement, mesh merging, PNG output) lives in :mod:`warpgrasp.render`.

Camera convention: ``cam_basis[v]`` is the camera-to-world rotation whose columns are the camera's right, up and
back axes (the camera looks along minus its third column, OpenGL style). Pixel (row ``i``, column ``j``) of an
``H x W`` image sits at normalized coordinates ``sx = (2 (j + 0.5) / W - 1) W / H`` and ``sy = 1 - 2 (i + 0.5) / H``.
"""

import warp as wp

AMBIENT = wp.constant(0.22)
HEADLIGHT = wp.constant(0.48)
KEYLIGHT = wp.constant(0.42)
# key light direction in camera coordinates (towards the light): upper left, slightly in front of the camera
KEY_DIR_CAM = wp.constant(wp.vec3(-0.48, 0.64, 0.6))


@wp.func
def camera_ray(
    origin: wp.vec3,
    basis: wp.mat33,
    scale: float,
    perspective: int,
    sx: float,
    sy: float,
):
    """Ray for the normalized image coordinates (sx, sy).

    Args:
        origin: camera position [m] (perspective) or centre of the image plane [m] (orthographic).
        basis: camera-to-world rotation, columns right, up, back.
        scale: orthographic half-height of the view [m], or tan(fov_y / 2) for a perspective camera.
        perspective: 1 for a pinhole camera, 0 for orthographic.
        sx: horizontal image coordinate, in [-W/H, W/H].
        sy: vertical image coordinate, in [-1, 1].

    Returns:
        Ray start [m] and unit direction.
    """
    if perspective != 0:
        d = basis * wp.vec3(sx * scale, sy * scale, -1.0)
        return origin, wp.normalize(d)
    start = origin + basis * wp.vec3(sx * scale, sy * scale, 0.0)
    return start, basis * wp.vec3(0.0, 0.0, -1.0)


@wp.func
def shade(normal: wp.vec3, ray_dir: wp.vec3, key_dir: wp.vec3, albedo: wp.vec3):
    """Lambert shading of a surface point with a headlight, a key light and ambient.

    Args:
        normal: unit face normal (either orientation; it is flipped to face the viewer).
        ray_dir: unit viewing ray direction.
        key_dir: unit direction towards the key light, world frame.
        albedo: surface colour, RGB in [0, 1].

    Returns:
        Shaded RGB colour in [0, 1].
    """
    n = normal
    if wp.dot(n, ray_dir) > 0.0:
        n = -n
    head = wp.max(-wp.dot(n, ray_dir), 0.0)
    key = wp.max(wp.dot(n, key_dir), 0.0)
    light = wp.min(AMBIENT + HEADLIGHT * head + KEYLIGHT * key, 1.0)
    return albedo * light


@wp.kernel(enable_backward=False)
def render_kernel(
    mesh_id: wp.uint64,
    face_mesh: wp.array[wp.int32],  # (F,) index of the source mesh of every face
    mesh_colors: wp.array[wp.vec3],  # (M,) RGB in [0, 1] per source mesh
    cam_origin: wp.array[wp.vec3],  # (V,) [m]
    cam_basis: wp.array[wp.mat33],  # (V,) camera-to-world rotation, columns right, up, back
    cam_scale: wp.array[wp.float32],  # (V,) ortho half-height [m] or tan(fov_y / 2)
    perspective: int,
    max_t: float,  # [m] farthest hit considered
    background: wp.vec3,  # RGB in [0, 1]
    # outputs
    out_rgb: wp.array3d[wp.vec3],  # (V, H, W) RGB in [0, 1]
):
    """Shade one pixel of one view; launched over (V, H, W)."""
    v, i, j = wp.tid()
    h = out_rgb.shape[1]
    w = out_rgb.shape[2]
    inv_h = 1.0 / float(h)
    sx = (2.0 * (float(j) + 0.5) - float(w)) * inv_h
    sy = 1.0 - 2.0 * (float(i) + 0.5) * inv_h
    basis = cam_basis[v]
    start, ray_dir = camera_ray(cam_origin[v], basis, cam_scale[v], perspective, sx, sy)
    color = background
    hit = wp.mesh_query_ray(mesh_id, start, ray_dir, max_t)
    if hit.result:
        key_dir = wp.normalize(basis * KEY_DIR_CAM)
        color = shade(hit.normal, ray_dir, key_dir, mesh_colors[face_mesh[hit.face]])
    out_rgb[v, i, j] = color


@wp.kernel(enable_backward=False)
def rgbd_kernel(
    mesh_id: wp.uint64,
    face_instance: wp.array[wp.int32],  # (F,) instance id of every face
    instance_colors: wp.array[wp.vec3],  # (I,) RGB in [0, 1] per instance id
    intrinsics: wp.array[wp.mat33],  # (V,) pinhole K: fx, fy, cx, cy [px]
    cam_to_world: wp.array[wp.transform],  # (V,) OpenCV camera (x right, y down, z forward) to world
    max_t: float,  # [m] farthest hit considered
    # outputs
    out_depth: wp.array3d[float],  # (V, H, W) z along the optical axis [m], 0 where nothing is hit
    out_rgb: wp.array3d[wp.vec3],  # (V, H, W) RGB in [0, 1], black where nothing is hit
    out_instance: wp.array3d[wp.int32],  # (V, H, W) instance id, -1 where nothing is hit
):
    """One pixel of a simulated RGB-D camera with instance ids; launched over (V, H, W).

    The ray through the centre of pixel (row i, column j) has camera direction
    ((j + 0.5 - cx) / fx, (i + 0.5 - cy) / fy, 1).
    """
    v, i, j = wp.tid()
    K = intrinsics[v]
    X = cam_to_world[v]
    d_cam = wp.vec3((float(j) + 0.5 - K[0, 2]) / K[0, 0], (float(i) + 0.5 - K[1, 2]) / K[1, 1], 1.0)
    origin = wp.transform_get_translation(X)
    ray_dir = wp.normalize(wp.transform_vector(X, d_cam))
    depth = float(0.0)
    color = wp.vec3(0.0, 0.0, 0.0)
    inst = int(-1)
    hit = wp.mesh_query_ray(mesh_id, origin, ray_dir, max_t)
    if hit.result:
        depth = hit.t / wp.length(d_cam)
        inst = face_instance[hit.face]
        key_dir = wp.normalize(wp.transform_vector(X, wp.vec3(-0.48, -0.64, -0.6)))
        color = shade(hit.normal, ray_dir, key_dir, instance_colors[inst])
    out_depth[v, i, j] = depth
    out_rgb[v, i, j] = color
    out_instance[v, i, j] = inst
