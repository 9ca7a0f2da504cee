"""Refinement speed and effect (issue 11 targets): 2,000 perturbed grasps refined for 50 steps, plain Warp vs the
PyTorch bridge, on one device.

Coarse grasps: the planner's valid grasps of the bundled can (repeated to ``--grasps``) with Gaussian noise
(``--noise-t`` [m] on the wrist, ``--noise-r`` [rad] about a random axis, ``--noise-q`` of each joint's range),
standing in for a network's coarse predictions. Reported:

* ``Planner.refine(steps=50, closing=False)`` (descent only) and ``closing=True`` (descent + approach + closing +
  validity): wall time, BSM (E*) before and after, valid fraction before (the validity test of the coarse grasps)
  and after;
* ``Planner.refine_arrays(steps=50)`` forward (Warp arrays, no tape), and through ``warpgrasp.torch.refine`` (zero
  copy; torch tensors on the same device), forward only: the bridge's overhead.

    python bench/refine_speed.py --device cuda:0 --hands barrett schunk_svh --out $OUT/refine_speed.json

Targets: 2,000 x 50 steps under 30 ms on one H100; BSM after >= 5x lower; valid after >= 3x as often as before.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=["barrett", "schunk_svh"])
    p.add_argument("--device", default=None)
    p.add_argument("--grasps", type=int, default=2000)
    p.add_argument("--steps", type=int, default=50)
    p.add_argument("--noise-t", type=float, default=0.01)
    p.add_argument("--noise-r", type=float, default=0.15)
    p.add_argument("--noise-q", type=float, default=0.1)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", type=Path, default=None)
    return p.parse_args(argv)


def coarse(planner, obj, n: int, args, seed: int = 0):
    from warpgrasp import transforms as tf

    g = planner.plan(obj, num_starts=256, seed=seed)
    good = g.subset(g.valid) if g.num_valid else g
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(good), n)
    pose = good.wrist_pose[idx].astype(np.float64).copy()
    pose[:, :3] += rng.normal(0, args.noise_t, (n, 3))
    axis = rng.normal(size=(n, 3))
    dq = tf.quat_from_axis_angle(axis / np.linalg.norm(axis, axis=1, keepdims=True), rng.normal(0, args.noise_r, n))
    pose[:, 3:] = tf.quat_multiply(dq, pose[:, 3:])
    h = planner.hand
    noise = rng.normal(0, args.noise_q, (n, len(h.joint_names))) * (h.joint_upper - h.joint_lower)
    q = good.joint_positions[idx] + noise
    return pose.astype(np.float32), np.clip(q, h.joint_lower, h.joint_upper).astype(np.float32)


def timed(fn, repeats: int, sync):
    fn()
    sync()
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        sync()
        best = min(best, time.perf_counter() - t)
    return best, out


def main(argv=None) -> int:
    args = parse_args(argv)
    import warp as wp

    wp.config.quiet = True
    import warpgrasp as wg
    from warpgrasp.assets import ASSETS_DIR

    device = wp.get_device(args.device)
    sync = lambda: wp.synchronize_device(device)  # noqa: E731
    obj = wg.ObjectCloud.from_file(ASSETS_DIR / "objects" / "can.obj", num_points=4096, seed=0)
    rows = []
    for name in args.hands:
        planner = wg.Planner(wg.Hand.load(name), wg.PlannerConfig(device=str(device)))
        pose, q = coarse(planner, obj, args.grasps, args)
        c = planner.refine(obj, pose, q, steps=0, closing=False)  # the coarse grasps, as they are
        # the validity test without its convergence requirement (coarse grasps never converged)
        cfg, e = planner.config, c.extra
        before_valid = ((e["box_points"] == 0) & (e["self_collisions"] == 0)
                        & (e["penetration_estimate"] <= cfg.penetration_tolerance)
                        & (e["contact_links"] >= cfg.min_contact_links) & (e["eps"] > cfg.min_epsilon)).mean()
        row = {"hand": name, "device": str(device), "grasps": args.grasps, "steps": args.steps}
        t, r = timed(lambda: planner.refine(obj, pose, q, steps=args.steps, closing=False), args.repeats, sync)  # noqa: B023 (timed within this iteration)
        row.update(refine_descent_s=t, bsm_before=float(np.median(r.extra["energy_initial"])),
                   bsm_after=float(np.median(r.energy)),
                   valid_before=float(before_valid), valid_after_descent=float(r.valid.mean()))
        t, r = timed(lambda: planner.refine(obj, pose, q, steps=args.steps, closing=True), 1, sync)  # noqa: B023 (timed within this iteration)
        row.update(refine_closing_s=t, valid_after_closing=float(r.valid.mean()),
                   bsm_after_closing=float(np.median(r.energy)))
        pos = wp.array(pose[:, :3], dtype=wp.vec3, device=device)
        quat = wp.array(pose[:, 3:], dtype=wp.quat, device=device)
        qq = wp.array(q, dtype=float, device=device)
        t, _ = timed(lambda: planner.refine_arrays(obj, pos, quat, qq, steps=args.steps), args.repeats, sync)  # noqa: B023 (timed within this iteration)
        row["refine_arrays_s"] = t
        try:
            import torch

            import warpgrasp.torch as wgt

            dev = "cuda" if device.is_cuda else "cpu"
            P, Q = torch.tensor(pose, device=dev), torch.tensor(q, device=dev)
            tsync = (lambda: torch.cuda.synchronize()) if device.is_cuda else (lambda: None)  # noqa: E731
            with torch.no_grad():
                # noqa comments: each lambda is timed within this iteration
                t, _ = timed(lambda: wgt.refine(planner, obj, P, Q, steps=args.steps), args.repeats,  # noqa: B023
                             lambda: (tsync(), sync()))  # noqa: B023
            row["torch_refine_s"] = t
        except ImportError:
            row["torch_refine_s"] = None
        rows.append(row)
        print(json.dumps(row), flush=True)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(rows, indent=1))
    head = (f"{'hand':<11}{'refine 50 (ms)':>15}{'+closing (ms)':>14}{'arrays (ms)':>12}{'torch (ms)':>11}"
            f"{'BSM before':>11}{'after':>9}{'valid before':>13}{'after':>7}")
    print("\n" + head + "\n" + "-" * len(head))
    for r in rows:
        tt = "-" if r["torch_refine_s"] is None else f"{1e3 * r['torch_refine_s']:.1f}"
        print(f"{r['hand']:<11}{1e3 * r['refine_descent_s']:>15.1f}{1e3 * r['refine_closing_s']:>14.1f}"
              f"{1e3 * r['refine_arrays_s']:>12.1f}{tt:>11}{r['bsm_before']:>11.4f}{r['bsm_after']:>9.4f}"
              f"{100 * r['valid_before']:>12.1f}%{100 * r['valid_after_closing']:>6.1f}%")
    print(f"device {device}; {args.grasps} grasps x {args.steps} steps; best of {args.repeats}; "
          "valid after = with closing")
    return 0


if __name__ == "__main__":
    sys.exit(main())
