"""Start-up benchmark: how long a newcomer waits before planning starts (issue 19).

    python bench/startup.py                                   # bundled hands and every hand of ../shared/hands
    python bench/startup.py --hands barrett --starts 8        # a quick look
    python bench/startup.py --repo ../other_checkout          # the same table for another checkout (before / after)

For each hand, each measurement in a fresh Python process (on the CPU unless ``--device``), with the Warp
kernel cache warm (kernels compiled once beforehand: one-time compilation is not start-up):

* ``import``: importing warp, trimesh and warpgrasp's hand module [s];
* ``load cold``: ``Hand.load`` with an empty hand cache (the set-up itself, and writing the cache entry) [s];
* ``load cached``: ``Hand.load`` again, from the cache entry [s];
* ``plan wall``: ``warpgrasp plan --hand H --object can --starts N`` end to end (process start to exit) with
  the hand cached [s], its ``planning`` seconds (from the one result line) and ``share`` = planning / wall;
* ``first plan``: the same command with an empty hand cache (what the very first command on a machine costs).

Targets of issue 19: ``load cold`` <= 2 s, ``load cached`` <= 0.3 s, ``share`` >= 0.5. Prints one table last.
A checkout without the hand cache (``--repo`` of older code) gets ``load cached`` = its plain load.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SHARED_HANDS = ("allegro_left", "barrett", "dclaw", "schunk_svh", "shadow_left")

LOAD = r"""
import json, sys, time
t0 = time.perf_counter()
import warp as wp
wp.config.log_level = wp.LOG_WARNING
wp.init()
import trimesh, yourdfpy, scipy.spatial  # noqa: F401
from warpgrasp.hand import Hand
t1 = time.perf_counter()
Hand.load(sys.argv[1])
t2 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "load": t2 - t1}))
"""


def _env(repo: Path, cache: Path) -> dict:
    return dict(os.environ, PYTHONPATH=str(repo), WARPGRASP_CACHE_DIR=str(cache), WARPGRASP_CACHE="1")


def _load(repo: Path, cache: Path, hand: str) -> dict:
    run = subprocess.run([sys.executable, "-c", LOAD, hand], capture_output=True, text=True, env=_env(repo, cache),
                         cwd=repo, check=True)
    return json.loads(run.stdout.strip().splitlines()[-1])


def _plan(repo: Path, cache: Path, hand: str, starts: int, device: str, out: Path) -> tuple[float, float]:
    """(wall seconds of the whole command, planning seconds of its result line)."""
    argv = [sys.executable, "-m", "warpgrasp.cli", "plan", "--hand", hand, "--object", "can.obj",
            "--starts", str(starts), "--device", device, "--out", str(out)]
    t0 = time.perf_counter()
    run = subprocess.run(argv, capture_output=True, text=True, env=_env(repo, cache), cwd=repo)
    wall = time.perf_counter() - t0
    if run.returncode != 0:
        raise RuntimeError(f"plan {hand} failed: {run.stderr.strip()[-500:]}")
    line = [ln for ln in run.stdout.splitlines() if "starts" in ln and "valid" in ln][-1]
    return wall, float(re.search(r"\), ([0-9.]+) s", line).group(1))


def measure(repo: Path, hand: str, starts: int, device: str) -> dict:
    with tempfile.TemporaryDirectory(prefix="warpgrasp-startup-") as tmp:
        tmp = Path(tmp)
        cold = _load(repo, tmp / "cache", hand)
        cached = _load(repo, tmp / "cache", hand)
        wall, planning = _plan(repo, tmp / "cache", hand, starts, device, tmp / "g.npz")
        first_wall, _ = _plan(repo, tmp / "empty", hand, starts, device, tmp / "g2.npz")
    return {"hand": hand, "import": cold["import"], "load_cold": cold["load"], "load_cached": cached["load"],
            "plan_wall": wall, "planning": planning, "share": planning / wall, "first_plan_wall": first_wall}


def format_table(rows: list[dict]) -> str:
    head = (f"{'hand':<28}{'import':>8}{'load cold':>11}{'load cached':>13}{'plan wall':>11}{'planning':>10}"
            f"{'share':>7}{'first plan':>12}")
    lines = [head]
    for r in rows:
        lines.append(f"{r['hand']:<28}{r['import']:>8.2f}{r['load_cold']:>11.2f}{r['load_cached']:>13.3f}"
                     f"{r['plan_wall']:>11.2f}{r['planning']:>10.2f}{r['share']:>7.2f}{r['first_plan_wall']:>12.2f}")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=None,
                   help="hands to time (default: barrett, schunk_svh and every hand of ../shared/hands)")
    p.add_argument("--starts", type=int, default=32, help="start poses of the timed plan")
    p.add_argument("--device", default="cpu", help="device of the timed plan")
    p.add_argument("--repo", default=str(HERE.parent), help="checkout to time (its root folder)")
    p.add_argument("--out", default=None, help="also write the rows as JSON here")
    args = p.parse_args(argv)
    repo = Path(args.repo).resolve()
    shared = HERE.parent.parent / "shared" / "hands"
    hands = args.hands or ["barrett", "schunk_svh"] + [str(shared / h) for h in SHARED_HANDS if (shared / h).is_dir()]
    with tempfile.TemporaryDirectory() as tmp:  # compile every kernel once, so no row pays for compilation
        _plan(repo, Path(tmp) / "cache", hands[0], 4, args.device, Path(tmp) / "warm.npz")
    rows = []
    for h in hands:
        rows.append(measure(repo, h, args.starts, args.device))
        rows[-1]["hand"] = Path(h).name if os.sep in h else h
        if os.sep in h:
            rows[-1]["hand"] = "shared/" + rows[-1]["hand"]
        print(format_table(rows[-1:]).splitlines()[-1], file=sys.stderr, flush=True)
    if args.out:
        Path(args.out).write_text(json.dumps({"repo": str(repo), "starts": args.starts, "device": args.device,
                                              "rows": rows}, indent=2))
    print(format_table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
