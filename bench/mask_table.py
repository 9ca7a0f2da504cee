"""Table II analogue (simulated): mask-conditioned planning on single-view partial clouds vs full clouds.

Scenes of ``--objects-per-scene`` dev objects are dropped onto a table with Newton and rendered by the project's
Warp ray caster (depth + instance masks). For every hand and every object visible from camera 0:

* partial: plan on the object's masked depth pixels back-projected (``ObjectCloud.from_depth``, camera-facing
  PCA normals), everything else the camera sees (table, neighbours) as obstacles of the collision test;
* completed: camera 0's partial cloud completed by its free-space-consistent mirror planes
  (``warpgrasp.data.complete_view``: vertical symmetry planes scored against camera 0's depth image), same
  obstacles as partial;
* fused: the same from every camera of the scene (``--cameras``), clouds concatenated (multi-view fusion);
* full: plan on the complete surface samples of the object at its scene pose, the other objects' complete
  samples and the table as obstacles.

Both sets of grasps are moved into the object's frame and measured against the true mesh: exact epsilon,
penetration, and (``--validate``) Newton simulation of the single object, paper protocol. The figure that
matters is valid-and-held per start, partial over full (target >= 70 %).

    python bench/mask_table.py --device cuda --scenes 6 --starts 256 --validate     # GPU
    python bench/mask_table.py --device cpu --scenes 1 --starts 8 --objects-per-scene 2   # CI size

``--set FIELD=VALUE`` (repeatable, value as JSON) plans with ``PlannerConfig`` overrides, e.g. ``--set
w_obstacle=0`` for a descent blind to the obstacles; use another ``--out`` per variant (rows resume).

Rows go to ``--out``/<hand>/rows.json (reruns resume, adding the conditions a row lacks); scenes to
``--out``/scenes/. Skips cleanly (exit 0) when the objects folder is absent.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from table1 import dev_object_files  # noqa: E402  (same object discovery and skip messages)

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OBJECTS = REPO.parent / "shared" / "objects" / "dev"
LABELS = ("partial", "completed", "fused", "full")


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=["barrett", "schunk_svh"])
    p.add_argument("--objects", type=Path, default=DEFAULT_OBJECTS, help="folder of object meshes")
    p.add_argument("--scenes", type=int, default=4)
    p.add_argument("--objects-per-scene", type=int, default=5)
    p.add_argument("--starts", type=int, default=64)
    p.add_argument("--cameras", type=int, default=4, help="views per scene; 'partial' uses view 0, 'fused' all")
    p.add_argument("--validate", action="store_true", help="Newton simulation of the valid grasps")
    p.add_argument("--device", default=None, help="cpu, cuda, cuda:0 (default: Warp's default)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-objects", type=int, default=None, help="first N objects only (CI)")
    p.add_argument("--out", type=Path, default=Path("warpgrasp-bench") / "mask")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE", dest="overrides",
                   help="PlannerConfig field override, value as JSON (repeatable), e.g. --set w_obstacle=0")
    args = p.parse_args(argv)
    args.config = {}
    for item in args.overrides:
        key, _, value = item.partition("=")
        try:
            args.config[key] = json.loads(value)
        except ValueError:
            args.config[key] = value
    return args


def make_scenes(files, args, device) -> list[dict]:
    """Place and render ``args.scenes`` scenes (cached under out/scenes)."""
    import trimesh

    from warpgrasp.data.scenes import SceneConfig, place_objects, render_scene
    from warpgrasp.grasps import atomic_save_npz

    cfg = SceneConfig(objects_per_scene=args.objects_per_scene, cameras=args.cameras, seed=args.seed)
    meshes = {f.stem: trimesh.load(f, force="mesh") for f in files}
    names = sorted(meshes)
    scenes = []
    for k in range(args.scenes):
        path = args.out / "scenes" / f"scene_{k:04d}.npz"
        if path.is_file():
            with np.load(path) as f:
                d = {key: f[key] for key in f.files}
        else:
            rng = np.random.default_rng([args.seed, k])
            chosen = [names[i] for i in rng.choice(len(names), min(cfg.objects_per_scene, len(names)), replace=False)]
            poses, settled = place_objects([meshes[n] for n in chosen], rng, cfg, device)
            d = dict(render_scene([meshes[n] for n in chosen], poses, cfg, rng, device), object_names=np.array(chosen),
                     object_poses=poses, settled=np.array(settled))
            atomic_save_npz(path, **d)
        d["meshes"] = [meshes[str(n)] for n in d["object_names"]]
        scenes.append(d)
    return scenes, cfg


def run_hand(hand_name: str, scenes, cfg, args, device) -> list[dict]:
    from warpgrasp.data.completion import complete_view
    from warpgrasp.data.partial import full_clouds, measure, to_object_frame, view_clouds
    from warpgrasp.hand import Hand
    from warpgrasp.planner import Planner, PlannerConfig

    rows_path = args.out / hand_name / "rows.json"
    rows = json.loads(rows_path.read_text()) if rows_path.is_file() else {}
    hand = Hand.load(hand_name)
    planner = Planner(hand, PlannerConfig(device=str(device), **args.config))
    for k, sc in enumerate(scenes):
        for i, name in enumerate(sc["object_names"]):
            key = f"{k}/{i}/{name}"
            labels = ["partial", "completed"] + (["fused"] if len(sc["depth"]) > 1 else []) + ["full"]
            row = rows.get(key, {"scene": k, "object": str(name)})
            if "skipped" in row or all(lab in row for lab in labels):
                continue
            try:
                part, obst = view_clouds(sc, 0, i, seed=args.seed)
                comp, info = complete_view(sc, 0, i, partial=part, seed=args.seed)
            except ValueError as exc:
                row["skipped"] = str(exc)
                rows[key] = row
                continue
            row["partial_points"] = len(part)
            row["completion"] = {"plane_normal": info.plane_normal.tolist(), "plane_offset": info.plane_offset,
                                 "violation": info.violation, "occluded": info.occluded,
                                 "second_plane": info.second_normal is not None,
                                 "second_violation": info.second_violation, "mirrored_points": info.mirrored_points}
            clouds = {"partial": lambda: (part, obst), "completed": lambda: (comp, obst),  # noqa: B023 (called below)
                      "fused": lambda: view_clouds(sc, list(range(len(sc["depth"]))), i, seed=args.seed),  # noqa: B023
                      "full": lambda: full_clouds(sc["meshes"], sc["object_poses"], i, cfg)}  # noqa: B023
            conditions = [(lab, clouds[lab]()) for lab in labels if lab not in row]
            for label, (obj, obstacles) in conditions:
                tic = time.perf_counter()
                g = planner.plan(obj, num_starts=args.starts, seed=args.seed, obstacles=obstacles)
                local = to_object_frame(g, sc["object_poses"][i])
                row[label] = dict(measure(local, hand, sc["meshes"][i], planner, validate=args.validate, device=device),
                                  plan_s=float(g.meta["timings"]["total_s"]), wall_s=time.perf_counter() - tic,
                                  obstacle_hits=int(np.asarray(g.extra["obstacle_collision"]).sum()))
            rows[key] = row
            rows_path.parent.mkdir(parents=True, exist_ok=True)
            rows_path.write_text(json.dumps(rows, indent=1))
            print(f"  {hand_name} scene {k} {name}: " + ", ".join(
                f"{lab} {row[lab]['valid']}/{row[lab]['starts']} valid" for lab in labels), flush=True)
    return [r for r in rows.values() if "skipped" not in r]


def pooled(rows: list[dict], label: str, validated: bool) -> dict:
    starts = sum(r[label]["starts"] for r in rows)
    valid = sum(r[label]["valid"] for r in rows)
    fc = sum(r[label]["fc"] for r in rows)
    held = sum(r[label]["sim_success"] or 0 for r in rows) if validated else None
    eps = [r[label]["eps_mean"] for r in rows if r[label]["eps_mean"] is not None]
    good = held if validated else fc
    return {"starts": starts, "valid": valid / max(starts, 1), "fc": fc / max(valid, 1),
            "eps": float(np.mean(eps)) if eps else None,
            "held": None if held is None else held / max(starts, 1), "good": good / max(starts, 1)}


def table(results: dict, validated: bool) -> str:
    head = (f"{'hand':<12}{'cloud':<9}{'objects':>8}{'starts':>8}{'valid %':>9}{'FC|valid':>9}{'eps':>7}{'held %':>8}"
            f"{'good %':>8}{'part/full':>10}")
    lines = [head, "-" * len(head)]
    for hand, rows in results.items():
        full = pooled(rows, "full", validated)
        for label in [lab for lab in LABELS if all(lab in r for r in rows)]:
            s = pooled(rows, label, validated)
            ratio = s["good"] / full["good"] if full["good"] else float("nan")
            held = "-" if s["held"] is None else f"{100 * s['held']:.1f}"
            eps = "-" if s["eps"] is None else f"{s['eps']:.3f}"
            lines.append(f"{hand:<12}{label:<9}{len(rows):>8}{s['starts']:>8}{100 * s['valid']:>9.1f}{s['fc']:>9.2f}"
                         f"{eps:>7}"
                         f"{held:>8}{100 * s['good']:>8.1f}{(f'{ratio:.2f}' if label != 'full' else ''):>10}")
    return "\n".join(lines)


def main(argv=None) -> int:
    args = parse_args(argv)
    files = dev_object_files(args.objects, args.max_objects)
    if files is None:
        return 0
    import warp as wp

    wp.config.quiet = True
    device = wp.get_device(args.device)
    scenes, cfg = make_scenes(files, args, device)
    results = {h: run_hand(h, scenes, cfg, args, device) for h in args.hands}
    summary = {h: {lab: pooled(r, lab, args.validate) for lab in LABELS if r and all(lab in x for x in r)}
               for h, r in results.items()}
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1))
    print()
    print(table(results, args.validate))
    what = "valid and held in simulation" if args.validate else "valid and in force closure on the true mesh"
    print(f"\ngood = {what}, per start; part/full = that cloud's good rate over the full cloud's (target >= 0.70 for"
          " a single view: 'partial' as seen, 'completed' mirror-completed; 'fused' back-projects every camera)")
    print(f"device {device}; scenes {args.scenes} x {args.objects_per_scene} objects; {args.starts} starts per object"
          + (f"; config {args.config}" if args.config else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
