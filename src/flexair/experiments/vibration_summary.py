"""A vibration experiment's rows summarised: per arm over seeds, reductions, verdict, scan.

The rows are ``run_arm``'s (error rows too: a job that raised or whose worker died has only its
identity, status and reason). Every figure is the median over seeds with min and max.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from flexair.analysis.flight import SIGNALS
from flexair.errors import FlexairError
from flexair.experiments.definitions import Experiment
from flexair.experiments.mechanism import mechanism_rule
from flexair.experiments.verdicts import experiment_verdict, paper_reference


def _spread(values: list[float | None]) -> dict:
    finite = [v for v in values if v is not None and np.isfinite(v)]
    if not finite:
        return {"median": None, "min": None, "max": None, "n": 0}
    return {"median": float(np.median(finite)), "min": float(np.min(finite)),
            "max": float(np.max(finite)), "n": len(finite)}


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


def summarise_rows(experiment: Experiment, rows: list[dict], first_seed: int) -> dict:
    """The whole summary of one experiment (what results.json holds for it)."""
    main = [r for r in rows if r.get("stiffness_scale", 1.0) == 1.0]
    summary = summarise_experiment(experiment, main)
    summary["stiffness_scan"] = summarise_scan(experiment, rows, first_seed)
    summary["controls"] = summarise_controls(experiment, main)
    summary["mechanism_measured"] = summarise_mechanism(experiment, main, first_seed)
    return summary
