"""Forward kinematics: NumPy reference and the Warp kernel against yourdfpy, mimic couplings included."""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp
from conftest import DEVICES, SHARED_URDFS, bundled_hand, random_configurations, random_poses

from warpgrasp import transforms as tf
from warpgrasp.kernels import fk as kf


def _yourdfpy_links(hand, q: np.ndarray) -> np.ndarray:
    """Link poses (L, 4, 4) in the root frame from yourdfpy (which applies the mimic joints itself)."""
    import yourdfpy

    urdf = yourdfpy.URDF.load(str(hand.urdf_path), build_scene_graph=True, load_meshes=False)
    assert sorted(urdf.actuated_joint_names) == sorted(hand.joint_names)
    urdf.update_cfg({n: float(v) for n, v in zip(hand.joint_names, q, strict=True)})
    return np.stack([urdf.get_transform(link, hand.tree.root_link) for link in hand.link_names])


def _hands():
    names = [("bundled", "barrett"), ("bundled", "schunk_svh")]
    names += [("shared", k) for k, p in SHARED_URDFS.items()]
    return names


def _get(kind, name):
    if kind == "bundled":
        return bundled_hand(name)
    path = SHARED_URDFS[name]
    if not path.is_file():
        pytest.skip(f"{path} not present")
    from warpgrasp.hand import Hand

    return Hand.from_urdf(path, name=f"shared_{name}")


@pytest.mark.parametrize("kind,name", _hands())
def test_numpy_fk_matches_yourdfpy(kind, name):
    hand = _get(kind, name)
    rng = np.random.default_rng(0)
    q = random_configurations(hand, 5, rng)
    identity = np.tile([0, 0, 0, 0, 0, 0, 1.0], (len(q), 1))
    ours = hand.link_transforms(identity, q)
    for i in range(len(q)):
        ref = _yourdfpy_links(hand, q[i])
        np.testing.assert_allclose(ours[i], ref, atol=1e-5)


@pytest.mark.parametrize("device", DEVICES)
@pytest.mark.parametrize("kind,name", _hands())
def test_warp_fk_matches_numpy(kind, name, device):
    hand = _get(kind, name)
    rng = np.random.default_rng(1)
    B = 6
    q = random_configurations(hand, B, rng)
    pose = random_poses(B, rng)
    hd, _ = hand.device_data(device)
    X = wp.zeros((B, hand.tree.num_bodies), dtype=wp.transform, device=device)
    wp.launch(kf.fk_bodies_kernel, X.shape, device=device,
              inputs=[hd, wp.array(pose[:, :3].astype(np.float32), dtype=wp.vec3, device=device),
                      wp.array(pose[:, 3:].astype(np.float32), dtype=wp.quat, device=device),
                      wp.zeros(B, dtype=wp.vec3, device=device), wp.array(q, dtype=float, device=device)],
              outputs=[X])
    got = tf.pose_to_matrix(X.numpy().astype(np.float64))
    ref = hand.body_transforms(pose, q)
    np.testing.assert_allclose(got, ref, atol=1e-5)
    # and the surface points through the kernel
    pts = wp.zeros((B, hand.num_points), dtype=wp.vec3, device=device)
    nrm = wp.zeros((B, hand.num_points), dtype=wp.vec3, device=device)
    wp.launch(kf.hand_points_kernel, pts.shape, inputs=[hd, X], outputs=[pts, nrm], device=device)
    ref_p, ref_n = hand.surface_points(pose, q)
    np.testing.assert_allclose(pts.numpy(), ref_p, atol=1e-5)
    np.testing.assert_allclose(nrm.numpy(), ref_n, atol=1e-5)


def test_mimic_joints_follow_their_leader(barrett):
    tree = barrett.tree
    q = np.array(barrett.open_q, np.float64)
    j12 = barrett.joint_index(["bh_j12_joint"])[0]
    q[j12] = 1.0
    full = tree.full_configuration(q)
    assert full["bh_j13_joint"] == pytest.approx(0.3442622950819672)
    j11 = barrett.joint_index(["bh_j11_joint"])[0]
    assert full["bh_j21_joint"] == pytest.approx(q[j11])


@pytest.mark.parametrize("device", DEVICES)
def test_fk_tape_gradient_matches_finite_differences(barrett, device):
    """d(sum of weighted body positions)/d(q, t, dw) from the tape against central differences (float64 host)."""
    hand = barrett
    rng = np.random.default_rng(2)
    B, NB = 3, hand.tree.num_bodies
    q0 = random_configurations(hand, B, rng)
    pose = random_poses(B, rng)
    weights = rng.normal(size=(B, NB, 3)).astype(np.float32)
    hd, _ = hand.device_data(device)

    def run(q, t, dw, grad=False):
        qa = wp.array(q, dtype=float, device=device, requires_grad=grad)
        ta = wp.array(t, dtype=wp.vec3, device=device, requires_grad=grad)
        ra = wp.array(pose[:, 3:].astype(np.float32), dtype=wp.quat, device=device, requires_grad=grad)
        wa = wp.array(dw, dtype=wp.vec3, device=device, requires_grad=grad)
        X = wp.zeros((B, NB), dtype=wp.transform, device=device, requires_grad=grad)
        tape = wp.Tape()
        with tape:
            wp.launch(kf.fk_bodies_kernel, (B, NB), inputs=[hd, ta, ra, wa, qa], outputs=[X], device=device)
        pos = X.numpy()[:, :, :3].astype(np.float64)
        if not grad:
            return float(np.sum(pos * weights))
        g = np.zeros((B, NB, 7), np.float32)
        g[:, :, :3] = weights
        tape.backward(grads={X: wp.array(g, dtype=wp.transform, device=device)})
        return qa.grad.numpy(), ta.grad.numpy(), wa.grad.numpy()

    t0 = pose[:, :3].astype(np.float32)
    w0 = np.zeros((B, 3), np.float32)
    gq, gt, gw = run(q0, t0, w0, grad=True)
    h = 1e-3
    for name, base, g in (("q", q0, gq), ("t", t0, gt), ("dw", w0, gw)):
        fd = np.zeros_like(base, dtype=np.float64)
        for idx in np.ndindex(base.shape):
            up, dn = base.copy(), base.copy()
            up[idx] += h
            dn[idx] -= h
            args_up = {"q": (up, t0, w0), "t": (q0, up, w0), "dw": (q0, t0, up)}[name]
            args_dn = {"q": (dn, t0, w0), "t": (q0, dn, w0), "dw": (q0, t0, dn)}[name]
            fd[idx] = (run(*args_up) - run(*args_dn)) / (2 * h)
        np.testing.assert_allclose(g, fd, rtol=2e-2, atol=2e-3, err_msg=f"gradient w.r.t. {name}")
