"""Ferrari-Canny epsilon of every grasp of a batch on the device, from the contacts of ``kernels.contact``.

The convention is that of ``warpgrasp.metrics`` (GraspIt!'s): the contacts are the patch points of
``kernels.hold.patch_kernel`` (one or more per touching link); contact i at object point p_i with inward
normal n_i spans the friction-cone edges f_ik = (n_i + mu (cos a_k t1_i + sin a_k t2_i)) / sqrt(1 + mu^2),
with wrenches w_ik = (f_ik, (p_i - c) x f_ik / r_max) (and, for soft fingers with torsional friction gamma,
(n_i, ((p_i - c) x n_i +- gamma n_i) / r_max)); the grasp wrench space is their convex hull and
epsilon is the radius of the largest origin-centred ball inside it. With h(u) = max_ik u . w_ik the support
function of the hull, epsilon = max(0, min over unit u of h(u)): the hull holds the origin strictly inside
exactly when h is positive in every direction, and a direction with h(u) <= 0 separates the origin from it.

The minimum over the 5-sphere is found by a multi-start local search: h is evaluated on fixed start
directions (the 12 signed axes and quasi-random ones), and projected subgradient steps (the subgradient of a
max is its maximising wrench) refine the best few. The result is h at a real direction, so it never lies
below the exact epsilon; the tests check it against the qhull reference of ``warpgrasp.metrics``.
"""

import warp as wp


@wp.func
def _tangent(n: wp.vec3):
    """First tangent of the basis ``warpgrasp.metrics._tangent_basis`` uses: helper = the axis of the
    smallest |component| of n, t1 = normalize(helper x n)."""
    ax = wp.abs(n[0])
    ay = wp.abs(n[1])
    az = wp.abs(n[2])
    helper = wp.vec3(1.0, 0.0, 0.0)
    if ay < ax and ay <= az:
        helper = wp.vec3(0.0, 1.0, 0.0)
    elif az < ax and az < ay:
        helper = wp.vec3(0.0, 0.0, 1.0)
    return wp.normalize(wp.cross(helper, n))


@wp.func
def _edge(n: wp.vec3, t1: wp.vec3, t2: wp.vec3, k: int, edges: int, mu: float):
    """Unit force edge k of the friction cone about the inward normal ``n`` (GraspIt!'s normalisation)."""
    angle = 6.283185307179586 * float(k) / float(edges)
    return (n + mu * (wp.cos(angle) * t1 + wp.sin(angle) * t2)) / wp.sqrt(1.0 + mu * mu)


@wp.func
def _support(
    uf: wp.vec3,
    ut: wp.vec3,
    beta: float,
    hmax: float,
    b: int,
    patch: wp.array2d[int],
    obj_points: wp.array[wp.vec3],
    obj_normals: wp.array[wp.vec3],
    center: wp.vec3,
    inv_rmax: float,
    mu: float,
    edges: int,
    torsion: float,
):
    """h(u) for u = (uf, ut) with its maximising wrench (wf, wt), and the gradient (gf, gt) of h's log-sum-exp
    smoothing at inverse temperature ``beta`` (the softmax-weighted mean of the wrenches; ``hmax``, a value
    of h near u, is subtracted inside the exponentials for stability; ``beta`` 0 skips it). Each contact
    spans its cone's edges and, with ``torsion`` > 0 (soft fingers), the two wrenches (n, r x n +- torsion n)."""
    best = float(-1.0e30)
    wf = wp.vec3(0.0)
    wt = wp.vec3(0.0)
    gf = wp.vec3(0.0)
    gt = wp.vec3(0.0)
    total = float(0.0)
    for c in range(patch.shape[1]):
        i = patch[b, c]
        if i < 0:
            continue
        n = -obj_normals[i]
        r = (obj_points[i] - center) * inv_rmax
        t1 = _tangent(n)
        t2 = wp.cross(n, t1)
        a = uf + wp.cross(ut, r)  # u . (f, r x f) = f . (uf + ut x r)
        extra = int(0)
        if torsion > 0.0:
            extra = 2
        for k in range(edges + extra):
            f = n
            tw = wp.cross(r, n)
            v = float(0.0)
            if k < edges:
                f = _edge(n, t1, t2, k, edges, mu)
                tw = wp.cross(r, f)
                v = wp.dot(f, a)
            else:
                tw = tw + wp.where(k == edges, torsion, -torsion) * n
                v = wp.dot(f, uf) + wp.dot(tw, ut)
            if v > best:
                best = v
                wf = f
                wt = tw
            if beta > 0.0:
                e = wp.exp(beta * (v - hmax))
                total += e
                gf += e * f
                gt += e * tw
    if total > 0.0:
        gf = gf / total
        gt = gt / total
    return best, wf, wt, gf, gt


@wp.struct
class EpsilonSearch:
    """Settings of the multi-start search of ``epsilon_kernel``."""

    mu: float  # friction coefficient
    edges: int  # friction-cone edges per contact
    torsion: float  # soft-finger torsional friction over r_max (0: hard point contacts)
    starts: wp.array[wp.spatial_vector]  # (D,) unit start directions (force, torque)
    refine: int  # how many of the lowest start directions are refined
    iterations: int  # subgradient steps per refined start
    step0: float  # first subgradient step [rad on the 5-sphere]
    decay: float  # factor the step shrinks by after every step
    beta0: float  # inverse temperature of the smoothed max at the first step [1 / wrench units]
    beta1: float  # ... and at the last


@wp.kernel(enable_backward=False)
def epsilon_kernel(
    patch: wp.array2d[int],  # (B, C) object point of each contact (kernels.hold.patch_kernel), -1 = none
    obj_points: wp.array[wp.vec3],  # (N,) [m]
    obj_normals: wp.array[wp.vec3],  # (N,) outward unit normals
    center: wp.vec3,  # torque origin c, the object's centre [m]
    inv_rmax: float,  # 1 / r_max, the largest distance from c to the object [1/m]
    search: EpsilonSearch,
    active: wp.array[int],  # (B,)
    # outputs
    out_eps: wp.array[float],  # (B,) epsilon (0 without force closure)
    out_contacts: wp.array[int],  # (B,) contacts counted
    scratch: wp.array2d[float],  # (B, D) h at each start direction
):
    b = wp.tid()
    if active[b] == 0:
        return
    count = int(0)
    for c in range(patch.shape[1]):
        if patch[b, c] >= 0:
            count += 1
    out_contacts[b] = count
    # two hard point contacts never resist the torque about the line through them (two soft ones may)
    if count < 2 or (count < 3 and search.torsion <= 0.0):
        out_eps[b] = 0.0
        return
    mu = search.mu
    edges = search.edges
    torsion = search.torsion
    starts = search.starts
    # h at every start direction; the ``refine`` lowest are refined
    best = float(1.0e30)
    for d in range(starts.shape[0]):
        u = starts[d]
        h, wf, wt, gf, gt = _support(wp.vec3(u[0], u[1], u[2]), wp.vec3(u[3], u[4], u[5]), 0.0, 0.0, b, patch,
                                     obj_points, obj_normals, center, inv_rmax, mu, edges, torsion)
        scratch[b, d] = h
        best = wp.min(best, h)
    for _s in range(search.refine):
        pick = int(0)
        low = float(1.0e30)
        for d in range(starts.shape[0]):
            if scratch[b, d] < low:
                low = scratch[b, d]
                pick = d
        scratch[b, pick] = 1.0e30
        u = starts[pick]
        uf = wp.vec3(u[0], u[1], u[2])
        ut = wp.vec3(u[3], u[4], u[5])
        eta = search.step0
        iterations = search.iterations
        for _it in range(iterations):
            h, wf, wt, gf, gt = _support(uf, ut, 0.0, 0.0, b, patch, obj_points, obj_normals, center,
                                         inv_rmax, mu, edges, torsion)
            best = wp.min(best, h)
            beta = search.beta0 * wp.pow(search.beta1 / search.beta0, float(_it) / float(iterations))
            h, wf, wt, gf, gt = _support(uf, ut, beta, h, b, patch, obj_points, obj_normals, center,
                                         inv_rmax, mu, edges, torsion)
            wf = gf  # the smoothed gradient: exponents are <= 0 about h, the max
            wt = gt
            # step along the smoothed gradient projected onto the sphere's tangent space, then renormalise
            dot = wp.dot(wf, uf) + wp.dot(wt, ut)
            gf = wf - dot * uf
            gt = wt - dot * ut
            gn = wp.sqrt(wp.dot(gf, gf) + wp.dot(gt, gt))
            if gn < 1.0e-12:
                break
            uf = uf - (eta / gn) * gf
            ut = ut - (eta / gn) * gt
            un = wp.sqrt(wp.dot(uf, uf) + wp.dot(ut, ut))
            uf = uf / un
            ut = ut / un
            eta = eta * search.decay
        h, wf, wt, gf, gt = _support(uf, ut, 0.0, 0.0, b, patch, obj_points, obj_normals, center,
                                     inv_rmax, mu, edges, torsion)
        best = wp.min(best, h)
    out_eps[b] = wp.max(best, 0.0)
