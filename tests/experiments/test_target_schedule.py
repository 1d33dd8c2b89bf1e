"""The report's target-network section, from real short runs' TensorBoard files: IDDQN's adaptive rule moves
tau, its ablation and the fixed schedule keep the configured value; the TFRecord reader equals
TensorBoard's own ``EventAccumulator``."""

import shutil

import numpy as np
import pytest
from tensorboard.backend.event_processing import event_accumulator as ea

from sb3_ranch.experiments.report import write_report
from sb3_ranch.experiments.runner import resolve_grid, run_grid
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.target_schedule import TAU_TAG, run_log_folder, scalar_trace

ROWS = ("IDDQN", "IDDQN-no-adaptive-target")


def _spec(row: str) -> RunSpec:
    return RunSpec(row, "interception", 0, n_timesteps=3000, eval_episodes=1, curve_episodes=0,
                   env_kwargs={"max_cycles": 50}, hyperparameters={"learning_starts": 300})  # fmt: skip


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    out = tmp_path_factory.mktemp("schedule")
    run_grid(resolve_grid([_spec(row) for row in ROWS]), out, progress=False)
    write_report(out)
    return out


def _section_rows(out) -> dict[str, list[str]]:
    text = (out / "report.md").read_text()
    section = text.split("## Target network schedule\n", 1)[1].split("\n## ", 1)[0]
    cells = [line.split("|")[1:-1] for line in section.splitlines() if line.startswith("| interception")]
    return {c[1].strip(): [x.strip() for x in c] for c in cells}


def test_report_shows_that_the_adaptive_rule_moves_tau_and_its_ablation_does_not(grid):
    table = _section_rows(grid)
    assert set(table) == set(ROWS)
    configured = resolve_run(_spec("IDDQN-no-adaptive-target")).entry.model_kwargs.get("tau", 1.0)
    fixed = table["IDDQN-no-adaptive-target"]
    assert fixed[-1] == "1" and {float(v) for v in fixed[3:8]} == {configured}  # one value, the file's tau
    adaptive = table["IDDQN"]
    low, high = (float(v) for v in adaptive[8].split(" - "))
    assert int(adaptive[-1]) > 1 and low < high
    _, values = scalar_trace(run_log_folder(grid, _spec("IDDQN")))
    assert float(adaptive[3]) == pytest.approx(values[0], rel=1e-3)  # tau at 0 % is the first logged value
    assert float(adaptive[7]) == pytest.approx(values[-1], rel=1e-3)


def test_reader_equals_tensorboards_event_accumulator(grid):
    folder = run_log_folder(grid, _spec("IDDQN"))
    steps, values = scalar_trace(folder)
    accumulator = ea.EventAccumulator(str(folder), size_guidance={ea.SCALARS: 0})
    accumulator.Reload()
    events = accumulator.Scalars(TAU_TAG)
    assert len(steps) == len(events) > 10
    np.testing.assert_array_equal(steps, [e.step for e in events])
    np.testing.assert_array_equal(values.astype(np.float32), np.array([e.value for e in events], np.float32))
    assert len(scalar_trace(folder, "no/such/tag")[0]) == 0


def test_truncated_file_and_newest_folder(grid, tmp_path):
    source = run_log_folder(grid, _spec("IDDQN"))
    (tmp_path / "tensorboard").mkdir()
    name = source.name.removesuffix("_1")
    old, new = tmp_path / "tensorboard" / f"{name}_1", tmp_path / "tensorboard" / f"{name}_2"
    shutil.copytree(source, old)
    shutil.copytree(source, new)
    (tmp_path / "tensorboard" / f"{name}_x").mkdir()  # not a run folder of SB3's
    assert run_log_folder(tmp_path, _spec("IDDQN")) == new
    assert run_log_folder(tmp_path, _spec("MADDQN")) is None
    event_file = next(new.glob("events.out.tfevents.*"))
    full = scalar_trace(new)
    event_file.write_bytes(event_file.read_bytes()[:-3])  # a file still being written: last record cut
    steps, values = scalar_trace(new)
    assert len(steps) <= len(full[0]) and np.array_equal(steps, full[0][: len(steps)])
