"""The algorithm registry is the one place a row is added: a row registered here (and nowhere else) is
offered by the command line, runs in a preset's grid, fills its line of the report and, with a file of its
own, is trained by rl_zoo3."""

from __future__ import annotations

import json
import re

import pytest
import torch
from stable_baselines3 import DQN

from sb3_ranch.algos.ddqn import DDQN
from sb3_ranch.algos.iddqn import IDDQN
from sb3_ranch.experiments.algorithms import (
    ALGORITHMS,
    AlgorithmSpec,
    get_algorithm,
    hparams_files,
    register_algorithm,
    unregister_algorithm,
    zoo_algorithms,
)
from sb3_ranch.experiments.cli import main
from sb3_ranch.experiments.presets import grid_specs, preset_from_dict
from sb3_ranch.experiments.report import write_report
from sb3_ranch.experiments.results import result_path, write_json_atomic
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.training import execute_run

PROBE = AlgorithmSpec(
    "IDDQN-probe",
    IDDQN,
    "iddqn",
    overrides={"replay_buffer_kwargs": {"balance_weight": 0.25}},
    description="IDDQN with half the priority weight of eq. (6)",
)


@pytest.fixture
def probe_row():
    register_algorithm(PROBE)
    yield PROBE
    unregister_algorithm(PROBE.name)


def test_a_registered_row_is_offered_by_the_command_line(probe_row, capsys, tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        main(["train", "--help"])
    assert exit_info.value.code == 0
    # argparse wraps the help text and may break a row name after its hyphen
    assert "IDDQN-probe" in re.sub(r"-\s+", "-", capsys.readouterr().out)
    argv = ["train", "--algo", "IDDQN-probe", "--task", "patrol", "--out", str(tmp_path), "--print-config"]
    assert main(argv) == 0
    lines = {line.split()[0]: line.split() for line in capsys.readouterr().out.splitlines() if line.strip()}
    assert lines["replay_buffer_kwargs.balance_weight"][1:] == ["0.25", "row", "IDDQN-probe"]
    assert not (tmp_path / "runs").exists()  # printed, not trained


def test_a_registered_row_is_gone_once_unregistered(capsys):
    register_algorithm(PROBE)
    unregister_algorithm(PROBE.name)
    assert PROBE.name not in ALGORITHMS
    with pytest.raises(SystemExit):
        main(["train", "--algo", "IDDQN-probe", "--task", "patrol"])
    assert "invalid choice: 'IDDQN-probe'" in capsys.readouterr().err


def _probe_preset(**extra) -> dict:
    return {"name": "probe", "algorithms": ["iddqn-probe", "Heuristic"], "tasks": ["patrol"], "seeds": 1,
            "n_timesteps": 150, "eval_episodes": 1, "env_kwargs": {"max_cycles": 25}, **extra}  # fmt: skip


def test_a_registered_row_runs_in_a_preset_grid(probe_row):
    preset = preset_from_dict(_probe_preset(hyperparameters={"IDDQN-PROBE": {"learning_starts": 40}}))
    assert preset.algorithms == ("IDDQN-probe", "Heuristic")  # the registry's spelling
    spec = grid_specs(preset)[0]
    run = resolve_run(spec)
    assert run.model_class is IDDQN and spec.run_id == "patrol/IDDQN-probe/seed_0"
    kwargs = run.entry.model_kwargs
    assert kwargs["replay_buffer_kwargs"]["balance_weight"] == 0.25 and kwargs["learning_starts"] == 40


def test_a_registered_row_fills_its_line_of_the_report(probe_row, tmp_path):
    torch.set_num_threads(1)
    preset = preset_from_dict(_probe_preset(hyperparameters={"*": {"n_envs": 1, "learning_starts": 40}}))
    write_json_atomic(tmp_path / "preset.json", preset.to_dict())
    for spec in grid_specs(preset):
        write_json_atomic(result_path(tmp_path, spec), execute_run(resolve_run(spec), tmp_path))
    text = write_report(tmp_path).read_text(encoding="utf-8")
    table = text.split("### patrol\n\n", 1)[1].split("\n\n", 1)[0]
    assert [line.split("|")[1].strip() for line in table.splitlines()[2:]] == ["IDDQN-probe", "Heuristic"]
    timing = text.split("## Timing per run", 1)[1]
    assert "| IDDQN-probe | 1 | 150 |" in timing
    records = json.loads((tmp_path / "results.json").read_text())
    assert sorted(record["algorithm"] for record in records) == ["Heuristic", "IDDQN-probe"]


def test_a_row_with_a_file_of_its_own_reaches_rl_zoo3(tmp_path):
    from rl_zoo3.utils import ALGOS

    from sb3_ranch.zoo.bridge import register_algorithms
    from sb3_ranch.zoo.cli import usage

    row = register_algorithm(AlgorithmSpec("DQN-probe", DQN, "dqn_probe", description="a file of its own"))
    try:
        assert zoo_algorithms()["dqn_probe"] is DQN and "dqn_probe" in usage()
        register_algorithms()
        assert ALGOS["dqn_probe"] is DQN
    finally:
        unregister_algorithm(row.name)
        ALGOS.pop("dqn_probe", None)
    assert "dqn_probe" not in zoo_algorithms()


def test_registering_refuses_a_taken_name_and_a_file_read_by_another_class():
    with pytest.raises(ValueError, match="a row called 'maddqn' exists already"):
        register_algorithm(AlgorithmSpec("maddqn", DDQN, "ddqn"))
    with pytest.raises(ValueError, match="iddqn.yml is read by IDDQN"):
        register_algorithm(AlgorithmSpec("DDQN-on-iddqn", DDQN, "iddqn"))
    with pytest.raises(ValueError, match="model_class must be an SB3 algorithm class"):
        AlgorithmSpec("Name", "DDQN", "ddqn")  # type: ignore[arg-type]
    assert get_algorithm("maddqn").model_class is DDQN


def test_every_row_has_its_class_and_one_class_per_file():
    files: dict[str, type] = {}
    for spec in ALGORITHMS.values():
        assert spec.description, spec.name
        if spec.is_heuristic:
            continue
        assert files.setdefault(spec.hparams_key, spec.model_class) is spec.model_class, spec.name
        assert resolve_run(RunSpec(spec.name, "herding", 0, 100, 1)).model_class is spec.model_class
    assert hparams_files() == files
    assert zoo_algorithms() == {
        k: v for k, v in files.items() if k not in ("vdn", "qmix", "matd3", "ppo", "mappo")
    }
