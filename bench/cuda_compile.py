"""One-time CUDA compilation of the project's kernel modules, measured without a GPU.

    python bench/cuda_compile.py                     # every warpgrasp.kernels module for sm_90 (H100 / H200)
    python bench/cuda_compile.py --arch 80 --modules hold force_closure

A fresh GPU machine (and a user's first GPU run) compiles every kernel module before the first plan; the
GPU sessions' logs showed ``warpgrasp.kernels.hold`` alone taking 73 s on an H100 and 65 s on an H200. Warp
compiles CUDA code with NVRTC, which runs on the CPU, so ``wp.compile_aot_module`` measures the same compilation
here, into a temporary folder (the kernel cache is not touched). Prints one row per module (seconds), the
slowest first, and the total; ``--json`` writes them.
"""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import sys
import tempfile
import time
from pathlib import Path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--arch", type=int, default=90, help="CUDA compute capability x 10 (default: 90)")
    p.add_argument("--modules", nargs="*", default=None, help="kernel modules (default: all of warpgrasp.kernels)")
    p.add_argument("--json", type=Path, default=None, help="write the seconds per module here")
    args = p.parse_args(argv)

    import warp as wp

    wp.config.quiet = True
    import warpgrasp.kernels as kernels

    wp.init()
    names = args.modules or sorted(m.name for m in pkgutil.iter_modules(kernels.__path__))
    seconds = {}
    for name in names:
        module = importlib.import_module(f"warpgrasp.kernels.{name}")
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            try:
                wp.compile_aot_module(module, arch=args.arch, module_dir=out, use_ptx=True)
            except RuntimeError as exc:
                if "No compilable kernels" not in str(exc):
                    raise
                continue  # functions only (kernels.math): compiled into the modules that use them
            seconds[name] = time.perf_counter() - t0
        print(f"  {name}: {seconds[name]:.1f} s", file=sys.stderr, flush=True)
    print(f"{'module':20s} {'s (sm_' + str(args.arch) + ')':>10s}")
    for name, s in sorted(seconds.items(), key=lambda kv: -kv[1]):
        print(f"{name:20s} {s:10.1f}")
    print(f"{'total':20s} {sum(seconds.values()):10.1f}")
    if args.json:
        args.json.write_text(json.dumps({"arch": args.arch, "seconds": seconds}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
