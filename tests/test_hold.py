"""The hold stage (``warpgrasp.stages.hold``, ``kernels.hold``): contact patches (``kernels.contact``), the
contact-force problems of the squeeze and the resistance test, the pregrasp, and the centring of coupled fingers;
each against an independent NumPy or scipy reference."""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp
from scipy.optimize import linprog

from warpgrasp import ObjectCloud, Planner, PlannerConfig, metrics
from warpgrasp.kernels import contact as kt
from warpgrasp.kernels import hold as kh
from warpgrasp.kernels.fk import HandData
from warpgrasp.stages import HOLD_COLUMNS, ObjectData, finger_groups


@wp.kernel
def _project_kernel(f: wp.array[wp.vec3], n: wp.array[wp.vec3], mu: float, out: wp.array[wp.vec3]):
    i = wp.tid()
    out[i] = kh.cone_project(f[i], n[i], mu)


def test_cone_projection_is_the_nearest_point_of_the_cone():
    """Projected forces lie in the friction cone, forces inside stay, and no sampled cone point is nearer."""
    rng = np.random.default_rng(0)
    f = rng.normal(size=(400, 3))
    n = rng.normal(size=(400, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    mu = 0.6
    out = wp.zeros(400, dtype=wp.vec3)
    wp.launch(_project_kernel, 400, inputs=[wp.array(f, dtype=wp.vec3), wp.array(n, dtype=wp.vec3), mu, out])
    p = out.numpy()
    fn = np.einsum("ij,ij->i", p, n)
    ft = np.linalg.norm(p - fn[:, None] * n, axis=1)
    assert (ft <= mu * fn + 1e-5).all()
    fn0 = np.einsum("ij,ij->i", f, n)
    inside = np.linalg.norm(f - fn0[:, None] * n, axis=1) <= mu * fn0
    np.testing.assert_allclose(p[inside], f[inside], atol=1e-6)
    for i in range(0, 400, 20):  # brute force: random points of the cone are never nearer
        t1 = np.cross(n[i], [1.0, 0.0, 0.0] if abs(n[i, 0]) < 0.9 else [0.0, 1.0, 0.0])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n[i], t1)
        a = rng.uniform(0, 2 * np.pi, 4000)
        s = rng.uniform(0, 3, 4000)
        r = mu * s * np.sqrt(rng.uniform(0, 1, 4000))
        c = s[:, None] * n[i] + r[:, None] * (np.cos(a)[:, None] * t1 + np.sin(a)[:, None] * t2)
        assert np.linalg.norm(f[i] - p[i]) <= np.linalg.norm(f[i] - c, axis=1).min() + 1e-6


def test_patch_kernel_matches_a_numpy_reference(barrett):
    """Random sample and link gaps: each touching link's contact points are its nearest object point (its
    link gap's), then farthest-point picks among its in-band samples at least the separation apart."""
    rng = np.random.default_rng(1)
    B, P, L, M, N = 24, barrett.num_points, len(barrett.link_names), 3, 500
    gap = rng.uniform(-0.002, 0.01, (B, P)).astype(np.float32)
    nn = rng.integers(-1, N, (B, P)).astype(np.int32)
    pts = rng.uniform(-0.05, 0.05, (N, 3)).astype(np.float32)
    tol, sep = 0.003, 0.02
    link_gap = rng.uniform(-0.001, 0.006, (B, L)).astype(np.float32)
    link_index = rng.integers(-1, N, (B, L)).astype(np.int32)
    out = wp.full((B, L * M), -1, dtype=int)
    wp.launch(kt.patch_kernel, (B, L),
              inputs=[barrett.link_data("cpu"), wp.array(gap, dtype=float), wp.array(nn, dtype=int),
              wp.array(link_gap, dtype=float), wp.array(link_index, dtype=int), wp.array(pts, dtype=wp.vec3), tol, sep,
              wp.ones(B, dtype=int)], outputs=[out])
    got = out.numpy().reshape(B, L, M)
    start = np.searchsorted(barrett.point_link, np.arange(L + 1))
    for b in range(B):
        for link in range(L):
            cand = [p for p in range(start[link], start[link + 1]) if gap[b, p] <= tol and nn[b, p] >= 0]
            ref = []
            if link_gap[b, link] <= tol and link_index[b, link] >= 0:
                ref.append(link_index[b, link])
                while len(ref) < M and cand:
                    d = [min(np.linalg.norm(pts[nn[b, p]] - pts[r]) for r in ref) for p in cand]
                    k = int(np.argmax(d))
                    if d[k] < sep:
                        break
                    ref.append(nn[b, cand[k]])
            np.testing.assert_array_equal(got[b, link], ref + [-1] * (M - len(ref)))


# ----------------------------------------------------------------------------------- contact forces
@wp.kernel
def _solve_kernel(hand: HandData, links: kh.HoldLinks, params: kh.HoldParams, body_X: wp.array2d[wp.transform],
                  patch: wp.array2d[int], pts: wp.array[wp.vec3], nrm: wp.array2d[wp.vec3],
                  w_f: wp.array[wp.vec3], w_t: wp.array[wp.vec3], f0: float, press: int,
                  steps: wp.array[float], start: wp.array2d[wp.vec3], forces: wp.array2d[wp.vec3],
                  prev: wp.array2d[wp.vec3], tau: wp.array2d[float], normal: wp.array2d[float]):
    b = wp.tid()
    kh.solve_forces(hand, links, params, body_X, patch, pts, nrm, b, w_f[b], w_t[b], f0, press, steps[b], start, 0.0,
                    forces, prev, tau, normal)


def _contact_problem(hand, rng, B: int, M: int = 2):
    """Random grasps of ``hand``: random joints, identity wrist, 2-5 touching links whose contacts are hand
    samples (object points there, the object's outward normal against the hand's)."""
    q = rng.uniform(hand.joint_lower, hand.joint_upper, (B, len(hand.joint_names))).astype(np.float32)
    pose = np.tile(np.array([0, 0, 0, 0, 0, 0, 1.0], np.float32), (B, 1))
    x, n = hand.surface_points(pose, q, dtype=np.float64)
    L = len(hand.link_names)
    patch = -np.ones((B, L * M), np.int32)
    pts, nrm = [], []
    for b in range(B):
        for link in rng.choice(np.unique(hand.point_link), int(rng.integers(2, 6)), replace=False):
            samples = rng.choice(np.flatnonzero(hand.point_link == link), M, replace=False)
            for m, s in enumerate(samples):
                patch[b, link * M + m] = len(pts)
                pts.append(x[b, s])
                nrm.append(-n[b, s])
    return pose, q, patch, np.array(pts), np.array(nrm)


def _jacobians(hand, pose, q, points, links):
    """(C, 3, J) d(point)/dq of points (C, 3) fixed on ``links`` (C,) (host kinematics, central differences:
    2 J forward-kinematics calls for all the points)."""
    bodies = hand.tree.link_body[np.asarray(links)]
    X0 = hand.body_transforms(pose, q)[0, bodies]  # (C, 4, 4)
    local = np.einsum("cij,cj->ci", np.linalg.inv(X0), np.c_[points, np.ones(len(points))])
    J = q.shape[1]
    steps = np.repeat(q.astype(np.float64), 2 * J, 0)
    h = 1e-5
    steps[np.arange(J), np.arange(J)] += h
    steps[J + np.arange(J), np.arange(J)] -= h
    X = hand.body_transforms(np.repeat(pose, 2 * J, 0), steps)[:, bodies]  # (2J, C, 4, 4)
    moved = np.einsum("kcij,cj->kci", X, local)[..., :3]
    return np.transpose((moved[:J] - moved[J:]) / (2 * h), (1, 2, 0))


def _inward(patch, nrm):
    """(B, C, 3) float32 inward unit normals of the contacts ``patch`` (B, C) into outward normals ``nrm`` (N, 3),
    0 where a slot is unused: the per-contact normals the hold kernels read (``Measure.patch_normal``)."""
    n = -nrm[np.maximum(patch, 0)] / np.linalg.norm(nrm[np.maximum(patch, 0)], axis=-1, keepdims=True)
    return np.where(patch[..., None] >= 0, n, 0.0).astype(np.float32)


def _launch_solve(hand, stage, pose, q, patch, pts, nrm, w_f, w_t, f0, press, params, iterations):
    B = len(pose)
    d = "cpu"
    stage.state.load(pose, q)
    stage.measure.forward_kinematics(record=False)
    L, J, C = len(hand.link_names), len(hand.joint_names), patch.shape[1]
    forces, prev = wp.zeros((B, C), dtype=wp.vec3, device=d), wp.zeros((B, C), dtype=wp.vec3, device=d)
    tau, normal = wp.zeros((B, J), dtype=float, device=d), wp.zeros((B, L), dtype=float, device=d)
    params.iterations = iterations
    steps = []
    for b in range(B):  # the kernel's Lipschitz bound, from the host Jacobians
        lw = lt = 0.0
        cs = np.flatnonzero(patch[b] >= 0)
        for c, Jc in zip(cs, _jacobians(hand, pose[b : b + 1], q[b : b + 1], pts[patch[b, cs]], cs // (C // L)),
                         strict=True):
            r = pts[patch[b, c]] - np.asarray(params.center)
            lw += 1 + r @ r / params.torque_scale**2
            lt += ((Jc / np.asarray(stage.links.effort.numpy())[None]) ** 2).sum()
        steps.append(1.0 / (params.kappa * lw / f0**2 + lt + (params.press_weight * (C // L) if press else 0.0)))
    wp.launch(_solve_kernel, B,
              inputs=[stage.arrays.data, stage.links, params, stage.state.body_X, wp.array(patch, dtype=int),
              wp.array(pts.astype(np.float32), dtype=wp.vec3), wp.array(_inward(patch, nrm), dtype=wp.vec3),
              wp.array(w_f.astype(np.float32), dtype=wp.vec3), wp.array(w_t.astype(np.float32), dtype=wp.vec3), f0,
              press, wp.array(np.array(steps, np.float32), dtype=float), wp.zeros_like(forces), forces, prev, tau,
              normal])
    return forces.numpy(), tau.numpy(), normal.numpy(), np.array(steps)


def _numpy_fista(hand, pose, q, patch, pts, nrm, w_f, w_t, f0, press, params, effort, step, iterations):
    """The same FISTA on Phi as ``kernels.hold.solve_forces`` (with its momentum restarts), written from its
    docstring with host kinematics."""
    L = len(hand.link_names)
    M = patch.shape[0] // L  # patch: this grasp's (L * M,) row
    cs = np.flatnonzero(patch >= 0)
    P, Nn = pts[patch[cs]], nrm[patch[cs]]
    inward = -Nn / np.linalg.norm(Nn, axis=1, keepdims=True)
    Js = list(_jacobians(hand, pose, q, P, cs // M))
    c0 = np.asarray(params.center, np.float64)
    rho, kappa, mu = params.torque_scale, params.kappa, params.mu

    def grad(f):
        rf = w_f + f.sum(0)
        rt = w_t + np.cross(P - c0, f).sum(0) / rho
        tau = sum(J.T @ fi for J, fi in zip(Js, f, strict=True))
        normal = np.zeros(L)
        for i, c in enumerate(cs):
            normal[c // M] += f[i] @ inward[i]
        g = kappa / f0**2 * (rf + np.cross(rt, P - c0) / rho)
        g = g + np.array([J @ (tau / effort**2) for J in Js])
        if press:
            for i, c in enumerate(cs):
                link = c // M
                short = 1 - normal[link] / f0
                if hand_finger[link] and short > 0:
                    g[i] -= params.press_weight * short / f0 * inward[i]
        return g, tau

    def project(f):
        out = np.empty_like(f)
        for i in range(len(f)):
            fn = f[i] @ inward[i]
            ft = f[i] - fn * inward[i]
            t = np.linalg.norm(ft)
            if t <= mu * fn:
                out[i] = f[i]
            elif mu * t <= -fn:
                out[i] = 0
            else:
                a = (fn + mu * t) / (1 + mu * mu)
                out[i] = a * inward[i] + a * mu / t * ft
        return out

    from warpgrasp.hand.setup import ROLE_CLOSE

    hand_finger = np.asarray(hand.joint_links, bool)[np.asarray(hand.joint_role) == ROLE_CLOSE].any(0)
    f = np.zeros((len(cs), 3))
    prev = f.copy()
    t = 1.0
    for _ in range(iterations):
        t_next = 0.5 * (1 + np.sqrt(1 + 4 * t * t))
        y = f + (t - 1) / t_next * (f - prev)
        t = t_next
        g, _ = grad(y)
        new = project(y - step * g)
        if (g * (new - f)).sum() > 0:  # gradient-based restart of the momentum
            t = 1.0
        prev, f = f, new
    return cs, f, grad(f)[1]


def test_contact_forces_match_a_numpy_reference(barrett):
    """The device FISTA (squeeze and resistance problems) gives the forces and joint torques of an independent
    NumPy implementation of the same objective on random Barrett contact sets, within float rounding."""
    rng = np.random.default_rng(2)
    B = 6
    pose, q, patch, pts, nrm = _contact_problem(barrett, rng, B)
    cfg = PlannerConfig(device="cpu", patch_points=2)
    stage = Planner(barrett, cfg).stages(B).hold
    params = kh.HoldParams()
    params.mu, params.kappa, params.torque_scale = 0.5, 100.0, 0.1
    params.press_weight = 30.0  # the squeeze's press term has its own weight
    params.center = wp.vec3(*pts.mean(0).astype(np.float32))
    effort = stage.links.effort.numpy().astype(np.float64)
    for press, f0, w_f in ((1, 1.0, np.zeros((B, 3))), (0, 0.5, rng.normal(size=(B, 3)))):
        w_f = w_f / np.maximum(np.linalg.norm(w_f, axis=1, keepdims=True), 1e-9) * f0 if not press else w_f
        w_t = np.zeros((B, 3))
        forces, tau, _, steps = _launch_solve(barrett, stage, pose, q, patch, pts, nrm, w_f, w_t, f0, press, params, 60)
        for b in range(B):
            cs, f_ref, tau_ref = _numpy_fista(barrett, pose[b : b + 1], q[b : b + 1], patch[b], pts, nrm, w_f[b],
                                              w_t[b], f0, press, params, effort, steps[b], 60)
            np.testing.assert_allclose(forces[b, cs], f_ref, atol=2e-3 * max(1.0, np.abs(f_ref).max()))
            np.testing.assert_allclose(tau[b], tau_ref, atol=2e-3 * max(0.1, np.abs(tau_ref).max()))


def test_a_lighter_press_weight_balances_the_squeeze_better(svh):
    """``squeeze_press_weight`` trades the wish that every touching finger link press with 1 N against the net
    wrench: on the SVH's grasps of the can a weight of 1 (against the wrench's 100, the default) leaves a smaller
    net wrench per unit normal force (``squeeze_imbalance``) on the same grasps, and the squeeze still presses."""
    obj = ObjectCloud.from_file(_asset("can.obj"), num_points=1024, seed=0)
    plans = {w: Planner(svh, PlannerConfig(device="cpu", squeeze_press_weight=w)).plan(obj, num_starts=8, seed=0)
             for w in (100.0, 1.0)}
    heavy, light = plans[100.0], plans[1.0]
    np.testing.assert_array_equal(heavy.wrist_pose, light.wrist_pose)  # the squeeze does not move the grasp
    v = heavy.valid & light.valid
    assert v.sum() >= 3
    assert np.median(light.extra["squeeze_imbalance"][v]) < 0.8 * np.median(heavy.extra["squeeze_imbalance"][v])
    assert (np.abs(light.extra["squeeze_torque"][v]).max(1) > 0).all()


def _resist_columns(hand, pose, q, patch, pts, nrm, mu, edges, widen):
    """Wrench columns (6, E) of every pyramidal cone edge (``edges`` edges of radius ``widen * mu`` per
    contact, torques about the origin) and their joint torques (J, E)."""
    L = len(hand.link_names)
    M = patch.shape[0] // L  # patch: this grasp's (L * M,) row
    cs = np.flatnonzero(patch >= 0)
    Js = _jacobians(hand, pose, q, pts[patch[cs]], cs // M)
    cols, tcols = [], []
    for c, J in zip(cs, Js, strict=True):
        p, n = pts[patch[c]], -nrm[patch[c]]
        n = n / np.linalg.norm(n)
        t1 = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        for k in range(edges):
            a = 2 * np.pi * k / edges
            e = n + widen * mu * (np.cos(a) * t1 + np.sin(a) * t2)
            cols.append(np.r_[e, np.cross(p, e)])
            tcols.append(J.T @ e)
    return np.array(cols).T, np.array(tcols).T


def _resist_lp(A, T, w, effort):
    """Whether the disturbance ``w`` (6,) can be balanced by non-negative combinations of the columns ``A``
    with every joint torque ``T`` within ``effort`` (a linear program)."""
    free = effort < 1e5
    res = linprog(np.zeros(A.shape[1]), A_ub=np.r_[T[free], -T[free]], b_ub=np.r_[effort[free], effort[free]],
                  A_eq=A, b_eq=-w, bounds=(0, None), method="highs")
    return res.status == 0


def test_resistance_verdict_agrees_with_a_linear_program(barrett):
    """Where the pyramids inscribed in and circumscribed about the friction cones give the same LP verdict
    (can the contacts balance a force of F newtons with every joint torque within its limit?), the kernel's
    margin agrees with it (>= 1 resists) on at least 85 % of random Barrett contact sets."""
    rng = np.random.default_rng(3)
    B = 40
    pose, q, patch, pts, nrm = _contact_problem(barrett, rng, B)
    center = pts.mean(0)
    cfg = PlannerConfig(device="cpu", patch_points=2, disturbance_arm=0.0, object_mass=0.1,
                        disturbance_per_mass=float(rng.choice([10.0, 60.0])), joint_effort=1.0)
    stages = Planner(barrett, cfg).stages(B)
    stages.state.load(pose, q)
    stage = stages.hold
    wp.copy(stages.measure.patch, wp.array(patch, dtype=int))
    wp.copy(stages.measure.patch_normal, wp.array(_inward(patch, nrm), dtype=wp.vec3))

    class _Obj:  # the ObjectData fields the stage reads
        points = wp.array(pts.astype(np.float32), dtype=wp.vec3)
        normals = wp.array(nrm.astype(np.float32), dtype=wp.vec3)
    obj = _Obj()
    obj.r_max, obj.center = 0.1, wp.vec3(*center.astype(np.float32))
    out = stage.forces(obj, wp.ones(B, dtype=int))
    effort = stage.links.effort.numpy().astype(np.float64)
    fd = cfg.disturbance_per_mass * cfg.object_mass
    agree = decided = 0
    for b in range(B):
        lp = []
        for widen in (np.cos(np.pi / 8), 1.0 / np.cos(np.pi / 8)):  # inscribed, circumscribed
            A, T = _resist_columns(barrett, pose[b : b + 1], q[b : b + 1], patch[b], pts, nrm, 0.5, 8, widen)
            ok = True
            for d in range(6):
                w = np.zeros(6)
                w[d // 2] = fd * (-1.0 if d % 2 == 0 else 1.0)
                w[3:] = np.cross(center, w[:3])  # the force acts at the centre; the LP's torques are about 0
                ok = ok and _resist_lp(A, T, w, effort)
            lp.append(ok)
        if lp[0] == lp[1]:
            decided += 1
            agree += (out["resist_margin"][b] >= 1.0) == lp[0]
    assert decided >= 20, decided
    assert agree >= 0.85 * decided, (agree, decided)


# ----------------------------------------------------------------------------------- planned grasps
@pytest.fixture(scope="module")
def sphere_plan(barrett):
    obj = ObjectCloud.from_file(_asset("sphere.obj"), num_points=4096)
    planner = Planner(barrett, PlannerConfig(device="cpu"))
    return obj, planner, planner.plan(obj, num_starts=8, seed=0)


def _asset(name):
    from warpgrasp.assets import ASSETS_DIR

    return ASSETS_DIR / "objects" / name


def test_squeeze_balances_and_presses_into_the_object(barrett, sphere_plan):
    """Valid grasps on the sphere: the squeeze forces balance (net wrench under 5 % of the normal force), the
    most loaded joint carries ``squeeze_effort`` of its limit, and the squeeze closes the touching fingers."""
    obj, planner, grasps = sphere_plan
    cfg = planner.config
    v = grasps.valid
    assert v.sum() >= 4
    assert (grasps.extra["squeeze_imbalance"][v] < 0.05).all(), grasps.extra["squeeze_imbalance"][v]
    tau = grasps.extra["squeeze_torque"][v]
    np.testing.assert_allclose(np.abs(tau).max(1), cfg.squeeze_effort * cfg.joint_effort, rtol=1e-4)
    closes = barrett.joint_role == 0
    assert ((tau[:, closes] * barrett.closing_sign[closes]) > -1e-6).all(), "the squeeze never opens a finger"
    sq = grasps.extra["squeeze_joints"][v]
    np.testing.assert_allclose(sq, np.clip(grasps.joint_positions[v] + tau / cfg.squeeze_stiffness, barrett.joint_lower,
                                           barrett.joint_upper), atol=1e-6)
    assert (grasps.extra["resist_margin"][v] >= 0).all() and grasps.extra["opposed"][v].all()


def test_pregrasp_clears_the_object(barrett, sphere_plan):
    """The pregrasp stands back along the approach by ``pregrasp_backoff`` with each finger opened towards the
    open hand until it clears the sphere by about ``pregrasp_gap`` (exact distances on the mesh)."""
    obj, planner, grasps = sphere_plan
    cfg = planner.config
    v = np.flatnonzero(grasps.valid)
    pre_pose, pre_q = grasps.extra["pregrasp_pose"][v], grasps.extra["pregrasp_joints"][v]
    from scipy.spatial.transform import Rotation

    back = Rotation.from_quat(grasps.wrist_pose[v, 3:]).apply(barrett.approach)
    np.testing.assert_allclose(pre_pose[:, :3], grasps.wrist_pose[v, :3] - cfg.pregrasp_backoff * back, atol=1e-5)
    np.testing.assert_allclose(pre_pose[:, 3:], grasps.wrist_pose[v, 3:], atol=1e-6)
    open_q = barrett.open_q if cfg.reopen_full else planner.open_q()
    q = grasps.joint_positions[v]
    lo, hi = np.minimum(q, open_q), np.maximum(q, open_q)
    assert ((pre_q >= lo - 1e-6) & (pre_q <= hi + 1e-6)).all(), "a pregrasp joint lies between grasp and open hand"
    con = metrics.find_contacts((pre_pose, pre_q), barrett, metrics.ObjectSurface(obj), contact_tol=1.0)
    group, group_links = finger_groups(barrett)
    fingers = group_links.astype(bool).any(0)
    gap = np.where(fingers[None], con.distance, np.inf).min(1)
    assert (gap >= 0.5 * cfg.pregrasp_gap).all(), gap


def test_hold_columns_are_saved_and_loaded(sphere_plan, tmp_path):
    """Every hold column goes through GraspSet.save / load unchanged."""
    from warpgrasp.grasps import GraspSet

    grasps = sphere_plan[2]
    back = GraspSet.load(grasps.save(tmp_path / "g.npz"))
    for key in HOLD_COLUMNS:
        np.testing.assert_array_equal(back.extra[key], grasps.extra[key])


def test_parallel_jaw_centres_on_a_box():
    """The bundled parallel-jaw gripper on a 3 x 5 x 8 cm box: the closing stage centres the wrist, so valid
    grasps touch with both fingers, and the patches' several points per pad put them in force closure; its
    prismatic drive's squeeze force is the effort converted at ``Hand.drive_arm``."""
    import trimesh

    from warpgrasp import Hand

    hand = Hand.load("parallel_jaw")
    obj = ObjectCloud.from_mesh(trimesh.creation.box((0.03, 0.05, 0.08)), num_points=4096)
    grasps = Planner(hand, PlannerConfig(device="cpu")).plan(obj, num_starts=12, seed=0)
    assert grasps.num_valid >= 1, grasps.num_valid
    stages = Planner(hand, PlannerConfig(device="cpu")).stages(int(grasps.num_valid))
    stages.state.load(grasps.wrist_pose[grasps.valid], grasps.joint_positions[grasps.valid])
    gap = stages.check.collisions(ObjectData(obj, "cpu")).link_gap
    fingers = [hand.link_names.index("pj_left_finger"), hand.link_names.index("pj_right_finger")]
    assert (gap[:, fingers] <= PlannerConfig().contact_tolerance + 1e-6).all(), gap[:, fingers]
    assert (grasps.extra["eps"][grasps.valid] > 0).all()
    # the prismatic drive in N at its lever arm: the squeeze presses with squeeze_effort x joint_effort / arm
    cfg, arm = PlannerConfig(), hand.drive_arm
    tau = grasps.extra["squeeze_torque"][grasps.valid]
    assert np.allclose(np.abs(tau).max(axis=1), cfg.squeeze_effort * cfg.joint_effort / arm[0], rtol=1e-3), tau
    q = grasps.joint_positions[grasps.valid]
    want = np.clip(q + tau * arm**2 / cfg.squeeze_stiffness, hand.joint_lower, hand.joint_upper)
    assert np.allclose(grasps.extra["squeeze_joints"][grasps.valid], want, atol=1e-6)


def test_parallel_jaw_reopens_its_full_stroke_for_a_wide_sphere():
    """``reopen_full``: the approach reopens the jaw to its own open pose (80 mm between the fingers), not to the
    starts' open hand inside the joint band (68 mm), so a 74 mm sphere gets valid grasps whose fingers stand
    wider than the band allows, and pregrasps that open wider still; reopened only to the band (False) no grasp
    is valid."""
    import trimesh

    from warpgrasp import Hand

    hand = Hand.load("parallel_jaw")
    obj = ObjectCloud.from_mesh(trimesh.creation.icosphere(4, 0.037), num_points=4096)
    band_edge = hand.joint_upper - PlannerConfig().joint_band * (hand.joint_upper - hand.joint_lower)
    planner = Planner(hand, PlannerConfig(device="cpu"))
    stages = planner.stages(1)
    np.testing.assert_allclose(stages.approach.open_q, hand.open_q)
    np.testing.assert_allclose(stages.hold.open_q, hand.open_q)
    full = planner.plan(obj, num_starts=8, seed=0)
    assert full.num_valid >= 2, full.num_valid
    assert (full.joint_positions[full.valid] > band_edge).all(), full.joint_positions[full.valid]
    pre = full.extra["pregrasp_joints"][full.valid]  # opened towards the full stroke too, never narrower
    assert (pre >= full.joint_positions[full.valid] - 1e-6).all() and (pre > band_edge).all(), pre
    banded = Planner(hand, PlannerConfig(device="cpu", reopen_full=False))
    for stage in (banded.stages(1).approach, banded.stages(1).hold):
        np.testing.assert_allclose(stage.open_q, np.minimum(hand.open_q, band_edge), rtol=1e-6)
    assert banded.plan(obj, num_starts=8, seed=0).num_valid == 0


def test_closing_at_rest_within_the_validity_tests_resolution():
    """A closing joint the loop leaves moving counts as at rest when its nearest link lies within
    [-penetration_tolerance, fc_contact_tolerance] of the object and, for a parallel jaw's coupled fingers,
    both fingertips lie within fc_contact_tolerance; a joint that stopped always is."""
    from warpgrasp import Hand
    from warpgrasp.kernels.contact import CLOSE_MOVING, CLOSE_TOUCHING

    hand = Hand.load("parallel_jaw")
    cfg = PlannerConfig(device="cpu")
    closing = Planner(hand, cfg).stages(1).closing
    left, right = hand.link_names.index("pj_left_finger"), hand.link_names.index("pj_right_finger")
    cases = [  # (left gap, right gap) [m] -> at rest
        ((0.0005, 0.0015), True), ((0.0005, 0.0025), False), ((-0.0005, 0.001), True), ((-0.0015, 0.001), False),
        ((0.003, 0.003), False)]
    gap = np.full((len(cases), len(hand.link_names)), 0.05)
    for i, ((a, b), _) in enumerate(cases):
        gap[i, left], gap[i, right] = a, b
    moving = np.full((len(cases), 1), int(CLOSE_MOVING))
    assert closing._at_rest(moving, gap).tolist() == [want for _, want in cases]
    assert closing._at_rest(np.full_like(moving, int(CLOSE_TOUCHING)), gap).all()
    assert cfg.penetration_tolerance == 0.001 and cfg.fc_contact_tolerance == 0.002  # the cases' band


def test_hold_stage_off_fills_neutral_columns(barrett):
    """With ``hold=False`` the columns are still there: pregrasp = grasp, zero squeeze torque and margin."""
    obj = ObjectCloud.from_file(_asset("sphere.obj"), num_points=2048)
    grasps = Planner(barrett, PlannerConfig(device="cpu", hold=False)).plan(obj, num_starts=2, seed=0)
    np.testing.assert_array_equal(grasps.extra["pregrasp_joints"], grasps.joint_positions)
    np.testing.assert_array_equal(grasps.extra["squeeze_torque"], 0)
    np.testing.assert_array_equal(grasps.extra["resist_margin"], 0)


def test_hold_stage_is_allocated_per_batch(barrett):
    """The stage's buffers follow the batch and the config's patch size."""
    cfg = PlannerConfig(device="cpu", patch_points=4)
    stages = Planner(barrett, cfg).stages(3)
    assert stages.measure.patch.shape == (3, 4 * len(barrett.link_names))
    assert stages.hold.forces_buf.shape == (3, 4 * len(barrett.link_names))
    assert stages.hold.G == len(finger_groups(barrett)[1])


def test_host_patches_follow_the_device_rule(barrett, sphere_plan):
    """``metrics.find_patches`` with one point and no shape contacts is ``find_contacts``; with shapes a link's
    first contact is never farther than its nearest sample's; on the planner's own cloud the host epsilon over the
    host patches agrees with the device's force-closure verdict on the valid sphere grasps."""
    obj, planner, grasps = sphere_plan
    cfg = planner.config
    valid = grasps.subset(grasps.valid)
    cloud = metrics.ObjectSurface(ObjectCloud(obj.points, obj.normals))
    one = metrics.find_patches(valid, barrett, cloud, 0.005, points=1, shapes=False)
    ref = metrics.find_contacts(valid, barrett, cloud, 0.005)
    np.testing.assert_array_equal(one.mask[..., 0], ref.mask)
    np.testing.assert_allclose(one.point[:, :, 0][ref.mask], ref.point[ref.mask])
    full = metrics.find_patches(valid, barrett, cloud, cfg.fc_contact_tolerance, cfg.patch_points, cfg.patch_separation)
    samples = metrics.find_patches(valid, barrett, cloud, cfg.fc_contact_tolerance, cfg.patch_points,
                                   cfg.patch_separation, shapes=False)
    both = samples.mask[..., 0]
    assert (full.distance[..., 0][both] <= samples.distance[..., 0][both] + 1e-12).all()
    assert full.mask[..., 0].sum() >= both.sum()
    eps = metrics.epsilon(valid, barrett, cloud, cfg.mu, cfg.cone_edges, cfg.fc_contact_tolerance,
                          patch_points=cfg.patch_points, separation=cfg.patch_separation)
    assert (eps > 0).mean() >= 0.9, eps


def test_coupled_fingers_counts_fingertip_bodies(tmp_path):
    """Closing joints that move several fingertip *bodies* make a hand coupled (the parallel jaw); a fingertip
    body that carries two links (a pad fixed to the distal link) is still one fingertip."""
    from warpgrasp import Hand, HandConfig
    from warpgrasp.stages import coupled_fingers

    assert coupled_fingers(Hand.load("parallel_jaw")) is not None
    body = ('<link name="palm"><collision><geometry><box size="0.02 0.08 0.08"/></geometry></collision></link>\n')
    for f, y in enumerate((0.025, -0.025)):
        for name, size, z in ((f"p{f}", "0.015 0.015 0.05", 0.025), (f"d{f}", "0.015 0.015 0.04", 0.02),
                              (f"t{f}", "0.012 0.012 0.01", 0.005)):
            body += (f'<link name="{name}"><collision><origin xyz="0 0 {z}"/><geometry><box size="{size}"/>'
                     '</geometry></collision></link>\n')
        sign = 1 if f == 0 else -1
        for name, parent, child, xyz in ((f"f{f}_1", "palm", f"p{f}", f"0 {y} 0.04"),
                                         (f"f{f}_2", f"p{f}", f"d{f}", "0 0 0.05")):
            body += (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
                     f'<origin xyz="{xyz}"/><axis xyz="0 {sign} 0"/>'
                     '<limit lower="-1.5" upper="1.5" effort="1" velocity="1"/></joint>\n')
        body += (f'<joint name="pad{f}" type="fixed"><parent link="d{f}"/><child link="t{f}"/>'
                 '<origin xyz="0 0 0.04"/></joint>\n')
    path = tmp_path / "pads.urdf"
    path.write_text('<?xml version="1.0"?>\n<robot name="pads">\n' + body + "</robot>\n")
    hand = Hand.from_urdf(path, HandConfig(num_points=400))
    tips = np.asarray(hand.tip_bodies)
    assert [(hand.tree.link_body == t).sum() for t in tips] == [2, 2]  # the case: two links per fingertip body
    assert coupled_fingers(hand) is None


def test_closing_remeasures_only_what_moved(svh, monkeypatch):
    """The closing stage re-measures only the links a joint moved since each hypothesis' last measurement
    (``kernels.closing.closing_moved_kernel``): the plans equal those of re-measuring every closing link."""
    from warpgrasp.stages import closing as sc

    obj = ObjectCloud.from_file(_asset("sphere.obj"), num_points=2048)
    cfg = PlannerConfig(device="cpu")
    fast = Planner(svh, cfg).plan(obj, num_starts=3, seed=1)
    calls = []
    run = sc.Closing._gaps

    def full(self, obj, obstacles, active, since_last):
        calls.append(since_last)
        if since_last:  # the old rule: every sample and shape a closing joint moves (no obstacles here)
            self.measure.gaps(obj, active, closing=True)
            return
        run(self, obj, obstacles, active, since_last)

    monkeypatch.setattr(sc.Closing, "_gaps", full)
    slow = Planner(svh, cfg).plan(obj, num_starts=3, seed=1)
    assert any(calls)
    np.testing.assert_array_equal(fast.wrist_pose, slow.wrist_pose)
    np.testing.assert_array_equal(fast.joint_positions, slow.joint_positions)
    np.testing.assert_array_equal(fast.valid, slow.valid)
    np.testing.assert_array_equal(fast.extra["eps"], slow.extra["eps"])


def test_two_fingertip_hands_default_to_soft_contacts():
    """``torsional_friction`` None resolves by the hand's fingertips: the parallel jaw (two) gets
    ``GRIPPER_TORSION``, the Barrett (three) hard contacts, and an explicit value is kept. On a 4 cm cylinder the
    default keeps more of the jaw's grasps than hard contacts where a pad's patch on the curved side spans only
    a few mm (a 1 mm contact band; at the default 2 mm the patches resist the torsion about the pads' axis on
    this cylinder either way since session 19's full reopening, but not on the dev objects: ``bench/NOTES.md``),
    each in force closure."""
    import trimesh

    from warpgrasp import Hand
    from warpgrasp.config import GRIPPER_TORSION

    jaw, barrett = Hand.load("parallel_jaw"), Hand.load("barrett")
    assert Planner(jaw, PlannerConfig(device="cpu")).config.torsional_friction == GRIPPER_TORSION
    assert Planner(barrett, PlannerConfig(device="cpu")).config.torsional_friction == 0.0
    assert Planner(jaw, PlannerConfig(device="cpu", torsional_friction=0.0)).config.torsional_friction == 0.0
    assert PlannerConfig().for_fingertips(2).torsional_friction == GRIPPER_TORSION
    with pytest.raises(ValueError, match="torsional_friction"):
        PlannerConfig(torsional_friction=-0.01)
    obj = ObjectCloud.from_mesh(trimesh.creation.cylinder(radius=0.02, height=0.1), num_points=2048, seed=0)
    band = {"device": "cpu", "fc_contact_tolerance": 0.001}  # a 1 mm band: a pad's patch a few mm wide
    soft = Planner(jaw, PlannerConfig(**band)).plan(obj, num_starts=8, seed=0)
    hard = Planner(jaw, PlannerConfig(torsional_friction=0.0, **band)).plan(obj, num_starts=8, seed=0)
    assert soft.num_valid > hard.num_valid, (soft.num_valid, hard.num_valid)
    assert (soft.extra["eps"][soft.valid] > PlannerConfig().min_epsilon).all()
