"""Kernels of the differentiable (taped) pose refinement: one plain gradient step and its Hessian probe.

``refine_update_kernel`` is the step x_{k+1} = x_k (-) lr_k g_k on (t, R, q), differentiable in both the
state and the gradient g_k. ``fd_offset_kernel`` places the two points x (+-) s a_b of the central
difference that gives the Hessian-vector product of the step's adjoint (``warpgrasp.refine``).
"""

import warp as wp

from .optim import JointLimits


@wp.func
def rotate_by(dw: wp.vec3, quat: wp.quat):
    """``quat`` turned by the world-frame rotation vector ``dw`` [rad]: normalize((dw / 2, 1)) * quat, the
    same map as ``kernels.math.wrist_transform`` (the exponential map to second order, smooth at zero)."""
    dq = wp.normalize(wp.quat(0.5 * dw[0], 0.5 * dw[1], 0.5 * dw[2], 1.0))
    return wp.normalize(dq * wp.normalize(quat))


@wp.func
def soft_bound(v: wp.vec3, m: float):
    """``v`` shortened smoothly to below ``m``: v / sqrt(1 + |v|^2 / m^2) (v itself for |v| << m)."""
    return v / wp.sqrt(1.0 + wp.dot(v, v) / (m * m))


@wp.kernel
def refine_update_kernel(
    pos: wp.array[wp.vec3],  # (B,) wrist positions x_k [m]
    quat: wp.array[wp.quat],  # (B,) wrist orientations (x, y, z, w)
    q: wp.array2d[float],  # (B, J) joints [rad or m]
    grad_t: wp.array[wp.vec3],  # (B,) dE*/dt
    grad_w: wp.array[wp.vec3],  # (B,) dE*/dw, world-frame rotation offset
    grad_q: wp.array2d[float],  # (B, J) dE*/dq
    lr: wp.vec3,  # (lr_t, lr_r, lr_q) of this step
    bound: wp.vec3,  # (max_t, max_r, max_q): the step's smooth bounds [m, rad, rad or m]
    limits: JointLimits,  # joint limits, and 1 for joints that move, 0 for locked ones (``free``)
    # outputs
    out_pos: wp.array[wp.vec3],  # (B,) x_{k+1}
    out_quat: wp.array[wp.quat],  # (B,) unit
    out_q: wp.array2d[float],  # (B, J) projected onto the joint limits
):
    """One plain gradient step (no momentum), each part shortened smoothly by ``soft_bound`` (not clipped, so
    the step stays a smooth map); joints are projected onto their limits."""
    b = wp.tid()
    out_pos[b] = pos[b] + soft_bound(-lr[0] * grad_t[b], bound[0])
    out_quat[b] = rotate_by(soft_bound(-lr[1] * grad_w[b], bound[1]), quat[b])
    for j in range(q.shape[1]):
        d = -lr[2] * limits.free[j] * grad_q[b, j]
        out_q[b, j] = wp.clamp(q[b, j] + d / wp.sqrt(1.0 + d * d / (bound[2] * bound[2])), limits.lower[j],
                               limits.upper[j])


@wp.kernel(enable_backward=False)
def fd_offset_kernel(
    pos: wp.array[wp.vec3],  # (B,) state x_k
    quat: wp.array[wp.quat],  # (B,)
    q: wp.array2d[float],  # (B, J)
    dir_t: wp.array[wp.vec3],  # (B,) direction a_b (adjoint of the step's gradient input)
    dir_w: wp.array[wp.vec3],  # (B,)
    dir_q: wp.array2d[float],  # (B, J)
    h: float,  # length of the offset s |a_b| in (m, rad) state units
    sign: float,  # +1 or -1
    # outputs
    out_pos: wp.array[wp.vec3],  # (B,) t + sign s a_t
    out_quat: wp.array[wp.quat],  # (B,) the state's quaternion (the offset goes into out_dw)
    out_dw: wp.array[wp.vec3],  # (B,) sign s a_w
    out_q: wp.array2d[float],  # (B, J) q + sign s a_q
    out_seed: wp.array[float],  # (B,) sign / (2 s): the energy's adjoint seed of this side
):
    """One side of the central difference (g(x + s a) - g(x - s a)) / 2s, s = h / |a_b| per grasp."""
    b = wp.tid()
    n2 = wp.dot(dir_t[b], dir_t[b]) + wp.dot(dir_w[b], dir_w[b])
    for j in range(q.shape[1]):
        n2 += dir_q[b, j] * dir_q[b, j]
    s = float(0.0)
    seed = float(0.0)
    if n2 > 0.0:
        s = sign * h / wp.sqrt(n2)
        seed = 0.5 / s
    out_pos[b] = pos[b] + s * dir_t[b]
    out_quat[b] = quat[b]
    out_dw[b] = s * dir_w[b]
    for j in range(q.shape[1]):
        out_q[b, j] = q[b, j] + s * dir_q[b, j]
    out_seed[b] = seed


@wp.kernel(enable_backward=False)
def load_state_kernel(
    pos: wp.array[wp.vec3],  # (B,)
    quat: wp.array[wp.quat],  # (B,)
    q: wp.array2d[float],  # (B, J)
    # outputs
    out_pos: wp.array[wp.vec3],  # (B,) copies (values only, never gradients)
    out_quat: wp.array[wp.quat],
    out_dw: wp.array[wp.vec3],  # (B,) zeroed
    out_q: wp.array2d[float],
):
    b = wp.tid()
    out_pos[b] = pos[b]
    out_quat[b] = quat[b]
    out_dw[b] = wp.vec3(0.0)
    for j in range(q.shape[1]):
        out_q[b, j] = q[b, j]


@wp.kernel(enable_backward=False)
def add_state_kernel(
    pos: wp.array[wp.vec3],  # (B,)
    quat: wp.array[wp.quat],  # (B,)
    q: wp.array2d[float],  # (B, J)
    # outputs
    out_pos: wp.array[wp.vec3],  # (B,) += pos
    out_quat: wp.array[wp.quat],  # (B,) += quat
    out_q: wp.array2d[float],  # (B, J) += q
):
    b = wp.tid()
    out_pos[b] = out_pos[b] + pos[b]
    out_quat[b] = out_quat[b] + quat[b]
    for j in range(q.shape[1]):
        out_q[b, j] = out_q[b, j] + q[b, j]


@wp.kernel(enable_backward=False)
def copy_vec3_kernel(
    src: wp.array[wp.vec3],  # (N,)
    # outputs
    dst: wp.array[wp.vec3],  # (N,) values only, never gradients (unlike wp.copy)
):
    i = wp.tid()
    dst[i] = src[i]
