"""``flexair reproduce``: every experiment, both arms, several seeds -> results.json and a report.

Jobs (experiment x arm x seed) run in a process pool over this machine's cores, with a progress
bar. Each finished job's log is kept under ``runs/``; figures are drawn from seed 0's runs. The
verdict of each experiment is decided by the criterion stated in its definition, over all seeds.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np
from tqdm import tqdm

from flexair.analysis.summary import jsonable
from flexair.errors import FlexairError
from flexair.experiments.definitions import EXPERIMENTS, Experiment
from flexair.experiments.execute import SIGNALS, run_arm
from flexair.experiments.report import write_report

DEFAULT_SEEDS = 5
QUICK_SEEDS = 1
QUICK_SCAN = (1.0, 0.3)  # --quick: the design's stiffness and one compliant point


def _job(args: tuple) -> dict:
    name, arm_index, seed, duration, out_dir, scale, keep_series = args
    experiment = EXPERIMENTS[name]
    if arm_index >= 0:
        arm = experiment.arms[arm_index]
    elif arm_index == -1:
        arm = experiment.control_arm
    else:
        arm = experiment.controls[-2 - arm_index]
    try:
        return run_arm(experiment, arm, seed, duration, out_dir, keep_series=keep_series,
                       stiffness_scale=scale)
    except FlexairError as error:  # a run that cannot even start is recorded, not lost
        return {"experiment": name, "arm": arm.label, "role": arm.role, "seed": seed,
                "stiffness_scale": scale, "status": "failed", "reason": f"error: {error}",
                "signals": {}, "diagnostics": {}, "failed_at_s": 0.0}


def reproduce(
    out_dir: str | Path,
    *,
    only: Sequence[str] | None = None,
    quick: bool = False,
    seeds: int | None = None,
    first_seed: int = 0,
    workers: int | None = None,
    progress: bool = True,
    duration_s: float | None = None,
    scan: bool = True,
    animations: bool = True,
    manipulation: dict | None = None,
    faults: list[dict] | None = None,
) -> dict:
    """Run the experiments and write results.json, report.html, report.md and figures.

    ``duration_s`` overrides every scenario's length (tests use it to run a few seconds);
    ``scan`` adds each experiment's stiffness scan (both arms, the first seed); ``animations``
    renders the first seed's flights (GIF + stills, for the report).
    """
    names = list(only) if only else list(EXPERIMENTS)
    unknown = [n for n in names if n not in EXPERIMENTS]
    if unknown:
        raise FlexairError(f"unknown experiment {unknown[0]!r} (experiments: "
                           f"{', '.join(EXPERIMENTS)})")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    n_seeds = seeds if seeds is not None else (QUICK_SEEDS if quick else DEFAULT_SEEDS)
    seed_list = list(range(first_seed, first_seed + n_seeds))
    jobs = []
    for name in names:
        experiment = EXPERIMENTS[name]
        duration = duration_s or (experiment.quick_duration_s if quick else None)
        scales = (QUICK_SCAN if quick else experiment.stiffness_scan) if scan else ()
        for arm_index, arm in enumerate(experiment.arms):
            for seed in seed_list:
                run_dir = out_dir / "runs" / name / arm.label / f"seed{seed}"
                jobs.append((name, arm_index, seed, duration, str(run_dir), 1.0,
                             seed == seed_list[0]))
            for scale in scales:
                if scale == 1.0:
                    continue  # the main runs' first seed is the scan's 1.0 point
                run_dir = out_dir / "runs" / name / arm.label / f"stiffness{scale:g}"
                jobs.append((name, arm_index, seed_list[0], duration, str(run_dir), scale,
                             False))
        for scale in scales:
            run_dir = out_dir / "runs" / name / "control-model-p5" / f"stiffness{scale:g}"
            jobs.append((name, -1, seed_list[0], duration, str(run_dir), scale, False))
        for k, _ in enumerate(experiment.controls):
            run_dir = out_dir / "runs" / name / f"control{k}" / f"seed{seed_list[0]}"
            jobs.append((name, -2 - k, seed_list[0], duration, str(run_dir), 1.0, False))
    workers = workers or max(1, min(len(jobs), os.cpu_count() or 1))
    started = time.perf_counter()
    results: list[dict] = []
    bar = tqdm(total=len(jobs), desc="flexair reproduce", unit="run", disable=not progress)
    try:
        if workers == 1:
            for job in jobs:
                results.append(_job(job))
                bar.update()
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(_job, job) for job in jobs]
                for future in as_completed(futures):
                    results.append(future.result())
                    bar.update()
    finally:
        bar.close()
        elapsed = time.perf_counter() - started
        summary = summarise(names, results, quick=quick, seeds=seed_list, elapsed_s=elapsed)
        (out_dir / "results.json").write_text(json.dumps(jsonable(summary), indent=2) + "\n")
    if animations:
        summary["animations"] = _animate(names, results, out_dir, progress)
    if manipulation is not None:
        summary["manipulation"] = manipulation
    if faults is not None:
        summary["faults"] = faults
    summary["paths"] = write_report(summary, results, out_dir)
    (out_dir / "results.json").write_text(json.dumps(jsonable(summary), indent=2) + "\n")
    return summary


def _animate(names: list[str], results: list[dict], out_dir: Path, progress: bool) -> dict:
    """GIF and stills of each experiment's first-seed flights (both arms)."""
    from flexair.sim.log import FlightLog
    from flexair.viz.animate import animate_flight

    first = [r for r in results if r.get("series") and r.get("log_dir") and r["role"] != "control"
             and r["experiment"] in names]
    out: dict = {}
    for run in tqdm(first, desc="animations", unit="run", disable=not progress):
        target = out_dir / "animations" / f"{run['experiment']}-{run['arm']}.gif"
        try:
            animation = animate_flight(FlightLog.load(run["log_dir"]), target, max_frames=40,
                                       stills=3, width=400, height=300)
        except (FlexairError, OSError, ValueError) as error:
            out.setdefault(run["experiment"], {})[run["arm"]] = {"error": str(error)}
            continue
        out.setdefault(run["experiment"], {})[run["arm"]] = {
            "gif": str(animation.path.relative_to(out_dir)),
            "stills": [str(p) for p in animation.stills],
            "renderer": animation.renderer,
        }
    return out


def _spread(values: list[float | None]) -> dict:
    finite = [v for v in values if v is not None and np.isfinite(v)]
    if not finite:
        return {"median": None, "min": None, "max": None, "n": 0}
    return {"median": float(np.median(finite)), "min": float(np.min(finite)),
            "max": float(np.max(finite)), "n": len(finite)}


def summarise(names: list[str], results: list[dict], *, quick: bool, seeds: list[int],
              elapsed_s: float) -> dict:
    experiments = {}
    for name in names:
        experiment = EXPERIMENTS[name]
        mine = [r for r in results if r["experiment"] == name]
        main = [r for r in mine if r.get("stiffness_scale", 1.0) == 1.0 and r["role"] != "control"]
        experiments[name] = summarise_experiment(experiment, main)
        experiments[name]["stiffness_scan"] = summarise_scan(experiment, mine, seeds[0])
        experiments[name]["controls"] = summarise_controls(experiment, mine, seeds[0])
    return {
        "quick": quick,
        "seeds": seeds,
        "elapsed_s": elapsed_s,
        "experiments": experiments,
    }


def summarise_experiment(experiment: Experiment, runs: list[dict]) -> dict:
    baseline, proposed = experiment.arms
    by_arm = {arm.label: sorted([r for r in runs if r["arm"] == arm.label],
                                key=lambda r: r["seed"]) for arm in experiment.arms}
    arms = {}
    for arm in experiment.arms:
        arm_runs = by_arm[arm.label]
        signals = {}
        for signal in SIGNALS:
            amplitudes = [r["signals"].get(signal, {}).get("peak_amplitude") for r in arm_runs]
            frequencies = [r["signals"].get(signal, {}).get("peak_frequency_hz")
                           for r in arm_runs]
            signals[signal] = {"peak_amplitude": _spread(amplitudes),
                               "peak_frequency_hz": _spread(frequencies),
                               "per_seed": amplitudes}
        arms[arm.label] = {
            "role": arm.role,
            "settings": arm.controller,
            "status": [r["status"] for r in arm_runs],
            "reasons": [r["reason"] for r in arm_runs],
            "failed_at_s": [r.get("failed_at_s") for r in arm_runs],
            "signals": signals,
            "lambda5_mean": _spread([r["diagnostics"].get("lambda5_mean") for r in arm_runs]),
            "nullspace_norm_mean": _spread([r["diagnostics"].get("nullspace_norm_mean")
                                            for r in arm_runs]),
            "saturated_fraction": _spread([r["diagnostics"].get("saturated_fraction")
                                           for r in arm_runs]),
            "shape": [r.get("shape") or {} for r in arm_runs],
        }
    reductions = {}
    for signal in SIGNALS:
        paired = []
        for b, p in zip(by_arm[baseline.label], by_arm[proposed.label], strict=False):
            base = b["signals"].get(signal, {}).get("peak_amplitude")
            prop = p["signals"].get(signal, {}).get("peak_amplitude")
            if base and prop is not None and base > 0:
                paired.append(100.0 * (1.0 - prop / base))
        reductions[signal] = {**_spread(paired), "per_seed": paired}
    verdict, explanation = _verdict(experiment, arms, reductions, by_arm)
    paper = {s: {"baseline": f.baseline, "proposed": f.proposed, "frequency_hz": f.frequency_hz,
                 "reduction_percent": (100.0 * (1 - f.proposed / f.baseline)
                                       if f.baseline and f.proposed is not None else None),
                 "note": f.note}
             for s, f in experiment.paper.items()}
    return {
        "title": experiment.title,
        "robot": experiment.robot,
        "scenario": experiment.scenario.summary,
        "band_hz": list(experiment.band_hz),
        "criterion": experiment.criterion,
        "paper_outcome": experiment.paper_outcome,
        "paper": paper,
        "arms": arms,
        "reduction_percent": reductions,
        "verdict": verdict,
        "verdict_explanation": explanation,
        "mechanism": _mechanism(experiment),
    }


def _mechanism(experiment: Experiment) -> dict | None:
    from flexair.experiments.mechanism import sensitivity_text, twist_sensitivity

    try:
        result = twist_sensitivity(experiment.robot, experiment.morphed_joints)
    except FlexairError as error:
        return {"error": str(error)}
    return {**result, "text": sensitivity_text(result)}


def summarise_controls(experiment: Experiment, runs: list[dict], seed: int) -> list[dict]:
    """The control arms at the first seed, beside that seed's baseline."""
    baseline = next((r for r in runs if r["arm"] == experiment.arms[0].label
                     and r["seed"] == seed and r.get("stiffness_scale", 1.0) == 1.0), None)
    rows = []
    for arm in experiment.controls:
        r = next((r for r in runs if r["arm"] == arm.label), None)
        if r is None:
            continue
        row = {"arm": arm.label, "status": r["status"], "reason": r["reason"],
               "lambda5_mean": r["diagnostics"].get("lambda5_mean")}
        for s in SIGNALS:
            peak = r["signals"].get(s, {}).get("peak_amplitude")
            base = baseline["signals"].get(s, {}).get("peak_amplitude") if baseline else None
            row[f"{s}_peak"] = peak
            row[f"{s}_reduction_percent"] = (100.0 * (1 - peak / base)
                                             if base and peak is not None else None)
        row["baseline_lambda5_mean"] = (baseline["diagnostics"].get("lambda5_mean")
                                        if baseline else None)
        rows.append(row)
    return rows


def summarise_scan(experiment: Experiment, runs: list[dict], seed: int) -> list[dict]:
    """Per stiffness scale (first seed): each arm's peaks and status, and the reductions."""
    rows = []
    scales = sorted({r.get("stiffness_scale", 1.0) for r in runs if r["seed"] == seed},
                    reverse=True)
    for scale in scales:
        at = [r for r in runs if r["seed"] == seed and r.get("stiffness_scale", 1.0) == scale]
        by_arm = {r["arm"]: r for r in at}
        row = {"stiffness_scale": scale, "arms": {}}
        for arm in (*experiment.arms, experiment.control_arm):
            r = by_arm.get(arm.label)
            if r is None:
                continue
            row["arms"][arm.label] = {
                "status": r["status"], "reason": r["reason"],
                **{f"{s}_peak": r["signals"].get(s, {}).get("peak_amplitude") for s in SIGNALS},
                **{f"{s}_frequency_hz": r["signals"].get(s, {}).get("peak_frequency_hz")
                   for s in SIGNALS},
                **{f"{s}_growth": r["signals"].get(s, {}).get("growth_ratio") for s in SIGNALS},
            }
        baseline, proposed = (a.label for a in experiment.arms)
        if baseline in row["arms"] and proposed in row["arms"]:
            for s in SIGNALS:
                b = row["arms"][baseline][f"{s}_peak"]
                p = row["arms"][proposed][f"{s}_peak"]
                row[f"{s}_reduction_percent"] = (100.0 * (1 - p / b) if b and p is not None
                                                 else None)
        rows.append(row)
    return rows


def _verdict(experiment: Experiment, arms: dict, reductions: dict, by_arm: dict
             ) -> tuple[str, str]:
    baseline, proposed = experiment.arms
    base_runs, prop_runs = by_arm[baseline.label], by_arm[proposed.label]
    if not base_runs or not prop_runs:
        return "not-run", "no runs"
    # a run that flew to the end but not in the commanded shape compares nothing of the paper's
    off_shape = [f"{r['arm']} seed {r['seed']}: {r['shape']['reason']}"
                 for r in (*base_runs, *prop_runs)
                 if r.get("status") == "ok" and not (r.get("shape") or {}).get("reached", False)]
    if off_shape:
        return "invalid", ("the commanded shape was not reached, so the arms compare nothing "
                           "of the paper's: " + "; ".join(off_shape))
    if experiment.kind == "takeoff":
        hits = 0
        for b, p in zip(base_runs, prop_runs, strict=False):
            b_roll = b["signals"].get("psi_roll", {}).get("peak_amplitude")
            p_roll = p["signals"].get("psi_roll", {}).get("peak_amplitude")
            base_worse = b["status"] != "ok" or (b_roll is not None and p_roll
                                                 and b_roll >= 2 * p_roll)
            if base_worse and p["status"] == "ok":
                hits += 1
        n = min(len(base_runs), len(prop_runs))
        text = (f"{hits} of {n} seeds: the fast-Q arm failed or oscillated at least twice as "
                "much while the slow-Q arm flew")
        return _grade(hits, n), text
    band = experiment.band_hz
    hits = 0
    n = min(len(base_runs), len(prop_runs))
    for k in range(n):
        ok = True
        for signal in SIGNALS:
            b = base_runs[k]["signals"].get(signal, {})
            p = prop_runs[k]["signals"].get(signal, {})
            if not b.get("peak_amplitude") or p.get("peak_amplitude") is None:
                ok = False
                continue
            reduction = 100.0 * (1 - p["peak_amplitude"] / b["peak_amplitude"])
            f = b.get("peak_frequency_hz")
            if reduction < 50.0 or f is None or not band[0] <= f <= band[1]:
                ok = False
        hits += ok
    text = (f"{hits} of {n} seeds met the criterion (both signals reduced by >= 50 %, baseline "
            f"peak within {band[0]:g}-{band[1]:g} Hz)")
    return _grade(hits, n), text


def _grade(hits: int, n: int) -> str:
    if n and hits == n:
        return "reproduced"
    if hits * 2 > n:
        return "partial"
    return "not-reproduced"
