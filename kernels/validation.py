"""Per-step drive kernels of the physics validation (host code in ``warpgrasp.sim``).

One thread per simulated world. A protocol is a fixed timeline of segments, shared by all worlds; each
segment says how the finger targets, the wrist offset and the external force on the object evolve over
it, and per-world tables hold the values those segments interpolate between. The step counter lives on
the device, so a whole step (these kernels plus the solver step) can be captured in a CUDA graph.

Frames: every world is simulated in its own hand frame (the hand's URDF root at the origin at rest, with
a translation-only wrist joint); the object frame of the grasp only enters through the per-world tables.
"""

import warp as wp

wp.set_module_options({"enable_backward": False})


@wp.func
def smoothstep(s: float):
    """Cubic ease ``3 s^2 - 2 s^3`` on [0, 1]: zero slope at both ends."""
    return s * s * (3.0 - 2.0 * s)


@wp.func
def smoothstep_slope(s: float):
    """Derivative of :func:`smoothstep` with respect to ``s``."""
    return 6.0 * s * (1.0 - s)


@wp.func
def support_wrench(
    X: wp.transform,
    v: wp.spatial_vector,
    X_rest: wp.transform,
    com: wp.vec3,
    mass: float,
    inertia: wp.mat33,
    kp: float,
    kd: float,
):
    """Critically damped spring-damper wrench (force, torque; world frame, at the centre of mass) pulling a
    body at pose ``X`` with velocity ``v`` (COM linear, angular) back to ``X_rest``, with gains per unit mass
    and per unit inertia."""
    dx = wp.transform_point(X, com) - wp.transform_point(X_rest, com)
    dq = wp.transform_get_rotation(X) * wp.quat_inverse(wp.transform_get_rotation(X_rest))
    axis = wp.vec3(0.0)
    angle = float(0.0)
    wp.quat_to_axis_angle(wp.normalize(dq), axis, angle)
    if angle > wp.pi:
        angle -= 2.0 * wp.pi
    R = wp.quat_to_matrix(wp.transform_get_rotation(X))
    I_world = R * inertia * wp.transpose(R)
    force = mass * (-kp * dx - kd * wp.spatial_top(v))
    torque = I_world * (-kp * angle * axis - kd * wp.spatial_bottom(v))
    return wp.spatial_vector(force, torque)


@wp.struct
class Timeline:
    """The protocol's segments, shared by every world (``warpgrasp.sim.worlds.Timeline``), K segments."""

    seg_end: wp.array[wp.int32]  # (K,) exclusive end step of each segment, increasing
    seg_q: wp.array2d[wp.float32]  # (K, 2) finger blend at segment start, end: 0 pregrasp, 1 grasp, 2 squeeze
    seg_stairs: wp.array[wp.int32]  # (K,) finger targets advance in this many stairs, 0 = a smooth ramp
    seg_lift: wp.array2d[wp.float32]  # (K, 2) fraction of the lift at segment start, end
    seg_force: wp.array[wp.int32]  # (K,) column of `force` applied during the segment, -1 for none
    seg_support: wp.array2d[wp.float32]  # (K, 2) strength of the object's support at segment start, end


@wp.struct
class WorldTables:
    """Per-world values the segments interpolate between (W worlds, C hand coordinates, F forces)."""

    q_pre: wp.array2d[wp.float32]  # (W, C) pregrasp hand coordinates [rad or m]
    q_grasp: wp.array2d[wp.float32]  # (W, C) grasp hand coordinates [rad or m]
    q_squeeze: wp.array2d[wp.float32]  # (W, C) squeeze targets of the hand coordinates [rad or m]
    lift: wp.array[wp.vec3]  # (W,) full wrist displacement of the lift, hand frame [m]
    approach: wp.array[wp.vec3]  # (W,) wrist displacement at the pregrasp from the grasp, hand frame [m]
    force: wp.array2d[wp.vec3]  # (W, F) forces on the object's centre of mass, hand frame [N]
    obj_start: wp.array[wp.transform]  # (W,) object pose at the start, hand frame (the support's rest pose)


@wp.struct
class WorldLayout:
    """Where the hand, wrist and object sit in each world's coordinates, and the object's support."""

    hand_coord: wp.array[wp.int32]  # (C,) coordinate index (within a world) of each hand coordinate
    hand_driven: wp.array[wp.int32]  # (C,) 1 where the coordinate has a PD drive, 0 for mimic followers
    wrist_coord: int  # first of the 3 wrist coordinates within a world
    wrist_dof: int  # first of the 3 wrist DOFs within a world
    coords_per_world: int
    dofs_per_world: int
    obj_body: int  # object body index within a world
    bodies_per_world: int
    obj_com: wp.vec3  # object centre of mass in its body frame [m]
    obj_mass: float  # [kg]
    obj_inertia: wp.mat33  # about the centre of mass, body frame [kg m^2]
    support_kp: float  # support stiffness per unit mass (inertia) [1/s^2]
    support_kd: float  # support damping per unit mass (inertia) [1/s]
    dt: float  # [s]


@wp.func
def finger_target(tables: WorldTables, w: int, c: int, blend: float):
    """Target of hand coordinate ``c`` of world ``w`` at ``blend``: pregrasp -> grasp over [0, 1], grasp ->
    squeeze over [1, 2] (piecewise linear)."""
    if blend <= 1.0:
        return tables.q_pre[w, c] + (tables.q_grasp[w, c] - tables.q_pre[w, c]) * blend
    return tables.q_grasp[w, c] + (tables.q_squeeze[w, c] - tables.q_grasp[w, c]) * (blend - 1.0)


@wp.kernel
def drive_worlds_kernel(
    step: wp.array[wp.int32],  # (1,) current step index
    timeline: Timeline,
    tables: WorldTables,
    layout: WorldLayout,
    body_q: wp.array[wp.transform],  # (W * bodies_per_world,) current body poses
    body_qd: wp.array[wp.spatial_vector],  # (W * bodies_per_world,) current body velocities (COM, world)
    # outputs
    joint_target_q: wp.array[wp.float32],  # (W * coords_per_world,)
    joint_target_qd: wp.array[wp.float32],  # (W * dofs_per_world,) wrist target velocities overwritten
    joint_q: wp.array[wp.float32],  # (W * coords_per_world,) wrist coordinates overwritten
    joint_qd: wp.array[wp.float32],  # (W * dofs_per_world,) wrist velocities overwritten
    body_f: wp.array[wp.spatial_vector],  # (W * bodies_per_world,) object wrench overwritten
):
    w = wp.tid()
    n = step[0]
    k = int(0)
    while k < timeline.seg_end.shape[0] - 1 and n >= timeline.seg_end[k]:
        k += 1
    start = int(0)
    if k > 0:
        start = timeline.seg_end[k - 1]
    length = wp.max(timeline.seg_end[k] - start, 1)
    s = wp.clamp(float(n - start) / float(length), 0.0, 1.0)

    # finger targets: piecewise linear through pregrasp, grasp and squeeze, smooth or in stairs
    sq = s
    stairs = timeline.seg_stairs[k]
    if stairs > 0:
        sq = wp.min(wp.floor(s * float(stairs)) + 1.0, float(stairs)) / float(stairs)
    blend = timeline.seg_q[k, 0] + (timeline.seg_q[k, 1] - timeline.seg_q[k, 0]) * sq
    base = w * layout.coords_per_world
    for c in range(layout.hand_coord.shape[0]):
        if layout.hand_driven[c] != 0:
            joint_target_q[base + layout.hand_coord[c]] = finger_target(tables, w, c, blend)

    # wrist: prescribed position and velocity on a smooth profile, also the PD target; the lift, and the way
    # from the pregrasp's wrist to the grasp's while the finger blend goes from 0 to 1 (linear in time)
    l0 = timeline.seg_lift[k, 0]
    dl = timeline.seg_lift[k, 1] - l0
    p = tables.lift[w] * (l0 + dl * smoothstep(s))
    v = tables.lift[w] * (dl * smoothstep_slope(s) / (float(length) * layout.dt))
    b0 = timeline.seg_q[k, 0]
    db = timeline.seg_q[k, 1] - b0
    smooth = b0 + db * s
    if smooth < 1.0:
        p = p + tables.approach[w] * (1.0 - smooth)
        v = v - tables.approach[w] * (db / (float(length) * layout.dt))
    for i in range(3):
        joint_q[base + layout.wrist_coord + i] = p[i]
        joint_qd[w * layout.dofs_per_world + layout.wrist_dof + i] = v[i]
        # the wrist's PD drive follows the same profile: a target left at rest would yank the hand back
        # towards the start every step and fling a held object during the lift
        joint_target_q[base + layout.wrist_coord + i] = p[i]
        joint_target_qd[w * layout.dofs_per_world + layout.wrist_dof + i] = v[i]

    # external force on the object (gravity is applied this way, see the module docstring of validation)
    f = wp.vec3(0.0, 0.0, 0.0)
    if timeline.seg_force[k] >= 0:
        f = tables.force[w, timeline.seg_force[k]]
    tau = wp.vec3(0.0, 0.0, 0.0)
    support = timeline.seg_support[k, 0] + (timeline.seg_support[k, 1] - timeline.seg_support[k, 0]) * s
    ob = w * layout.bodies_per_world + layout.obj_body
    if support > 0.0:
        sw = support_wrench(body_q[ob], body_qd[ob], tables.obj_start[w], layout.obj_com, layout.obj_mass,
                            layout.obj_inertia, layout.support_kp, layout.support_kd)
        f = f + support * wp.spatial_top(sw)
        tau = support * wp.spatial_bottom(sw)
    body_f[ob] = wp.spatial_vector(f, tau)


@wp.kernel
def advance_step_kernel(
    # outputs
    step: wp.array[wp.int32],  # (1,)
):
    step[0] = step[0] + 1


@wp.kernel
def accumulate_overflow_kernel(
    step_overflow: wp.array[wp.int32],  # (W,) the solver's capacity-overflow bits of the latest step
    overflow: wp.array[wp.int32],  # (W,) their union since the worlds were loaded
):
    w = wp.tid()
    overflow[w] = overflow[w] | step_overflow[w]
