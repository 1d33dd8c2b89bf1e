"""The command line's flags fuzzed (hypothesis): any value either parses or ends with one line on stderr
that names the flag and exit code 2; any ``--env-kwarg KEY=VALUE`` either is valid for the task's env or
fails with one ``ValueError`` naming the key."""

import argparse
import contextlib
import io
import os

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sb3_ranch.experiments.cli import _env_kwarg, build_parser
from sb3_ranch.experiments.env_entry import check_env_kwargs
from sb3_ranch.tasks import TASKS

#: the same examples on every run, so CI fails only for a change of the code; to explore new inputs run
#: ``SB3_RANCH_FUZZ_EXPLORE=1 python -m pytest ...`` (hypothesis then draws fresh examples each run)
FUZZ = settings(
    max_examples=50,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=not os.environ.get("SB3_RANCH_FUZZ_EXPLORE"),
)
#: what a flag's value might be: numbers in every notation, words, empty, YAML-ish and shell-ish text
VALUES = st.one_of(
    st.integers(-(10**12), 10**12).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(str),
    st.sampled_from(
        ["", " ", "1e5", "2.5", "-0", "0x10", "nan", "inf", "cuda:1", "cpu", "auto", "ray", "[1]"]
    ),
    st.text(alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=8),
)
BASE = {
    "train": ["train", "--algo", "MADQN", "--task", "patrol"],
    "compare": ["compare", "--preset", "smoke", "--out", "x"],
    "evaluate": ["evaluate", "--heuristic", "--task", "patrol"],
    "record": ["record", "--heuristic", "--task", "patrol", "--out", "x.gif"],
}
FLAGS = [
    ("train", flag)
    for flag in (
        "--seed",
        "--timesteps",
        "--eval-episodes",
        "--eval-freq",
        "--checkpoint-freq",
        "--keep-checkpoints",
        "--device",
        "--verbose",
        "--env-kwarg",
        "--algo",
        "--task",
    )
] + [
    ("compare", "--jobs"),
    ("compare", "--backend"),
    ("compare", "--keep-checkpoints"),
    ("evaluate", "--episodes"),
    ("evaluate", "--seed"),
    ("record", "--fps"),
]


@pytest.mark.parametrize(("command", "flag"), FLAGS)
@FUZZ
@given(value=VALUES)
def test_a_flag_value_parses_or_fails_in_one_line_naming_the_flag(command, flag, value):
    stderr = io.StringIO()
    try:
        with contextlib.redirect_stderr(stderr):
            build_parser().parse_args([*BASE[command], f"{flag}={value}"])
    except SystemExit as exit_:
        lines = stderr.getvalue().splitlines()
        assert exit_.code == 2 and len(lines) == 1, lines
        assert flag in lines[0] and "error:" in lines[0], lines[0]


@pytest.mark.parametrize("task", TASKS)
@FUZZ
@given(
    key=st.sampled_from(["n_robots", "max_cycles", "n_cattle", "decision_interval", "reward_mode", "bogus"]),
    value=VALUES,
)
def test_an_env_kwarg_is_valid_or_fails_naming_its_key(task, key, value):
    try:
        parsed_key, parsed = _env_kwarg(f"{key}={value}")
    except argparse.ArgumentTypeError as error:  # argparse's exit 2 with this one line
        assert key in str(error) and "\n" not in str(error), str(error)
        return
    assert parsed_key == key
    try:
        checked = check_env_kwargs(task, {key: parsed})
    except ValueError as error:
        message = str(error)
        assert key in message and "\n" not in message, message
    else:
        assert checked[key] == parsed and key != "bogus"


def test_env_kwarg_values_are_read_as_yaml():
    assert _env_kwarg("max_cycles=200") == ("max_cycles", 200)
    assert _env_kwarg("reward_mode=shaped") == ("reward_mode", "shaped")
    assert _env_kwarg("breakaway_window=[1, 2]") == ("breakaway_window", yaml.safe_load("[1, 2]"))
