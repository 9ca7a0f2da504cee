"""What every ``warpgrasp`` sub-command shares: the ``--hand``, ``--mesh-root``, ``--device``, ``--protocol`` and
``--verbose`` arguments, argument types that name their flag, checks of input and output paths made before any
heavy work, bundled object names, loading an object by file or name, a quiet Warp, and running a parsed command.

Every check raises :class:`UsageError` (a ValueError), which :func:`run_command` (``warpgrasp.cli.main``) prints
as one ``error:`` line on stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import warp as wp

from .assets import ASSETS_DIR
from .hand import Hand, HandConfig
from .hand.model import BUNDLED_HANDS, resolve_hand
from .object import ObjectCloud
from .sim.config import Protocol

__all__ = ["HAND_HELP", "DEVICE_HELP", "UsageError", "Parser", "HelpFormatter", "add_hand_arguments",
           "add_device_argument", "positive_int", "nonnegative_float", "protocol_value", "resolve_device",
           "check_output", "check_output_folder", "resolve_object", "resolve_objects", "load_hand", "check_hand",
           "quiet_warp", "BUNDLED_OBJECTS", "load_object", "add_verbose_argument", "one_line", "run_command"]

HAND_HELP = "bundled hand (barrett, schunk_svh), a URDF file or a folder holding one URDF"
DEVICE_HELP = "Warp device: auto (CUDA when present, else the CPU), cpu, cuda or cuda:N"
BUNDLED_OBJECTS = ("box", "bottle", "can", "mug", "sphere")
"""Objects under ``assets/objects`` (``.obj``), accepted by name with or without the extension."""


class UsageError(ValueError):
    """Bad command-line input; ``warpgrasp.cli.main`` prints it as one line and exits with status 2."""


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Help that shows every flag's default (none for flags without one, switches and positionals)."""

    def _get_help_string(self, action):
        if action.default is None or isinstance(action.default, bool) or action.default == []:
            return action.help
        return super()._get_help_string(action)


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr (exit status 2), naming the flag."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


def add_hand_arguments(p: argparse.ArgumentParser, required: bool = True, positional: bool = False,
                       default: str | None = None, help: str = HAND_HELP) -> None:
    """``--hand`` (or a positional ``hand``) and ``--mesh-root``."""
    if positional:
        p.add_argument("hand", help=help)
    else:
        p.add_argument("--hand", required=required and default is None, default=default, help=help)
    p.add_argument("--mesh-root", action="append", default=[], metavar="DIR", dest="mesh_roots",
                   help="a folder outside the hand's own that its URDF's mesh files may be read from (repeatable; "
                        "HandConfig.mesh_roots)")


def add_device_argument(p: argparse.ArgumentParser) -> None:
    """``--device`` with the default ``auto`` of every sub-command."""
    p.add_argument("--device", default="auto", help=DEVICE_HELP)


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1 (argparse names the flag in its error)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def nonnegative_float(text: str) -> float:
    """argparse type: a finite number >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}") from None
    if not (value >= 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text}")
    return value


def protocol_value(text: str) -> str:
    """argparse type of ``--protocol``: a ``warpgrasp.sim.Protocol`` value; ``six_directions`` and other
    spellings of one (case, ``_`` for ``-``, a plural ``s``) are accepted with a note on stderr."""
    values = [p.value for p in Protocol]
    if text in values:
        return text

    def norm(s):
        s = s.strip().lower().replace("_", "-")
        return s[:-1] if s.endswith("s") else s

    for v in values:
        if norm(text) == norm(v):
            print(f"note: --protocol {text} is spelled {v}; using {v}", file=sys.stderr)
            return v
    raise argparse.ArgumentTypeError(f"unknown protocol {text!r}; choose from {', '.join(values)}")


def quiet_warp(verbose: bool = False) -> None:
    """Initialise Warp without its banner, module-load lines and (on a machine without CUDA) its native
    "CUDA driver not found" warning, unless ``verbose``."""
    if verbose:
        wp.config.log_level = wp.LOG_INFO
        wp.init()
        return
    wp.config.log_level = wp.LOG_WARNING
    try:
        fd = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):
        fd = None
    if fd is None:
        wp.init()
        return
    sys.stderr.flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
            try:
                wp.init()
            finally:
                os.dup2(saved, fd)
    finally:
        os.close(saved)


def resolve_device(name: str | None, flag: str = "--device") -> str:
    """The Warp device ``--device`` names, checked: ``auto`` (or None) is ``cuda`` when Warp sees a CUDA
    device, else ``cpu``.

    Raises:
        UsageError: ``cuda`` on a machine without a CUDA device, or a name Warp does not know.
    """
    name = "auto" if name is None else str(name).strip()
    if name == "auto":
        return "cuda:0" if wp.is_cuda_available() else "cpu"
    if name.startswith("cuda") and not wp.is_cuda_available():
        raise UsageError(f"{flag} {name}: this machine has no CUDA device that Warp can use; use {flag} cpu or auto")
    try:
        return str(wp.get_device(name))
    except (RuntimeError, ValueError, TypeError) as exc:
        raise UsageError(f"{flag} {name}: {str(exc).splitlines()[0] if str(exc) else 'not a Warp device'} "
                         f"(use auto, cpu, cuda or cuda:N)") from None


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_writable_folder(folder: Path, flag: str, path: Path) -> None:
    """Raise unless a file can be created in ``folder`` (or in the folder that would be created there)."""
    base = _nearest_existing(folder)
    if not base.is_dir():
        raise UsageError(f"{flag} {path}: {base} is a file, not a folder")
    try:
        fd, tmp = tempfile.mkstemp(prefix=".warpgrasp-write-test-", dir=base)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise UsageError(f"{flag} {path}: cannot create a file in {base}: {reason}") from None
    os.close(fd)
    os.remove(tmp)


def check_output(path: str | os.PathLike, flag: str = "--out", suffix: str | None = None) -> Path:
    """An output file path, checked before any work: the right ``suffix``, not a folder, and a folder
    (existing, or one that can be created) where a file can be written.

    Raises:
        UsageError: naming ``flag`` and the path.
    """
    p = Path(path).expanduser()
    if suffix is not None and p.suffix.lower() != suffix:
        raise UsageError(f"{flag} must end in {suffix}, got {path}")
    if p.is_dir():
        raise UsageError(f"{flag} {path} is a folder, expected a {suffix or 'file'} path")
    _check_writable_folder(p.parent, flag, p)
    return p


def check_output_folder(path: str | os.PathLike, flag: str = "--out") -> Path:
    """An output folder, checked before any work: not a file, and writable (or creatable)."""
    p = Path(path).expanduser()
    if p.exists() and not p.is_dir():
        raise UsageError(f"{flag} {path} is a file, expected a folder")
    _check_writable_folder(p, flag, p)
    return p


def resolve_object(name: str | os.PathLike, flag: str = "--object") -> Path:
    """The object file ``name`` means: an existing path, else a bundled object (``can`` or ``can.obj``).

    Raises:
        UsageError: neither (the message lists the bundled objects).
    """
    p = Path(name).expanduser()
    if p.exists():
        return p
    text = str(name)
    stem = text[: -len(".obj")] if text.endswith(".obj") else text
    if stem in BUNDLED_OBJECTS:
        return ASSETS_DIR / "objects" / f"{stem}.obj"
    raise UsageError(f"{flag} {name}: no such file or folder (bundled objects: {', '.join(BUNDLED_OBJECTS)})")


def resolve_objects(names, flag: str = "--objects") -> list[Path]:
    """:func:`resolve_object` of every item of a list flag (files or folders)."""
    return [resolve_object(n, flag) for n in names]


def check_hand(args, flag: str = "--hand") -> Path:
    """The URDF ``--hand`` names, found before any work (unknown names and missing files are usage errors);
    ``flag`` "" for a positional argument."""
    try:
        return resolve_hand(args.hand)
    except FileNotFoundError:
        raise UsageError(f"{flag} {args.hand}: no such URDF file".strip()) from None
    except ValueError as exc:
        if str(exc).startswith("unknown hand"):
            raise UsageError(f"{flag} {args.hand}: not a bundled hand ({', '.join(sorted(BUNDLED_HANDS))}), a URDF "
                             f"file or a folder holding one".strip()) from None
        raise UsageError(f"{flag} {args.hand}: {exc}".strip()) from None


def load_hand(args):
    """The hand of ``--hand`` with ``--mesh-root`` folders (``HandConfig.mesh_roots``)."""
    roots = tuple(getattr(args, "mesh_roots", None) or ())
    return Hand.load(args.hand, HandConfig(mesh_roots=roots) if roots else None)


def load_object(path, num_points: int, seed: int):
    """The ObjectCloud of a file or a bundled object's name (``can``, ``can.obj``); FileNotFoundError for
    neither."""
    stem = str(path)[:-4] if str(path).endswith(".obj") else str(path)
    found = resolve_object(path) if Path(path).exists() or stem in BUNDLED_OBJECTS else Path(path)
    return ObjectCloud.from_file(found, num_points=num_points, seed=seed)


def add_verbose_argument(p: argparse.ArgumentParser, default=argparse.SUPPRESS) -> None:
    """``--verbose``: Warp's banner, module-load lines and native warnings."""
    p.add_argument("--verbose", action="store_true", default=default,
                   help="show Warp's banner, module-load lines and native warnings")


def one_line(exc: BaseException) -> str:
    """The message of a user error as one line (an operating-system error as 'file: reason')."""
    if isinstance(exc, OSError) and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}" if exc.filename else exc.strerror
    else:
        text = str(exc) or type(exc).__name__
    return " ".join(text.split())


def run_command(parser: argparse.ArgumentParser, argv=None) -> int:
    """Parse ``argv`` and run the chosen sub-command's ``func``; returns the exit status (2 with a one-line
    ``error:`` on stderr for bad input, 130 when interrupted)."""
    args = parser.parse_args(argv)
    try:
        quiet_warp(getattr(args, "verbose", False))
        return int(args.func(args) or 0)
    except (ValueError, OSError, MemoryError) as exc:
        print(f"error: {one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
