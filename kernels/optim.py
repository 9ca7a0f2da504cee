"""Per-start gradient steps on (R, t, q) with step decay, momentum or Adam, and the convergence test.

The rotation is updated on SO(3): ``quat <- exp(-a g_w) * quat`` with ``g_w`` the gradient of E* with
respect to a world-frame rotation offset (``wrist_dw``). The step counter lives on the device so the inner
loop can be replayed from a captured graph.
"""

import warp as wp

OPT_SGD = wp.constant(0)
OPT_MOMENTUM = wp.constant(1)
OPT_ADAM = wp.constant(2)


@wp.struct
class StepParams:
    """Step sizes and optimiser constants (see ``warpgrasp.planner.PlannerConfig``)."""

    lr_t: float
    lr_r: float
    lr_q: float
    decay: float
    max_t: float  # largest translation per step [m]
    max_r: float  # largest rotation per step [rad]
    max_q: float  # largest joint change per step [rad or m]
    optimizer: int
    beta1: float
    beta2: float
    eps0: float  # convergence threshold on |E - E_prev|
    min_steps: int  # no convergence test before this many steps


@wp.struct
class JointLimits:
    """A hand's joint limits and barrier bands (read-only; ``warpgrasp.stages.HandArrays``)."""

    lower: wp.array[float]  # (J,) lower limits [rad or m]
    upper: wp.array[float]  # (J,) upper limits [rad or m]
    band: wp.array[float]  # (J,) joint-barrier widths [rad or m], 0 for locked joints
    free: wp.array[float]  # (J,) 1 for joints the optimiser moves, 0 for locked ones


@wp.func
def _clip_norm(v: wp.vec3, m: float):
    n = wp.length(v)
    if n > m:
        return v * (m / n)
    return v


@wp.func
def _direction(g: float, m: wp.array2d[float], v: wp.array2d[float], b: int, k: int, opt: int, b1: float, b2: float,
               t: float):
    if opt == OPT_MOMENTUM:
        m[b, k] = b1 * m[b, k] + g
        return m[b, k]
    if opt == OPT_ADAM:
        m[b, k] = b1 * m[b, k] + (1.0 - b1) * g
        v[b, k] = b2 * v[b, k] + (1.0 - b2) * g * g
        mh = m[b, k] / (1.0 - wp.pow(b1, t))
        vh = v[b, k] / (1.0 - wp.pow(b2, t))
        return mh / (wp.sqrt(vh) + 1.0e-8)
    return g


@wp.func
def take_step(
    params: StepParams,
    limits: JointLimits,
    k: int,  # steps taken so far
    b: int,  # start
    e: float,  # E* at the current pose
    gt: wp.vec3,  # dE*/d wrist position
    gw: wp.vec3,  # dE*/d world rotation offset
    grad_q: wp.array2d[float],  # (B, J)
    wrist_pos: wp.array[wp.vec3],  # (B,) updated in place
    wrist_quat: wp.array[wp.quat],  # (B,) updated in place
    q: wp.array2d[float],  # (B, J) updated in place
    m: wp.array2d[float],  # (B, 6 + J)
    v: wp.array2d[float],  # (B, 6 + J)
    energy_prev: wp.array[float],  # (B,)
    active: wp.array[int],  # (B,)
    converged: wp.array[int],  # (B,)
):
    """The convergence test, then one optimiser step of start ``b`` (shared by the taped and analytic paths)."""
    if k >= params.min_steps and wp.abs(e - energy_prev[b]) < params.eps0:
        active[b] = 0
        converged[b] = 1
        return
    energy_prev[b] = e
    scale = wp.pow(params.decay, float(k))
    t = float(k + 1)
    opt = params.optimizer
    dt = wp.vec3(
        _direction(gt[0], m, v, b, 0, opt, params.beta1, params.beta2, t),
        _direction(gt[1], m, v, b, 1, opt, params.beta1, params.beta2, t),
        _direction(gt[2], m, v, b, 2, opt, params.beta1, params.beta2, t),
    )
    dw = wp.vec3(
        _direction(gw[0], m, v, b, 3, opt, params.beta1, params.beta2, t),
        _direction(gw[1], m, v, b, 4, opt, params.beta1, params.beta2, t),
        _direction(gw[2], m, v, b, 5, opt, params.beta1, params.beta2, t),
    )
    dt = _clip_norm(-params.lr_t * scale * dt, params.max_t)
    dw = _clip_norm(-params.lr_r * scale * dw, params.max_r)
    wrist_pos[b] = wrist_pos[b] + dt
    angle = wp.length(dw)
    if angle > 0.0:
        dq = wp.quat_from_axis_angle(dw / angle, angle)
        wrist_quat[b] = wp.normalize(dq * wp.normalize(wrist_quat[b]))
    for j in range(q.shape[1]):
        d = _direction(grad_q[b, j], m, v, b, 6 + j, opt, params.beta1, params.beta2, t)
        d = wp.clamp(-params.lr_q * scale * d, -params.max_q, params.max_q) * limits.free[j]
        q[b, j] = wp.clamp(q[b, j] + d, limits.lower[j], limits.upper[j])


@wp.kernel(enable_backward=False)
def step_kernel(
    params: StepParams,
    limits: JointLimits,
    step: wp.array[int],  # (1,) steps taken so far
    energy: wp.array[float],  # (B,) E* at the current pose
    grad_t: wp.array[wp.vec3],  # (B,)
    grad_w: wp.array[wp.vec3],  # (B,)
    grad_q: wp.array2d[float],  # (B, J)
    # outputs, updated in place
    wrist_pos: wp.array[wp.vec3],  # (B,) updated in place
    wrist_quat: wp.array[wp.quat],  # (B,) updated in place
    q: wp.array2d[float],  # (B, J) updated in place
    m: wp.array2d[float],  # (B, 6 + J) optimiser first moment
    v: wp.array2d[float],  # (B, 6 + J) optimiser second moment
    energy_prev: wp.array[float],  # (B,) updated in place
    active: wp.array[int],  # (B,) set to 0 on convergence
    converged: wp.array[int],  # (B,) set to 1 on convergence
):
    """One step from taped gradients (``wrist_pos.grad``, ``wrist_dw.grad``, ``q.grad``)."""
    b = wp.tid()
    if active[b] == 0:
        return
    take_step(params, limits, step[0], b, energy[b], grad_t[b], grad_w[b], grad_q, wrist_pos, wrist_quat, q, m, v,
              energy_prev, active, converged)


@wp.kernel(enable_backward=False)
def advance_counter_kernel(step: wp.array[int]):  # (1,)
    step[0] = step[0] + 1
