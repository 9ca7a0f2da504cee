"""Table IV analogue: valid proportion and time per valid grasp under point noise, both bundled hands.

For sigma = 0, 2 mm, 5 mm and 1 cm, runs ``warpgrasp eval --noise-std sigma`` (:func:`warpgrasp.evaluate.evaluate`)
over ``../shared/objects/dev/``: the planner sees the object's points with Gaussian noise and normals re-estimated
from the noisy cloud (no mesh); epsilon and penetration are measured on the clean object. Prints our rows beside the
paper's (DiPGrasp Table IV, RTX 3080, valid counted after physics simulation).

    python bench/noise_table.py --device cuda --starts 2000             # the paper's setting (GPU)
    python bench/noise_table.py --device cpu --starts 8 --max-objects 1   # CI size

Reports go to ``--out``/<hand>/sigma_<mm>mm/report.json; reruns resume. Skips cleanly (exit 0) when the objects
folder is absent.

Success criteria (asserted): one complete report per (hand, sigma), valid fractions in [0, 1]. The paper's trend
(valid proportion falling with sigma) is reported, not asserted.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from table1 import dev_object_files  # noqa: E402  (same object discovery and skip messages)

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OBJECTS = REPO.parent / "shared" / "objects" / "dev"
SIGMAS = (0.0, 0.002, 0.005, 0.01)


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hands", nargs="+", default=["barrett", "schunk_svh"])
    p.add_argument("--objects", type=Path, default=DEFAULT_OBJECTS, help="folder of object meshes")
    p.add_argument("--sigmas", nargs="+", type=float, default=list(SIGMAS), help="noise levels [m]")
    p.add_argument("--starts", type=int, default=2000)
    p.add_argument("--device", default=None, help="cpu, cuda, cuda:0 (default: Warp's default)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-objects", type=int, default=None, help="first N objects only (CI)")
    p.add_argument("--out", type=Path, default=Path("warpgrasp-bench") / "noise")
    p.add_argument("--overwrite", action="store_true")
    return p.parse_args(argv)


def _label(sigma: float) -> str:
    return "no noise" if sigma == 0 else (f"s={sigma * 100:g}cm" if sigma >= 0.01 else f"s={sigma * 1e3:g}mm")


def table(results: dict[str, dict[float, dict]], sigmas, ev) -> str:
    """Rows per hand: valid proportion and seconds per valid grasp, ours and the paper's, one column per sigma."""
    width = 14
    lines = [f"{'':<30}" + "".join(f"{_label(s):>{width}}" for s in sigmas)]
    lines.append("-" * len(lines[0]))
    for hand, by_sigma in results.items():
        paper = ev.PAPER_NOISE.get(hand, {})
        lines.append(hand)

        def cell(x, scale, spec):
            return f"{'-' if x is None else format(x * scale, spec):>{width}}"

        lines.append(f"{'  valid proportion (%)':<30}" + "".join(
            cell(by_sigma[s]["valid_fraction"], 100, ".2f") for s in sigmas))
        lines.append(f"{'  paper [RTX 3080]':<30}" + "".join(
            cell(paper.get(s, (None,))[0], 100, ".2f") for s in sigmas))
        lines.append(f"{'  ave. time (s)':<30}" + "".join(
            cell(by_sigma[s]["ms_per_valid_grasp"], 1e-3, ".3f") for s in sigmas))
        lines.append(f"{'  paper [RTX 3080]':<30}" + "".join(
            cell(paper.get(s, (None, None))[1], 1, ".3f") for s in sigmas))
        lines.append(f"{'  eps (clean object)':<30}" + "".join(cell(by_sigma[s]["eps_mean"], 1, ".3f") for s in sigmas))
    return "\n".join(lines)


def main(argv=None) -> int:
    args = parse_args(argv)
    files = dev_object_files(args.objects, args.max_objects)
    if files is None:
        return 0
    import warp as wp

    from warpgrasp.hand import Hand

    ev = importlib.import_module("warpgrasp.evaluate")
    device = wp.get_device(args.device)
    results: dict[str, dict[float, dict]] = {}
    with wp.ScopedDevice(device):
        for name in args.hands:
            hand = Hand.load(name)
            planner = ev._make_planner(hand, device)
            results[name] = {}
            for sigma in args.sigmas:
                config = ev.EvalConfig(starts=args.starts, seed=args.seed, noise_std=sigma, render=False,
                                       overwrite=args.overwrite)
                out = args.out / name / f"sigma_{sigma * 1e3:g}mm" / "report.json"
                print(f"== {name}, noise {sigma * 1e3:g} mm: {len(files)} objects x {args.starts} starts on {device}")
                report = ev.evaluate(hand, files, out, config, planner=planner, device=device)
                assert set(report["objects"]) == {f.stem for f in files}
                assert 0.0 <= report["overall"]["valid_fraction"] <= 1.0
                results[name][sigma] = report["overall"]
    print()
    print(table(results, args.sigmas, ev))
    print("\nvalid = planner-valid (the paper counts valid after physics simulation); "
          "time = planning s per valid grasp")
    return 0


if __name__ == "__main__":
    sys.exit(main())
