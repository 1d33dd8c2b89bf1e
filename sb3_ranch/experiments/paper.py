"""The paper's reported numbers (text of its "Results and discussion"; figures 1-3 are not machine-read).

Order of every tuple: :data:`sb3_ranch.tasks.TASKS` (patrol, interception, herding); ``None`` where the
paper gives no number. The paper reports one figure per algorithm and task, without seeds, spread or
episode counts; its PL has no unit (we report metres) and its rewards come from its own reward functions,
not ours, so only the ranking and the rough size of the gaps are comparable.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from sb3_ranch.tasks import TASKS

PaperRow = tuple[float | None, float | None, float | None]


#: metric -> row -> (patrol, interception, herding)
PAPER: Mapping[str, Mapping[str, PaperRow]] = MappingProxyType(
    {
        "success_rate": {  # percent
            "IDDQN": (87.72, 86.89, 86.98),
            "MADDQN": (81.23, 80.06, 79.96),
            "MATD3": (78.21, 76.53, 74.86),
            "MADQN": (72.68, 71.22, 74.16),
        },
        "team_return": {  # "cumulative average reward"
            "IDDQN": (76.9, 77.3, 11.2),
            "MADDQN": (17.8, 61.2, None),
            "MATD3": (-26.7, 3.7, None),
            "MADQN": (-33.6, -5.6, None),
        },
        "completion_time": {  # seconds
            "IDDQN": (23.1, 20.64, 71.36),
            "MADDQN": (26.3, None, None),
            "MATD3": (28.6, None, None),
            "MADQN": (33.28, None, None),
        },
        "path_length": {  # no unit in the paper
            "IDDQN": (39.0, 18.0, 27.0),
            "MADDQN": (41.0, None, None),
            "MATD3": (47.0, None, None),
            "MADQN": (56.0, None, None),
        },
    }
)


def paper_value(metric: str, row: str, task: str) -> float | None:
    """The paper's number for one cell, or ``None`` (not reported, or a row/task the paper lacks)."""
    per_row = PAPER.get(metric, {}).get(row)
    if per_row is None or task not in TASKS:
        return None
    return per_row[TASKS.index(task)]


def paper_series(metric: str, tasks: tuple[str, ...] | list[str]) -> dict[str, list[float | None]]:
    """Per paper row, its numbers for ``tasks`` in that order (for the figures' markers)."""
    return {row: [paper_value(metric, row, task) for task in tasks] for row in PAPER.get(metric, {})}
