"""Matplotlib charts (Agg backend) saved as PNG files: learning curves, grouped bar charts, trajectories.

Every function takes plain data (the report's come from :mod:`sb3_ranch.experiments.report_figures`,
``sb3-ranch record``'s trajectory from :mod:`sb3_ranch.experiments.commands`) and a path, draws one
figure, saves it and closes it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

#: per row, per task: (estimate, low, high)
BarData = Mapping[str, Mapping[str, tuple[float, float, float]]]
#: per row, per task: (timesteps, curves of shape (n_seeds, n_points))
CurveData = Mapping[str, Mapping[str, tuple[np.ndarray, np.ndarray]]]

DPI = 110


def _colors(rows: Sequence[str]) -> dict[str, tuple]:
    cmap = plt.get_cmap("tab10" if len(rows) <= 10 else "tab20")
    return {row: cmap(i % cmap.N) for i, row in enumerate(rows)}


def _save(fig: plt.Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return path


def learning_curves(
    curves: CurveData,
    tasks: Sequence[str],
    path: Path,
    reference_lines: Mapping[str, Mapping[str, float]] | None = None,
    ylabel: str = "team return per episode",
    xlabel: str = "timesteps (robot transitions)",
) -> Path:
    """One panel per task: mean over seeds (line) and min-max over seeds (band) of each learner's curve.

    :param curves: per row and task, the evaluation timesteps and the per-seed values at them.
    :param reference_lines: per row and task, a constant drawn dashed (e.g. the heuristic's mean).
    :param ylabel: the y axis label of every panel.
    :param xlabel: the x axis label of every panel.
    """
    rows = list(curves) + [r for r in (reference_lines or {}) if r not in curves]
    colors = _colors(rows)
    fig, axes = plt.subplots(1, len(tasks), figsize=(5 * len(tasks), 3.8), squeeze=False)
    for ax, task in zip(axes[0], tasks, strict=True):
        for row, per_task in curves.items():
            if task not in per_task:
                continue
            steps, values = per_task[task]
            ax.plot(steps, values.mean(axis=0), color=colors[row], label=row)
            ax.fill_between(steps, values.min(axis=0), values.max(axis=0), color=colors[row], alpha=0.15)
        for row, per_task in (reference_lines or {}).items():
            if task in per_task and np.isfinite(per_task[task]):
                ax.axhline(per_task[task], color=colors[row], linestyle="--", label=row)
        ax.set_title(task)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    legend = {}  # every row of every panel once, so a row missing from the last panel is still named
    for ax in axes[0]:
        legend.update(zip(*reversed(ax.get_legend_handles_labels()), strict=True))
    if legend:
        axes[0][-1].legend(list(legend.values()), list(legend), fontsize=8, loc="best")
    fig.suptitle("Greedy evaluation during training (line: mean over seeds, band: min-max)")
    return _save(fig, path)


def _grouped_bars(
    ax: plt.Axes,
    data: BarData,
    tasks: Sequence[str],
    colors: Mapping[str, tuple],
    paper: Mapping[str, Sequence[float | None]] | None,
) -> None:
    rows = list(data)
    width = 0.8 / max(len(rows), 1)
    positions = np.arange(len(tasks))
    for i, row in enumerate(rows):
        values = np.array([data[row].get(task, (np.nan,) * 3) for task in tasks], dtype=float)
        x = positions - 0.4 + width * (i + 0.5)
        errors = np.abs(values[:, 1:].T - values[:, 0])
        ax.bar(x, values[:, 0], width, color=colors[row], label=row)
        ax.errorbar(
            x, values[:, 0], yerr=np.nan_to_num(errors), fmt="none", ecolor="black", capsize=2, lw=0.8
        )
        paper_values = (paper or {}).get(row)
        if paper_values is not None:
            y = np.array([np.nan if v is None else v for v in paper_values[: len(tasks)]], dtype=float)
            ax.scatter(x, y, marker="x", color="black", zorder=3, s=25)
        for xi in x[~np.isfinite(values[:, 0])]:  # no value (e.g. TCT of a row that never succeeded)
            ax.annotate("–", (xi, 0), ha="center", va="bottom", fontsize=8, color=colors[row])
    ax.set_xticks(positions, tasks)
    ax.set_xlim(-0.5, len(tasks) - 0.5)  # groups stay under their labels even when every bar is empty
    ax.grid(axis="y", alpha=0.3)


def bar_chart(
    data: BarData,
    tasks: Sequence[str],
    path: Path,
    ylabel: str,
    title: str,
    paper: Mapping[str, Sequence[float | None]] | None = None,
) -> Path:
    """Grouped bars (one group per task, one bar per row) with CI whiskers; paper values as black x."""
    fig, ax = plt.subplots(figsize=(max(6.0, 1.2 * len(tasks) * max(len(data), 1) * 0.45), 4))
    _grouped_bars(ax, data, tasks, _colors(list(data)), paper)
    ax.set_ylabel(ylabel)
    ax.set_title(title + ("  (x: paper)" if paper else ""))
    ax.legend(fontsize=8, ncol=2, loc="best")
    return _save(fig, path)


def bar_panels(
    panels: Sequence[tuple[str, BarData, Mapping[str, Sequence[float | None]] | None]],
    tasks: Sequence[str],
    path: Path,
    title: str,
) -> Path:
    """Several grouped bar charts stacked vertically (e.g. path length above completion time)."""
    rows = list(dict.fromkeys(row for _, data, _ in panels for row in data))
    colors = _colors(rows)
    fig, axes = plt.subplots(
        len(panels), 1, figsize=(max(6.0, 0.55 * len(tasks) * len(rows)), 3.5 * len(panels))
    )
    for ax, (ylabel, data, paper) in zip(np.atleast_1d(axes), panels, strict=True):
        _grouped_bars(ax, data, tasks, colors, paper)
        ax.set_ylabel(ylabel)
    np.atleast_1d(axes)[0].legend(fontsize=8, ncol=2, loc="best")
    fig.suptitle(title + "  (whiskers: 95 % bootstrap CI; x: paper)")
    return _save(fig, path)


def trajectories(
    paths_by_row: Mapping[str, np.ndarray],
    path: Path,
    title: str,
    pasture_size: float = 100.0,
    herds_by_row: Mapping[str, np.ndarray] | None = None,
    scenes_by_row: Mapping[str, Sequence[tuple]] | None = None,
) -> Path:
    """One panel per row: every robot's path of one evaluation episode in the pasture (metres).

    :param paths_by_row: per row, positions of shape ``(steps + 1, n_robots, 2)``.
    :param herds_by_row: per row, the herd at the start and the end, ``(2, n_cattle, 2)`` (grey / brown dots).
    :param scenes_by_row: per row, the task's landmarks (waypoints, intrusion area, pen) as the env's
        :meth:`~sb3_ranch.envs.core.base.RanchEnv.scene` primitives, drawn under the paths.
    """
    rows = list(paths_by_row)
    n_cols = min(4, max(len(rows), 1))
    n_rows = int(np.ceil(len(rows) / n_cols)) or 1
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(3.6 * n_cols, 3.6 * n_rows), squeeze=False)
    robot_colors = plt.get_cmap("Set1")
    for ax in axes.ravel()[len(rows) :]:
        ax.axis("off")
    for ax, row in zip(axes.ravel(), rows, strict=False):
        positions = np.asarray(paths_by_row[row], dtype=float)
        for primitive in (scenes_by_row or {}).get(row, ()):
            ax.add_patch(_scene_patch(primitive))
        herd = (herds_by_row or {}).get(row)
        if herd is not None:
            herd = np.asarray(herd, dtype=float)
            ax.scatter(herd[0, :, 0], herd[0, :, 1], s=6, color="lightgrey", label="herd, start")
            ax.scatter(herd[1, :, 0], herd[1, :, 1], s=6, color="saddlebrown", label="herd, end")
        for robot in range(positions.shape[1]):
            xy = positions[:, robot]
            color = robot_colors(robot % 9)
            ax.plot(xy[:, 0], xy[:, 1], color=color, lw=1.2, label=f"robot {robot + 1}")
            ax.scatter(*xy[0], color=color, marker="o", s=20)
            ax.scatter(*xy[-1], color=color, marker="s", s=20, edgecolors="black")
        ax.add_patch(plt.Rectangle((0, 0), pasture_size, pasture_size, fill=False, color="grey", lw=1))
        ax.set_xlim(-2, pasture_size + 2)
        ax.set_ylim(-2, pasture_size + 2)
        ax.set_aspect("equal")
        ax.set_title(row, fontsize=10)
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=7, loc="upper left")
    fig.suptitle(title + "  (o: start, square: end)")
    return _save(fig, path)


def _scene_patch(primitive: Sequence[Any]) -> Any:
    """A matplotlib patch for one scene primitive (see :func:`trajectories`)."""
    kind, *rest = primitive
    if kind == "circle":
        centre, radius, colour, _ = rest
        return plt.Circle(centre, radius, fill=False, color=np.asarray(colour) / 255, lw=1.2, ls="--")
    if kind == "rect":
        (x0, y0), (x1, y1), colour, _ = rest
        rgba = (*(np.asarray(colour) / 255), 0.25)
        return plt.Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=rgba, edgecolor=rgba[:3], lw=1.5)
    raise ValueError(f"unknown scene primitive {kind!r}")
