"""The env side of a hyperparameter entry (:mod:`sb3_ranch.experiments.hparams`): its ``env_kwargs``
checked against the task's env constructor, the entity feature extractor built from that env's layout, the
shaping discount matched to the learner's, and the action mode the algorithm needs.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from typing import Any

from stable_baselines3 import TD3

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.core.base import SHAPED_MODES
from sb3_ranch.experiments._hparam_checks import (
    HyperparamError,
    _as_mapping,
    _checked_options,
    _constructor_defaults,
)
from sb3_ranch.tasks import env_id_of, task_of


@functools.cache
def env_options(task: str) -> dict[str, Any]:
    """Constructor arguments of the task's env class with their defaults (``render_mode`` excluded).

    :param task: ``"patrol"``, ``"interception"`` or ``"herding"`` (builds one default env, ~1 ms)
    """
    env = make_parallel_env(task)
    options = _constructor_defaults(type(env))
    env.close()
    options.pop("render_mode", None)
    return options


def check_env_kwargs(task: str, env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """Validate env kwargs of ``task`` as a hyperparameter file's ``env_kwargs`` are (names, types, ranges):
    for runs with no file, the heuristic's and ``evaluate``/``record``'s ``--env-kwarg``.

    :param task: one of :data:`sb3_ranch.tasks.TASKS`
    :param env_kwargs: keyword arguments of the task's env
    """
    return parse_env_kwargs(dict(env_kwargs), env_id_of(task))


def parse_env_kwargs(value: Any, env_id: str) -> dict[str, Any]:
    """Keys must be constructor arguments of the task's env; types follow their defaults; the ranges are
    the env's own (an env is built with them, ~1 ms, and its ``ValueError`` reported), never copied here."""
    task = task_of(env_id)
    if task is None:  # a foreign id: its env validates its own kwargs
        return _as_mapping("env_kwargs", value)
    checked = _checked_options("env_kwargs", value, env_options(task))
    try:
        make_parallel_env(task, **checked).close()
    except ValueError as error:
        raise HyperparamError(f"env_kwargs: {error}") from error
    return checked


def entity_extractor(
    algo: str, env_id: str, env_kwargs: Mapping[str, Any], policy_kwargs: Mapping[str, Any]
) -> dict[str, Any]:
    """``policy_kwargs.features_extractor`` (a whitelisted class) as SB3's ``features_extractor_class`` and
    ``features_extractor_kwargs``: the slot columns come from the entity layout of the env the run trains on
    (built once with the entry's env kwargs, ~1 ms)."""
    name = f"{algo}.yml[{env_id}]: policy_kwargs.features_extractor"
    rest = {key: value for key, value in policy_kwargs.items() if key != "features_extractor"}
    if policy_kwargs["features_extractor"] is None:  # null: SB3's flat input (undoes a file's)
        return rest
    task = task_of(env_id)
    if task is None:
        raise HyperparamError(f"{name}: reads a ranch env's entity slots, {env_id} has none")
    env = make_parallel_env(task, **env_kwargs)
    layout = env.obs_layout
    env.close()
    if layout is None:
        level = env_kwargs.get("role_hints", "the default")
        raise HyperparamError(f"{name}: needs role_hints local or none (entity slots), not {level}")
    extractor_class = policy_kwargs["features_extractor"]
    extractor = extractor_class.layout_kwargs(layout)
    return {**rest, "features_extractor_class": extractor_class, "features_extractor_kwargs": extractor}


def match_shaping_gamma(env_kwargs: dict[str, Any], gamma: Any) -> dict[str, str]:
    """Shaped rewards are potential-based with the learner's own discount (``shaping_gamma = gamma``,
    filled in when the file leaves it out) or undiscounted (``shaping_gamma = 1``: the progress form
    ``Phi(s') - Phi(s)``, potential-based for the episode's undiscounted return; docs/environments.md says
    why it is the tuned default). Any other value is a mistake and refused.

    :return: ``{"env_kwargs.shaping_gamma": "gamma"}`` when it was filled in, else ``{}``
    """
    if env_kwargs.get("reward_mode") not in SHAPED_MODES or not isinstance(gamma, int | float):
        return {}
    if "shaping_gamma" not in env_kwargs:
        env_kwargs["shaping_gamma"] = float(gamma)
        return {"env_kwargs.shaping_gamma": "gamma"}
    if min(abs(env_kwargs["shaping_gamma"] - gamma), abs(env_kwargs["shaping_gamma"] - 1.0)) > 1e-12:
        raise HyperparamError(
            f"env_kwargs.shaping_gamma ({env_kwargs['shaping_gamma']}) must equal gamma ({gamma}) or 1.0: "
            "the shaping gamma * Phi(s') - Phi(s) is potential-based only with the learner's discount or "
            "(for the undiscounted episode return) with 1"
        )
    return {}


def check_action_mode(model_class: type, algo: str, env_id: str, env_kwargs: Mapping[str, Any]) -> None:
    """The TD3 rows (ISTD3, MATD3) need the ranch envs' continuous actions, every other learner (the DQN
    family, VDN / QMIX, whose robots each pick one of the same discrete actions) their discrete ones.

    :param model_class: the entry's algorithm class
    :param algo: its file stem (for the message)
    :param env_id: gymnasium id of the entry
    :param env_kwargs: the entry's checked env kwargs
    """
    if task_of(env_id) is None:
        return
    continuous = bool(env_kwargs.get("continuous_actions", False))
    # TD3 acts in Box(-1, 1, (2,)) per robot, the others in Discrete(9) (jointly MultiDiscrete([9] * n))
    needs_continuous = issubclass(model_class, TD3)
    if continuous != needs_continuous:
        want = "true" if needs_continuous else "false (the default)"
        raise HyperparamError(f"env_kwargs.continuous_actions must be {want} for {algo} on {env_id}")
