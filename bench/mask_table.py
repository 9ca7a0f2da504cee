"""Table II analogue (simulated): mask-conditioned planning on single-view partial clouds vs full clouds, validated
in the scene.

Scenes of ``--objects-per-scene`` dev objects are dropped onto a table with Newton and rendered by the project's
Warp ray caster (depth + instance masks). For every hand and every object visible from camera 0:

* partial: plan on the object's masked depth pixels back-projected (``ObjectCloud.from_depth``, camera-facing
  PCA normals), everything else the camera sees (table, neighbours) as obstacles of the collision test;
* completed: camera 0's partial cloud completed by its free-space-consistent mirror planes
  (``warpgrasp.data.complete_view``: vertical symmetry planes scored against camera 0's depth image), same
  obstacles as partial;
* fused: the same from every camera of the scene (``--cameras``), clouds concatenated (multi-view fusion);
* full: plan on the complete surface samples of the object at its scene pose, the other objects' complete
  samples and the table as obstacles;
* isolated: the same complete samples without any obstacle (the isolated object at its scene pose), the
  denominator of the issue's target (full in the scene >= 0.5 of the isolated object's rate, held alone).

Every set of grasps is moved into the object's frame and measured against the true mesh (exact epsilon,
penetration). With ``--validate`` each valid grasp is simulated twice in Newton, paper protocol
(``warpgrasp.sim``): **in the scene** (``ValidationScene.from_scene``: the object resting on the table among its
neighbours at their poses, table and neighbours static, gravity from the start, the hand closing, lifting the
object 20 cm off the table, holding and shaking it; a hand that presses on the table or a neighbour with more
than 1 N or sinks into one deeper than 1 cm fails, phase ``collision``), and **alone** (the same object pose
against gravity, no table and no neighbours, the support spring while the fingers close: the object-only
validation of the same poses). Reported per start: valid, held in the scene, held alone, their ratio, held in
the scene over the full cloud's and over the isolated object's held alone, each with a 95 % bootstrap interval
over objects (``bench/mask_stats.py``), and the valid grasps that hit the table or a neighbour.

    python bench/mask_table.py --device cuda --scenes 16 --starts 256 --validate     # GPU size
    python bench/mask_table.py --device cpu --scenes 4 --objects-per-scene 4 --starts 64 --validate   # CPU size
    python bench/mask_table.py --device cpu --scenes 1 --starts 8 --objects-per-scene 2   # CI size

``--set FIELD=VALUE`` (repeatable, value as JSON) plans with ``PlannerConfig`` overrides, e.g. ``--set
w_obstacle=0`` for a descent blind to the obstacles; use another ``--out`` per variant (rows resume).

Rows go to ``--out``/<hand>/rows.json, written atomically after every condition (reruns resume, adding the
conditions a row lacks or holds at another ``--starts`` or without the validation); scenes to ``--out``/scenes/;
the summary with every interval to ``--out``/summary.json. Skips cleanly (exit 0) when the objects folder is absent.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mask_stats import LABELS, summarize, table  # noqa: E402
from table1 import dev_object_files, planner_overrides  # noqa: E402  (same object discovery, skips and --set)

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OBJECTS = REPO.parent / "shared" / "objects" / "dev"


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=["barrett", "schunk_svh"])
    p.add_argument("--objects", type=Path, default=DEFAULT_OBJECTS, help="folder of object meshes")
    p.add_argument("--scenes", type=int, default=4)
    p.add_argument("--objects-per-scene", type=int, default=5)
    p.add_argument("--starts", type=int, default=64)
    p.add_argument("--cameras", type=int, default=4, help="views per scene; 'partial' uses view 0, 'fused' all")
    p.add_argument("--validate", action="store_true",
                   help="Newton simulation of the valid grasps, in the scene and with the object alone")
    p.add_argument("--conditions", nargs="+", default=list(LABELS), choices=LABELS, help="clouds to plan on")
    p.add_argument("--bootstrap", type=int, default=2000, help="bootstrap draws of the intervals")
    p.add_argument("--device", default=None, help="cpu, cuda, cuda:0 (default: Warp's default)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-objects", type=int, default=None, help="first N objects only (CI)")
    p.add_argument("--out", type=Path, default=Path("warpgrasp-bench") / "mask")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE", dest="overrides",
                   help="PlannerConfig field override, value as JSON (repeatable), e.g. --set free_approach=false; "
                        "use another --out for other settings (rows resume by --out)")
    return p.parse_args(argv)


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


def _done(entry: dict | None, args) -> bool:
    """Whether a stored condition was made at these settings (same starts, validated when asked)."""
    return entry is not None and entry.get("starts") == args.starts and (not args.validate or "held_scene" in entry)


def _write_rows(path: Path, rows: dict) -> None:
    from warpgrasp.grasps import atomic_write

    atomic_write(path, lambda tmp: Path(tmp).write_text(json.dumps(rows, indent=1)))


def simulate(local, hand, validators: dict) -> dict:
    """Valid object-frame grasps simulated in the scene and alone: counts, failed phases in the scene, and the
    largest hand-obstacle force [N] and penetration [m] among valid grasps."""
    valid = local.subset(local.valid)
    out = {"held_scene": 0, "held_alone": 0, "held_both": 0, "collision": 0, "scene_failed": {},
           "obstacle_force_max": None, "obstacle_depth_max": None}
    if not len(valid):
        return out
    rs, ra = validators["scene"]().run(valid), validators["alone"]().run(valid)
    phases, n = np.unique(rs.failed_phase[~rs.success], return_counts=True)
    out.update(held_scene=int(rs.success.sum()), held_alone=int(ra.success.sum()),
               held_both=int((rs.success & ra.success).sum()), collision=int((rs.failed_phase == "collision").sum()),
               scene_failed={str(p): int(c) for p, c in zip(phases, n, strict=False)},
               capacities=rs.meta.get("capacities"))
    if rs.obstacle_force is not None:
        out.update(obstacle_force_max=float(np.nanmax(rs.obstacle_force)),
                   obstacle_depth_max=float(np.nanmax(rs.obstacle_depth)))
    return out


def run_hand(hand_name: str, scenes, cfg, args, device) -> list[dict]:
    from warpgrasp.data.completion import complete_view
    from warpgrasp.data.partial import full_clouds, measure, to_object_frame, view_clouds
    from warpgrasp.hand import Hand
    from warpgrasp.planner import Planner, PlannerConfig
    from warpgrasp.sim import ValidationConfig, ValidationScene, Validator

    rows_path = args.out / hand_name / "rows.json"
    rows = json.loads(rows_path.read_text()) if rows_path.is_file() else {}
    hand = Hand.load(hand_name)
    planner = Planner(hand, PlannerConfig(device=str(device), **planner_overrides(args.overrides)))
    sim_cfg = ValidationConfig.preset("paper")
    keys = []  # the rows of these scenes (the file may hold more, from a larger run)
    for k, sc in enumerate(scenes):
        for i, name in enumerate(sc["object_names"]):
            key = f"{k}/{i}/{name}"
            keys.append(key)
            labels = [lab for lab in args.conditions if lab != "fused" or len(sc["depth"]) > 1]
            row = rows.get(key, {"scene": k, "object": str(name)})
            if "skipped" in row or all(_done(row.get(lab), args) for lab in labels):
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
                      "full": lambda: full_clouds(sc["meshes"], sc["object_poses"], i, cfg),  # noqa: B023
                      "isolated": lambda: (full_clouds(sc["meshes"], sc["object_poses"], i, cfg)[0], None)}  # noqa: B023
            surroundings = ValidationScene.from_scene(sc, i, table_half_size=cfg.table_half_size)
            made = {}  # one validator per (object, variant), shared by its conditions (model built once)

            def validator(which, mesh=sc["meshes"][i], s=surroundings, made=made):
                if which not in made:
                    made[which] = Validator(hand, mesh, sim_cfg, device, scene=s if which == "scene" else s.alone())
                return made[which]

            validators = {w: (lambda w=w: validator(w)) for w in ("scene", "alone")}
            for label in [lab for lab in labels if not _done(row.get(lab), args)]:
                obj, obstacles = clouds[label]()
                tic = time.perf_counter()
                g = planner.plan(obj, num_starts=args.starts, seed=args.seed, obstacles=obstacles)
                local = to_object_frame(g, sc["object_poses"][i])
                entry = dict(measure(local, hand, sc["meshes"][i], planner, device=device),
                             plan_s=float(g.meta["timings"]["total_s"]),
                             obstacle_hits=int(np.asarray(g.extra["obstacle_collision"]).sum()))
                entry.pop("sim_success", None)
                entry.pop("valid_success_fraction", None)
                if args.validate:
                    entry.update(simulate(local, hand, validators))
                entry["wall_s"] = time.perf_counter() - tic
                row[label] = entry
                rows[key] = row
                _write_rows(rows_path, rows)
            held = "" if not args.validate else ", ".join(
                f"{lab} {row[lab]['held_scene']}/{row[lab]['held_alone']}" for lab in labels)
            print(f"  {hand_name} scene {k} {name}: " + ", ".join(
                f"{lab} {row[lab]['valid']}/{row[lab]['starts']} valid" for lab in labels)
                + (f"; held scene/alone {held}" if held else ""), flush=True)
        _write_rows(rows_path, rows)
    return [rows[key] for key in keys if key in rows and "skipped" not in rows[key]]


def load_scenes(args):
    """(scenes, SceneConfig, Warp device) of ``args`` (``--objects``, ``--device``, the scene settings and ``--out``,
    see :func:`make_scenes`), or None after printing why the bench skips (no objects folder)."""
    files = dev_object_files(args.objects, args.max_objects)
    if files is None:
        return None
    import warp as wp

    wp.config.quiet = True
    device = wp.get_device(args.device)
    return (*make_scenes(files, args, device), device)


def main(argv=None) -> int:
    args = parse_args(argv)
    loaded = load_scenes(args)
    if loaded is None:
        return 0
    scenes, cfg, device = loaded
    results = {h: run_hand(h, scenes, cfg, args, device) for h in args.hands}
    summary = summarize(results, reps=args.bootstrap, seed=args.seed)
    out = {"settings": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
           "device": str(device), "summary": summary}
    _write_rows(args.out / "summary.json", out)
    print()
    print(table(summary))
    what = "valid and held in Newton" if args.validate else "(not validated: run with --validate)"
    print(f"\nper start, 95 % bootstrap intervals over objects; held = {what}; scene = on the table among the "
          "neighbours, alone = the same pose without them; hits = valid grasps whose hand hit the table or a "
          "neighbour in simulation")
    print(f"device {device}; scenes {args.scenes} x {args.objects_per_scene} objects; {args.starts} starts per object")
    return 0


if __name__ == "__main__":
    sys.exit(main())
