"""Figures of a sweep's table: a metric against one axis, or a heat map over two.

Over one axis the line is the median over seeds (and over any axis not plotted), the band spans
the smallest to the largest value, so the seed-to-seed spread is visible beside the trend; one
line per value of ``group``. Over two axes each cell is that median. Points whose metric has no
value (a failed flight, a window too short for a spectrum) are left out and counted in the title.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from flexair.errors import FlexairError
from flexair.sweep.results import cell, read_table
from flexair.sweep.spec import NON_NUMERIC_METRICS, SweepSpec


def _numeric(values: tuple[Any, ...]) -> bool:
    return all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)


def layout(spec: SweepSpec) -> dict[str, Any]:
    """What to draw: the spec's ``[plot]`` choices, else defaults from the axes.

    One non-seed axis: a line over it. Two: a line per value of the text-valued one if there is
    one (an objective, a pose source), else a heat map. More: a heat map over the first two.
    """
    plot = spec.plot
    axes = [a for a in spec.axes if a.path != "seed"]
    metrics = list(plot.metrics) or [m for m in spec.metrics if m not in NON_NUMERIC_METRICS]
    x, y, group = plot.x, plot.y, plot.group
    if x is None:
        if not axes:
            raise FlexairError(f"{spec.name}: nothing to plot against (the only axis is seed)")
        x = axes[0].path
        others = [a for a in axes if a.path != x]
        if len(others) == 1 and not _numeric(others[0].values):
            group = others[0].path
        elif len(others) == 1 and not _numeric(spec.axis(x).values):
            x, group = others[0].path, x
        elif others:
            y = others[0].path
    x_values = spec.axis(x).values
    log_x = plot.log_x
    if log_x is None:
        positive = _numeric(x_values) and min(x_values) > 0
        log_x = bool(positive and max(x_values) / min(x_values) >= 20)
    return {"x": x, "y": y, "group": group, "metrics": metrics, "log_x": log_x,
            "log_y": plot.log_y}


def plot_sweep(spec: SweepSpec, csv_path: str | Path, out_dir: str | Path | None = None
               ) -> list[Path]:
    """One PNG per metric next to the CSV (or in ``out_dir``); returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from flexair.sweep.grid import expand

    csv_path = Path(csv_path)
    folder = Path(out_dir) if out_dir else csv_path.parent
    keys = {p.key for p in expand(spec)}
    rows = [r for r in read_table(csv_path) if r["key"] in keys]
    if not rows:
        raise FlexairError(f"{csv_path}: no finished points of this sweep to plot")
    choice = layout(spec)
    if not choice["metrics"]:
        raise FlexairError(f"{spec.name}: no numeric metric to plot (metrics: "
                           f"{', '.join(spec.metrics)})")
    paths = []
    for metric in choice["metrics"]:
        fig, ax = plt.subplots(figsize=(7.0, 4.5), dpi=120)
        if choice["y"]:
            missing = _heat_map(fig, ax, spec, rows, metric, choice)
        else:
            missing = _lines(ax, spec, rows, metric, choice)
        note = f" ({missing} of {len(rows)} points without a value)" if missing else ""
        ax.set_title(f"{spec.title}\n{metric}{note}", fontsize=10)
        fig.tight_layout()
        path = folder / f"{metric}.png"
        fig.savefig(path)
        plt.close(fig)
        paths.append(path)
    return paths


def _value(row: dict[str, Any], metric: str) -> float | None:
    value = row.get(metric)
    if isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value):
        return float(value)
    return None


def _same(row_value: Any, axis_value: Any) -> bool:
    """A CSV cell against a spec value (cells are read back as numbers where they can be)."""
    return cell(row_value) == cell(axis_value) or row_value == axis_value


def _pooled(spec: SweepSpec, choice: dict) -> str:
    """What each plotted value pools: seeds, and any axis the figure does not show."""
    shown = {choice["x"], choice["y"], choice["group"]}
    hidden = [a.path.split(".")[-1] for a in spec.axes if a.path not in shown | {"seed"}]
    return " and ".join(["seeds", *hidden]) if hidden else "seeds"


def _positions(values: tuple[Any, ...]) -> tuple[list[float], list[str] | None]:
    if _numeric(values):
        return [float(v) for v in values], None
    return list(range(len(values))), [str(v) for v in values]


def _lines(ax: Any, spec: SweepSpec, rows: list[dict], metric: str, choice: dict) -> int:
    x_axis = spec.axis(choice["x"])
    groups = spec.axis(choice["group"]).values if choice["group"] else (None,)
    positions, labels = _positions(x_axis.values)
    missing = sum(1 for r in rows if _value(r, metric) is None)
    for group in groups:
        medians, lows, highs, xs = [], [], [], []
        for position, value in zip(positions, x_axis.values, strict=True):
            found = [_value(r, metric) for r in rows if _same(r[x_axis.path], value)
                     and (group is None or _same(r[choice["group"]], group))]
            found = [v for v in found if v is not None]
            if found:
                xs.append(position)
                medians.append(float(np.median(found)))
                lows.append(min(found))
                highs.append(max(found))
        label = f"{choice['group'].split('.')[-1]} = {group}" if group is not None else None
        if labels:  # categories: no line between them, the spread as an error bar
            spread = [np.subtract(medians, lows), np.subtract(highs, medians)]
            ax.errorbar(xs, medians, yerr=spread, fmt="o", capsize=4, label=label)
            continue
        (line,) = ax.plot(xs, medians, marker="o", label=label)
        ax.fill_between(xs, lows, highs, alpha=0.2, color=line.get_color(), linewidth=0)
    if labels:
        ax.set_xticks(positions, labels)
    if choice["log_x"] and not labels:
        ax.set_xscale("log")
    if choice["log_y"]:
        ax.set_yscale("log")
    ax.set_xlabel(x_axis.path)
    ax.set_ylabel(f"{metric}\n(median, band: min-max over {_pooled(spec, choice)})")
    ax.grid(True, alpha=0.3)
    if choice["group"]:
        ax.legend(fontsize=8)
    return missing


def _heat_map(fig: Any, ax: Any, spec: SweepSpec, rows: list[dict], metric: str,
              choice: dict) -> int:
    import matplotlib
    x_axis, y_axis = spec.axis(choice["x"]), spec.axis(choice["y"])
    grid = np.full((len(y_axis.values), len(x_axis.values)), np.nan)
    missing = sum(1 for r in rows if _value(r, metric) is None)
    for i, y_value in enumerate(y_axis.values):
        for j, x_value in enumerate(x_axis.values):
            found = [_value(r, metric) for r in rows
                     if _same(r[x_axis.path], x_value) and _same(r[y_axis.path], y_value)]
            found = [v for v in found if v is not None]
            if found:
                grid[i, j] = float(np.median(found))
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="lightgrey")
    image = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto", cmap=cmap)
    fig.colorbar(image, ax=ax, label=f"{metric} (median over {_pooled(spec, choice)})")
    middle = float(np.nanmean(grid)) if np.isfinite(grid).any() else 0.0
    for i in range(grid.shape[0]):
        for j in range(grid.shape[1]):
            value = grid[i, j]
            text = f"{value:.3g}" if np.isfinite(value) else "-"
            dark = np.isfinite(value) and value < middle  # light text on viridis' dark end
            ax.text(j, i, text, ha="center", va="center", fontsize=7,
                    color="white" if dark else "black")
    ax.set_xticks(range(len(x_axis.values)), [str(v) for v in x_axis.values])
    ax.set_yticks(range(len(y_axis.values)), [str(v) for v in y_axis.values])
    ax.set_xlabel(x_axis.path)
    ax.set_ylabel(y_axis.path)
    return missing

