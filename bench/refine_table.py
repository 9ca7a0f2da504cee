"""Table III analogue: refining a small network's coarse grasps with the planner, and joint training with E*.

DiPGrasp Sec. V-C: a PointNet-style network (``warpgrasp.learn.GraspNet``) learns the planner's valid grasps
(bundled Barrett hand) on the dev objects but three (``--holdout``), from the start point each was planned from;
on the held-apart objects it predicts one coarse grasp per farthest-point-sampled surface point, and
``Planner.refine(obj, wrist, q, steps=k)`` refines them for k = 10 / 50 / 100 / 200 (then the approach and
closing stages and the validity test). Per row: BSM (E*, ``Planner.energy``), epsilon exact
(``warpgrasp.metrics.epsilon``, 0 without force closure, mean over all grasps) and the planner's device epsilon
(the refine GraspSet's ``eps`` column), the valid fraction, and the time per refinement call (all grasps of an
object in one batch; the ``coarse`` row's time is the network's forward pass). The coarse grasps are tested
as predicted (``refine(steps=0, closing=False)``; their "valid" is the planner's validity test without its
convergence requirement, which a grasp that was never descended cannot meet).

Joint training: per seed, the network trains supervised for ``epochs - joint_epochs`` epochs, then from that
snapshot for ``joint_epochs`` more epochs once supervised alone and once with loss = supervised + lambda E*
(``warpgrasp.torch.energy``, the paper's joint training); the coarse grasps' mean epsilon of both arms is
reported as mean +- standard deviation over seeds. The refine table uses the first seed's networks.

    python bench/refine_table.py --device cpu --out bench/results/refine_cpu          # CI size (minutes)
    python bench/refine_table.py --device cuda --starts 256 --eval-starts 64 --epochs 200 --joint-epochs 40

Writes ``--out``/dataset (the training grasps, resumable), ``--out``/refine_table.json (every figure, the
training histories, settings), ``--out``/grasps/<arm>_<object>_<k>.npz (the refined GraspSets). Skips
cleanly (exit 0) when the objects folder is absent.

Success criteria (asserted): every row's metrics are finite and valid fractions lie in [0, 1]; the supervised
loss falls during training. The paper's trends (BSM falling with refinement steps; joint training raising
the coarse epsilon, 0.085 -> 0.101) are reported, not asserted.
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from table1 import dev_object_files  # noqa: E402  (same object discovery and skip messages)

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OBJECTS = REPO.parent / "shared" / "objects" / "dev"
HOLDOUT = ("ycb_003_cracker_box", "ycb_006_mustard_bottle", "ycb_025_mug")
PAPER = {"SimpleGrasp": 863.61, "3-step": 148.44, "6-step": 90.08, "10-step": 67.43, "13-step": 60.32}  # BSM x1e-5


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--objects", type=Path, default=DEFAULT_OBJECTS, help="folder of object meshes")
    p.add_argument("--holdout", nargs="+", default=list(HOLDOUT), help="object names held apart for evaluation")
    p.add_argument("--starts", type=int, default=16, help="dataset starts per training object")
    p.add_argument("--object-points", type=int, default=2048, help="cloud points per object")
    p.add_argument("--eval-starts", type=int, default=8, help="coarse grasps per held-apart object")
    p.add_argument("--steps", nargs="+", type=int, default=[10, 50, 100, 200], help="refinement steps")
    p.add_argument("--epochs", type=int, default=60)
    p.add_argument("--joint-epochs", type=int, default=20, help="last epochs of the joint arm (with E*)")
    p.add_argument("--energy-weight", type=float, default=10.0, help="lambda of supervised + lambda E*")
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--batch-size", type=int, default=32)
    p.add_argument("--num-points", type=int, default=512, help="cloud points the network sees")
    p.add_argument("--width", type=int, default=256, help="GraspNet global feature size")
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    p.add_argument("--device", default="cpu", help="cpu, cuda, cuda:0")
    p.add_argument("--out", type=Path, default=Path("warpgrasp-bench") / "refine")
    return p.parse_args(argv)


def _metrics(planner, hand, obj, pose, q, gs=None, no_convergence=False) -> dict:
    """BSM, exact and device epsilon, valid of grasps (G, 7) / (G, J); ``gs`` the refine GraspSet."""
    from warpgrasp import metrics

    cfg = planner.config
    valid = np.asarray(gs.valid, bool)
    if no_convergence:  # the validity test (stages.Check) without "converged"
        valid = ((gs.extra["box_points"] == 0) & (gs.extra["self_collisions"] == 0)
                 & (gs.extra["penetration_estimate"] <= cfg.penetration_tolerance)
                 & (gs.extra["contact_links"] >= cfg.min_contact_links))
        if cfg.require_force_closure:
            valid &= gs.extra["eps"] > cfg.min_epsilon
    return {"bsm": np.asarray(planner.energy(obj, pose, q), np.float64),
            "eps_exact": np.asarray(metrics.epsilon((pose, q), hand, obj, mu=cfg.mu), np.float64),
            "eps_device": np.asarray(gs.extra["eps"], np.float64), "valid": valid}


def _summary(rows: list[dict]) -> dict:
    cat = {k: np.concatenate([r[k] for r in rows]) for k in ("bsm", "eps_exact", "eps_device", "valid")}
    return {"n": int(len(cat["bsm"])), "bsm": float(cat["bsm"].mean()), "eps_exact": float(cat["eps_exact"].mean()),
            "eps_device": float(cat["eps_device"].mean()), "valid": float(cat["valid"].mean()),
            "eps_exact_valid": float(cat["eps_exact"][cat["valid"]].mean()) if cat["valid"].any() else None}


def evaluate_net(net, planner, hand, eval_set, args, steps=(), grasps_dir=None, arm="net") -> dict:
    """Coarse (and, for ``steps``, refined) metrics of ``net`` on the held-apart objects."""
    from warpgrasp.learn import predict

    rows = {"coarse": []}
    times = {"coarse": []}
    for name, obj, idx in eval_set:
        tic = time.perf_counter()
        pose, q = predict(net, obj, obj.points[idx], obj.normals[idx], num_points=args.num_points, seed=0)
        times["coarse"].append(time.perf_counter() - tic)
        gs0 = planner.refine(obj, pose, q, steps=0, closing=False)
        rows["coarse"].append(_metrics(planner, hand, obj, pose, q, gs0, no_convergence=True))
        for k in steps:
            gs = planner.refine(obj, pose, q, steps=k)
            times.setdefault(k, []).append(gs.meta["timings"]["total_s"])
            rows.setdefault(k, []).append(_metrics(planner, hand, obj, gs.wrist_pose, gs.joint_positions, gs))
            if grasps_dir is not None:
                gs.extra["eps_exact"] = rows[k][-1]["eps_exact"].astype(np.float32)
                gs.save(grasps_dir / f"{arm}_{name}_{k}.npz")
    out = {}
    for key, r in rows.items():
        out[str(key)] = {**_summary(r), "seconds_per_call": float(np.mean(times[key])),
                         "ms_per_grasp": 1e3 * float(np.sum(times[key])) / sum(len(x["bsm"]) for x in r)}
    return out


def table(result: dict, args) -> str:
    lines = [f"Table III analogue (bundled barrett; {result['device']}; {result['eval_grasps']} coarse grasps on "
             f"{', '.join(args.holdout)}; seed {args.seeds[0]})",
             f"{'arm':<11}{'rows':<10}{'BSM x1e-5':>11}{'eps exact':>11}{'eps device':>11}{'valid':>8}{'s/call':>9}"
             f"{'ms/grasp':>10}"]
    lines.append("-" * len(lines[-1]))
    for arm, rows in result["refine_table"].items():
        for key, r in rows.items():
            label = "coarse" if key == "coarse" else f"{key}-step"
            lines.append(f"{arm:<11}{label:<10}{r['bsm'] * 1e5:>11.1f}{r['eps_exact']:>11.4f}{r['eps_device']:>11.4f}"
                         f"{r['valid']:>8.1%}{r['seconds_per_call']:>9.2f}{r['ms_per_grasp']:>10.1f}")
    j = result["joint_training"]
    lines.append("")
    lines.append(f"coarse eps exact over seeds {args.seeds} (mean +- std; paper 0.085 -> 0.101):")
    for arm in ("supervised", "joint"):
        lines.append(f"  {arm:<11} eps exact {j[arm]['eps_exact_mean']:.4f} +- {j[arm]['eps_exact_std']:.4f}   "
                     f"eps device {j[arm]['eps_device_mean']:.4f} +- {j[arm]['eps_device_std']:.4f}   "
                     f"BSM x1e-5 {j[arm]['bsm_mean'] * 1e5:.1f} +- {j[arm]['bsm_std'] * 1e5:.1f}   "
                     f"valid {j[arm]['valid_mean']:.1%}")
    lines.append("paper (Barrett, BSM x1e-5): " + ", ".join(f"{k} {v}" for k, v in PAPER.items()))
    return "\n".join(lines)


def main(argv=None) -> int:
    args = parse_args(argv)
    files = dev_object_files(args.objects, None)
    if files is None:
        return 0
    try:
        import torch
    except ImportError:
        print("skip: torch not installed (pip install 'warpgrasp[torch]')")
        return 0
    import warp as wp

    wp.config.quiet = True
    from warpgrasp.data import DatasetConfig, build_dataset
    from warpgrasp.hand import Hand
    from warpgrasp.learn import GraspNet, TrainConfig, samples_from_dataset, train
    from warpgrasp.object import ObjectCloud
    from warpgrasp.planner import Planner, PlannerConfig

    tic0 = time.perf_counter()
    hold = set(args.holdout)
    train_files = [f for f in files if f.stem not in hold]
    eval_files = [f for f in files if f.stem in hold]
    if len(eval_files) != len(hold) or not train_files:
        print(f"skip: held-apart objects {sorted(hold - {f.stem for f in eval_files})} not in {args.objects}")
        return 0
    hand = Hand.load("barrett")
    planner = Planner(hand, PlannerConfig(device=args.device))
    args.out.mkdir(parents=True, exist_ok=True)
    grasps_dir = args.out / "grasps"
    grasps_dir.mkdir(exist_ok=True)
    tic = time.perf_counter()
    build_dataset(hand, train_files, args.out / "dataset",
                  DatasetConfig(starts=args.starts, object_points=args.object_points,
                                                                        device=args.device), progress=False)
    t_data = time.perf_counter() - tic
    samples = samples_from_dataset(args.out / "dataset")
    print(f"training samples: {len(samples)} valid grasps on {len(samples.names)} objects "
          f"({t_data:.0f} s to plan/load)")
    eval_set = []
    for f in eval_files:
        obj = ObjectCloud.from_mesh(f, num_points=args.object_points, seed=0)
        eval_set.append((f.stem, obj, obj.farthest_point_sample(args.eval_starts, seed=1)))

    device = torch.device("cuda" if str(planner.device).startswith("cuda") else "cpu")
    first, second = args.epochs - args.joint_epochs, args.joint_epochs
    base = dict(lr=args.lr, batch_size=args.batch_size, num_points=args.num_points, energy_weight=args.energy_weight)
    per_seed, histories, refine_rows, n_params = {}, {}, {}, None
    for seed in args.seeds:
        torch.manual_seed(seed)
        net = GraspNet(hand, width=args.width, head=args.width).to(device)
        n_params = net.num_parameters
        h0 = train(net, samples, TrainConfig(epochs=first, seed=seed, **base)) if first else []
        per_seed[seed], histories[seed] = {}, {}
        for arm in ("supervised", "joint"):
            arm_net = copy.deepcopy(net)
            cfg = TrainConfig(epochs=second, joint_epochs=second if arm == "joint" else 0, seed=1000 + seed, **base)
            h = train(arm_net, samples, cfg, planner=planner) if second else []
            histories[seed][arm] = h0 + [{**r, "epoch": r["epoch"] + first} for r in h]
            steps = args.steps if seed == args.seeds[0] else ()
            res = evaluate_net(arm_net, planner, hand, eval_set, args, steps, grasps_dir if steps else None, arm)
            per_seed[seed][arm] = res["coarse"]
            if steps:
                refine_rows[arm] = res
            c = res["coarse"]
            print(f"seed {seed} {arm:<10} final loss {histories[seed][arm][-1]['supervised']:.3f}  coarse: "
                  f"eps exact {c['eps_exact']:.4f}, BSM {c['bsm']:.2e}, valid {c['valid']:.1%}", flush=True)
    joint = {}
    for arm in ("supervised", "joint"):
        joint[arm] = {}
        for k in ("eps_exact", "eps_device", "bsm", "valid"):
            v = np.array([per_seed[s][arm][k] for s in args.seeds])
            joint[arm][f"{k}_mean"] = float(v.mean())
            joint[arm][f"{k}_std"] = float(v.std(ddof=1) if len(v) > 1 else 0.0)
            joint[arm][f"{k}_per_seed"] = v.tolist()
    result = {"device": str(planner.device), "eval_grasps": sum(len(i) for _, _, i in eval_set),
              "train_objects": samples.names, "train_samples": len(samples), "parameters": n_params,
              "settings": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
              "refine_table": refine_rows, "joint_training": joint,
              "per_seed": {str(s): v for s, v in per_seed.items()},
              "histories": {str(s): v for s, v in histories.items()}, "dataset_seconds": t_data,
              "total_seconds": time.perf_counter() - tic0}
    (args.out / "refine_table.json").write_text(json.dumps(result, indent=1) + "\n")

    for arm, rows in refine_rows.items():
        for key, r in rows.items():
            assert all(np.isfinite(r[k]) for k in ("bsm", "eps_exact", "eps_device")), (arm, key, r)
            assert 0.0 <= r["valid"] <= 1.0
    for s in args.seeds:
        h = histories[s]["supervised"]
        if len(h) > 1:
            assert h[-1]["supervised"] < h[0]["supervised"], f"seed {s}: supervised loss did not fall"
    print(f"\nparameters {n_params}; total {result['total_seconds']:.0f} s; "
          f"details in {args.out / 'refine_table.json'}\n")
    print(table(result, args))
    return 0


if __name__ == "__main__":
    sys.exit(main())
