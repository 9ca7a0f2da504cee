"""On-disk cache of the derived hand set-up, so that a hand is set up once per machine, not once per command.

:class:`warpgrasp.hand.Hand` writes everything it derives (samples, normals, palmar map, weights, shapes,
self-collision pairs, joint roles, open / closed poses, d_gripper, the repaired link meshes) to one ``.npz``
of plain arrays (no pickles) and reads it back on the next load of the same hand. An entry is keyed by the
sha256 of:

* the URDF's bytes and the bytes of every mesh file it references (in the order they are read);
* every ``HandConfig`` field;
* the set-up code (``warpgrasp/hand/*.py``, ``urdf.py``, ``collision_host.py``, ``transforms.py``,
  ``object.py`` (its farthest-point sampler), ``kernels/raycast.py``), the warpgrasp version and the versions of the
  libraries the set-up calls (NumPy, SciPy, trimesh, Warp): editing the set-up code or upgrading one of them
  invalidates every entry.

The key is stored inside the entry too. An entry that cannot be read (truncated, corrupt, written by other
code) or whose stored key differs is ignored and rebuilt; entries are written to a temporary file and
renamed into place (``os.replace``), so concurrent writers of the same hand never leave a partial entry.
A cache folder that cannot be written is skipped silently: the hand is then set up on every load.

Environment:
    ``WARPGRASP_CACHE_DIR``: the cache's root folder (entries under ``hands/``); default
    ``$XDG_CACHE_HOME/warpgrasp`` or ``~/.cache/warpgrasp``.
    ``WARPGRASP_CACHE``: ``0`` (or ``false``, ``no``, ``off``) disables reading and writing entries;
    ``Hand.load(..., cache=False)`` does so for one load.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np

from .. import __version__, kernels
from ..grasps import atomic_save_npz
from ..urdf import mesh_files

__all__ = ["cache_dir", "coacd_cache_dir", "enabled", "entry_path", "hand_key", "read", "write"]

FORMAT = 1
"""Layout version of an entry; part of every key."""
_SET_UP_SOURCES = ("hand/*.py", "urdf.py", "collision_host.py", "transforms.py", "object.py")  # of warpgrasp/
_SET_UP_KERNELS = ("raycast.py",)  # of warpgrasp.kernels (the repository's kernels/ folder)
_LIBRARIES = ("numpy", "scipy", "trimesh", "warp")


def enabled() -> bool:
    """Whether hand set-ups are cached (``WARPGRASP_CACHE`` is not 0 / false / no / off)."""
    return os.environ.get("WARPGRASP_CACHE", "1").strip().lower() not in ("0", "false", "no", "off")


def cache_dir() -> Path:
    """The folder of the hand entries: ``$WARPGRASP_CACHE_DIR/hands`` or the user cache's ``warpgrasp/hands``."""
    root = os.environ.get("WARPGRASP_CACHE_DIR")
    if not root:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(base, "warpgrasp")
    return Path(root).expanduser() / "hands"


@functools.cache
def code_fingerprint() -> str:
    """sha256 of the set-up code, the warpgrasp version and the set-up's library versions (once per process)."""
    h = hashlib.sha256(f"format {FORMAT} warpgrasp {__version__}".encode())
    for lib in _LIBRARIES:
        try:
            h.update(f" {lib} {version(lib if lib != 'warp' else 'warp-lang')}".encode())
        except PackageNotFoundError:
            h.update(f" {lib} ?".encode())
    files = set()
    package, kernel_folder = Path(__file__).resolve().parents[1], Path(kernels.__file__).resolve().parent
    for folder, patterns in ((package, _SET_UP_SOURCES), (kernel_folder, _SET_UP_KERNELS)):
        for pattern in patterns:
            for p in folder.glob(pattern):
                files.add(p.resolve())
    for p in sorted(files):
        h.update(f" {p.parent.name}/{p.name} ".encode() + p.read_bytes())
    return h.hexdigest()


def hand_key(tree, config) -> str:
    """The cache key of ``tree`` (a parsed URDF) set up with ``config`` (a ``HandConfig``): sha256 hex.

    Raises:
        ValueError: a mesh file of the URDF is missing or outside the allowed folders (``urdf.mesh_files``).
    """
    h = hashlib.sha256(code_fingerprint().encode())
    h.update(b" urdf " + tree.sha256.encode())
    for link, filename, path in mesh_files(tree, config.geometry, config.mesh_roots):
        h.update(f" mesh {link} {filename} ".encode() + hashlib.sha256(path.read_bytes()).digest())
    fields = {f.name: getattr(config, f.name) for f in dataclasses.fields(config)}
    h.update(b" config " + json.dumps(fields, sort_keys=True, default=_exact).encode())
    return h.hexdigest()


def _exact(value):
    """JSON form of a config value JSON lacks (arrays, NumPy scalars: exact values via ``tolist``)."""
    return value.tolist() if hasattr(value, "tolist") else repr(value)


def entry_path(tree, key: str) -> Path:
    """Where the entry of ``key`` lives: ``<cache_dir>/<URDF stem>-<key prefix>.npz``."""
    stem = "".join(c if c.isalnum() or c in "-_" else "_" for c in tree.path.stem)[:40]
    return cache_dir() / f"{stem}-{key[:32]}.npz"


def read(path: Path, key: str) -> dict | None:
    """The arrays and scalars of the entry at ``path`` when it exists, reads cleanly and holds ``key``; None
    otherwise (missing, truncated, corrupt, or stale: another key)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["__meta__"]))
            if meta.get("key") != key or meta.get("format") != FORMAT:
                return None
            arrays = {name: z[name] for name in meta["arrays"]}
        return {"arrays": arrays, "scalars": meta["scalars"]}
    except Exception:  # any unreadable entry is rebuilt
        return None


def write(path: Path, key: str, arrays: dict, scalars: dict) -> bool:
    """Write an entry atomically; False (nothing written, no temporary file left) when the folder cannot be
    written."""
    meta = {"format": FORMAT, "key": key, "arrays": sorted(arrays), "scalars": scalars}
    try:
        atomic_save_npz(path, __meta__=np.array(json.dumps(meta)), **arrays)
    except OSError:
        return False
    return True


def coacd_cache_dir() -> str | None:
    """Folder of Newton's on-disk CoACD cache (``coacd/`` beside the hand cache, keyed by Newton on the mesh and
    the settings), so each object is decomposed once per machine; None when ``WARPGRASP_CACHE`` is off."""
    return str(cache_dir().parent / "coacd") if enabled() else None
