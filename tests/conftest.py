"""Shared fixtures: devices, bundled hands, the shared/ folder beside the checkout."""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
import warp as wp

wp.config.log_level = wp.LOG_WARNING  # no Warp banner or module-load lines in the test output

# Hand set-ups are cached on disk (warpgrasp.hand.cache): the suite writes its entries into one folder of its
# own, shared by every test and every CLI subprocess of this run, never into the user's cache (unless
# WARPGRASP_CACHE_DIR is set on purpose).
if not os.environ.get("WARPGRASP_CACHE_DIR"):
    _SESSION_CACHE = tempfile.mkdtemp(prefix="warpgrasp-test-cache-")
    os.environ["WARPGRASP_CACHE_DIR"] = _SESSION_CACHE
    atexit.register(shutil.rmtree, _SESSION_CACHE, True)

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


@pytest.fixture
def hand_cache_dir(tmp_path, monkeypatch):
    """An empty hand cache of this test only; returns the folder its entries go to."""
    monkeypatch.setenv("WARPGRASP_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("WARPGRASP_CACHE", raising=False)
    return tmp_path / "cache" / "hands"


def random_configurations(hand, n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, J) uniform joint values inside the limits."""
    return rng.uniform(hand.joint_lower, hand.joint_upper, (n, len(hand.joint_names))).astype(np.float32)


def random_poses(n: int, rng: np.random.Generator, scale: float = 0.2) -> np.ndarray:
    """(n, 7) random wrist poses: positions in a cube of side ``scale`` [m], uniform unit quaternions."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return np.concatenate([rng.uniform(-scale / 2, scale / 2, (n, 3)), q], 1)
