"""What makes a planned grasp hold: contact patches, the contact forces of the squeeze, the wrench-resistance
test and the pregrasp (host code in ``warpgrasp.stages.hold``).

* **Patches**: the contact points every force computation here takes, up to M per touching link
  (``kernels.contact.patch_kernel``).
* **Forces** (``hold_kernel``): contact forces f_c inside the friction cones |f_t| <= mu f_n, found by
  accelerated projected gradient (FISTA) on

      Phi(f) = kappa/2 |G f + w|^2 / F0^2 + 1/2 sum_j (tau_j / tau_max_j)^2
               + k_p/2 sum_l (1 - N_l / F0)_+^2 + t/2 sum_c |f_c,t|^2 / F0^2

  with G f = (sum f_c, sum (p_c - c) x f_c / r) the net wrench on the object (torque over the object radius r),
  tau = J^T f the joint torques of the links' Jacobians (a revolute joint with world axis a through o:
  a . ((p - o) x f), a prismatic one a . f, mimic multipliers included) and N_l the normal force of finger
  link l and f_c,t the tangential part of f_c (the last two sums in the squeeze only; k_p
  ``squeeze_press_weight``, kept well below kappa so that balance comes first). *Squeeze*: w = 0 and
  F0 = 1 N: the forces balance (net wrench ~ 0, so closing onto them does not shove the object) and every
  touching finger link presses towards F0 as far as the balance allows, by opposing normals before friction
  (weight t): a squeeze held by friction alone creeps out of the hand, the "watermelon seed"; the torques are
  then scaled so the most loaded joint carries ``squeeze_effort`` of its limit.
  *Resistance*: for each disturbance w_d (a force of ``disturbance`` N along -x, +x, -y, +y, -z, +z of the
  object frame, then, with ``arm`` > 0, a torque of ``disturbance * arm`` N m about each axis both ways), the
  forces that balance it with the least torque, starting from the squeeze's grip scaled to the disturbance; w_d is
  resisted when the residual stays under ``RESIDUAL_TOL`` of |w_d|, with margin tau_max / max |tau| (>= 1: the
  drives can hold it). A grasp's margin is the least over the disturbances (0 when one cannot be balanced). Palm
  links (moved by no actuated joint) carry any force: the wrist holds them.
* **Pregrasp** (``pregrasp_*_kernel``): per finger (the closing joints that move the same fingertips), the
  smallest fraction s of the way from the grasp back to the open hand at which every link the finger moves
  clears the object by ``pregrasp_gap``, by bisection.

``tests/test_hold.py`` checks the forces against an independent NumPy solver and the resistance verdict
against a linear program (scipy) on random contact sets.
"""

import warp as wp

from .fk import HandData, joint_lever

# Fixed loops of more than 4 iterations (the power iterations) stay loops, and the joint chains are walked in a
# loop: unrolled, each of the solver's inlined copies of ``evaluate`` and ``wrench_gradient`` multiplied the
# kernel's code, and the module took 65-73 s to compile on an H100 / H200 (85 s for sm_90 PTX in
# bench/cuda_compile.py; about 2 s now).
wp.set_module_options({"max_unroll": 4})

RESIDUAL_TOL = wp.constant(0.1)  # a disturbance is balanced when the residual wrench is under this share of it
MAX_MARGIN = wp.constant(1000.0)  # resistance margins are capped here (a disturbance the palm alone takes)
POWER_ITERATIONS = wp.constant(12)  # power-iteration products for each grasp's curvature bounds
GRIP_START = wp.constant(3.0)  # the resistance problems start from the squeeze grip times this times the disturbance


@wp.struct
class HoldLinks:
    """Per-link and per-joint data of the hold computations (read-only)."""

    link_body: wp.array[int]  # (L,) body of each URDF link
    link_finger: wp.array[int]  # (L,) 1 where a closing joint moves the link
    link_point_start: wp.array[int]  # (L + 1,) CSR offsets of each link's samples
    effort: wp.array[float]  # (J,) drive torque (force) limit of each actuated joint [N m or N]


@wp.struct
class HoldParams:
    """Settings of ``hold_kernel`` (``warpgrasp.config.PlannerConfig`` fields)."""

    mu: float  # friction coefficient of the cones
    kappa: float  # weight of the wrench residual against the torque cost
    iterations: int  # FISTA iterations per problem
    disturbance: float  # force of each disturbance [N]
    arm: float  # torque of each torque disturbance over its force [m]; 0: forces only
    squeeze_effort: float  # share of its drive limit the most loaded joint gets in the squeeze
    opposition_cos: float  # two contact normals oppose when their dot product is at most -this
    tangent_weight: float  # squeeze only: weight of the tangential (friction) forces, so normals balance first
    press_weight: float  # squeeze only: weight of every touching finger link's press of at least F0
    torque_scale: float  # r, the object radius the torque residual is divided by [m]
    center: wp.vec3  # torque origin, the object's centre [m]


@wp.func
def cone_project(f: wp.vec3, n: wp.vec3, mu: float):
    """Euclidean projection of force ``f`` onto the friction cone {|f_t| <= mu f_n} about the unit normal ``n``."""
    fn = wp.dot(f, n)
    ft = f - fn * n
    t = wp.length(ft)
    if t <= mu * fn:
        return f
    if mu * t <= -fn:
        return wp.vec3(0.0)
    a = (fn + mu * t) / (1.0 + mu * mu)
    return a * n + (a * mu / wp.max(t, 1.0e-20)) * ft


@wp.func
def contact_data(patch: wp.array2d[int], obj_points: wp.array[wp.vec3],
                 normals: wp.array2d[wp.vec3], b: int, c: int):
    """Object point (-1 if unused), its position and inward unit normal of contact slot ``c`` of grasp ``b``."""
    i = patch[b, c]
    if i < 0:
        return i, wp.vec3(0.0), wp.vec3(0.0)
    return i, obj_points[i], wp.normalize(normals[b, c])


@wp.func
def evaluate(
    hand: HandData,
    links: HoldLinks,
    params: HoldParams,
    body_X: wp.array2d[wp.transform],
    patch: wp.array2d[int],
    obj_points: wp.array[wp.vec3],
    normals: wp.array2d[wp.vec3],  # (B, C) inward contact normals
    b: int,
    forces: wp.array2d[wp.vec3],  # (B, C) the forces evaluated
    w_f: wp.vec3,
    w_t: wp.vec3,  # the disturbance's torque, already over the torque scale
    tau: wp.array2d[float],  # (B, J) out: joint torques of ``forces``
    normal: wp.array2d[float],  # (B, L) out: normal force of each link
):
    """Residual wrench (force, torque / r) of ``forces`` plus the disturbance, with the joint torques and the
    links' normal forces written to ``tau`` and ``normal``."""
    M = patch.shape[1] // normal.shape[1]
    for j in range(tau.shape[1]):
        tau[b, j] = 0.0
    for l in range(normal.shape[1]):
        normal[b, l] = 0.0
    rf = w_f
    rt = w_t
    for c in range(patch.shape[1]):
        i, p, n = contact_data(patch, obj_points, normals, b, c)
        if i < 0:
            continue
        f = forces[b, c]
        rf += f
        rt += wp.cross(p - params.center, f) / params.torque_scale
        l = c // M
        normal[b, l] = normal[b, l] + wp.dot(f, n)
        k = links.link_body[l]
        for d in range(hand.body_chain.shape[1]):
            jb = hand.body_chain[k, d]
            if jb > 0:
                dof = hand.body_dof[jb]
                tau[b, dof] = tau[b, dof] + wp.dot(joint_lever(hand, body_X, b, jb, p), f)
    return rf, rt


@wp.func
def wrench_gradient(
    hand: HandData,
    links: HoldLinks,
    params: HoldParams,
    body_X: wp.array2d[wp.transform],
    patch: wp.array2d[int],
    obj_points: wp.array[wp.vec3],
    normals: wp.array2d[wp.vec3],  # (B, C) inward contact normals
    b: int,
    c: int,
    p: wp.vec3,
    rf: wp.vec3,
    rt: wp.vec3,
    scale: float,  # weight of the wrench term (kappa / F0^2; 0 leaves it out)
    torques: float,  # weight of the torque term (1 or 0)
    tau: wp.array2d[float],  # (B, J) joint torques of the forces the gradient is taken at
):
    """The quadratic part of dPhi/df_c at contact slot ``c`` (point ``p``) from the residual wrench (rf, rt)
    and joint torques ``tau`` of the forces it is taken at: scale (rf + rt x (p - c) / r) + J_c^T-weighted
    torques."""
    g = scale * (rf + wp.cross(rt, p - params.center) / params.torque_scale)
    if torques > 0.0:
        k = links.link_body[c // (patch.shape[1] // (links.link_point_start.shape[0] - 1))]
        for d in range(hand.body_chain.shape[1]):
            jb = hand.body_chain[k, d]
            if jb > 0:
                dof = hand.body_dof[jb]
                e = links.effort[dof]
                g += (torques * tau[b, dof] / (e * e)) * joint_lever(hand, body_X, b, jb, p)
    return g


@wp.func
def top_curvature(
    hand: HandData,
    links: HoldLinks,
    params: HoldParams,
    body_X: wp.array2d[wp.transform],
    patch: wp.array2d[int],
    obj_points: wp.array[wp.vec3],
    normals: wp.array2d[wp.vec3],  # (B, C) inward contact normals
    b: int,
    scale: float,
    torques: float,
    v: wp.array2d[wp.vec3],  # (B, C) scratch: the iterate
    hv: wp.array2d[wp.vec3],  # (B, C) scratch: its product
    tau: wp.array2d[float],
    normal: wp.array2d[float],
):
    """Largest eigenvalue of the Hessian of ``scale`` |G f|^2 / 2 + ``torques`` |D J^T f|^2 / 2 by power
    iteration (``POWER_ITERATIONS`` products from the contact normals), times 1.05 for safety."""
    zero = wp.vec3(0.0)
    for c in range(patch.shape[1]):
        i, p, n = contact_data(patch, obj_points, normals, b, c)
        v[b, c] = n + 0.1 * wp.vec3(float(c % 3), float(c % 5), 1.0)
    lam = float(0.0)
    for _it in range(POWER_ITERATIONS):
        norm = float(0.0)
        for c in range(patch.shape[1]):
            norm += wp.dot(v[b, c], v[b, c])
        norm = wp.sqrt(wp.max(norm, 1.0e-30))
        for c in range(patch.shape[1]):
            v[b, c] = v[b, c] / norm
        rf, rt = evaluate(hand, links, params, body_X, patch, obj_points, normals, b, v, zero, zero, tau, normal)
        lam = float(0.0)
        for c in range(patch.shape[1]):
            i, p, n = contact_data(patch, obj_points, normals, b, c)
            if i < 0:
                hv[b, c] = zero
                continue
            hv[b, c] = wrench_gradient(hand, links, params, body_X, patch, obj_points, normals, b, c, p, rf, rt,
                                       scale, torques, tau)
            lam += wp.dot(hv[b, c], hv[b, c])
        lam = wp.sqrt(lam)
        for c in range(patch.shape[1]):
            v[b, c] = hv[b, c]
    return 1.05 * lam


@wp.func
def solve_forces(
    hand: HandData,
    links: HoldLinks,
    params: HoldParams,
    body_X: wp.array2d[wp.transform],
    patch: wp.array2d[int],
    obj_points: wp.array[wp.vec3],
    normals: wp.array2d[wp.vec3],  # (B, C) inward contact normals
    b: int,
    w_f: wp.vec3,
    w_t: wp.vec3,
    f0: float,  # force scale F0 [N]
    press: int,  # 1: the squeeze's terms (every touching finger link pressing towards f0, friction weighed)
    step: float,  # 1 / Lipschitz constant of the gradient
    start: wp.array2d[wp.vec3],  # (B, C) forces to start from, times ``start_scale``
    start_scale: float,
    forces: wp.array2d[wp.vec3],  # (B, C) out: the solution
    prev: wp.array2d[wp.vec3],  # (B, C) scratch
    tau: wp.array2d[float],  # (B, J) out: its joint torques
    normal: wp.array2d[float],  # (B, L) out: its links' normal forces
):
    """FISTA on Phi (module docstring) from ``start_scale * start``, with gradient-based restarts of the
    momentum (O'Donoghue and Candes 2015); returns the residual wrench of the solution."""
    M = patch.shape[1] // normal.shape[1]
    scale = params.kappa / (f0 * f0)
    for c in range(patch.shape[1]):
        forces[b, c] = start_scale * start[b, c]
        prev[b, c] = forces[b, c]
    t = float(1.0)
    for _it in range(params.iterations):
        t_next = 0.5 * (1.0 + wp.sqrt(1.0 + 4.0 * t * t))
        beta = (t - 1.0) / t_next
        t = t_next
        for c in range(patch.shape[1]):  # prev <- the extrapolated point y
            y = forces[b, c] + beta * (forces[b, c] - prev[b, c])
            prev[b, c] = y
        rf, rt = evaluate(hand, links, params, body_X, patch, obj_points, normals, b, prev, w_f, w_t, tau, normal)
        ascent = float(0.0)
        for c in range(patch.shape[1]):
            i, p, n = contact_data(patch, obj_points, normals, b, c)
            if i < 0:
                continue
            g = wrench_gradient(hand, links, params, body_X, patch, obj_points, normals, b, c, p, rf, rt, scale,
                                1.0, tau)
            l = c // M
            if press != 0:
                y = prev[b, c]
                g += (params.tangent_weight / (f0 * f0)) * (y - wp.dot(y, n) * n)
                if links.link_finger[l] != 0:
                    short = 1.0 - normal[b, l] / f0
                    if short > 0.0:
                        g -= (params.press_weight * short / f0) * n
            y = prev[b, c]
            old = forces[b, c]
            new = cone_project(y - step * g, n, params.mu)
            ascent += wp.dot(g, new - old)
            prev[b, c] = old
            forces[b, c] = new
        if ascent > 0.0:  # the momentum points uphill: restart it
            t = 1.0
    rf, rt = evaluate(hand, links, params, body_X, patch, obj_points, normals, b, forces, w_f, w_t, tau, normal)
    return rf, rt


@wp.kernel(enable_backward=False)
def hold_kernel(
    hand: HandData,
    links: HoldLinks,
    params: HoldParams,
    body_X: wp.array2d[wp.transform],  # (B, NB) body poses of the grasps
    patch: wp.array2d[int],  # (B, L * M) contact points (patch_kernel), -1 = none
    obj_points: wp.array[wp.vec3],  # (N,) [m]
    normals: wp.array2d[wp.vec3],  # (B, C) inward unit normal of each contact
    active: wp.array[int],  # (B,)
    # scratch
    forces: wp.array2d[wp.vec3],  # (B, L * M)
    prev: wp.array2d[wp.vec3],  # (B, L * M)
    grip: wp.array2d[wp.vec3],  # (B, L * M) the squeeze's forces, where the resistance problems start
    tau: wp.array2d[float],  # (B, J)
    normal: wp.array2d[float],  # (B, L)
    # outputs
    out_squeeze: wp.array2d[float],  # (B, J) squeeze torques [N m or N]
    out_imbalance: wp.array[float],  # (B,) |net wrench| / total normal force of the squeeze forces
    out_resist: wp.array[float],  # (B,) resistance margin (>= 1 resists every disturbance)
    out_opposed: wp.array[int],  # (B,) 1: a finger contact's normal opposes another contact's
    out_friction: wp.array[float],  # (B,) friction the squeeze needs: its largest |f_t| / f_n
):
    b = wp.tid()
    J = tau.shape[1]
    for j in range(J):
        out_squeeze[b, j] = 0.0
    out_imbalance[b] = 0.0
    out_resist[b] = 0.0
    out_opposed[b] = 0
    out_friction[b] = 0.0
    if active[b] == 0:
        return
    M = patch.shape[1] // normal.shape[1]
    # opposition of the contacts, then the curvatures of the wrench map and the torque map (the FISTA steps)
    count = int(0)
    opposed = int(0)
    for c in range(patch.shape[1]):
        i, p, n = contact_data(patch, obj_points, normals, b, c)
        if i < 0:
            continue
        count += 1
        if links.link_finger[c // M] != 0:
            for c2 in range(patch.shape[1]):
                i2, p2, n2 = contact_data(patch, obj_points, normals, b, c2)
                if i2 >= 0 and c2 // M != c // M and wp.dot(n, n2) <= -params.opposition_cos:
                    opposed = 1
    out_opposed[b] = opposed
    if count == 0:
        return
    zero = wp.vec3(0.0)
    lw = top_curvature(hand, links, params, body_X, patch, obj_points, normals, b, 1.0, 0.0, forces, prev, tau,
                       normal)
    lt = top_curvature(hand, links, params, body_X, patch, obj_points, normals, b, 0.0, 1.0, forces, prev, tau,
                       normal)

    # the squeeze: balanced forces, every touching finger link pressing towards 1 N as far as the balance allows
    press_l = params.press_weight * float(M) + params.tangent_weight  # curvature of the press and friction terms
    step = 1.0 / (params.kappa * lw + lt + press_l)
    rf, rt = solve_forces(hand, links, params, body_X, patch, obj_points, normals, b, zero, zero, 1.0, 1, step,
                          grip, 0.0, forces, prev, tau, normal)
    fmax = float(0.0)
    for c in range(patch.shape[1]):
        grip[b, c] = forces[b, c]
        i, p, n = contact_data(patch, obj_points, normals, b, c)
        if i >= 0:
            fmax = wp.max(fmax, wp.dot(forces[b, c], n))
    need = float(0.0)
    for c in range(patch.shape[1]):  # contacts carrying a twentieth of the largest normal force or more
        i, p, n = contact_data(patch, obj_points, normals, b, c)
        fn = wp.dot(forces[b, c], n)
        if i >= 0 and fn > 0.05 * fmax:
            need = wp.max(need, wp.length(forces[b, c] - fn * n) / fn)
    out_friction[b] = need
    total = float(0.0)
    for l in range(normal.shape[1]):
        total += wp.max(normal[b, l], 0.0)
    out_imbalance[b] = wp.sqrt(wp.dot(rf, rf) + wp.dot(rt, rt)) / wp.max(total, 1.0e-9)
    load = float(0.0)
    for j in range(J):
        load = wp.max(load, wp.abs(tau[b, j]) / links.effort[j])
    if load > 1.0e-9:
        for j in range(J):
            out_squeeze[b, j] = params.squeeze_effort * tau[b, j] / load

    # resistance: each disturbance balanced with the least torque
    fd = params.disturbance
    margin = float(MAX_MARGIN)
    n_dist = 6
    if params.arm > 0.0:
        n_dist = 12
    for d in range(n_dist):
        axis = wp.vec3(0.0)
        axis[(d % 6) // 2] = wp.where(d % 2 == 0, -1.0, 1.0)
        w_f = wp.vec3(0.0)
        w_t = wp.vec3(0.0)
        size = fd
        if d < 6:
            w_f = fd * axis
        else:
            w_t = (fd * params.arm / params.torque_scale) * axis
            size = fd * params.arm / params.torque_scale
        step = 1.0 / (params.kappa * lw / (size * size) + lt)
        # from the squeeze's balanced grip scaled to the disturbance: friction needs normal force to work
        rf, rt = solve_forces(hand, links, params, body_X, patch, obj_points, normals, b, w_f, w_t, size, 0, step,
                              grip, GRIP_START * fd, forces, prev, tau, normal)
        if wp.sqrt(wp.dot(rf, rf) + wp.dot(rt, rt)) > RESIDUAL_TOL * size:
            margin = 0.0
        else:
            load = float(0.0)
            for j in range(J):
                load = wp.max(load, wp.abs(tau[b, j]) / links.effort[j])
            if load > 0.0:
                margin = wp.min(margin, 1.0 / load)
    out_resist[b] = margin


@wp.kernel(enable_backward=False)
def pregrasp_start_kernel(
    group_links: wp.array2d[int],  # (G, L) 1 where a joint of finger g moves the link
    link_gap: wp.array2d[float],  # (B, L) gaps at the grasp [m]
    target: float,  # clearance of the pregrasp [m]
    active: wp.array[int],  # (B,)
    # outputs
    s_lo: wp.array2d[float],  # (B, G) largest fraction known too close
    s_hi: wp.array2d[float],  # (B, G) smallest fraction known clear (or 1)
    s_now: wp.array2d[float],  # (B, G) fraction tried next
):
    """Bisection start: fingers already clear at the grasp stay (s = 0); the others try the open hand first."""
    b, g = wp.tid()
    gap = float(1.0e30)
    for l in range(link_gap.shape[1]):
        if group_links[g, l] != 0:
            gap = wp.min(gap, link_gap[b, l])
    if active[b] == 0 or gap >= target:
        s_lo[b, g] = 0.0
        s_hi[b, g] = 0.0
        s_now[b, g] = 0.0
    else:
        s_lo[b, g] = 0.0
        s_hi[b, g] = 1.0
        s_now[b, g] = 1.0


@wp.kernel(enable_backward=False)
def pregrasp_set_kernel(
    joint_group: wp.array[int],  # (J,) finger of each closing joint, -1 for the others
    q: wp.array2d[float],  # (B, J) grasp joints
    q_open: wp.array[float],  # (J,) open hand
    s: wp.array2d[float],  # (B, G) fraction of the way to the open hand
    # outputs
    q_out: wp.array2d[float],  # (B, J)
):
    b, j = wp.tid()
    g = joint_group[j]
    v = q[b, j]
    if g >= 0:
        v = v + s[b, g] * (q_open[j] - v)
    q_out[b, j] = v


@wp.kernel(enable_backward=False)
def pregrasp_update_kernel(
    group_links: wp.array2d[int],  # (G, L)
    link_gap: wp.array2d[float],  # (B, L) gaps at the fractions tried [m]
    target: float,  # [m]
    active: wp.array[int],  # (B,)
    # state, updated in place
    s_lo: wp.array2d[float],  # (B, G)
    s_hi: wp.array2d[float],  # (B, G)
    s_now: wp.array2d[float],  # (B, G)
):
    """One bisection step per finger. A finger that is not clear even when fully open keeps s = 1."""
    b, g = wp.tid()
    if active[b] == 0 or s_hi[b, g] == s_lo[b, g]:
        return
    gap = float(1.0e30)
    for l in range(link_gap.shape[1]):
        if group_links[g, l] != 0:
            gap = wp.min(gap, link_gap[b, l])
    s = s_now[b, g]
    if gap >= target:
        s_hi[b, g] = s
    elif s >= 1.0:
        s_lo[b, g] = 1.0  # not clear when open: stays open
        s_hi[b, g] = 1.0
    else:
        s_lo[b, g] = s
    s_now[b, g] = 0.5 * (s_lo[b, g] + s_hi[b, g])


@wp.kernel(enable_backward=False)
def backoff_kernel(
    approach: wp.vec3,  # approach direction in the hand's root frame (unit)
    distance: float,  # how far the wrist moves back [m]
    wrist_quat: wp.array[wp.quat],  # (B,)
    active: wp.array[int],  # (B,)
    # output, updated in place
    wrist_pos: wp.array[wp.vec3],  # (B,) [m]
):
    """The pregrasp's wrist: the grasp's moved back against its approach direction by ``distance``."""
    b = wp.tid()
    if active[b] != 0:
        wrist_pos[b] = wrist_pos[b] - distance * wp.quat_rotate(wp.normalize(wrist_quat[b]), approach)
