"""warpgrasp: fast, differentiable dexterous grasp planning (DiPGrasp) on NVIDIA Warp.

Public API::

    import warpgrasp as wg
    hand = wg.Hand.load("barrett")                      # or wg.Hand.from_urdf("my_hand.urdf")
    obj = wg.ObjectCloud.from_file("mug.obj")            # mesh, .ply/.npy/.npz cloud, or arrays
    grasps = wg.Planner(hand, wg.PlannerConfig(device="cpu")).plan(obj, num_starts=256, seed=0)
    grasps.save("grasps.npz")

Names are imported lazily so ``import warpgrasp`` stays light.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
from pathlib import Path as _Path

__version__ = "0.1.0"


class _CheckoutFinder(importlib.abc.MetaPathFinder):
    """In a plain source checkout (PYTHONPATH=repo, no install) the top-level ``kernels/`` and ``assets/``
    folders are the subpackages ``warpgrasp.kernels`` and ``warpgrasp.assets``, as the package-dir mapping of
    ``pyproject.toml`` installs them; nothing else of the checkout (``bench``, ``tests``) becomes importable as
    ``warpgrasp.*``."""

    def __init__(self, folders: dict):
        self.folders = folders

    def find_spec(self, fullname, path=None, target=None):
        folder = self.folders.get(fullname)
        if folder is None:
            return None
        return importlib.util.spec_from_file_location(fullname, folder / "__init__.py",
                                                      submodule_search_locations=[str(folder)])


_root = _Path(__file__).resolve().parent.parent
if not (_Path(__file__).parent / "kernels").exists() and (_root / "kernels" / "__init__.py").is_file():
    sys.meta_path.insert(0, _CheckoutFinder({f"{__name__}.{sub}": _root / sub for sub in ("kernels", "assets")}))

_LAZY = {
    "Hand": ".hand",
    "HandConfig": ".hand",
    "ObjectCloud": ".object",
    "Planner": ".planner",
    "PlannerConfig": ".planner",
    "Optimizer": ".planner",
    "plan_grasps": ".planner",
    "GraspSet": ".grasps",
    "metrics": ".metrics",
    "Validator": ".sim",
    "ValidationConfig": ".sim",
    "validate": ".sim",
    "evaluate": ".evaluate",  # the module (its ``evaluate`` function shares the name)
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'warpgrasp' has no attribute {name!r}")
    mod = importlib.import_module(module, __name__)
    value = mod if name in ("metrics", "evaluate") else getattr(mod, name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(list(globals()) + __all__)
