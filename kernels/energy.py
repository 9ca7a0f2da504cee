"""The barrier-augmented force-based surface-matching energy E* of DiPGrasp, per start pose.

E* = w_p E_p + w_fc ||G c||^2 + w_n E_n + w_b E_b + w_q E_b,q with, for hand point x (outward normal n,
palmar weight w_x) matched to object point y (outward normal n_y) and s = (x - y) . n_y:

    E_p   = sum_x w_x s^2 / sum_x w_x                       point-to-plane error (palmar points)
    E_n   = sum_x w_x (n . n_y + 1)^2 / sum_x w_x            normal alignment (palmar points)
    E_b   = sum_x b(s; d_hat) / P                            IPC barrier on the signed distance (all points;
                                                            |x - y| where x is more beside y than below it)
    ||Gc||   = |sum_i n_i| + |sum_i (x_i - c) x n_i| / r    net wrench of unit normal forces at 4 contacts,
                                                            torque over the object radius r, each norm
                                                            smoothed as sqrt(|v|^2 + d^2) - d (the paper's
                                                            unsquared form; or |f|^2 + |t|^2, squared)
    E_b,q = sum_j b(q_j - lo_j; h_j) + b(hi_j - q_j; h_j)    joint-limit barrier, h_j = frac * (hi_j - lo_j)
    E_obs = sum_x b(s_o; d_hat_o) / P                        obstacle barrier (all points, only with obstacles):
                                                            E_b's shape against the nearest point y_o of an
                                                            obstacle cloud (table, neighbours), s_o = (x - y_o) . n_o

Every term accumulates into one slot per start pose, so the kernels are differentiable by ``wp.Tape``.
"""

import warp as wp

from .fk import HandData
from .math import ipc_barrier, ipc_barrier_grad


@wp.struct
class EnergyParams:
    """Weights and constants of E* (see ``warpgrasp.planner.PlannerConfig`` for units)."""

    w_point: float
    w_normal: float
    w_barrier: float
    w_force: float
    w_joint: float
    d_hat: float
    barrier_floor: float  # distance below which the surface barrier continues quadratically [m]
    inv_weight_sum: float  # 1 / sum of palmar weights
    inv_num_points: float  # 1 / P
    fc_norm: int  # 1: the force-closure residual is ||f|| + ||t|| / r (smoothed), 0: |f|^2 + |t|^2
    fc_inv_radius: float  # 1 / r, the torque scale of the unsquared residual [1/m]
    spacing: float  # mean distance between neighbouring object points [m]
    fc_smooth: float  # smoothing delta of the unsquared norms: sqrt(|v|^2 + delta^2) - delta
    w_obstacle: float  # weight of the obstacle barrier E_obs
    obstacle_d_hat: float  # its activation distance [m]
    obstacle_floor: float  # distance below which it continues quadratically [m]
    obstacle_spacing: float  # mean distance between neighbouring obstacle points [m]


@wp.struct
class ObstacleMatches:
    """The obstacle cloud of E_obs and every hand sample's nearest obstacle point (``on`` 0: no obstacles, the
    arrays are not read)."""

    points: wp.array[wp.vec3]  # (M,) obstacle points [m]
    normals: wp.array[wp.vec3]  # (M,) their outward normals
    index: wp.array2d[int]  # (B, P) obstacle point matched to each hand sample, -1 = none
    on: int


@wp.func
def barrier_distance(v: wp.vec3, s: float, spacing: float):
    """Signed distance the barrier sees for offset ``v`` = x - y from the matched object point and its
    point-to-plane distance ``s``: ``s``, except behind the plane but farther beside the matched point than
    below it by more than the cloud's point ``spacing`` (beside an edge or a rim, outside the object): its
    distance |v|. A point inside lies below its nearest sample, off to the side by at most about the spacing."""
    if s < 0.0:
        lateral = wp.sqrt(wp.max(wp.dot(v, v) - s * s, 0.0))
        if lateral > spacing - s:
            return wp.sqrt(wp.dot(v, v) + 1.0e-12)
    return s


@wp.func
def barrier_distance_grad(v: wp.vec3, s: float, ny: wp.vec3, spacing: float):
    """:func:`barrier_distance` of offset ``v`` (point-to-plane distance ``s`` along the matched normal ``ny``)
    and its gradient in the hand point: returns (d, dd/dx), the match held fixed."""
    d = float(s)
    dd = wp.vec3(ny)
    if s < 0.0:  # beside an edge: |v|
        lateral = wp.sqrt(wp.max(wp.dot(v, v) - s * s, 0.0))
        if lateral > spacing - s:
            d = wp.sqrt(wp.dot(v, v) + 1.0e-12)
            dd = v / d
    return d, dd


@wp.func
def point_energy(params: EnergyParams, x: wp.vec3, n: wp.vec3, y: wp.vec3, ny: wp.vec3, w: float):
    """E_p + E_n + E_b of one hand sample ``x`` (normal ``n``, palmar weight ``w``) matched to object point ``y``
    (normal ``ny``), each term already divided by its normaliser."""
    v = x - y
    s = wp.dot(v, ny)
    c = wp.dot(n, ny) + 1.0
    e = w * (params.w_point * s * s + params.w_normal * c * c) * params.inv_weight_sum
    return e + params.w_barrier * ipc_barrier(barrier_distance(v, s, params.spacing), params.d_hat,
                                              params.barrier_floor) * params.inv_num_points


@wp.func
def point_energy_grad(params: EnergyParams, x: wp.vec3, n: wp.vec3, y: wp.vec3, ny: wp.vec3, w: float):
    """:func:`point_energy` and its hand-written gradient: returns (e, dE/dx, dE/dn)."""
    v = x - y
    s = wp.dot(v, ny)
    c = wp.dot(n, ny) + 1.0
    k = w * params.inv_weight_sum
    e = k * (params.w_point * s * s + params.w_normal * c * c)
    gx = (2.0 * k * params.w_point * s) * ny
    gn = (2.0 * k * params.w_normal * c) * ny
    d, dd = barrier_distance_grad(v, s, ny, params.spacing)
    kb = params.w_barrier * params.inv_num_points
    e += kb * ipc_barrier(d, params.d_hat, params.barrier_floor)
    gx += (kb * ipc_barrier_grad(d, params.d_hat, params.barrier_floor)) * dd
    return e, gx, gn


@wp.func
def obstacle_energy(params: EnergyParams, x: wp.vec3, y: wp.vec3, ny: wp.vec3):
    """E_obs of one hand sample ``x`` matched to obstacle point ``y`` (normal ``ny``), divided by P: E_b's
    barrier (``barrier_distance``, ``ipc_barrier``) with the obstacles' activation distance and spacing."""
    v = x - y
    d = barrier_distance(v, wp.dot(v, ny), params.obstacle_spacing)
    return params.w_obstacle * ipc_barrier(d, params.obstacle_d_hat, params.obstacle_floor) * params.inv_num_points


@wp.func
def obstacle_energy_grad(params: EnergyParams, x: wp.vec3, y: wp.vec3, ny: wp.vec3):
    """:func:`obstacle_energy` and its hand-written gradient: returns (e, dE/dx)."""
    v = x - y
    d, dd = barrier_distance_grad(v, wp.dot(v, ny), ny, params.obstacle_spacing)
    k = params.w_obstacle * params.inv_num_points
    e = k * ipc_barrier(d, params.obstacle_d_hat, params.obstacle_floor)
    return e, (k * ipc_barrier_grad(d, params.obstacle_d_hat, params.obstacle_floor)) * dd


@wp.kernel
def point_energy_kernel(
    hand: HandData,
    params: EnergyParams,
    body_X: wp.array2d[wp.transform],  # (B, NB)
    obj_points: wp.array[wp.vec3],  # (N,)
    obj_normals: wp.array[wp.vec3],  # (N,)
    nn_index: wp.array2d[int],  # (B, P) matched object point, -1 = none
    active: wp.array[int],  # (B,)
    # outputs
    out_energy: wp.array[float],  # (B,) accumulated
):
    b, p = wp.tid()
    i = nn_index[b, p]
    if active[b] == 0 or i < 0:
        return
    X = body_X[b, hand.point_body[p]]
    x = wp.transform_point(X, hand.point_local[p])
    n = wp.transform_vector(X, hand.normal_local[p])
    wp.atomic_add(out_energy, b, point_energy(params, x, n, obj_points[i], obj_normals[i], hand.point_weight[p]))


@wp.kernel
def obstacle_energy_kernel(
    hand: HandData,
    params: EnergyParams,
    body_X: wp.array2d[wp.transform],  # (B, NB)
    obstacles: ObstacleMatches,  # (M,) cloud, (B, P) matches
    active: wp.array[int],  # (B,)
    # outputs
    out_energy: wp.array[float],  # (B,) accumulated
):
    """E_obs of hand sample p of start b (launched only with obstacles)."""
    b, p = wp.tid()
    i = obstacles.index[b, p]
    if active[b] == 0 or i < 0:
        return
    x = wp.transform_point(body_X[b, hand.point_body[p]], hand.point_local[p])
    wp.atomic_add(out_energy, b, obstacle_energy(params, x, obstacles.points[i], obstacles.normals[i]))


@wp.func
def contact_wrench(
    hand: HandData,
    body_X: wp.array2d[wp.transform],  # (B, NB)
    contact_index: wp.array2d[int],  # (B, 4) hand points used as contacts, -1 = unused
    center: wp.vec3,  # object centre [m]
    b: int,
):
    """Net force f = sum n_i and torque t = sum (x_i - c) x n_i of unit normal forces at start ``b``'s contacts,
    and how many contacts there are."""
    f = wp.vec3(0.0)
    t = wp.vec3(0.0)
    count = int(0)
    for k in range(4):
        p = contact_index[b, k]
        if p >= 0:
            X = body_X[b, hand.point_body[p]]
            n = wp.transform_vector(X, hand.normal_local[p])
            f += n
            t += wp.cross(wp.transform_point(X, hand.point_local[p]) - center, n)
            count += 1
    return f, t, count


@wp.func
def force_closure_energy(params: EnergyParams, f: wp.vec3, t: wp.vec3):
    """w_fc ||G c|| of net force ``f`` and torque ``t`` (``contact_wrench``): the smoothed unsquared norms,
    torque over the object radius, or |f|^2 + |t|^2 (``params.fc_norm``)."""
    if params.fc_norm != 0:
        d = params.fc_smooth
        ts = t * params.fc_inv_radius
        return params.w_force * (wp.sqrt(wp.dot(f, f) + d * d) + wp.sqrt(wp.dot(ts, ts) + d * d) - 2.0 * d)
    return params.w_force * (wp.dot(f, f) + wp.dot(t, t))


@wp.kernel
def force_closure_kernel(
    hand: HandData,
    params: EnergyParams,
    body_X: wp.array2d[wp.transform],  # (B, NB)
    contact_index: wp.array2d[int],  # (B, 4) hand points used as contacts, -1 = unused
    center: wp.vec3,  # object centre [m]
    active: wp.array[int],  # (B,)
    # outputs
    out_energy: wp.array[float],  # (B,) accumulated
):
    b = wp.tid()
    if active[b] == 0:
        return
    f, t, count = contact_wrench(hand, body_X, contact_index, center, b)
    if count > 0:
        wp.atomic_add(out_energy, b, force_closure_energy(params, f, t))


@wp.kernel
def joint_barrier_kernel(
    params: EnergyParams,
    q: wp.array2d[float],  # (B, J)
    lower: wp.array[float],  # (J,)
    upper: wp.array[float],  # (J,)
    band: wp.array[float],  # (J,) barrier width h_j [rad or m]
    active: wp.array[int],  # (B,)
    # outputs
    out_energy: wp.array[float],  # (B,) accumulated
):
    b, j = wp.tid()
    if active[b] == 0:
        return
    h = band[j]
    if h <= 0.0:
        return
    e = ipc_barrier(q[b, j] - lower[j], h, 0.01 * h) + ipc_barrier(upper[j] - q[b, j], h, 0.01 * h)
    wp.atomic_add(out_energy, b, params.w_joint * e)


@wp.kernel(enable_backward=False)
def select_contacts_kernel(
    hand: HandData,
    nn_dist: wp.array2d[float],  # (B, P) distance of each hand point to the object [m]
    hand_points: wp.array2d[wp.vec3],  # (B, P) hand points [m]
    fraction: float,  # share of palmar points nearest the object that are candidates (0.2)
    active: wp.array[int],  # (B,)
    # outputs
    out_contacts: wp.array2d[int],  # (B, 4) farthest-point sample of the candidates
):
    """Paper Sec. III-B: 4 contacts by FPS among the palmar points in the nearest ``fraction``."""
    b = wp.tid()
    if active[b] == 0:
        return
    num_palmar = hand.palmar_points.shape[0]  # the points with a palmar weight > 0, in index order
    # distance threshold of the nearest `fraction` of palmar points, by bisection on the value
    lo = float(0.0)
    hi = float(0.0)
    nearest = int(-1)
    nearest_d = float(1.0e30)
    for s in range(num_palmar):
        p = hand.palmar_points[s]
        d = nn_dist[b, p]
        hi = wp.max(hi, d)
        if d < nearest_d:
            nearest_d = d
            nearest = p
    for k in range(4):
        out_contacts[b, k] = -1
    if num_palmar == 0:
        return
    want = wp.max(int(fraction * float(num_palmar)), 4)
    for _it in range(16):
        mid = 0.5 * (lo + hi)
        count = int(0)
        for s in range(num_palmar):
            if nn_dist[b, hand.palmar_points[s]] <= mid:
                count += 1
        if count >= want:
            hi = mid
        else:
            lo = mid
    # farthest point sampling among candidates, starting at the nearest palmar point
    out_contacts[b, 0] = nearest
    for k in range(1, 4):
        best = int(-1)
        best_d = float(-1.0)
        for s in range(num_palmar):
            p = hand.palmar_points[s]
            if nn_dist[b, p] <= hi:
                x = hand_points[b, p]
                dmin = float(1.0e30)
                for m in range(k):
                    dmin = wp.min(dmin, wp.length_sq(x - hand_points[b, out_contacts[b, m]]))
                if dmin > best_d:
                    best_d = dmin
                    best = p
        out_contacts[b, k] = best
