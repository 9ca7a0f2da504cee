"""warpgrasp.learn: GraspNet outputs, E* gradients into its parameters, supervised and joint training."""

from __future__ import annotations

import copy
import importlib
import sys

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from warpgrasp import transforms as tf  # noqa: E402
from warpgrasp.assets import ASSETS_DIR  # noqa: E402
from warpgrasp.data import DatasetConfig, build_dataset  # noqa: E402
from warpgrasp.learn import (  # noqa: E402  # noqa: E402
    GraspNet,
    TrainConfig,
    matrix_to_quat,
    predict,
    rotation_6d_to_matrix,
    samples_from_dataset,
    train,
)
from warpgrasp.object import ObjectCloud  # noqa: E402
from warpgrasp.planner import Planner, PlannerConfig  # noqa: E402

OBJECTS = [ASSETS_DIR / "objects" / "can.obj", ASSETS_DIR / "objects" / "box.obj"]


@pytest.fixture(scope="module")
def planner(barrett):
    return Planner(barrett, PlannerConfig(device="cpu", rolls=2))


@pytest.fixture(scope="module")
def samples(barrett, tmp_path_factory):
    """Valid grasps of the bundled can and box: 8 starts each, 2048-point clouds, 2 rolls per start."""
    out = tmp_path_factory.mktemp("learn") / "dataset"
    build_dataset(barrett, OBJECTS, out, DatasetConfig(starts=8, object_points=2048, device="cpu"),
                  PlannerConfig(rolls=2), progress=False)
    s = samples_from_dataset(out)
    assert len(s) >= 4 and s.names == ["box", "can"]
    return s


def _net(barrett, seed=0):
    torch.manual_seed(seed)
    return GraspNet(barrett, width=128, head=128)


def test_rotation_helpers_round_trip():
    R = rotation_6d_to_matrix(torch.randn(500, 6, dtype=torch.float64))
    np.testing.assert_allclose(R.transpose(1, 2) @ R, np.broadcast_to(np.eye(3), (500, 3, 3)), atol=1e-12)
    np.testing.assert_allclose(torch.linalg.det(R), 1.0, atol=1e-12)
    q = matrix_to_quat(R)
    np.testing.assert_allclose(tf.quat_to_matrix(q.numpy()), R.numpy(), atol=1e-10)
    R180 = torch.diag(torch.tensor([1.0, -1.0, -1.0], dtype=torch.float64))[None].requires_grad_()  # a half turn
    q180 = matrix_to_quat(R180)
    q180.sum().backward()
    assert torch.isfinite(R180.grad).all()


def test_outputs_are_valid_grasps(barrett, samples):
    net = GraspNet(barrett)
    assert net.num_parameters < 1_000_000
    torch.manual_seed(1)
    torch.nn.init.normal_(net.head[-1].weight, std=3.0)  # large outputs: saturated sigmoids, arbitrary 6-D
    torch.nn.init.normal_(net.head[-1].bias, std=3.0)
    obj = samples.objects[0]
    idx = np.arange(0, len(obj), 97)
    pose, q = predict(net, obj, obj.points[idx], obj.normals[idx], num_points=256)
    G, J = len(idx), len(barrett.joint_names)
    assert pose.shape == (G, 7) and q.shape == (G, J) and np.isfinite(pose).all() and np.isfinite(q).all()
    np.testing.assert_allclose(np.linalg.norm(pose[:, 3:], axis=1), 1.0, atol=1e-5)
    assert (q >= barrett.joint_lower).all() and (q <= barrett.joint_upper).all()
    # an untrained (zero-head) network returns the planner's start pose at roll 0, joints mid-range
    pose0, q0 = predict(GraspNet(barrett), obj, obj.points[idx], obj.normals[idx], num_points=256)
    R = tf.quat_to_matrix(pose0[:, 3:].astype(np.float64))
    np.testing.assert_allclose(R @ barrett.approach, -obj.normals[idx], atol=1e-5)
    np.testing.assert_allclose(q0, np.broadcast_to(0.5 * (barrett.joint_lower + barrett.joint_upper), q0.shape),
                               atol=1e-5)


def test_energy_gradient_reaches_the_parameters(barrett, planner, samples):
    import warpgrasp.torch as wgt

    net = _net(barrett)
    torch.nn.init.normal_(net.head[-1].weight, std=0.05)  # a zero last layer passes no gradient to the ones before
    obj = samples.objects[1]
    idx = np.arange(0, len(obj), 128)
    pts = torch.as_tensor(obj.points[None]).expand(len(idx), -1, -1)
    nrm = torch.as_tensor(obj.normals[None]).expand(len(idx), -1, -1)
    pose, q, _ = net(pts, nrm, torch.as_tensor(obj.points[idx]), torch.as_tensor(obj.normals[idx]))
    e = wgt.energy(planner, obj, pose, q)
    assert e.shape == (len(idx),) and torch.isfinite(e).all() and (e > 0).all()
    e.mean().backward()
    for name, p in net.named_parameters():
        assert p.grad is not None and torch.isfinite(p.grad).all(), name
    assert net.point_mlp[0].weight.grad.abs().sum() > 0 and net.head[-1].weight.grad.abs().sum() > 0


def test_supervised_training_reduces_the_loss(barrett, samples):
    net = _net(barrett)
    # 40 epochs: at 25 the fall ran within a few per cent of the bar on some planners' grasps (0.52-0.66 of the
    # first epoch's loss), at 40 it is 0.26-0.41
    hist = train(net, samples, TrainConfig(epochs=40, lr=3e-3, batch_size=8, num_points=256, seed=0))
    assert [h["mode"] for h in hist] == ["supervised"] * 40
    first, last = hist[0]["supervised"], np.mean([h["supervised"] for h in hist[-3:]])
    assert last < 0.6 * first, (first, last)
    # seeded: the same run again gives the same losses
    again = train(_net(barrett), samples, TrainConfig(epochs=2, lr=3e-3, batch_size=8, num_points=256, seed=0))
    np.testing.assert_allclose([h["supervised"] for h in again], [h["supervised"] for h in hist[:2]], rtol=1e-5)


def test_joint_training_runs(barrett, planner, samples):
    net = _net(barrett, seed=2)
    before = copy.deepcopy(net.state_dict())
    cfg = TrainConfig(epochs=3, joint_epochs=2, energy_weight=10.0, batch_size=8, num_points=256, seed=1)
    hist = train(net, samples, cfg, planner=planner)
    assert [h["mode"] for h in hist] == ["supervised", "joint", "joint"]
    assert all(np.isfinite(h["energy"]) and h["energy"] > 0 for h in hist[1:]) and "energy" not in hist[0]
    assert any(not torch.equal(before[k], v) for k, v in net.state_dict().items())
    with pytest.raises(ValueError, match="needs a planner"):
        train(net, samples, cfg)
    with pytest.raises(ValueError, match="joint_epochs"):
        TrainConfig(epochs=2, joint_epochs=3)


def test_missing_torch_names_the_extra(monkeypatch):
    import warpgrasp.learn as learn

    monkeypatch.setitem(sys.modules, "torch", None)  # import torch now raises ImportError
    for mod in ("warpgrasp.learn.model", "warpgrasp.learn.training"):
        monkeypatch.delitem(sys.modules, mod, raising=False)
    learn = importlib.reload(learn)  # the package itself imports without torch
    with pytest.raises(ImportError, match=r"pip install 'warpgrasp\[torch\]'"):
        learn.GraspNet  # noqa: B018
    with pytest.raises(AttributeError):
        learn.no_such_name  # noqa: B018


def test_samples_carry_the_start_normals(samples):
    for o, obj in enumerate(samples.objects):
        m = samples.object_index == o
        d = np.linalg.norm(samples.start[m][:, None] - obj.points[None], axis=-1)
        np.testing.assert_array_equal(samples.start_normal[m], obj.normals[d.argmin(1)])
    assert isinstance(samples.objects[0], ObjectCloud)
