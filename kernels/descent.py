"""The planner's gradient step without a tape: E* and its analytic gradient in two launches per step.

``kernels.energy`` + ``wp.Tape`` stay the differentiable path (refinement through the planner, gradients into
other Warp code). The descent itself only needs dE*/d(t, w, q) of every start, and the tape spends most of its
time on per-point atomics: the forward adds 1,000 samples into one energy slot per start, the adjoint adds
them back into the body-pose gradients. Here every thread of ``body_energy_kernel`` (start, body) walks the
samples of one body (``HandData.body_points``) and reduces, in registers, their energy and the world wrench of
their gradient

    F_k = sum_x dE/dx,        T_k = sum_x x × dE/dx + n × dE/dn        (about the object-frame origin),

with E = E_p + E_n + E_b of each sample's object match and, with obstacles, E_obs of its obstacle match,

and ``descent_step_kernel`` (start) adds ||Gc|| at the contacts and E_b,q, maps the wrenches to the wrist and the
joints by the Jacobian transpose (a revolute joint with world axis a through o: dE/dθ = a · (T - o × F) over the
bodies below it; a prismatic one: a · F; the wrist: dE/dt = sum F, dE/dw = sum T - t × sum F), then takes the
optimiser step (``kernels.optim.take_step``). Both agree with the tape to float rounding
(``tests/test_descent.py``).
"""

import warp as wp

from .energy import (
    EnergyParams,
    ObstacleMatches,
    contact_wrench,
    force_closure_energy,
    obstacle_energy_grad,
    point_energy_grad,
)
from .fk import MAX_DEPTH, HandData, body_pose
from .math import JOINT_PRISMATIC, JOINT_REVOLUTE, ipc_barrier, ipc_barrier_grad, wrist_transform
from .optim import JointLimits, StepParams, take_step


@wp.func
def obstacle_wrench(hand: HandData, params: EnergyParams, obstacles: ObstacleMatches, X: wp.transform, b: int, p: int):
    """E_obs of hand sample ``p`` of start ``b`` on body pose ``X`` and its gradient's (force, torque about the
    origin); zeros without obstacles or an obstacle match."""
    if obstacles.on == 0:
        return 0.0, wp.vec3(0.0), wp.vec3(0.0)
    i = obstacles.index[b, p]
    if i < 0:
        return 0.0, wp.vec3(0.0), wp.vec3(0.0)
    x = wp.transform_point(X, hand.point_local[p])
    e, gx = obstacle_energy_grad(params, x, obstacles.points[i], obstacles.normals[i])
    return e, gx, wp.cross(x, gx)


@wp.kernel(enable_backward=False)
def body_energy_kernel(
    hand: HandData,
    params: EnergyParams,
    wrist_pos: wp.array[wp.vec3],  # (B,) [m]
    wrist_quat: wp.array[wp.quat],  # (B,)
    wrist_dw: wp.array[wp.vec3],  # (B,) rotation offset [rad], zero while planning
    q: wp.array2d[float],  # (B, J)
    obj_points: wp.array[wp.vec3],  # (N,)
    obj_normals: wp.array[wp.vec3],  # (N,)
    nn_index: wp.array2d[int],  # (B, P) matched object point, -1 = none
    obstacles: ObstacleMatches,  # (M,) obstacle cloud, (B, P) matches; on = 0 without obstacles
    active: wp.array[int],  # (B,)
    # outputs
    out_body_X: wp.array2d[wp.transform],  # (B, NB) body poses
    out_energy: wp.array2d[float],  # (B, NB) E_p + E_n + E_b (+ E_obs) of the body's samples
    out_force: wp.array2d[wp.vec3],  # (B, NB) F_k
    out_torque: wp.array2d[wp.vec3],  # (B, NB) T_k about the origin
):
    """Body k of start b: its pose, and over its samples E_p + E_n + E_b (+ E_obs) and the gradient wrench
    (F_k, T_k)."""
    b, k = wp.tid()
    if active[b] == 0:
        return
    X = body_pose(hand, wrist_transform(wrist_pos[b], wrist_quat[b], wrist_dw[b]), q, b, k)
    out_body_X[b, k] = X
    e = float(0.0)
    F = wp.vec3(0.0)
    T = wp.vec3(0.0)
    for s in range(hand.body_point_start[k], hand.body_point_start[k + 1]):
        p = hand.body_points[s]
        i = nn_index[b, p]
        if i >= 0:
            x = wp.transform_point(X, hand.point_local[p])
            n = wp.transform_vector(X, hand.normal_local[p])
            ep, gx, gn = point_energy_grad(params, x, n, obj_points[i], obj_normals[i], hand.point_weight[p])
            e += ep
            F += gx
            T += wp.cross(x, gx) + wp.cross(n, gn)
        if obstacles.on != 0:
            eo, fo, to = obstacle_wrench(hand, params, obstacles, X, b, p)
            e += eo
            F += fo
            T += to
    out_energy[b, k] = e
    out_force[b, k] = F
    out_torque[b, k] = T


@wp.func
def force_closure_wrenches(
    hand: HandData,
    params: EnergyParams,
    body_X: wp.array2d[wp.transform],  # (B, NB)
    contact_index: wp.array2d[int],  # (B, 4)
    center: wp.vec3,
    b: int,
    force: wp.array2d[wp.vec3],  # (B, NB) += the contacts' wrenches
    torque: wp.array2d[wp.vec3],  # (B, NB)
):
    """w_fc ||G c|| of start ``b`` (as ``kernels.energy.force_closure_kernel``); its gradient at the contacts
    goes into their bodies' wrenches. Returns the energy."""
    f, t, count = contact_wrench(hand, body_X, contact_index, center, b)
    if count == 0:
        return 0.0
    e = force_closure_energy(params, f, t)
    gf = (2.0 * params.w_force) * f  # its gradient in f and in t (the summed torque, before the 1 / r scale)
    gt = (2.0 * params.w_force) * t
    if params.fc_norm != 0:
        d = params.fc_smooth
        ts = t * params.fc_inv_radius
        gf = (params.w_force / wp.sqrt(wp.dot(f, f) + d * d)) * f
        gt = (params.w_force * params.fc_inv_radius / wp.sqrt(wp.dot(ts, ts) + d * d)) * ts
    for c in range(4):
        p = contact_index[b, c]
        if p >= 0:
            k = hand.point_body[p]
            X = body_X[b, k]
            x = wp.transform_point(X, hand.point_local[p])
            n = wp.transform_vector(X, hand.normal_local[p])
            gx = wp.cross(n, gt)
            gn = gf + wp.cross(gt, x - center)
            force[b, k] = force[b, k] + gx
            torque[b, k] = torque[b, k] + wp.cross(x, gx) + wp.cross(n, gn)
    return e


@wp.kernel(enable_backward=False)
def descent_step_kernel(
    hand: HandData,
    params: EnergyParams,
    step_params: StepParams,
    limits: JointLimits,
    step: wp.array[int],  # (1,) steps taken so far
    body_X: wp.array2d[wp.transform],  # (B, NB) from body_energy_kernel
    body_energy: wp.array2d[float],  # (B, NB)
    contact_index: wp.array2d[int],  # (B, 4)
    center: wp.vec3,  # object centre [m]
    # outputs, updated in place
    force: wp.array2d[wp.vec3],  # (B, NB) wrenches of body_energy_kernel (the contacts' are added here)
    torque: wp.array2d[wp.vec3],  # (B, NB)
    wrist_pos: wp.array[wp.vec3],  # (B,) updated in place
    wrist_quat: wp.array[wp.quat],  # (B,) updated in place
    q: wp.array2d[float],  # (B, J) updated in place
    grad_q: wp.array2d[float],  # (B, J) scratch: dE*/dq
    m: wp.array2d[float],  # (B, 6 + J)
    v: wp.array2d[float],  # (B, 6 + J)
    energy_prev: wp.array[float],  # (B,)
    energy_out: wp.array[float],  # (B,) E* at the pose before the step
    active: wp.array[int],  # (B,)
    converged: wp.array[int],  # (B,)
):
    """Start b: E* (into ``energy_out``), dE*/d(t, w, q) by the Jacobian transpose of the body wrenches, then
    the optimiser step and the convergence test (``kernels.optim.take_step``)."""
    b = wp.tid()
    if active[b] == 0:
        return
    e = force_closure_wrenches(hand, params, body_X, contact_index, center, b, force, torque)
    J = q.shape[1]
    for j in range(J):
        h = limits.band[j]
        g = float(0.0)
        if h > 0.0:
            lo = limits.lower[j]
            hi = limits.upper[j]
            e += params.w_joint * (ipc_barrier(q[b, j] - lo, h, 0.01 * h) + ipc_barrier(hi - q[b, j], h, 0.01 * h))
            g = params.w_joint * (ipc_barrier_grad(q[b, j] - lo, h, 0.01 * h)
                                  - ipc_barrier_grad(hi - q[b, j], h, 0.01 * h))
        grad_q[b, j] = g
    F_all = wp.vec3(0.0)
    T_all = wp.vec3(0.0)
    for k in range(body_X.shape[1]):
        e += body_energy[b, k]
        F = force[b, k]
        T = torque[b, k]
        F_all += F
        T_all += T
        for d in range(wp.static(MAX_DEPTH)):
            jb = hand.body_chain[k, d]
            if jb > 0:
                Xj = body_X[b, jb]
                a = wp.quat_rotate(wp.transform_get_rotation(Xj), hand.body_axis[jb])
                g = float(0.0)
                if hand.body_type[jb] == JOINT_REVOLUTE:
                    g = wp.dot(a, T - wp.cross(wp.transform_get_translation(Xj), F))
                elif hand.body_type[jb] == JOINT_PRISMATIC:
                    g = wp.dot(a, F)
                dof = hand.body_dof[jb]
                grad_q[b, dof] = grad_q[b, dof] + hand.body_mult[jb] * g
    energy_out[b] = e
    gw = T_all - wp.cross(wrist_pos[b], F_all)
    take_step(step_params, limits, step[0], b, e, F_all, gw, grad_q, wrist_pos, wrist_quat, q, m, v, energy_prev,
              active, converged)
