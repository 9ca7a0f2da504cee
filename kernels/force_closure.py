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
directions (the 12 signed axes and quasi-random ones), projected subgradient steps (the subgradient of a max
is its maximising wrench) refine the best few, and each refined direction is then polished onto a facet of
the hull by a vertex search on the polar polytope (``_polish``): the subgradient steps alone stop short of
the thin minima of nearly degenerate grasps (three or four contacts: 10x above the exact value on some
planned grasps, so grasps with epsilon 0.002 passed a 0.02 threshold). The result is h at a real direction,
so it never lies below the exact epsilon; the tests check it against the qhull reference of
``warpgrasp.metrics``.
"""

import warp as wp

vec6i = wp.types.vector(length=6, dtype=int)  # wrench slots of a vertex's six tight constraints


@wp.struct
class Wrenches:
    """The contact wrenches of a batch, as ``_support`` spans them: patches, object geometry and cones."""

    patch: wp.array2d[int]  # (B, C) object point of each contact, -1 = none
    obj_points: wp.array[wp.vec3]  # (N,) [m]
    normals: wp.array2d[wp.vec3]  # (B, C) inward unit normal of each contact (contact.contact_normal_kernel)
    center: wp.vec3  # torque origin c [m]
    inv_rmax: float  # 1 / r_max [1/m]
    mu: float  # friction coefficient
    edges: int  # friction-cone edges per contact
    torsion: float  # soft-finger torsional friction over r_max (0: hard point contacts)


@wp.func
def _per_contact(ws: Wrenches):
    """Wrenches spanned per contact: the cone's edges, and the two torsional ones with soft contacts."""
    if ws.torsion > 0.0:
        return ws.edges + 2
    return ws.edges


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
    ws: Wrenches,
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
    for c in range(ws.patch.shape[1]):
        i = ws.patch[b, c]
        if i < 0:
            continue
        n = ws.normals[b, c]
        r = (ws.obj_points[i] - ws.center) * ws.inv_rmax
        t1 = _tangent(n)
        t2 = wp.cross(n, t1)
        a = uf + wp.cross(ut, r)  # u . (f, r x f) = f . (uf + ut x r)
        for k in range(_per_contact(ws)):
            f = n
            tw = wp.cross(r, n)
            v = float(0.0)
            if k < ws.edges:
                f = _edge(n, t1, t2, k, ws.edges, ws.mu)
                tw = wp.cross(r, f)
                v = wp.dot(f, a)
            else:
                tw = tw + wp.where(k == ws.edges, ws.torsion, -ws.torsion) * n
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


@wp.func
def _wrench(
    slot: int,
    b: int,
    ws: Wrenches,
):
    """Wrench ``slot`` = c * W + k of grasp ``b`` (contact slot c of ``patch``, its k-th of W = edges (+ 2 with
    ``torsion``) wrenches, as ``_support`` spans them) and whether that slot holds a contact."""
    per = _per_contact(ws)
    c = slot // per
    k = slot - c * per
    i = ws.patch[b, c]
    if i < 0:
        return wp.spatial_vector(), False
    n = ws.normals[b, c]
    r = (ws.obj_points[i] - ws.center) * ws.inv_rmax
    if k < ws.edges:
        t1 = _tangent(n)
        f = _edge(n, t1, wp.cross(n, t1), k, ws.edges, ws.mu)
        tw = wp.cross(r, f)
        return wp.spatial_vector(f[0], f[1], f[2], tw[0], tw[1], tw[2]), True
    tw = wp.cross(r, n) + wp.where(k == ws.edges, ws.torsion, -ws.torsion) * n
    return wp.spatial_vector(n[0], n[1], n[2], tw[0], tw[1], tw[2]), True


@wp.func
def _double(w: wp.spatial_vector):
    """w in float64: the polish's Gram-Schmidt loses orthogonality in float32 on ill-conditioned vertices."""
    return wp.spatial_vectord(wp.float64(w[0]), wp.float64(w[1]), wp.float64(w[2]), wp.float64(w[3]),
                              wp.float64(w[4]), wp.float64(w[5]))


@wp.func
def _set_row(m: wp.spatial_matrixd, i: int, v: wp.spatial_vectord):
    """m with row i set to v."""
    for j in range(6):
        m[i, j] = v[j]
    return m


@wp.func
def _row(m: wp.spatial_matrixd, i: int):
    """Row i of m."""
    return wp.spatial_vectord(m[i, 0], m[i, 1], m[i, 2], m[i, 3], m[i, 4], m[i, 5])


@wp.func
def _residual(rows: wp.spatial_matrixd, count: int, skip: int, x: wp.spatial_vectord):
    """``x`` minus its projection onto the span of rows 0..count-1 of ``rows`` other than ``skip`` (modified
    Gram-Schmidt: the rows are orthonormalised into a local copy first)."""
    q = wp.spatial_matrixd()
    nq = int(0)
    for i in range(count):
        if i == skip:
            continue
        v = _row(rows, i)
        for j in range(nq):
            qj = _row(q, j)
            v = v - wp.dot(qj, v) * qj
        vn = wp.length(v)
        if vn > wp.float64(1.0e-12):
            q = _set_row(q, nq, v / vn)
            nq += 1
    for j in range(nq):
        qj = _row(q, j)
        x = x - wp.dot(qj, x) * qj
    return x


@wp.func
def _ratio(
    v: wp.spatial_vectord,
    d: wp.spatial_vectord,
    b: int,
    ws: Wrenches,
    basis: vec6i,
    nb: int,
):
    """The ratio test of the polar polytope {v : w . v <= 1 for every wrench w}: the largest t >= 0 with
    v + t d inside it, and the wrench slot that blocks there (-1: nothing does, the polytope is unbounded
    along d and the origin is not strictly inside the wrench hull). The ``nb`` wrench slots of ``basis`` (tight,
    d runs along their face) are skipped."""
    per = _per_contact(ws)
    t_best = wp.float64(1.0e30)
    blocker = int(-1)
    for c in range(ws.patch.shape[1]):
        if ws.patch[b, c] < 0:
            continue
        for k in range(per):
            s = c * per + k
            skip = int(0)
            for j in range(nb):
                if basis[j] == s:
                    skip = 1
            if skip == 1:
                continue
            w32, ok = _wrench(s, b, ws)
            w = _double(w32)
            rate = wp.dot(w, d)
            if rate > wp.float64(1.0e-12):
                t = wp.max(wp.float64(1.0) - wp.dot(w, v), wp.float64(0.0)) / rate
                if t < t_best:
                    t_best = t
                    blocker = s
    return t_best, blocker


@wp.func
def _polish(
    u: wp.spatial_vector,
    b: int,
    ws: Wrenches,
    pivots: int,
):
    """Epsilon from a search direction ``u`` (with h(u) > 0) by a local vertex search on the polar polytope
    P = {v : w . v <= 1 for every wrench w}: a facet of the wrench hull with unit normal n at distance e from
    the origin is the vertex n / e of P, so epsilon = 1 / (the largest |v| over P's vertices). From v = u / h(u)
    (on P's boundary) the search moves within the tight constraints' face along the component of v that
    increases |v| until six are tight (a vertex), then pivots to the adjacent vertex of largest |v| while one
    is larger (at most ``pivots`` times); float64 inside. Returns h at a real direction (the last vertex's
    v / |v|, or the edge along which P is unbounded: then h <= 0, no force closure), so never below the exact
    epsilon."""
    rows = wp.spatial_matrixd()
    slots = vec6i()
    zero = wp.float64(0.0)
    ud = _double(u)
    t0, first = _ratio(wp.spatial_vectord(), ud, b, ws, slots, 0)
    if first < 0:
        return _direction_h(ud, b, ws)
    v = t0 * ud
    w0, ok0 = _wrench(first, b, ws)
    rows = _set_row(rows, 0, _double(w0))
    slots[0] = first
    nb = int(1)
    # to a vertex: within the face, along v's component off the tight rows (|v| grows)
    for _k in range(5):
        p = _residual(rows, nb, -1, v)
        if wp.length(p) < wp.float64(1.0e-9) * wp.length(v):  # v in the rows' span: any face direction grows |v|
            for axis in range(6):
                e = wp.spatial_vectord()
                e[axis] = wp.float64(1.0)
                p = _residual(rows, nb, -1, e)
                if wp.length(p) > wp.float64(0.1):
                    break
        t, s = _ratio(v, p, b, ws, slots, nb)
        if s < 0:  # P unbounded along p
            return _direction_h(p, b, ws)
        v = v + t * p
        w, ok = _wrench(s, b, ws)
        rows = _set_row(rows, nb, _double(w))
        slots[nb] = s
        nb += 1
    # pivots: leave tight row j along the edge orthogonal to the other five, to the next vertex of largest |v|
    for _it in range(pivots):
        best_vv = wp.dot(v, v) * wp.float64(1.0 + 1.0e-9)
        best_j = int(-1)
        best_s = int(-1)
        best_v = v
        for j in range(6):
            d = -_residual(rows, 6, j, _row(rows, j))
            dn = wp.length(d)
            if dn < wp.float64(1.0e-12):
                continue
            d = d / dn
            t, s = _ratio(v, d, b, ws, slots, 6)
            if s < 0:  # P unbounded along d
                return _direction_h(d, b, ws)
            cand = v + t * d
            cv = wp.dot(cand, cand)
            if cv > best_vv:
                best_vv = cv
                best_j = j
                best_s = s
                best_v = cand
        if best_j < 0:
            break
        v = best_v
        w, ok = _wrench(best_s, b, ws)
        rows = _set_row(rows, best_j, _double(w))
        slots[best_j] = best_s
    if wp.length(v) <= zero:
        return _direction_h(ud, b, ws)
    return _direction_h(v, b, ws)


@wp.func
def _direction_h(
    x: wp.spatial_vectord,
    b: int,
    ws: Wrenches,
):
    """h at the direction of ``x`` (float32, as the search evaluates it)."""
    n = x / wp.length(x)
    h, wf, wt, gf, gt = _support(wp.vec3(float(n[0]), float(n[1]), float(n[2])),
                                 wp.vec3(float(n[3]), float(n[4]), float(n[5])), 0.0, 0.0, b, ws)
    return h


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
    polish: int  # how many refined directions (the first, of the lowest start h) and the best one are polished
    pivots: int  # most vertex pivots per polish (``_polish``)


@wp.kernel(enable_backward=False)
def epsilon_kernel(
    patch: wp.array2d[int],  # (B, C) object point of each contact (kernels.hold.patch_kernel), -1 = none
    obj_points: wp.array[wp.vec3],  # (N,) [m]
    normals: wp.array2d[wp.vec3],  # (B, C) inward unit normal of each contact (contact_normal_kernel)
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
    ws = Wrenches()
    ws.patch = patch
    ws.obj_points = obj_points
    ws.normals = normals
    ws.center = center
    ws.inv_rmax = inv_rmax
    ws.mu = search.mu
    ws.edges = search.edges
    ws.torsion = search.torsion
    starts = search.starts
    # h at every start direction; the ``refine`` lowest are refined
    best = float(1.0e30)
    best_u = starts[0]
    for d in range(starts.shape[0]):
        u = starts[d]
        h, wf, wt, gf, gt = _support(wp.vec3(u[0], u[1], u[2]), wp.vec3(u[3], u[4], u[5]), 0.0, 0.0, b, ws)
        scratch[b, d] = h
        if h < best:
            best = h
            best_u = u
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
            h, wf, wt, gf, gt = _support(uf, ut, 0.0, 0.0, b, ws)
            if h < best:
                best = h
                best_u = wp.spatial_vector(uf[0], uf[1], uf[2], ut[0], ut[1], ut[2])
            beta = search.beta0 * wp.pow(search.beta1 / search.beta0, float(_it) / float(iterations))
            h, wf, wt, gf, gt = _support(uf, ut, beta, h, b, ws)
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
        h, wf, wt, gf, gt = _support(uf, ut, 0.0, 0.0, b, ws)
        if h < best:
            best = h
            best_u = wp.spatial_vector(uf[0], uf[1], uf[2], ut[0], ut[1], ut[2])
        if h > 0.0 and _s < search.polish:
            best = wp.min(best, _polish(wp.spatial_vector(uf[0], uf[1], uf[2], ut[0], ut[1], ut[2]), b, ws,
                                        search.pivots))
    if best > 0.0 and search.polish > 0:
        best = wp.min(best, _polish(best_u, b, ws, search.pivots))
    out_eps[b] = wp.max(best, 0.0)
