"""Grasp containers and their on-disk format.

A :class:`GraspSet` holds one row per start pose of a planning call, valid or not, so the valid proportion
can be read off the file (``Planner.plan(..., hypotheses="all")``: one row per roll hypothesis, ``rolls`` rows per
start in start order, ``meta["hypotheses"] == "all"``). Poses are expressed in the object's frame; quaternions are
(x, y, z, w), as in Warp.

File format (``GraspSet.save`` / ``GraspSet.load``): one ``.npz`` with

=================== =============== ====================================================================
key                 shape, dtype    meaning
=================== =============== ====================================================================
``wrist_pose``      (G, 7) float32  position [m] and unit quaternion (x, y, z, w) of the hand URDF's root
                                    link, in the object frame
``joint_names``     (J,) str        actuated joints of the hand, in URDF order
``joint_positions`` (G, J) float32  joint values [rad or m]
``energy``          (G,) float32    final barrier-augmented surface-matching energy E*
``valid``           (G,) bool       converged, collision free, touching, in force closure
``start_point``     (G, 3) float32  object surface point the start pose was aimed at [m]
``meta``            () str          JSON: hand name and URDF sha256, object source, number of starts,
                                    seed, device, config, timings
``eps``             (G,) float32    Ferrari-Canny epsilon of the planned contacts (device estimate, an
                                    upper bound within a few % of the exact value), 0 without closure
``pregrasp_pose``   (G, 7) float32  the pregrasp's wrist: the grasp's backed off along its approach [m]
``pregrasp_joints`` (G, J) float32  the pregrasp's joints: each finger opened until it clears the object
                                    (among obstacles no further than they allow)
``squeeze_joints``  (G, J) float32  the squeeze: grasp + ``squeeze_torque`` / ``squeeze_stiffness``
``squeeze_torque``  (G, J) float32  joint torques pressing the squeeze's balanced contact forces [N m or N]
``resist_margin``   (G,) float32    drive headroom against the resistance test's pushes (>= 1 resists)
``start_free``      (G,) bool       the start's approach corridor is free of the plan's obstacles (and with
                                    ``free_approach`` its open hand clears them at some roll)
(extra columns)     (G, ...)        any further per-grasp arrays, e.g. ``bsm``, ``sim_success``
=================== =============== ====================================================================
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["GraspSet", "atomic_save_npz", "atomic_write"]

_CORE = ("wrist_pose", "joint_names", "joint_positions", "energy", "valid", "start_point", "meta")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike, write, suffix: str = ".tmp") -> Path:
    """Create ``path`` by calling ``write(tmp_path)`` on a temporary file beside it, then renaming it.

    A crash or an exception mid-write never leaves a partial file at ``path`` (nor the temporary file). The
    file gets the permissions a plain ``open(path, "w")`` would give it (0666 less the umask).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600 files; outputs get the permissions open() would
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path


def atomic_save_npz(path: str | os.PathLike, /, **arrays) -> Path:
    """Write ``arrays`` to ``path`` (``.npz`` appended if missing) as an uncompressed ``.npz``, atomically.

    Any key is stored, including ``path``, ``file`` and ``allow_pickle`` (which ``np.savez(file, **arrays)``
    would take as its own arguments).
    """
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz") if path.suffix else path.with_suffix(".npz")

    def write(tmp):  # np.savez's layout: one uncompressed .npy member per key
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED, allowZip64=True) as zf:
            for key, value in arrays.items():
                with zf.open(key + ".npy", "w", force_zip64=True) as f:
                    np.lib.format.write_array(f, np.asanyarray(value), allow_pickle=True)

    return atomic_write(path, write, suffix=".tmp.npz")


@dataclass
class GraspSet:
    """Planned grasps of one hand on one object; one row per start pose (or per roll hypothesis, see above).

    Attributes:
        wrist_pose: (G, 7) float32 root-link position [m] and quaternion (x, y, z, w), object frame.
        joint_names: actuated joint names, URDF order, length J.
        joint_positions: (G, J) float32 joint values [rad or m].
        energy: (G,) float32 final E*.
        valid: (G,) bool, converged, collision free, touching and in force closure.
        start_point: (G, 3) float32 surface point each start was aimed at [m].
        meta: JSON-serialisable metadata.
        extra: further per-grasp columns (first dimension G), saved beside the core fields.
    """

    wrist_pose: np.ndarray
    joint_names: list[str]
    joint_positions: np.ndarray
    energy: np.ndarray
    valid: np.ndarray
    start_point: np.ndarray
    meta: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        self.wrist_pose = np.asarray(self.wrist_pose, np.float32).reshape(-1, 7)
        g = len(self.wrist_pose)
        self.joint_names = [str(n) for n in self.joint_names]
        self.joint_positions = np.asarray(self.joint_positions, np.float32).reshape(g, len(self.joint_names))
        self.energy = np.asarray(self.energy, np.float32).reshape(g)
        self.valid = np.asarray(self.valid, bool).reshape(g)
        self.start_point = np.asarray(self.start_point, np.float32).reshape(g, 3)
        for k, v in self.extra.items():
            if len(v) != g:
                raise ValueError(f"GraspSet column {k!r} has {len(v)} rows, expected {g}")

    def __len__(self) -> int:
        return len(self.wrist_pose)

    @property
    def num_valid(self) -> int:
        """Number of valid grasps."""
        return int(self.valid.sum())

    @property
    def valid_fraction(self) -> float:
        """Valid grasps over start poses (0 for an empty set)."""
        return float(self.valid.mean()) if len(self) else 0.0

    def subset(self, index) -> GraspSet:
        """Rows selected by a boolean mask or an index array, with the same metadata."""
        index = np.asarray(index)
        return GraspSet(
            self.wrist_pose[index],
            list(self.joint_names),
            self.joint_positions[index],
            self.energy[index],
            self.valid[index],
            self.start_point[index],
            dict(self.meta),
            {k: np.asarray(v)[index] for k, v in self.extra.items()},
        )

    def best(self, k: int) -> GraspSet:
        """The ``k`` best valid grasps (fewer when fewer are valid): highest ``eps`` (force-closure quality)
        first, ties and sets without an ``eps`` column by lowest energy."""
        idx = np.flatnonzero(self.valid)
        eps = self.extra.get("eps")
        if eps is not None:
            eps = np.nan_to_num(np.asarray(eps, np.float64)[idx], nan=-1.0)
            order = np.lexsort((self.energy[idx], -eps))
        else:
            order = np.argsort(self.energy[idx], kind="stable")
        return self.subset(idx[order][:k])

    def save(self, path: str | os.PathLike) -> Path:
        """Write the set to one ``.npz`` (format in the module docstring), atomically."""
        clash = set(self.extra) & set(_CORE)
        if clash:
            raise ValueError(f"extra columns clash with core fields: {sorted(clash)}")
        return atomic_save_npz(
            path,
            wrist_pose=self.wrist_pose,
            joint_names=np.asarray(self.joint_names, dtype=str),
            joint_positions=self.joint_positions,
            energy=self.energy,
            valid=self.valid,
            start_point=self.start_point,
            meta=np.asarray(json.dumps(self.meta, default=_json_default)),
            **{k: np.asarray(v) for k, v in self.extra.items()},
        )

    @classmethod
    def load(cls, path: str | os.PathLike) -> GraspSet:
        """Read a set written by :meth:`save`."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"grasp file not found: {path}")
        with np.load(path, allow_pickle=False) as f:
            missing = [k for k in _CORE if k not in f.files]
            if missing:
                raise ValueError(f"{path} is not a warpgrasp GraspSet file: missing {missing}")
            extra = {k: f[k] for k in f.files if k not in _CORE}
            return cls(
                f["wrist_pose"],
                [str(s) for s in f["joint_names"]],
                f["joint_positions"],
                f["energy"],
                f["valid"],
                f["start_point"],
                json.loads(str(f["meta"])),
                extra,
            )


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")
