"""Why planning in table scenes falls short (issue 21): where each start stops, and where the valid grasps touch.

For every hand and every object of ``bench/mask_table.py``'s scenes (the same scene files, ``--out``/scenes), plans
the object's full surface among the rest of the scene (``full``) and, for comparison, the same pose with no
obstacle (``isolated``), every roll hypothesis kept (``hypotheses="all"``), and reports:

* **per start, the last stage its best hypothesis reached** (:data:`STAGES`, in pipeline order): ``not_free`` (no
  free approach corridor), ``dropped`` (the open hand collides at the start), ``not_converged``, ``box`` (object
  points in a link shape), ``self`` (self collision), ``few_links`` (fewer than ``min_contact_links`` links touch),
  ``no_closure`` (epsilon <= ``min_epsilon``), ``obstacle`` (hits or comes within ``obstacle_clearance`` of the
  table or a neighbour), ``other`` (the remaining validity criteria: penetration, the hold stage's admission) and
  ``valid``;
* **per valid grasp, where it touches**: the heights of its contact samples (hand samples within
  ``--contact-mm`` of the true mesh at the grasp) above the object's lowest point, over the object's height (0 = the
  bottom, 1 = the top), as the lowest and the median contact;
* with ``--validate``, the valid grasps simulated in the scene (paper protocol, ``ValidationScene.from_scene``, as
  ``bench/mask_table.py``) or alone for ``isolated``: held or the phase that failed, and the contact heights of
  the held grasps against the failed ones.

    python bench/scene_why.py --hands barrett schunk_svh --starts 16            # planning only, about 3 min a hand
    python bench/scene_why.py --hands schunk_svh --starts 16 --validate --objects-per-scene 4 --scenes 4

Rows (every start's stage, every valid grasp's heights and outcome) go to ``--out``/why_<hand>.json; the scenes
are read from (or made into) ``--out``/scenes, so ``--out`` of a ``mask_table.py`` run reuses its scenes. Skips
cleanly (exit 0) when the objects folder is absent. Session 18 of ``bench/NOTES.md`` has what it found.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mask_table import DEFAULT_OBJECTS, load_scenes  # noqa: E402  (the same scenes)
from table1 import planner_overrides  # noqa: E402  (the same --set)

STAGES = ("not_free", "dropped", "not_converged", "box", "self", "few_links", "no_closure", "obstacle", "other",
          "valid")
"""Where a hypothesis stops, in pipeline order: a start's stage is the latest its hypotheses reached."""


def hypothesis_stages(extra: dict, valid: np.ndarray, min_contact_links: int, min_epsilon: float) -> np.ndarray:
    """(H,) str the stage of :data:`STAGES` at which each hypothesis stopped, from the GraspSet columns ``extra``
    (``start_free``, ``start_dropped``, ``converged``, ``box_points``, ``self_collisions``, ``contact_links``,
    ``eps``, ``obstacle_collision``; a missing column fails no hypothesis) and ``valid`` (H,) bool: the earliest
    failed criterion, ``other`` for an invalid hypothesis that fails none of them."""
    H = len(valid)

    def col(name, default):
        return np.asarray(extra[name]) if name in extra else np.full(H, default)

    failed = [("not_free", ~col("start_free", True).astype(bool)),
              ("dropped", col("start_dropped", False).astype(bool)),
              ("not_converged", ~col("converged", True).astype(bool)), ("box", col("box_points", 0) > 0),
              ("self", col("self_collisions", 0) > 0),
              ("few_links", col("contact_links", min_contact_links) < min_contact_links),
              ("no_closure", col("eps", np.inf) <= min_epsilon),
              ("obstacle", col("obstacle_collision", False).astype(bool))]
    out = np.full(H, "other", dtype=object)
    for name, bad in reversed(failed):  # the earliest failure wins
        out[bad] = name
    out[np.asarray(valid, bool)] = "valid"
    return out


def start_stages(stages: np.ndarray, rolls: int) -> np.ndarray:
    """(S,) str the latest stage of :data:`STAGES` among each start's ``rolls`` consecutive hypotheses (H = S rolls)."""
    rank = {s: i for i, s in enumerate(STAGES)}
    r = np.vectorize(rank.__getitem__)(stages.reshape(-1, rolls))
    return np.asarray(STAGES, dtype=object)[r.max(axis=1)]


def contact_heights(points: np.ndarray, mesh, contact: float) -> tuple[float, float]:
    """(lowest, median) height of the hand samples ``points`` (P, 3) within ``contact`` [m] of ``mesh`` (scene
    frame), above the mesh's lowest point over its height; (nan, nan) when none is that close."""
    import trimesh

    d = np.abs(trimesh.proximity.signed_distance(mesh, np.asarray(points, np.float64)))
    near = np.asarray(points)[d <= contact]
    if not len(near):
        return float("nan"), float("nan")
    z0, z1 = mesh.bounds[:, 2]
    h = (near[:, 2] - z0) / max(z1 - z0, 1e-9)
    return float(h.min()), float(np.median(h))


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=["barrett", "schunk_svh"])
    p.add_argument("--objects", type=Path, default=DEFAULT_OBJECTS, help="folder of object meshes")
    p.add_argument("--scenes", type=int, default=4)
    p.add_argument("--objects-per-scene", type=int, default=4)
    p.add_argument("--cameras", type=int, default=4, help="views per scene (only for making new scene files)")
    p.add_argument("--starts", type=int, default=16)
    p.add_argument("--conditions", nargs="+", default=["full", "isolated"], choices=["full", "isolated"])
    p.add_argument("--validate", action="store_true", help="simulate the valid grasps (paper protocol)")
    p.add_argument("--contact-mm", type=float, default=4.0, help="hand samples this near the mesh are contacts")
    p.add_argument("--device", default=None, help="cpu, cuda, cuda:0 (default: Warp's default)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-objects", type=int, default=None, help="first N objects only (CI)")
    p.add_argument("--out", type=Path, default=Path("warpgrasp-bench") / "mask")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE", dest="overrides",
                   help="PlannerConfig override (value as JSON), repeatable")
    return p.parse_args(argv)


def run_hand(hand_name: str, scenes, cfg, args, device) -> list[dict]:
    """Rows of one hand: per object and condition, the start stages and the valid grasps' heights and outcomes."""
    from warpgrasp import transforms as tf
    from warpgrasp.data.partial import full_clouds, to_object_frame
    from warpgrasp.hand import Hand
    from warpgrasp.planner import Planner, PlannerConfig, _best_hypotheses  # the planner's own pick per start
    from warpgrasp.sim import ValidationConfig, ValidationScene, Validator

    hand = Hand.load(hand_name)
    planner = Planner(hand, PlannerConfig(device=str(device), **planner_overrides(args.overrides)))
    pcfg = planner.config
    rows = []
    for k, sc in enumerate(scenes):
        for i, name in enumerate(sc["object_names"]):
            mesh = sc["meshes"][i].copy().apply_transform(tf.pose_to_matrix(np.asarray(sc["object_poses"][i],
                                                                                         np.float64)))
            obj, obstacles = full_clouds(sc["meshes"], sc["object_poses"], i, cfg)
            surroundings = ValidationScene.from_scene(sc, i, table_half_size=cfg.table_half_size) if args.validate \
                else None
            for cond in args.conditions:
                g = planner.plan(obj, num_starts=args.starts, seed=args.seed,
                                 obstacles=obstacles if cond == "full" else None, hypotheses="all")
                K = len(g) // args.starts
                stages = hypothesis_stages(g.extra, g.valid, pcfg.min_contact_links, pcfg.min_epsilon)
                starts = start_stages(stages, K)
                pick = _best_hypotheses(np.asarray(g.valid), np.asarray(g.extra["eps"]), np.asarray(g.energy), K)
                chosen = g.subset(pick[np.asarray(g.valid)[pick]])  # the grasps plan() returns as valid
                pts, _ = hand.surface_points(chosen.wrist_pose, chosen.joint_positions) if len(chosen) else ([], None)
                heights = [contact_heights(p, mesh, args.contact_mm / 1000) for p in pts]
                row = {"scene": k, "object": str(name), "condition": cond, "starts": args.starts, "rolls": K,
                       "start_stage": starts.tolist(),
                       "valid": [{"lowest": lo, "median": md} for lo, md in heights]}
                if args.validate and len(chosen):
                    local = to_object_frame(chosen, sc["object_poses"][i])
                    scene = surroundings if cond == "full" else surroundings.alone()
                    validator = Validator(hand, sc["meshes"][i], ValidationConfig.preset("paper"), device, scene=scene)
                    r = validator.run(local)
                    for v, ok, phase in zip(row["valid"], r.success, r.failed_phase, strict=True):
                        v["held"], v["failed_phase"] = bool(ok), str(phase)
                rows.append(row)
                counts = {s: int((starts == s).sum()) for s in STAGES if (starts == s).any()}
                print(f"  {hand_name} scene {k} {name} {cond}: {counts}", flush=True)
    return rows


def summary_table(rows_by_hand: dict) -> str:
    """Per hand and condition: share of starts per stage, and the valid grasps' contact heights (medians of the
    per-grasp lowest and median contact), split by held / failed when simulated."""
    lines = [f"{'hand':12s} {'cloud':9s} {'starts':>6s}  " + " ".join(f"{s[:10]:>10s}" for s in STAGES)]
    notes = []
    for hand, rows in rows_by_hand.items():
        for cond in dict.fromkeys(r["condition"] for r in rows):
            mine = [r for r in rows if r["condition"] == cond]
            st = np.concatenate([r["start_stage"] for r in mine])
            lines.append(f"{hand[:12]:12s} {cond:9s} {len(st):6d}  " +
                         " ".join(f"{np.mean(st == s):10.2f}" for s in STAGES))
            grasps = [v for r in mine for v in r["valid"]]
            for label, sel in (("all valid", grasps), ("held", [v for v in grasps if v.get("held") is True]),
                               ("not held", [v for v in grasps if v.get("held") is False])):
                if not sel:  # held / not held stay empty without --validate
                    continue
                lo = np.nanmedian([v["lowest"] for v in sel])
                md = np.nanmedian([v["median"] for v in sel])
                notes.append(f"{hand[:12]:12s} {cond:9s} {label:9s} {len(sel):4d} grasps: contact height (share of "
                             f"the object's) lowest {lo:.2f}, median {md:.2f}")
    return "\n".join(lines + [""] + notes)


def main(argv=None) -> int:
    args = parse_args(argv)
    loaded = load_scenes(args)
    if loaded is None:
        return 0
    scenes, cfg, device = loaded
    from warpgrasp.grasps import atomic_write

    out = {}
    for hand in args.hands:
        out[hand] = run_hand(hand, scenes, cfg, args, device)
        atomic_write(args.out / f"why_{Path(hand).name}.json",
                     lambda tmp, rows=out[hand]: Path(tmp).write_text(json.dumps(rows, indent=1)))
    print()
    print(summary_table(out))
    print(f"\nshare of starts whose best hypothesis stopped at each stage; device {device}; "
          f"{args.scenes} scenes x {args.objects_per_scene} objects; {args.starts} starts")
    return 0


if __name__ == "__main__":
    sys.exit(main())
