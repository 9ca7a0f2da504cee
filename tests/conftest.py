"""Shared fixtures: devices, bundled hands, the shared/ folder beside the checkout."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import warp as wp

wp.config.quiet = True

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
SHARED_HANDS = SHARED / "hands"
SHARED_URDFS = {
    "barrett": SHARED_HANDS / "barrett" / "bh282.urdf",
    "schunk_svh": SHARED_HANDS / "schunk_svh" / "svh_right.urdf",
}
DEVICES = ["cpu"] + (["cuda:0"] if wp.is_cuda_available() else [])


def pytest_collection_modifyitems(config, items):
    if wp.is_cuda_available():
        return
    skip = pytest.mark.skip(reason="needs a CUDA device")
    for item in items:
        if "gpu" in item.keywords:
            item.add_marker(skip)


_HANDS = {}


def bundled_hand(name: str):
    from warpgrasp.hand import Hand

    if name not in _HANDS:
        _HANDS[name] = Hand.load(name)
    return _HANDS[name]


@pytest.fixture(scope="session")
def barrett():
    return bundled_hand("barrett")


@pytest.fixture(scope="session")
def svh():
    return bundled_hand("schunk_svh")


def random_configurations(hand, n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, J) uniform joint values inside the limits."""
    return rng.uniform(hand.joint_lower, hand.joint_upper, (n, len(hand.joint_names))).astype(np.float32)


def random_poses(n: int, rng: np.random.Generator, scale: float = 0.2) -> np.ndarray:
    """(n, 7) random wrist poses: positions in a cube of side ``scale`` [m], uniform unit quaternions."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return np.concatenate([rng.uniform(-scale / 2, scale / 2, (n, 3)), q], 1)
