"""MAPPO: PPO with a shared decentralised actor and a value function of the global state."""

from __future__ import annotations

from typing import ClassVar, TypeVar

from stable_baselines3 import PPO
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import MaybeCallback

from sb3_ranch.algos.mappo.policies import MultiInputPolicy

SelfMAPPO = TypeVar("SelfMAPPO", bound="MAPPO")


class MAPPO(PPO):
    """
    Multi-Agent PPO (MAPPO): PPO under parameter sharing whose value function sees the global state.

    Paper: https://arxiv.org/abs/2103.01955 (Yu et al., NeurIPS 2022 Datasets and Benchmarks). One actor
    ``pi(a_i | o_i)`` is shared by every robot and reads the robot's own observation only; the value
    function ``V(o_i, s)`` reads the robot's observation and its copy's global state ``s`` (the env's
    ``state()``), the paper's agent-specific global state. Both are trained on the team reward (the sum of
    the robots' rewards), with PPO's clipped objective per robot: every robot is one SB3 env, each with
    its own ratio, advantage (GAE of ``V(o_i, s)``) and value target. So MAPPO differs from IPPO (SB3 PPO
    on ``make_vec_env``) in its critic's input and its team reward, and is otherwise SB3's PPO.

    The env must give ``Dict({"obs", "state"})`` observations: :func:`sb3_ranch.algos.mappo.
    make_robot_state_vec_env` (one SB3 env per robot of each copy, a timestep one robot transition as
    under ``make_vec_env``). Execution is decentralised: ``predict`` takes the robots' observations alone.

    The constructor is SB3 PPO's (same arguments, defaults and meaning); ``policy`` is
    ``"MultiInputPolicy"`` (:class:`~sb3_ranch.algos.mappo.policies.MAPPOPolicy`).
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MultiInputPolicy": MultiInputPolicy}

    def learn(
        self: SelfMAPPO,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 1,
        tb_log_name: str = "MAPPO",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfMAPPO:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )
