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
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from flexair.analysis.flight import SIGNALS
from flexair.analysis.summary import jsonable
from flexair.errors import FlexairError
from flexair.experiments.definitions import EXPERIMENTS, Arm, Experiment
from flexair.experiments.execute import run_arm
from flexair.experiments.mechanism import mechanism_rule
from flexair.experiments.report import write_report
from flexair.experiments.verdicts import experiment_verdict, paper_reference

DEFAULT_SEEDS = 5
QUICK_SEEDS = 1
QUICK_SCAN = (1.0, 0.5)  # --quick: the design's stiffness and one more compliant point


@dataclass(frozen=True)
class Job:
    """One flight of ``flexair reproduce``: an arm of an experiment at a seed and stiffness."""

    experiment: str
    arm: Arm
    seed: int
    duration_s: float | None
    run_dir: str
    stiffness_scale: float = 1.0
    keep_series: bool = False


def _job(job: Job) -> dict:
    experiment = EXPERIMENTS[job.experiment]
    try:
        return run_arm(experiment, job.arm, job.seed, job.duration_s, job.run_dir,
                       keep_series=job.keep_series, stiffness_scale=job.stiffness_scale)
    except FlexairError as error:  # a run that cannot even start is recorded, not lost
        return {"experiment": job.experiment, "arm": job.arm.label, "role": job.arm.role,
                "seed": job.seed, "stiffness_scale": job.stiffness_scale, "status": "failed",
                "reason": f"error: {error}", "signals": {}, "diagnostics": {},
                "failed_at_s": 0.0}


def experiment_jobs(experiment: Experiment, seeds: list[int], duration_s: float | None,
                    scales: tuple[float, ...], out_dir: Path) -> list[Job]:
    """Both arms and the equal-operating-point controls on every seed; the stiffness scan and
    the mechanism arms (one feedback path cut at a time) at the first seed."""
    name, first = experiment.name, seeds[0]
    runs = out_dir / "runs" / name
    jobs = [Job(name, arm, seed, duration_s, str(runs / arm.label / f"seed{seed}"),
                keep_series=seed == first and arm.role != "control")
            for arm in (*experiment.arms, *experiment.controls) for seed in seeds]
    for arm in experiment.arms:
        jobs += [Job(name, arm, first, duration_s, str(runs / arm.label / f"stiffness{s:g}"), s)
                 for s in scales if s != 1.0]  # the main runs' first seed is the 1.0 point
    control = experiment.control_arm
    jobs += [Job(name, control, first, duration_s,
                 str(runs / "control-model-p5" / f"stiffness{s:g}"), s)
             for s in sorted({1.0, *scales}, reverse=True)]
    for path, arm in experiment.mechanism_arms.items():
        if arm.label != control.label:  # the model-pose cut is the scan's 1.0 point
            jobs.append(Job(name, arm, first, duration_s,
                            str(runs / f"mechanism-{path}" / f"seed{first}")))
    return jobs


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
    jobs: list[Job] = []
    for name in names:
        experiment = EXPERIMENTS[name]
        duration = duration_s or (experiment.quick_duration_s if quick else None)
        scales = (QUICK_SCAN if quick else experiment.stiffness_scan) if scan else ()
        jobs += experiment_jobs(experiment, seed_list, duration, scales, out_dir)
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
    """Per experiment: both arms of the first seed side by side, at the flight's own pace, over
    the few seconds around the baseline's largest lambda5 oscillation (``flexair.viz.vibration``).
    """
    from flexair.description import load_robot
    from flexair.viz.vibration import largest_oscillation_window, render_vibration

    out: dict = {}
    for name in tqdm(names, desc="animations", unit="experiment", disable=not progress):
        experiment = EXPERIMENTS[name]
        runs = [next((r for r in results if r["experiment"] == name and r["arm"] == arm.label
                      and r.get("series") and r.get("qpos_file")), None)
                for arm in experiment.arms]
        if any(r is None for r in runs):
            continue
        baseline = runs[0]
        try:
            t = np.array(baseline["series"]["t"])
            window = largest_oscillation_window(t, np.array(baseline["series"]["lambda5"]),
                                                tuple(baseline["window_s"]))
            animation = render_vibration(
                load_robot(experiment.robot), [(r["arm"], Path(r["qpos_file"])) for r in runs],
                window, out_dir / "animations" / f"{name}-vibration.gif", title="")
        except (FlexairError, OSError, ValueError) as error:
            out[name] = {"error": str(error)}
            continue
        out[name] = {"gif": str(animation.path.relative_to(out_dir)),
                     "still": str(animation.still), "window_s": list(animation.window_s),
                     "fps": animation.fps, "frames": animation.frames,
                     "size_px": list(animation.size_px), "renderer": animation.renderer,
                     "arms": [r["arm"] for r in runs]}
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
        main = [r for r in mine if r.get("stiffness_scale", 1.0) == 1.0]
        experiments[name] = summarise_experiment(experiment, main)
        experiments[name]["stiffness_scan"] = summarise_scan(experiment, mine, seeds[0])
        experiments[name]["controls"] = summarise_controls(experiment, main)
        experiments[name]["mechanism_measured"] = summarise_mechanism(experiment, main,
                                                                      seeds[0])
    return {
        "quick": quick,
        "seeds": seeds,
        "elapsed_s": elapsed_s,
        "experiments": experiments,
    }


SIGNAL_FIGURES = ("peak_amplitude", "peak_frequency_hz", "paper_window_peak_amplitude",
                  "paper_window_peak_frequency_hz", "half_peak_to_peak",
                  "high_percentile_amplitude")


def summarise_experiment(experiment: Experiment, runs: list[dict]) -> dict:
    """Per arm (over seeds), the paired reductions and the verdict by the declared rules."""
    baseline, proposed = experiment.arms
    by_arm = {arm.label: sorted([r for r in runs if r["arm"] == arm.label],
                                key=lambda r: r["seed"]) for arm in experiment.arms}
    arms = {}
    for arm in experiment.arms:
        arm_runs = by_arm[arm.label]
        signals = {}
        for signal in SIGNALS:
            values = {figure: [r["signals"].get(signal, {}).get(figure) for r in arm_runs]
                      for figure in SIGNAL_FIGURES}
            signals[signal] = {**{figure: _spread(v) for figure, v in values.items()},
                               "per_seed": values["peak_amplitude"]}
        arms[arm.label] = {
            "role": arm.role,
            "settings": arm.controller,
            "seeds": [r["seed"] for r in arm_runs],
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
    verdict, explanation, outcomes = experiment_verdict(experiment, runs)
    reductions = {}
    for signal in SIGNALS:
        paired = []
        for b, p in zip(by_arm[baseline.label], by_arm[proposed.label], strict=False):
            base = b["signals"].get(signal, {}).get("peak_amplitude")
            prop = p["signals"].get(signal, {}).get("peak_amplitude")
            if base and prop is not None and base > 0:
                paired.append(100.0 * (1.0 - prop / base))
        reductions[signal] = {**_spread(paired), "per_seed": paired}
    paper = {s: {"baseline": f.baseline, "proposed": f.proposed, "frequency_hz": f.frequency_hz,
                 "reduction_percent": (100.0 * (1 - f.proposed / f.baseline)
                                       if f.baseline and f.proposed is not None else None),
                 "note": f.note}
             for s, f in experiment.paper.items()}
    reference = paper_reference(experiment)
    return {
        "title": experiment.title,
        "robot": experiment.robot,
        "scenario": experiment.scenario.summary,
        "band_hz": list(experiment.band_hz),
        "window_s": list(experiment.scenario.analysis_window_s or ()),
        "paper_window_s": list(experiment.paper_window_s or ()),
        "criterion": experiment.criterion,
        "amplitude_floor": {s: reference.amplitude_floor(s) for s in SIGNALS},
        "paper_outcome": experiment.paper_outcome,
        "paper": paper,
        "arms": arms,
        "reduction_percent": reductions,
        "verdict": verdict.value,
        "verdict_explanation": explanation,
        "seed_outcomes": [asdict(o) for o in outcomes],
        "mechanism": _mechanism(experiment),
    }


def _mechanism(experiment: Experiment) -> dict | None:
    from flexair.experiments.mechanism import sensitivity_text, twist_sensitivity

    try:
        result = twist_sensitivity(experiment.robot, experiment.morphed_joints)
    except FlexairError as error:
        return {"error": str(error)}
    return {**result, "text": sensitivity_text(result)}


def summarise_controls(experiment: Experiment, runs: list[dict]) -> list[dict]:
    """Each control arm on every seed, beside that seed's baseline."""
    baselines = {r["seed"]: r for r in runs if r["arm"] == experiment.arms[0].label}
    rows = []
    for arm in experiment.controls:
        for r in sorted((r for r in runs if r["arm"] == arm.label), key=lambda r: r["seed"]):
            baseline = baselines.get(r["seed"])
            row = {"arm": arm.label, "seed": r["seed"], "status": r["status"],
                   "reason": r["reason"], "lambda5_mean": r["diagnostics"].get("lambda5_mean"),
                   "shape_reached": (r.get("shape") or {}).get("reached")}
            for s in SIGNALS:
                peak = r["signals"].get(s, {}).get("peak_amplitude")
                base = (baseline["signals"].get(s, {}).get("peak_amplitude") if baseline
                        else None)
                row[f"{s}_peak"] = peak
                row[f"{s}_reduction_percent"] = (100.0 * (1 - peak / base)
                                                 if base and peak is not None else None)
            row["baseline_lambda5_mean"] = (baseline["diagnostics"].get("lambda5_mean")
                                            if baseline else None)
            rows.append(row)
    return rows


def summarise_mechanism(experiment: Experiment, runs: list[dict], seed: int) -> dict:
    """The measured mechanism: the first seed's baseline beside its one-path-cut arms."""
    def at_seed(label: str) -> dict | None:
        return next((r for r in runs if r["arm"] == label and r["seed"] == seed), None)

    cuts = {path: at_seed(arm.label) for path, arm in experiment.mechanism_arms.items()}
    floors = {s: paper_reference(experiment).amplitude_floor(s) for s in SIGNALS}
    return mechanism_rule(at_seed(experiment.arms[0].label), cuts, floors)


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
