"""The simple_spread study's conversion to EPyMARL's MPE scale (studies/simple_spread.py): hand-computed
values, and one real mpe2 episode scored with the original MPE's shared reward written out here."""

import re
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mpe2 import simple_spread_v4

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "studies"))
import simple_spread as study  # noqa: E402


def test_hand_computed_episode():
    # D = 40 (distance summed over 25 steps), P = 2 overlapping pairs: mpe2 T = -1.5 * 40 - 2 = -62;
    # original MPE, one agent's shared reward: -3 * 40 - 3 * 25 - 2 * 2 = -199.
    assert study.to_epymarl_scale(-62.0) == -199.0
    assert study.from_epymarl_scale(-199.0) == -62.0
    # 4 agents, 10 steps, D = 5, P = 1: T = -2 * 5 - 1 = -11; E = -4 * 5 - 4 * 10 - 2 = -62.
    assert study.to_epymarl_scale(-11.0, n_agents=4, episode_steps=10) == -62.0


def test_round_trip_and_table_row_value():
    for team_return in (-58.1, -106.9, 0.0, -22.9):
        epymarl = study.to_epymarl_scale(team_return)
        assert study.from_epymarl_scale(epymarl) == pytest.approx(team_return, abs=1e-12)
    assert study.to_epymarl_scale(-58.1) == pytest.approx(-191.2)  # VDN's row in docs/algorithm.md


def _original_mpe_shared_reward(world: Any) -> float:
    """openai/multiagent-particle-envs simple_spread.py: each agent gets minus the nearest-agent distance
    of every landmark and -1 for every agent it overlaps, itself included; collaborative worlds give every
    agent the sum over agents (environment.py, shared_reward)."""
    agents, landmarks = world.agents, world.landmarks
    shared = 0.0
    for agent in agents:
        reward = -sum(min(np.linalg.norm(a.state.p_pos - lm.state.p_pos) for a in agents) for lm in landmarks)
        for other in agents:
            if np.linalg.norm(other.state.p_pos - agent.state.p_pos) < other.size + agent.size:
                reward -= 1.0
        shared += reward
    return shared


def test_conversion_matches_the_original_reward_on_a_real_episode():
    env = simple_spread_v4.parallel_env(N=3, max_cycles=25)
    env.reset(seed=9)  # a seed whose random episode holds overlaps (4 pair-steps)
    rng = np.random.default_rng(9)
    team_return, original_return, steps, pairs = 0.0, 0.0, 0, 0
    while env.agents:
        _, rewards, _, _, _ = env.step({agent: int(rng.integers(5)) for agent in env.agents})
        team_return += float(sum(rewards.values()))
        original_return += _original_mpe_shared_reward(env.unwrapped.world)
        steps, pairs = steps + 1, pairs + study.episode_parts(env)[1]
    env.close()
    assert steps == study.MAX_CYCLES and pairs > 0  # the overlap terms are exercised
    assert study.to_epymarl_scale(team_return) == pytest.approx(original_return, abs=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "name"), [({"n_agents": 0}, "n_agents"), ({"episode_steps": 0}, "episode_steps")]
)
def test_bad_episode_shape_is_refused(kwargs, name):
    with pytest.raises(ValueError, match=name):
        study.to_epymarl_scale(-1.0, **kwargs)
    with pytest.raises(ValueError, match=name):
        study.from_epymarl_scale(-1.0, **kwargs)


def test_the_docs_show_the_committed_runs_table():
    root = Path(__file__).resolve().parents[1]
    page = (root / "docs" / "algorithm.md").read_text(encoding="utf-8")
    shown = re.search(r"<!-- simple-spread -->\n(.*?)\n<!-- /simple-spread -->", page, re.S)
    assert shown, "docs/algorithm.md lacks the <!-- simple-spread --> block"
    assert shown.group(1) == study.table(root / "results_record" / "studies" / "simple_spread")
