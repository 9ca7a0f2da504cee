"""Planning speed benchmark: warpgrasp against a PyTorch baseline of the same algorithm, in one run.

    python bench/plan_speed.py --device cuda:0            # the full table on the GPU machine
    python bench/plan_speed.py --device cpu --quick       # tiny version (CI checks it does not rot)

For each hand (Barrett, Schunk SVH), object (can, mug) and number of starts (80, 256, 2000, 8000): the
end-to-end wall time of ``Planner.plan`` (median of ``--repeats`` runs after a warm-up that absorbs kernel
compilation), valid grasps, valid grasps per second, ms per valid grasp, peak device memory and the time
split (start sampling / optimisation / collision test). The PyTorch baseline (``bench/torch_reference.py``,
dense ``torch.cdist`` matches, autograd, batches of 256) runs in the same process on the same device; its
final poses go through warpgrasp's own collision test so both count valid grasps the same way.

Prints one table last, writes details to ``$OUT/plan_speed.json`` (or ``--out``) and appends the table with
the date and the device name to ``bench/RESULTS.md`` (unless ``--no-record``).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def device_name(device: str) -> str:
    import warp as wp

    d = wp.get_device(device)
    return d.name if d.is_cuda else f"CPU ({os.cpu_count()} cores)"


def peak_reset(device):
    import warp as wp

    d = wp.get_device(device)
    if d.is_cuda and wp.is_mempool_enabled(d):
        wp.synchronize_device(d)
        return wp.get_mempool_used_mem_current(d)
    return None


def peak_read(device, base):
    import warp as wp

    d = wp.get_device(device)
    if base is None:
        return float("nan")
    return (wp.get_mempool_used_mem_high(d)) / 2**20


def run_warp(planner, obj, starts, repeats, seed=0):
    import warp as wp

    planner.plan(obj, num_starts=starts, seed=seed)  # warm-up: compilation, object data
    times, last = [], None
    base = peak_reset(planner.device)
    for _ in range(repeats):
        wp.synchronize_device(planner.device)
        t0 = time.perf_counter()
        last = planner.plan(obj, num_starts=starts, seed=seed)
        times.append(time.perf_counter() - t0)
    t = last.meta["timings"]
    return {
        "seconds": statistics.median(times), "all_seconds": times, "valid": int(last.num_valid),
        "peak_mb": peak_read(planner.device, base), "sampling_s": t["sampling_s"],
        "optimisation_s": t["optimisation_s"], "collision_s": t["collision_s"], "batch_size": last.meta["batch_size"],
    }


def kernel_profile(planner, obj, starts):
    """Per-kernel time of one eager (uncaptured) plan call: [(name, total ms, launches)], slowest first.

    On CUDA from Warp's CUDA activity timing (kernels, memcpy, memset); on the CPU, where a launch runs to
    completion before it returns, by timing every ``wp.launch`` / ``wp.launch_tiled`` call."""
    from dataclasses import replace

    import warp as wp

    from warpgrasp.planner import Planner

    eager = Planner(planner.hand, replace(planner.config, cuda_graph=False))
    eager.plan(obj, num_starts=starts, seed=0)
    agg = {}
    if eager.device.is_cuda:
        wp.timing_begin(cuda_filter=wp.TIMING_KERNEL | wp.TIMING_MEMCPY | wp.TIMING_MEMSET)
        eager.plan(obj, num_starts=starts, seed=0)
        for r in wp.timing_end():
            t, n = agg.get(r.name, (0.0, 0))
            agg[r.name] = (t + r.elapsed, n + 1)
    else:
        originals = wp.launch, wp.launch_tiled

        def timed(fn):
            def launch(kernel, *args, **kwargs):
                t0 = time.perf_counter()
                out = fn(kernel, *args, **kwargs)
                t, n = agg.get(kernel.key, (0.0, 0))
                agg[kernel.key] = (t + 1000.0 * (time.perf_counter() - t0), n + 1)
                return out
            return launch

        wp.launch, wp.launch_tiled = timed(originals[0]), timed(originals[1])
        try:
            eager.plan(obj, num_starts=starts, seed=0)
        finally:
            wp.launch, wp.launch_tiled = originals
    return sorted(((k, v[0], v[1]) for k, v in agg.items()), key=lambda x: -x[1])


def torch_valid(planner, obj, wrist, q):
    """Count valid grasps of final poses with warpgrasp's own test (collision free, touching, in force
    closure when the config asks for it; convergence is not required)."""
    stages = planner.stages(len(wrist))
    stages.state.load(wrist, q)
    res = stages.check.collisions(planner.object_data(obj))
    ok = res.collision_free & (res.contact_links >= planner.config.min_contact_links)
    if planner.config.require_force_closure:
        ok &= res.eps > planner.config.min_epsilon
    return int(ok.sum())


def run_torch(hand, cfg, obj, starts, device, planner):
    try:
        import torch
        from torch_reference import TorchPlanner
    except ImportError as exc:
        return {"error": f"torch baseline unavailable: {exc}"}
    tdev = "cuda" if str(device).startswith("cuda") else "cpu"
    tp = TorchPlanner(hand, cfg, device=tdev, batch_size=256)
    try:
        tp.plan(obj, num_starts=2, seed=0)  # warm-up: CUDA/cuBLAS initialisation, object upload
        if tdev == "cuda":
            torch.cuda.synchronize()
            torch.cuda.reset_peak_memory_stats()
        out = tp.plan(obj, num_starts=starts, seed=0)
        peak = torch.cuda.max_memory_allocated() / 2**20 if tdev == "cuda" else float("nan")
    except RuntimeError as exc:  # out of memory and the like
        return {"error": str(exc).splitlines()[0]}
    valid = torch_valid(planner, obj, np.asarray(out["wrist_pose"], np.float32), np.asarray(out["q"], np.float32))
    valid_conv = valid  # the torch reference reports convergence separately; validity as warpgrasp tests it
    return {"seconds": float(out["seconds"]), "valid": valid_conv, "peak_mb": peak,
            "converged": int(np.asarray(out["converged"]).sum())}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--device", default="cuda:0")
    p.add_argument("--quick", action="store_true", help="tiny sizes (CPU smoke test)")
    p.add_argument("--hands", nargs="+", default=["barrett", "schunk_svh"])
    p.add_argument("--objects", nargs="+", default=["can.obj", "mug.obj"])
    p.add_argument("--starts", nargs="+", type=int, default=[80, 256, 2000, 8000])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--torch-max-starts", type=int, default=2000,
                   help="largest start count given to the torch baseline (run on the first object only)")
    p.add_argument("--no-torch", action="store_true")
    p.add_argument("--object-points", type=int, default=None,
                   help="object surface samples (default 10000, or 2x the start count when larger)")
    p.add_argument("--out", default=None, help="JSON details (default $OUT/plan_speed.json or bench-out/)")
    p.add_argument("--no-record", action="store_true", help="do not append to bench/RESULTS.md")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE", dest="overrides",
                   help="PlannerConfig field override, value as JSON (repeatable), e.g. --set rolls=1")
    p.add_argument("--no-profile", action="store_true", help="skip the per-kernel profile (on by default on CUDA)")
    p.add_argument("--profile", action="store_true", help="the per-kernel profile on the CPU too")
    args = p.parse_args(argv)
    overrides = {}
    for item in args.overrides:
        key, _, value = item.partition("=")
        try:
            overrides[key] = json.loads(value)
        except ValueError:
            overrides[key] = value
    if args.quick:
        args.starts, args.repeats, args.objects, args.torch_max_starts = [8], 1, args.objects[:1], 8
        args.object_points = 1024

    import warp as wp

    wp.config.quiet = True
    from dataclasses import replace

    from warpgrasp.assets import ASSETS_DIR
    from warpgrasp.hand import Hand
    from warpgrasp.object import ObjectCloud
    from warpgrasp.planner import Planner, PlannerConfig

    card = device_name(args.device)
    rows, details = [], {"device": card, "date": dt.date.today().isoformat(), "runs": []}
    for hname in args.hands:
        hand = Hand.load(hname)
        cfg = PlannerConfig(device=args.device, **overrides)
        if args.quick:
            cfg = replace(cfg, outer_iterations=3)
        planner = Planner(hand, cfg)
        for oname in args.objects:
            for n in args.starts:
                npts = max(args.object_points or 10000, 2 * n)
                obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / oname, num_points=npts, seed=0)
                w = run_warp(planner, obj, n, args.repeats)
                t = None
                if not args.no_torch and n <= args.torch_max_starts and oname == args.objects[0]:
                    t = run_torch(hand, planner.config, obj, n, args.device, planner)
                rec = {"hand": hname, "object": oname, "starts": n, "object_points": npts, "warp": w, "torch": t}
                details["runs"].append(rec)
                print(json.dumps(rec), flush=True)
                rows.append(rec)

    if (args.profile or wp.get_device(args.device).is_cuda and not args.quick) and not args.no_profile:
        prof_n = 2000 if 2000 in args.starts else max(args.starts)
        for hname in args.hands:
            prof = kernel_profile(Planner(Hand.load(hname), PlannerConfig(device=args.device, **overrides)),
                                  ObjectCloud.from_file(ASSETS_DIR / "objects" / args.objects[0],
                                                       num_points=max(args.object_points or 10000, 2 * prof_n), seed=0),
                                                       prof_n)
            details.setdefault("kernel_profile", {})[hname] = prof
            print(f"kernel time, {hname}, {prof_n} starts (eager, uncaptured):")
            for name, ms, n in prof[:12]:
                print(f"  {ms:9.2f} ms  {n:6d} x  {name}")

    out = Path(args.out) if args.out else Path(os.environ.get("OUT", "bench-out")) / "plan_speed.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(details, indent=2))

    head = (f"{'card':<24} {'hand':<11} {'object':<9} {'starts':>6} {'s':>7} {'valid':>6} {'valid/s':>9} "
            f"{'ms/valid':>9} {'peakMB':>8} {'opt s':>7} {'col s':>6} {'torch s':>8} {'x torch':>8}")
    lines = [head]
    for r in rows:
        w, t = r["warp"], r["torch"]
        vps = w["valid"] / w["seconds"] if w["seconds"] > 0 else float("nan")
        msv = 1000 * w["seconds"] / w["valid"] if w["valid"] else float("inf")
        ts, ratio = "-", "-"
        if t and "seconds" in t:
            ts = f"{t['seconds']:.2f}"
            if t["valid"] and w["valid"]:
                ratio = f"{(t['seconds'] / t['valid']) / (w['seconds'] / w['valid']):.1f}"
        elif t:
            ts = "err"
        lines.append(f"{card[:24]:<24} {r['hand']:<11} {r['object'][:9]:<9} {r['starts']:>6} {w['seconds']:>7.3f} "
                     f"{w['valid']:>6} {vps:>9.1f} {msv:>9.2f} {w['peak_mb']:>8.1f} {w['optimisation_s']:>7.3f} "
                     f"{w['collision_s']:>6.3f} {ts:>8} {ratio:>8}")
    table = "\n".join(lines)
    if not args.no_record and not args.quick:
        with open(HERE / "RESULTS.md", "a") as f:
            overrides = " (" + " ".join(args.overrides) + ")" if args.overrides else ""
            f.write(f"\n## plan_speed {details['date']} on {card}{overrides}"
                    f"\n\n```\n{table}\n```\n")
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
