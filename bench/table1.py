"""Table I analogue: epsilon, valid proportion and time per valid grasp of both bundled hands on the dev objects.

Runs ``warpgrasp eval`` (:func:`warpgrasp.evaluate.evaluate`) for Barrett and Schunk SVH over
``../shared/objects/dev/`` (12 YCB-style objects) and prints our rows under the paper's (DiPGrasp Table I: Barrett
eps 0.201, 67.66 % valid, 0.030 s; SVH 0.170, 26.5 %, 0.118 s; RTX 3080, valid counted after physics simulation).

    python bench/table1.py --device cuda --starts 2000            # the paper's setting (GPU)
    python bench/table1.py --device cpu --starts 8 --max-objects 1  # CI size

Reports go to ``--out``/<hand>/report.json with one .npz (and .png) per object; a rerun resumes finished objects.
Skips cleanly (exit 0) when the objects folder is absent.

Success criteria (asserted): every hand's report has all per-object, per-category and overall fields, every
planned object is in it, and valid fractions lie in [0, 1]. The paper's eps and valid proportion are targets to
report against (the "target" column), not asserted.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OBJECTS = REPO.parent / "shared" / "objects" / "dev"
PAPER_OTHERS = [("ISF (B)", 0.159, 61.9, 2.13), ("EigenGrasp (B)", 0.237, None, 18.75), ("DexGraspNet*", 0.1145, 18.0, 2.47)]
FIELDS = ("starts", "valid", "valid_fraction", "eps_mean", "eps_force_closure_fraction", "penetration_mm_mean",
          "seconds", "ms_per_valid_grasp")


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=["barrett", "schunk_svh"])
    p.add_argument("--objects", type=Path, default=DEFAULT_OBJECTS, help="folder of object meshes")
    p.add_argument("--starts", type=int, default=2000)
    p.add_argument("--device", default=None, help="cpu, cuda, cuda:0 (default: Warp's default)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-objects", type=int, default=None, help="first N objects only (CI)")
    p.add_argument("--out", type=Path, default=Path("warpgrasp-bench") / "table1")
    p.add_argument("--overwrite", action="store_true")
    p.add_argument("--no-png", action="store_true")
    return p.parse_args(argv)


def table(reports: list[dict], ev) -> str:
    """Paper rows, then for each hand its paper row and ours, with whether ours meets the paper's eps / valid."""
    head = f"{'Method':<34}{'eps':>8}{'valid (%)':>11}{'ave. time (s)':>15}  target (eps, valid)"
    lines = [head, "-" * len(head)]
    for name, eps, valid, sec in PAPER_OTHERS:
        lines.append(f"{name + ', paper':<34}{eps:>8.3f}{'/' if valid is None else f'{valid:.2f}':>11}{sec:>15.3f}")
    for rep in reports:
        ref = ev.PAPER_TABLE1.get(rep["hand"])
        o = rep["overall"]
        if ref:
            lines.append(f"{ref['method'] + ' [RTX 3080]':<34}{ref['eps']:>8.3f}{100 * ref['valid_fraction']:>11.2f}"
                         f"{ref['s_per_valid']:>15.3f}")
        eps, vf, ms = o["eps_mean"], o["valid_fraction"], o["ms_per_valid_grasp"]
        meets = "" if not ref else "  " + ", ".join(
            "n/a" if x is None else ("met" if x >= r else "below") for x, r in ((eps, ref["eps"]), (vf, ref["valid_fraction"])))
        lines.append(f"{'warpgrasp ' + rep['hand'] + ' [' + str(rep.get('device')) + ']':<34}"
                     f"{'-' if eps is None else f'{eps:.3f}':>8}{100 * vf:>11.2f}"
                     f"{'-' if ms is None else f'{ms / 1e3:.3f}':>15}{meets}")
    return "\n".join(lines)


def check(report: dict, stems: list[str]) -> None:
    """The success criteria of the module docstring."""
    assert set(report["objects"]) == set(stems), (sorted(report["objects"]), stems)
    for row in [*report["objects"].values(), *report["categories"].values(), report["overall"]]:
        missing = [k for k in FIELDS if k not in row]
        assert not missing, missing
        assert 0.0 <= row["valid_fraction"] <= 1.0
    assert report["overall"]["starts"] == report["config"]["starts"] * len(stems)


def dev_object_files(folder: Path, max_objects: int | None) -> list | None:
    """Object files in ``folder`` (the first ``max_objects``), or None after printing why the bench skips."""
    if not folder.is_dir():
        print(f"skip: objects folder {folder} not found")
        return None
    files = importlib.import_module("warpgrasp.evaluate").find_objects([folder])[:max_objects]
    if not files:
        print(f"skip: no object files in {folder}")
        return None
    return files


def main(argv=None) -> int:
    args = parse_args(argv)
    files = dev_object_files(args.objects, args.max_objects)
    if files is None:
        return 0
    import warp as wp

    from warpgrasp.hand import Hand

    ev = importlib.import_module("warpgrasp.evaluate")
    device = wp.get_device(args.device)
    config = ev.EvalConfig(starts=args.starts, seed=args.seed, render=not args.no_png, overwrite=args.overwrite)
    reports = []
    with wp.ScopedDevice(device):
        for name in args.hands:
            hand = Hand.load(name)
            print(f"== {name}: {len(files)} objects x {args.starts} starts on {device}")
            report = ev.evaluate(hand, files, args.out / name / "report.json", config, device=device)
            check(report, [f.stem for f in files])
            reports.append(report)
    print()
    print(table(reports, ev))
    print("\nvalid = planner-valid (the paper counts valid after physics simulation); time = planning s per valid grasp")
    return 0


if __name__ == "__main__":
    sys.exit(main())
