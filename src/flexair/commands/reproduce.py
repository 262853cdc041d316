"""``flexair reproduce``: the paper's vibration-suppression experiments, results and report."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from flexair import checked
from flexair.commands.common import checked_flag, output_dir
from flexair.errors import FlexairError
from flexair.experiments import EXPERIMENTS, reproduce

FAULTS = "faults"  # the fault table (issue 10) is one more selectable part of the run


def run_fault_table(duration_s: float) -> list[dict]:
    from flexair.faults.suite import fault_rows, run_case, standard_cases

    return fault_rows([run_case(case, duration_s=duration_s) for case in standard_cases()])


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "reproduce", help="run the paper's experiments in simulation and write the report",
        description="Run every experiment of the paper's Sec. VI-B (both arms, several seeds), "
        "then write results.json, figures, report.html and report.md. Experiments: "
        + ", ".join(EXPERIMENTS))
    parser.add_argument("--quick", action="store_true",
                        help="shorter runs, one seed (every experiment still runs)")
    parser.add_argument("--only", nargs="+", metavar="NAME",
                        help="run only these experiments (vibration or manipulation)")
    parser.add_argument("--seed", type=int, default=0, help="first seed")
    parser.add_argument("--seeds", type=int, default=None,
                        help="seeds per arm (default 5, or 1 with --quick)")
    parser.add_argument("--workers", type=int, default=None, help="parallel runs (default: cores)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="output folder (default flexair-out/reproduce-DATE-TIME)")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace the folder given with --out if it holds a previous run")
    parser.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    # a new folder per run by default, so nothing of an earlier run is overwritten
    from flexair.experiments.manipulation import MANIPULATION, reproduce_manipulation

    everything = [*EXPERIMENTS, *MANIPULATION, FAULTS]
    names = args.only or everything
    unknown = [n for n in names if n not in everything]
    if unknown:
        raise FlexairError(f"--only {unknown[0]!r}: unknown experiment (experiments: "
                           f"{', '.join(everything)})")
    checked_flag("--seed", checked.seed, args.seed)
    if args.seeds is not None:
        checked_flag("--seeds", checked.integer, args.seeds, 1, 1000)
    if args.workers is not None:
        checked_flag("--workers", checked.integer, args.workers, 1, 1024)
    # validated first: a typo must not cost a previous run its folder
    default = Path("flexair-out") / f"reproduce-{time.strftime('%Y%m%d-%H%M%S')}"
    out = output_dir(args.out, default, args.overwrite)
    vibration = [n for n in names if n in EXPERIMENTS]
    manipulation = [n for n in names if n in MANIPULATION]
    started = time.perf_counter()
    manipulation_summary = None
    if manipulation:
        print(f"manipulation experiments: {', '.join(manipulation)}")
        manipulation_summary = reproduce_manipulation(manipulation, out / "manipulation",
                                                      quick=args.quick)
    fault_rows = None
    if FAULTS in names:
        print("fault cases (issue 10): thruster loss, mocap dropouts, stuck joints")
        fault_rows = run_fault_table(duration_s=4.0 if args.quick else 6.0)
        for row in fault_rows:
            print(f"  {row['robot']:>11} {row['fault']:<40} {row['outcome']}")
    summary = None
    if vibration:
        summary = reproduce(out, only=vibration, quick=args.quick, seeds=args.seeds,
                            first_seed=args.seed, workers=args.workers,
                            manipulation=manipulation_summary, faults=fault_rows)
    elapsed = time.perf_counter() - started
    print()
    for name, experiment in (summary or {}).get("experiments", {}).items():
        print(f"{name:>24}: {experiment['verdict']:<15} {experiment['verdict_explanation']}")
    for name, result in (manipulation_summary or {}).get("experiments", {}).items():
        print(f"{name:>24}: {result.get('verdict', '-'):<15} {result.get('reason', '')}")
    print(f"\nfinished in {elapsed:.0f} s")
    if summary:
        print(f"report: {summary['paths']['html']}")
        print(f"results: {out / 'results.json'}")
    if manipulation_summary:
        print(f"manipulation report: {manipulation_summary['paths']['html']}")
    return 0
