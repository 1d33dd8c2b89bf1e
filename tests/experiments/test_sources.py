"""Where each value comes from (``sb3-ranch train ... --print-config``): every resolved value is listed once,
equal to what the run uses, and credited to the layer that set it."""

from __future__ import annotations

import pytest
import yaml

from sb3_ranch.experiments.algorithms import ALGORITHMS, get_algorithm
from sb3_ranch.experiments.cli import main
from sb3_ranch.experiments.env_entry import env_options
from sb3_ranch.experiments.hparams import hparams_path, read_file
from sb3_ranch.experiments.sources import run_settings
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.tasks import TASKS, env_id_of


def _flat(mapping: dict, prefix: str = "") -> dict:
    return {f"{prefix}{key}": value for key, value in mapping.items()}


@pytest.mark.parametrize("row", list(ALGORITHMS))
def test_every_value_of_every_row_is_the_runs_and_credited_to_its_layer(row):
    for task in TASKS:
        spec = RunSpec(row, task, 0, 100, 1, env_kwargs={"max_cycles": 40})
        run = resolve_run(spec)
        settings = {s.key: s for s in run_settings(run)}
        env = {**env_options(task), **run.env_kwargs}
        assert {k: s.value for k, s in settings.items() if k.startswith("env_kwargs.")} == _flat(
            env, "env_kwargs."
        )
        assert settings["env_kwargs.max_cycles"].source == "run env_kwargs"
        if run.entry is None:
            continue
        for key, value in run.entry.raw.items():  # every value the run's entry holds is listed, equal
            if key in ("n_timesteps", "env_kwargs"):
                continue
            if isinstance(value, dict):
                for sub, item in value.items():
                    assert settings[f"{key}.{sub}"].value == item, (row, task, key, sub)
            else:
                assert settings[key].value == value, (row, task, key)
        file_entry = read_file(hparams_path(get_algorithm(row).hparams_key))[env_id_of(task)]
        overrides = get_algorithm(row).overrides
        for key, value in file_entry.items():  # the file's values, unless the row replaces them
            if key in overrides or key in ("n_timesteps", "env_kwargs") or isinstance(value, dict):
                continue
            assert settings[key].source.startswith("file zoo_hparams/"), (row, task, key)
        for key, value in overrides.items():
            for dotted in [f"{key}.{sub}" for sub in value] if isinstance(value, dict) else [key]:
                assert settings[dotted].source == f"row {row}", (row, task, dotted)
        model = run.model_class.__name__
        assert settings["stats_window_size"].source == f"class default ({model})"  # nothing sets it


def test_print_config_shows_shaping_gamma_derived_from_gamma(tmp_path, capsys):
    entry = read_file(hparams_path("ddqn"))["RanchPatrol-v0"]
    del entry["env_kwargs"]["shaping_gamma"]
    custom = tmp_path / "ddqn.yml"
    custom.write_text(yaml.safe_dump({"RanchPatrol-v0": entry}))
    argv = ["train", "--algo", "MADDQN", "--task", "patrol", "--hparams", str(custom), "--preset", "quick",
            "--env-kwarg", "n_robots=2", "--out", str(tmp_path), "--print-config"]  # fmt: skip
    assert main(argv) == 0
    lines = {line.split()[0]: line.split(maxsplit=2) for line in capsys.readouterr().out.splitlines()[3:]}
    assert lines["env_kwargs.shaping_gamma"][1:] == [str(entry["gamma"]), "derived: = gamma"]
    assert lines["gamma"][2] == f"file {custom}"
    assert lines["env_kwargs.n_robots"][1:] == ["2", "--env-kwarg"]
    assert lines["max_grad_norm"][2] == "class default (DDQN)"
    assert lines["replay_buffer_kwargs.handle_timeout_termination"][2] == "class default (ReplayBuffer)"
    assert not (tmp_path / "runs").exists()


def test_print_config_names_iddqns_mechanism_defaults(tmp_path, capsys):
    entry = read_file(hparams_path("iddqn"))["RanchPatrol-v0"]
    for key in ("admit_all_until_full", "use_value_eviction"):  # a file that leaves them to the class
        del entry["replay_buffer_kwargs"][key]
    custom = tmp_path / "iddqn.yml"
    custom.write_text(yaml.safe_dump({"RanchPatrol-v0": entry}))
    argv = ["train", "--algo", "IDDQN", "--task", "patrol", "--hparams", str(custom), "--out", str(tmp_path),
            "--print-config"]  # fmt: skip
    assert main(argv) == 0
    lines = {line.split()[0]: line.split(maxsplit=2) for line in capsys.readouterr().out.splitlines()[3:]}
    source = "class default (IDDQN.mechanism_defaults)"
    assert lines["replay_buffer_kwargs.admit_all_until_full"][1:] == ["true", source]
    assert lines["replay_buffer_kwargs.use_value_eviction"][1:] == ["false", source]
    assert lines["replay_buffer_kwargs.balance_weight"][2] == "class default (TSValueReplayBuffer)"


def test_print_config_credits_the_paper_preset_and_the_row(capsys, tmp_path):
    argv = ["train", "--algo", "IDDQN-no-refresh", "--task", "herding", "--preset", "paper",
            "--out", str(tmp_path), "--print-config"]  # fmt: skip
    assert main(argv) == 0
    lines = {line.split()[0]: line.split(maxsplit=2) for line in capsys.readouterr().out.splitlines()[3:]}
    assert lines["gamma"][1:] == ["0.9", "preset paper (paper_settings)"]
    assert lines["env_kwargs.reward_mode"][1:] == ['"paper"', "preset paper (paper_settings)"]
    assert lines["replay_buffer_kwargs.use_refresh"][1:] == ["false", "row IDDQN-no-refresh"]
    assert lines["env_kwargs.shaping_gamma"][2].endswith("(unused: not shaped)")
    assert lines["target_update_kwargs.trend_scale"][2] == "class default (AdaptiveTargetUpdateConfig)"
