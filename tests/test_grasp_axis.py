"""The grasp axis the aligned roll closes across (``Sampling.grasp_axis``, ``stages.sampling.opposition_axis``):
against a naive reference on random fingertips, what decides it on a hand with a thumb, and the bundled hands."""

import numpy as np
import pytest

from warpgrasp.stages.sampling import ISOTROPIC_OPPOSITION, opposition_anisotropy, opposition_axis, tip_motion_axis


def naive_opposition_axis(open_tips, closed_tips, approach):
    """Reference: a double loop over fingertip pairs, the votes' scatter matrix built term by term."""
    a = np.asarray(approach, float) / np.linalg.norm(approach)
    flat = lambda p: np.asarray(p, float) - np.dot(p, a) * a  # noqa: E731
    moves = [flat(c - o) for o, c in zip(open_tips, closed_tips, strict=True)]
    if max(np.linalg.norm(m) for m in moves) < 1e-4:
        return None
    C = np.zeros((3, 3))
    for i in range(len(open_tips)):
        for j in range(i + 1, len(open_tips)):
            g_open, g_closed = flat(open_tips[i] - open_tips[j]), flat(closed_tips[i] - closed_tips[j])
            shrink = np.linalg.norm(g_open) - np.linalg.norm(g_closed)
            if shrink > 1e-4 and np.linalg.norm(g_open) > 1e-6:
                u = g_open / np.linalg.norm(g_open)
                C += shrink * np.outer(u, u)
    if not C.any():
        M = sum(np.outer(m, m) for m in moves)
        return np.linalg.eigh(M)[1][:, -1]
    return np.linalg.eigh(C)[1][:, -1]


def _same_axis(u, v, tol=1e-6):
    return abs(abs(float(np.dot(u, v))) - 1.0) < tol


def test_opposition_axis_matches_naive_reference():
    rng = np.random.default_rng(3)
    for _ in range(200):
        F = int(rng.integers(1, 6))
        po = rng.normal(scale=0.05, size=(F, 3))
        pc = po + rng.normal(scale=0.03, size=(F, 3))
        approach = rng.normal(size=3)
        got, want = opposition_axis(po, pc, approach), naive_opposition_axis(po, pc, approach)
        if want is None:
            assert got is None
            continue
        assert got is not None and np.isclose(np.linalg.norm(got), 1.0)
        assert abs(np.dot(got, approach)) < 1e-6 * np.linalg.norm(approach)
        assert _same_axis(got, want, 1e-4)


def test_thumb_pairs_decide_not_the_curl_of_side_by_side_fingers():
    """Four fingers side by side curl 6 cm towards the wrist (along -z) and a thumb swings across (along -y):
    the fingertips' motions point along z, but only thumb-finger gaps shrink, so the axis is theirs."""
    approach = np.array([1.0, 0, 0])
    ys = np.array([-0.03, -0.01, 0.01, 0.03])
    po = np.vstack([np.stack([np.zeros(4), ys, np.full(4, 0.10)], 1), [[0.0, 0.08, 0.07]]])
    pc = np.vstack([np.stack([np.full(4, 0.05), ys, np.full(4, 0.04)], 1), [[0.05, 0.035, 0.05]]])
    motion, axis = tip_motion_axis(po, pc, approach), opposition_axis(po, pc, approach)
    assert abs(motion[2]) > 0.9  # the curl dominates the motions
    assert abs(np.dot(axis, motion)) < 0.95 and abs(axis[1]) > 0.5
    # the finger-finger pairs cast no vote: with one finger left, the axis is its gap to the thumb
    one = opposition_axis(po[[0, 4]], pc[[0, 4]], approach)
    gap = po[4] - po[0]
    gap[0] = 0.0
    assert _same_axis(one, gap / np.linalg.norm(gap))
    # a fifth finger curling beside the others moves the axis less than a second thumb would
    more = opposition_axis(np.vstack([po, [[0.0, 0.05, 0.10]]]), np.vstack([pc, [[0.05, 0.05, 0.04]]]), approach)
    assert _same_axis(more, axis, 0.05)


def test_tips_that_do_not_move_across_the_approach_have_no_axis():
    po = np.array([[0.0, 0.02, 0.1], [0.0, -0.02, 0.1]])
    assert opposition_axis(po, po + [0, 0, -0.03], [0, 0, 1.0]) is None


@pytest.mark.parametrize("name", ["barrett", "parallel_jaw", "schunk_svh"])
def test_bundled_hands_close_their_fingertips_along_the_axis(name):
    """On every bundled hand the closed fingertips are closer together along the axis than the open ones, and
    the two-jaw and Barrett axes are those of their fingers' closing (the old motion axis, unchanged)."""
    from warpgrasp import Hand, Planner, PlannerConfig

    hand = Hand.load(name)
    axis = Planner(hand, PlannerConfig(device="cpu")).grasp_axis()
    X = hand.body_transforms(np.repeat(np.array([[0.0, 0, 0, 0, 0, 0, 1]]), 2, 0),
                             np.stack([hand.open_q, hand.closed_q]).astype(np.float64))
    po, pc = X[0, hand.tip_bodies, :3, 3] @ axis, X[1, hand.tip_bodies, :3, 3] @ axis
    assert np.ptp(pc) < np.ptp(po) - 0.01
    motion = tip_motion_axis(X[0, hand.tip_bodies, :3, 3], X[1, hand.tip_bodies, :3, 3], hand.approach)
    if name == "schunk_svh":  # the thumb's opposition, not the fingers' curl
        assert abs(np.dot(axis, motion)) < np.cos(np.radians(20))
    else:
        assert _same_axis(axis, motion, 1e-3)


def test_anisotropy_tells_a_claw_from_hands_with_an_opposition():
    """Three fingertips 120 deg apart closing to the centre converge equally from every side (ratio 1); the
    same claw with one finger shorter converges more along that finger's line (ratio above 1, from the
    naive scatter matrix); a thumb hand's ratio is large, a two-jaw gripper's infinite."""
    approach = np.array([0.0, 0, 1])
    ang = np.radians([90.0, 210.0, 330.0])
    ring = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], 1)
    po, pc = 0.06 * ring + [0, 0, 0.1], 0.02 * ring + [0, 0, 0.1]
    assert abs(opposition_anisotropy(po, pc, approach) - 1.0) < 1e-6
    assert opposition_anisotropy(po, pc, approach) < ISOTROPIC_OPPOSITION
    # reference: the scatter matrix of naive_opposition_axis, eigenvalue ratio
    rng = np.random.default_rng(5)
    for _ in range(50):
        qo = po + rng.normal(scale=0.01, size=po.shape)
        qc = pc + rng.normal(scale=0.01, size=pc.shape)
        C = np.zeros((3, 3))
        for i in range(3):
            for j in range(i + 1, 3):
                go, gc = (qo[i] - qo[j]) * [1, 1, 0], (qc[i] - qc[j]) * [1, 1, 0]
                shrink = np.linalg.norm(go) - np.linalg.norm(gc)
                if shrink > 1e-4:
                    C += shrink * np.outer(go, go) / np.linalg.norm(go) ** 2
        w = np.linalg.eigvalsh(C)
        assert np.isclose(opposition_anisotropy(qo, qc, approach), w[-1] / w[-2], rtol=1e-6)
    jaw_o, jaw_c = np.array([[0.0, 0.04, 0.1], [0.0, -0.04, 0.1]]), np.array([[0.0, 0.01, 0.1], [0.0, -0.01, 0.1]])
    assert opposition_anisotropy(jaw_o, jaw_c, approach) == float("inf")
    # the thumb hand of test_thumb_pairs_decide_not_the_curl_of_side_by_side_fingers
    ys = np.array([-0.03, -0.01, 0.01, 0.03])
    ho = np.vstack([np.stack([np.zeros(4), ys, np.full(4, 0.10)], 1), [[0.0, 0.08, 0.07]]])
    hc = np.vstack([np.stack([np.full(4, 0.05), ys, np.full(4, 0.04)], 1), [[0.05, 0.035, 0.05]]])
    assert opposition_anisotropy(ho, hc, [1.0, 0, 0]) > 5 * ISOTROPIC_OPPOSITION


@pytest.mark.parametrize("name", ["barrett", "parallel_jaw", "schunk_svh"])
def test_bundled_hands_have_a_dominant_opposition(name):
    from warpgrasp import Hand, Planner, PlannerConfig

    sampling = Planner(Hand.load(name), PlannerConfig(device="cpu")).sampling
    assert sampling.opposition_anisotropy() > 5 * ISOTROPIC_OPPOSITION


def test_shared_claw_has_no_dominant_opposition():
    """The shared D'Claw (three fingers 120 deg apart) is below ``ISOTROPIC_OPPOSITION``; skips without it."""
    from conftest import SHARED_HANDS

    from warpgrasp import Hand, Planner, PlannerConfig

    path = SHARED_HANDS / "dclaw"
    if not path.is_dir():
        pytest.skip("shared hands not available")
    sampling = Planner(Hand.load(str(path)), PlannerConfig(device="cpu")).sampling
    assert sampling.opposition_anisotropy() < ISOTROPIC_OPPOSITION
