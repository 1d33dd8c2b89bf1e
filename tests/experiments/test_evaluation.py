"""A run's summary over its episodes: path length over successes, failures apart, the paper-term return."""

import math

import pytest

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.episodes import EpisodeResult
from sb3_ranch.experiments.evaluation import evaluate, heuristic_policy, paper_reward_env, summarize

SHAPED = {"reward_mode": "shaped", "decision_interval": 5, "max_cycles": 200}


def _episode(
    success: bool, path_length: float, completion_time: float, **task_metrics: float
) -> EpisodeResult:
    return EpisodeResult(
        success=success,
        team_return=10.0 * success,
        length=50,
        completion_time=completion_time,
        path_length=path_length,
        collisions=1.0,
        task_metrics=task_metrics,
    )


def test_path_length_and_completion_time_over_successes_with_failures_apart():
    episodes = [_episode(True, 30.0, 12.0), _episode(True, 50.0, 20.0), _episode(False, 90.0, 100.0)]
    summary = summarize(episodes)
    assert summary["success_rate"] == pytest.approx(2 / 3)
    assert summary["path_length"] == pytest.approx(40.0)  # (30 + 50) / 2: the failed 90 m left out
    assert summary["completion_time"] == pytest.approx(16.0)
    assert (summary["failures"], summary["path_length_failed"]) == (1.0, 90.0)
    assert math.isnan(summary["paper_return"])  # no episode was scored on the paper's reward
    only_failures = summarize([_episode(False, 70.0, 100.0), _episode(False, 80.0, 100.0)])
    assert math.isnan(only_failures["path_length"]) and math.isnan(only_failures["completion_time"])
    assert (only_failures["failures"], only_failures["path_length_failed"]) == (2.0, 75.0)


def test_paper_return_is_separate_from_the_task_metrics():
    summary = summarize([_episode(True, 1.0, 1.0, paper_return=4.0, coverage=1.0), _episode(True, 1.0, 1.0)])
    assert summary["paper_return"] == 4.0 and summary["task/coverage"] == 1.0
    assert "task/paper_return" not in summary


@pytest.mark.parametrize("task", ["patrol", "interception", "herding"])
def test_shaped_episodes_are_rescored_on_the_papers_reward(task):
    """The heuristic acts from the env's state, not its reward: its episodes on the paper's reward are
    the same episodes, so their team return is what the replay of the shaped episodes must give."""
    paper_kwargs = {**SHAPED, "reward_mode": "paper"}
    direct = evaluate(make_parallel_env(task, **paper_kwargs), heuristic_policy(task), 2, seed=11)
    shaped = evaluate(
        make_parallel_env(task, **SHAPED),
        heuristic_policy(task),
        2,
        seed=11,
        paper_env=paper_reward_env(task, SHAPED),
    )
    for on_paper, rescored in zip(direct, shaped, strict=True):
        assert rescored.task_metrics["paper_return"] == pytest.approx(on_paper.team_return, rel=1e-12)
        assert on_paper.task_metrics["paper_return"] == on_paper.team_return  # paper reward: the same sum
        assert rescored.team_return != pytest.approx(on_paper.team_return)  # the shaped reward differs
        assert (rescored.length, rescored.path_length) == (on_paper.length, on_paper.path_length)
    unscored = evaluate(make_parallel_env(task, **SHAPED), heuristic_policy(task), 1, seed=11)
    assert "paper_return" not in unscored[0].task_metrics


def test_a_common_reward_run_is_scored_robot_by_robot():
    """On the team's summed reward (``common_reward``) the paper return is each robot's own, the same number
    as on the robots' own reward: the team sum would be n_robots times as large."""
    own_kwargs = {**SHAPED, "reward_mode": "paper"}
    common_kwargs = {**own_kwargs, "common_reward": True}
    own = evaluate(make_parallel_env("patrol", **own_kwargs), heuristic_policy("patrol"), 2, seed=11)
    common = evaluate(
        make_parallel_env("patrol", **common_kwargs),
        heuristic_policy("patrol"),
        2,
        seed=11,
        paper_env=paper_reward_env("patrol", common_kwargs),
    )
    for mine, team in zip(own, common, strict=True):
        assert team.task_metrics["paper_return"] == pytest.approx(mine.team_return, rel=1e-12)
        assert team.team_return != pytest.approx(mine.team_return)  # the trained-on reward is the sum
