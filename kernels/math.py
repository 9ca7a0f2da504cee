"""Geometric building blocks shared by every warpgrasp kernel.

Conventions (used everywhere in warpgrasp):
    * quaternions are (x, y, z, w), as ``wp.quat``;
    * a transform ``X_a_b`` maps points in frame ``b`` to frame ``a``: ``p_a = wp.transform_point(X_a_b, p_b)``;
    * the wrist pose of a grasp is the pose of the hand URDF's root link in the object frame;
    * lengths are metres, angles radians.
"""

import warp as wp

JOINT_FIXED = wp.constant(0)
JOINT_REVOLUTE = wp.constant(1)
JOINT_PRISMATIC = wp.constant(2)


@wp.func
def wrist_transform(pos: wp.vec3, quat: wp.quat, dw: wp.vec3):
    """Wrist pose from a position, a (not necessarily unit) quaternion and a world-frame rotation offset.

    The rotation is ``exp(dw) * normalize(quat)`` to first order: ``dw`` is a tangent vector [rad] that the
    planner keeps at zero and differentiates against, so its gradient is the rotational gradient on SO(3).
    """
    half = 0.5 * dw
    dq = wp.normalize(wp.quat(half[0], half[1], half[2], 1.0))
    return wp.transform(pos, dq * wp.normalize(quat))


@wp.func
def joint_transform(jtype: int, axis: wp.vec3, value: float):
    """Motion of a joint of type ``jtype`` about/along the unit ``axis`` by ``value`` [rad or m]."""
    if jtype == JOINT_REVOLUTE:
        return wp.transform(wp.vec3(0.0), wp.quat_from_axis_angle(axis, value))
    if jtype == JOINT_PRISMATIC:
        return wp.transform(axis * value, wp.quat_identity())
    return wp.transform_identity()


@wp.func
def _ipc_raw(d: float, dhat: float):
    r = d - dhat
    return -r * r * wp.log(d / dhat)


@wp.func
def ipc_barrier(d: float, dhat: float, d0: float):
    """IPC barrier ``b(d) = -(d - dhat)^2 ln(d / dhat)`` for ``0 < d < dhat``, 0 beyond ``dhat``.

    Below ``d0`` (and for negative ``d``, i.e. penetration) the barrier continues as its second-order
    Taylor polynomial at ``d0``, so it stays finite, C2 and keeps pushing outward ever harder.
    """
    if d >= dhat:
        return 0.0
    if d > d0:
        return _ipc_raw(d, dhat)
    r = d0 - dhat
    g = -2.0 * r * wp.log(d0 / dhat) - r * r / d0
    h = -2.0 * wp.log(d0 / dhat) - 4.0 * r / d0 + r * r / (d0 * d0)
    x = d - d0
    return _ipc_raw(d0, dhat) + g * x + 0.5 * h * x * x


@wp.func
def ipc_barrier_grad(d: float, dhat: float, d0: float):
    """Derivative of :func:`ipc_barrier` with respect to ``d`` (hand-written, for the analytic gradient)."""
    if d >= dhat:
        return 0.0
    if d > d0:
        r = d - dhat
        return -2.0 * r * wp.log(d / dhat) - r * r / d
    r = d0 - dhat
    g = -2.0 * r * wp.log(d0 / dhat) - r * r / d0
    h = -2.0 * wp.log(d0 / dhat) - 4.0 * r / d0 + r * r / (d0 * d0)
    return g + h * (d - d0)
