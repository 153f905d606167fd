"""Plots of a sweep: each metric against each swept parameter, mean ± sd over the runs."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from aeroswarm.sweep.spec import SweepSpec

NOT_METRICS = {
    "index", "seed", "wall_time_s", "real_time_factor", "sim_time_s", "recording.samples",
    "recording.rate_hz",
}  # fmt: skip
MAX_PANELS = 12


def _metrics(spec: SweepSpec, rows: list[dict[str, Any]]) -> list[str]:
    """Numeric columns that vary from run to run (the interesting ones), less those that
    repeat a swept parameter (``groups.quadcopters.drones`` in a sweep of ``drones``)."""
    found = []
    for name in rows[0] if rows else []:
        if name in NOT_METRICS or name in spec.parameters:
            continue
        if any(all(row.get(name) == row[key] for row in rows) for key in spec.parameters):
            continue
        values = [row.get(name) for row in rows]
        numbers = [v for v in values if isinstance(v, int | float) and not isinstance(v, bool)]
        finite = [v for v in numbers if math.isfinite(v)]
        if len(finite) == len(values) and len(set(finite)) > 1:
            found.append(name)
    return found


def _axis_label(spec: SweepSpec, parameter: str) -> str:
    """``parameter [unit]`` where the configuration key has a unit."""
    from aeroswarm.errors import ConfigError
    from aeroswarm.scenarios.loading import key_unit, load_scenario

    try:
        unit = key_unit(load_scenario(spec.scenario, sets=spec.sets), parameter)
    except ConfigError:
        unit = None
    return f"{parameter} [{unit}]" if unit else parameter


def _values(spec: SweepSpec, rows: list[dict[str, Any]], parameter: str) -> list[Any]:
    """The parameter's values: numbers in increasing order, others (a preset, a flag) in
    the order the grid gives them."""
    present = [row[parameter] for row in rows]
    given = spec.grid.get(parameter) or sorted(set(present))
    values = [value for value in given if value in present]
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        return sorted(values)
    return values


def _panel(axis: Any, rows: list[dict[str, Any]], parameter: str, metric: str,
           values: list[Any], numeric: bool) -> None:  # fmt: skip
    """One metric against the parameter: a line with the ± sd band for a number, points
    with ± sd bars for categories (a line between them would mean nothing)."""
    positions = np.array(values, dtype=float) if numeric else np.arange(len(values))
    groups = [[row[metric] for row in rows if row[parameter] == value] for value in values]
    mean = np.array([np.mean(g) for g in groups])
    spread = np.array([np.std(g) for g in groups])
    if numeric:
        axis.fill_between(positions, mean - spread, mean + spread, alpha=0.25)
        axis.plot(positions, mean, "o-", lw=1.4, ms=4)
    else:
        axis.errorbar(positions, mean, yerr=spread, fmt="o", ms=6, capsize=5, lw=1.4)
        axis.set_xticks(positions, [str(v) for v in values], fontsize=8)
        axis.set_xlim(-0.5, len(values) - 0.5)
    for position, group in zip(positions, groups, strict=True):
        axis.plot([position] * len(group), group, ".", color="0.4", ms=3)
    axis.set_title(metric, fontsize=9)
    axis.grid(alpha=0.3)


def sweep_figures(spec: SweepSpec, rows: list[dict[str, Any]]) -> Iterator[tuple[str, Any]]:
    """(parameter, matplotlib figure) for each swept parameter, if there are metrics."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [row for row in rows if row.get("status") == "ok"]
    metrics = _metrics(spec, ok)[:MAX_PANELS]
    for parameter in spec.parameters if metrics else []:
        values = _values(spec, ok, parameter)
        numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
        columns = min(3, len(metrics))
        lines = math.ceil(len(metrics) / columns)
        figure, axes = plt.subplots(lines, columns, figsize=(4.3 * columns, 3.2 * lines),
                                    squeeze=False)  # fmt: skip
        for axis, metric in zip(axes.ravel(), metrics, strict=False):
            _panel(axis, ok, parameter, metric, values, numeric)
        for axis in axes.ravel()[len(metrics) :]:
            axis.set_visible(False)
        label = _axis_label(spec, parameter)
        for axis in axes[-1]:
            axis.set_xlabel(label)
        seeds = f"{spec.seeds} seed{'s' * (spec.seeds > 1)}"
        figure.suptitle(f"sweep of {spec.scenario}: mean ± sd over {seeds} (dots: runs)")
        figure.tight_layout()
        yield parameter, figure


def sweep_plots(folder: Path, spec: SweepSpec, rows: list[dict[str, Any]]) -> list[Path]:
    """One figure per swept parameter, ``plots/<parameter>.png``; returns the paths."""
    import matplotlib.pyplot as plt

    paths: list[Path] = []
    for parameter, figure in sweep_figures(spec, rows):
        (folder / "plots").mkdir(parents=True, exist_ok=True)
        path = folder / "plots" / f"{parameter.replace('/', '_')}.png"
        figure.savefig(path, dpi=100)
        plt.close(figure)
        paths.append(path)
    return paths
