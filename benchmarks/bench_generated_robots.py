"""Every generated robot the thrust objective flies, the default objective flies too (issue 14).

Generates robots with ``flexair.description.generate`` (seeds 0..N-1), writes each as a robot
file and loads it back, and flies it from the air (hover, --air seconds) and from the ground
(take off to 1 m and hold, --ground seconds) with the thrust objective and with the candidate
(default: regulated-difference), same seed. Limits and the thrust band: flexair.bench.generated.
Prints one line per robot and the counts: robots the baseline holds, of those the candidate
holds, and of those whose every thruster's mean thrust is within the band of the baseline's; then
the range of the candidate/baseline mean-thrust ratio (the tracked thruster, every thruster).

    nice -n 10 .venv/bin/python benchmarks/bench_generated_robots.py [--robots 50] [--workers 2]
        [--candidate regulated-difference|thrust-difference] [--air 30] [--ground 15]
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from functools import partial

from flexair.bench.generated import (
    MAX_POSITION_RMS_M,
    MAX_TILT_RAD,
    THRUST_BAND,
    compare,
    thrust_ratio_band,
)


def _line(r: dict) -> str:
    def cell(flight: dict) -> str:
        return (f"{'ok ' if flight['holds'] else 'NO '}{flight['max_tilt_rad']:.3f}/"
                f"{flight['position_rms_m']:.3f}")
    parts = [f"{r['seed']:>4} {r['flexible']:<5} {'vec' if r['vectoring'] else 'fix'} "
             f"{r['hover_ratio']:.2f}"]
    for where in ("air", "ground"):
        f = r["flights"][where]
        parts.append(f"{where}: base {cell(f['baseline'])} cand {cell(f['candidate'])}")
    worst = r["worst_thrust_ratio"]
    parts.append(f"worst thrust ratio {worst:.2f}" if worst is not None else "")
    return "  ".join(parts)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=50)
    parser.add_argument("--first", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--candidate", default="regulated-difference")
    parser.add_argument("--air", type=float, default=30.0)
    parser.add_argument("--ground", type=float, default=15.0)
    parser.add_argument("--json", help="write every robot's figures to this file")
    args = parser.parse_args()
    job = partial(compare, candidate=args.candidate, air_s=args.air, ground_s=args.ground)
    seeds = range(args.first, args.first + args.robots)
    print(f"limits: tilt <= {MAX_TILT_RAD} rad and position RMS <= {MAX_POSITION_RMS_M} m after "
          f"settling; mean thrust within +-{THRUST_BAND:.0%} (+0.5 N) of the baseline's")
    print("seed  kind  rotors ratio  (tilt/position-rms per flight)")
    results = []
    with ProcessPoolExecutor(args.workers) as pool:
        for result in pool.map(job, seeds):
            results.append(result)
            print(_line(result), flush=True)
    flown = [r for r in results if r["baseline_holds"]]
    kept = [r for r in flown if r["candidate_holds"]]
    banded = [r for r in kept if r["thrust_within_band"]]
    print(f"robots: {len(results)}; the thrust objective holds {len(flown)} (air {args.air:g} s "
          f"and ground {args.ground:g} s); {args.candidate} holds {len(kept)} of those; mean "
          f"thrust of every thruster within the band in {len(banded)} of those")
    for label, tracked_only in (("the tracked (flexible-link) thruster", True),
                                ("every thruster", False)):
        band = thrust_ratio_band(kept, tracked_only)
        text = f"{band[0]:.2f}-{band[1]:.2f}" if band else "-"
        print(f"mean thrust of {label}, {args.candidate} / thrust, over those flights: {text}")
    lost = [r["seed"] for r in flown if not r["candidate_holds"]]
    if lost:
        print(f"lost by {args.candidate}: seeds {lost}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(results, handle, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
