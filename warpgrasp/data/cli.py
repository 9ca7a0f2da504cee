"""``warpgrasp dataset`` and ``warpgrasp scenes``: argument handling, wired into ``warpgrasp.cli``.

    warpgrasp dataset --hand barrett --objects meshes/ --starts 2000 --out ds/ --validate [--ray [ADDRESS]]
    warpgrasp scenes --dataset ds/ --out scenes/ --num 10 --cameras 4
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..cli_args import (
    UsageError,
    add_device_argument,
    add_hand_arguments,
    check_hand,
    check_output_folder,
    load_hand,
    nonnegative_float,
    positive_int,
    protocol_value,
    resolve_device,
    resolve_objects,
)
from ..sim.config import Protocol
from .dataset import DatasetConfig, build_dataset
from .scenes import SceneConfig, build_scenes

__all__ = ["add_dataset_parser", "add_scenes_parser", "run_dataset", "run_scenes"]


def add_dataset_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``warpgrasp dataset`` on an ``argparse`` sub-parser collection and return it."""
    p = subparsers.add_parser("dataset",
                              help="plan (and validate) grasps for a folder of meshes: one shard per object, resumable",
                              description="Build or resume a grasp dataset (see warpgrasp.data.dataset for the "
                                          "layout): one GraspSet shard per object, index.json and summary.json.")
    add_hand_arguments(p)
    p.add_argument("--objects", required=True, nargs="+",
                   help="mesh files and/or folders of meshes; bundled objects by name (can, can.obj)")
    p.add_argument("--out", required=True, help="output folder (index.json, summary.json, grasps/<object>.npz)")
    p.add_argument("--starts", type=positive_int, default=2000, help="start poses per object")
    p.add_argument("--seed", type=int, default=0, help="seed of the start poses and surface samples (every object)")
    p.add_argument("--object-points", type=positive_int, default=4096, help="surface samples per mesh")
    p.add_argument("--validate", action="store_true", help="simulate the valid grasps in Newton (sim_success)")
    p.add_argument("--protocol", type=protocol_value, default=Protocol.PAPER.value,
                   metavar="{" + ",".join(m.value for m in Protocol) + "}",
                   help="validation protocol (with --validate)")
    add_device_argument(p)
    p.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                   help="run one Ray task per object: a local cluster, or ADDRESS of a running one ('auto')")
    p.add_argument("--ray-cpus", type=positive_int, default=None, help="CPUs of the local Ray cluster (default: all)")
    p.add_argument("--overwrite", action="store_true", help="rebuild a folder made with other settings")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_dataset)
    return p


def run_dataset(args) -> int:
    """``warpgrasp dataset``: build or resume; prints a one-line summary."""
    out = check_output_folder(args.out, "--out")
    objects = resolve_objects(args.objects)
    check_hand(args)
    device = resolve_device(args.device)
    cfg = DatasetConfig(starts=args.starts, seed=args.seed, object_points=args.object_points, validate=args.validate,
                        protocol=args.protocol, device=device)
    opts = {"init": {"num_cpus": args.ray_cpus}} if args.ray_cpus else {}
    s = build_dataset(load_hand(args), objects, out, cfg, overwrite=args.overwrite, ray=args.ray, ray_options=opts,
                      progress=not args.no_progress)
    t = s["totals"]
    sim = f", {t['sim_success']} held in simulation" if t["sim_success"] is not None else ""
    print(f"{s['hand']['name']}: {t['done']}/{t['objects']} objects ({t['failed']} failed, "
          f"{s['planned_this_run']} planned this run), {t['starts']} starts, {t['valid']} valid{sim}, "
          f"{s['run_wall_s']:.1f} s on {device} -> {args.out}")
    for name, e in s["objects"].items():
        if e["status"] == "failed":
            print(f"  failed {name}: {e['error']}", file=sys.stderr)
    return 0


def add_scenes_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``warpgrasp scenes`` on an ``argparse`` sub-parser collection and return it."""
    p = subparsers.add_parser("scenes",
                              help="table scenes of a dataset's objects: Newton placement, grasps, RGB-D views",
                              description="Drop dataset objects on a table, carry their grasps over, render RGB-D "
                                          "+ masks.")
    p.add_argument("--dataset", required=True, help="a warpgrasp dataset folder")
    p.add_argument("--out", required=True, help="output folder (scene_XXXX.npz, summary.json)")
    p.add_argument("--num", type=positive_int, default=10, help="scenes")
    p.add_argument("--objects-per-scene", type=positive_int, default=5, help="dataset objects dropped on each table")
    p.add_argument("--cameras", type=positive_int, default=4, help="RGB-D views per scene")
    p.add_argument("--size", type=positive_int, nargs=2, default=(240, 320), metavar=("H", "W"), help="image size [px]")
    p.add_argument("--depth-noise", type=nonnegative_float, default=0.0,
                   help="depth noise std per metre of depth [m/m]")
    p.add_argument("--grasps-per-object", type=positive_int, default=64, help="best grasps of each object carried over")
    p.add_argument("--seed", type=int, default=0, help="seed of the object choice, drop poses and cameras")
    add_device_argument(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_scenes)
    return p


def run_scenes(args) -> int:
    """``warpgrasp scenes``: build or resume; prints a one-line summary."""
    out = check_output_folder(args.out, "--out")
    if not (Path(args.dataset) / "index.json").is_file():
        raise UsageError(f"--dataset {args.dataset}: not a warpgrasp dataset folder (no index.json)")
    device = resolve_device(args.device)
    cfg = SceneConfig(num_scenes=args.num, objects_per_scene=args.objects_per_scene, cameras=args.cameras,
                      image_size=tuple(args.size), depth_noise=args.depth_noise,
                      grasps_per_object=args.grasps_per_object, seed=args.seed)
    s = build_scenes(args.dataset, out, cfg, device=device, progress=not args.no_progress)
    settled = sum(bool(r["settled"]) for r in s["scenes"].values())
    print(f"{len(s['scenes'])} scenes ({settled} settled): {s['grasps_kept']} of {s['grasps_carried']} carried grasps "
          f"kept (no table or neighbour collision) -> {args.out}")
    return 0
