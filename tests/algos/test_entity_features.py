"""The range-and-bearing features extractor: hand-computed features, the columns the loader takes from the
env's layout, the loader's errors, and a DDQN that trains, saves and loads with it on a ranch env."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from sb3_ranch import DDQN
from sb3_ranch.algos.entity_features import EntityPolarExtractor, HerdCentredPolarExtractor
from sb3_ranch.envs import make_parallel_env, make_vec_env
from sb3_ranch.experiments.hparams import HyperparamError, load_entry
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.training import build_model

POLAR = {"policy_kwargs": {"features_extractor": "entity_polar"}}


def test_range_and_unit_vector_by_hand():
    space = gym.spaces.Box(-1.0, 1.0, (6,), np.float32)
    extractor = EntityPolarExtractor(space, xy_columns=[0, 3])
    obs = th.tensor([[0.3, -0.4, 0.9, 0.0, 0.0, 0.7]])  # slot 1 empty: (0, 0)
    features = extractor(obs)
    assert extractor.features_dim == 6 + 3 * 2
    expected = [0.3, -0.4, 0.9, 0.0, 0.0, 0.7, 0.5, 0.0, 0.6, 0.0, -0.8, 0.0]
    np.testing.assert_allclose(features.numpy()[0], expected, atol=1e-6)
    assert not list(extractor.state_dict())  # nothing learned or saved: the columns are fixed


def test_herd_centred_range_and_unit_vector_by_hand():
    space = gym.spaces.Box(-1.0, 1.0, (8,), np.float32)
    # slots at columns 0 (a teammate), 3 (the herd centre) and 5 (empty)
    extractor = HerdCentredPolarExtractor(space, xy_columns=[0, 3, 5], centre_column=3)
    obs = th.tensor([[0.3, 0.4, 1.0, 0.0, 0.4, 0.0, 0.0, 0.5]])
    features = extractor(obs).numpy()[0]
    assert extractor.features_dim == 8 + 3 * 3 + 3 * 2
    # robot-centred: ranges 0.5, 0.4, 0; unit vectors (0.6, 0.8), (0, 1), (0, 0)
    np.testing.assert_allclose(features[8:17], [0.5, 0.4, 0.0, 0.6, 0.0, 0.0, 0.8, 1.0, 0.0], atol=1e-6)
    # herd-centred: the teammate at (0.3, 0.4) - (0.0, 0.4) = (0.3, 0): range 0.3, unit (1, 0); the empty
    # slot stays zero
    np.testing.assert_allclose(features[17:], [0.3, 0.0, 1.0, 0.0, 0.0, 0.0], atol=1e-6)
    with pytest.raises(ValueError, match="centre_column"):
        HerdCentredPolarExtractor(space, xy_columns=[0, 5], centre_column=3)


def test_loader_gives_the_herd_centred_extractor_the_herd_slot():
    entry = load_entry(
        "ddqn",
        "RanchInterception-v0",
        overrides={
            "env_kwargs": {"role_hints": "none", "obs_role_target": False, "obs_role_direction": False},
            "policy_kwargs": {"features_extractor": "entity_polar_herd"},
        },
    )
    kwargs = entry.model_kwargs["policy_kwargs"]
    assert kwargs["features_extractor_class"] is HerdCentredPolarExtractor
    env = make_parallel_env("interception", **entry.env_kwargs)
    obs, _ = env.reset(seed=5)
    centre = kwargs["features_extractor_kwargs"]["centre_column"]
    row = obs[env.agents[0]]
    herd = (env.pasture.cattle_pos.mean(axis=0) - env.pasture.robot_pos[0]) / env.world.size
    np.testing.assert_allclose(row[centre : centre + 2], herd, atol=1e-6)
    env.close()


@pytest.mark.parametrize("columns", [[], [-1], [5]])
def test_bad_columns_are_refused(columns):
    space = gym.spaces.Box(-1.0, 1.0, (6,), np.float32)
    with pytest.raises(ValueError, match="xy_columns"):
        EntityPolarExtractor(space, xy_columns=columns)


@pytest.mark.parametrize("task", ["patrol", "interception", "herding"])
def test_layout_columns_are_the_true_relative_positions(task):
    env = make_parallel_env(task, role_hints="none", obs_agent_id=True)
    obs, _ = env.reset(seed=3)
    pasture, size = env.pasture, env.world.size
    row = obs[env.agents[0]]
    columns = env.obs_layout.position_columns()
    slots = np.stack([row[columns], row[np.add(columns, 1)]], axis=1) * size  # metres, robot 0's frame
    me = pasture.robot_pos[0]
    # the teammates' and the nearest animals' true offsets are among the slots, nearest first
    mates = sorted(pasture.robot_pos[1:] - me, key=np.linalg.norm)
    np.testing.assert_allclose(slots[: len(mates)], mates, atol=1e-6)
    herd_centre = pasture.cattle_pos.mean(axis=0) - me
    np.testing.assert_allclose(slots[len(mates)], herd_centre, atol=1e-6)
    k = env.obs_layout.block("cattle").n_slots
    nearest = sorted(pasture.cattle_pos - me, key=np.linalg.norm)[:k]
    np.testing.assert_allclose(slots[len(mates) + 1 : len(mates) + 1 + k], nearest, atol=1e-6)
    assert 0 not in columns  # the robot's own absolute position is not a slot
    env.close()


def test_loader_fills_the_columns_of_the_runs_level():
    entry = load_entry("ddqn", "RanchPatrol-v0", overrides={**POLAR, "env_kwargs": {"role_hints": "none"}})
    policy_kwargs = entry.constructor_kwargs()["policy_kwargs"]
    assert policy_kwargs["features_extractor_class"] is EntityPolarExtractor
    env = make_parallel_env("patrol", **entry.env_kwargs)
    assert policy_kwargs["features_extractor_kwargs"] == {"xy_columns": env.obs_layout.position_columns()}
    assert policy_kwargs["net_arch"] == [64, 64]  # the file's other policy kwargs are kept
    assert entry.raw["policy_kwargs"]["features_extractor"] == "entity_polar"  # the record keeps the name


#: a hinted level (its observation has no entity slots), with the shaped reward that level needs
HINTED = {"role_hints": "direction", "reward_mode": "shaped"}


@pytest.mark.parametrize(
    ("algo", "env_id", "overrides", "message"),
    [
        ("ddqn", "RanchInterception-v0", {**POLAR, "env_kwargs": HINTED}, "role_hints local or none"),
        ("ddqn", "RanchPatrol-v0", {"policy_kwargs": {"features_extractor": "attention"}}, "entity_polar"),
    ],
)
def test_loader_errors_name_the_problem(algo, env_id, overrides, message):
    with pytest.raises(HyperparamError, match=message):
        load_entry(algo, env_id, overrides=overrides)


@pytest.mark.parametrize("row", ["IPPO", "ISTD3", "VDN", "QMIX", "MATD3", "MAPPO"])
def test_other_rows_take_it_through_the_run_path(row):
    spec = RunSpec(row, "patrol", 0, 10, 1, env_kwargs={"role_hints": "none"}, hyperparameters=POLAR)
    model = build_model(resolve_run(spec))
    extractors = [m for m in model.policy.modules() if isinstance(m, EntityPolarExtractor)]
    assert extractors and all(m.features_dim == extractors[0].features_dim for m in extractors)
    obs = model.get_env().reset()
    model.predict(obs, deterministic=True)  # the extractor runs in the forward pass of every row


def test_ddqn_trains_saves_and_loads_with_the_extractor(tmp_path):
    th.set_num_threads(1)
    overrides = {**POLAR, "env_kwargs": {"role_hints": "none"}, "learning_starts": 50, "n_envs": 1}
    entry = load_entry("ddqn", "RanchHerding-v0", overrides=overrides)
    env = make_vec_env("herding", n_envs=1, seed=0, **entry.env_kwargs)
    model = DDQN(env=env, seed=0, **entry.constructor_kwargs())
    assert isinstance(model.q_net.features_extractor, EntityPolarExtractor)
    model.learn(120)
    model.save(tmp_path / "model")
    loaded = DDQN.load(tmp_path / "model")
    obs = env.reset()
    np.testing.assert_array_equal(
        model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0]
    )
    for name, tensor in model.q_net.state_dict().items():
        assert th.equal(tensor, loaded.q_net.state_dict()[name]), name


@pytest.mark.parametrize("row", ["VDN", "MATD3", "MAPPO"])
def test_joint_rows_save_and_load_with_the_extractor(row, tmp_path):
    th.set_num_threads(1)
    spec = RunSpec(row, "herding", 0, 10, 1, env_kwargs={"role_hints": "none"}, hyperparameters=POLAR)
    model = build_model(resolve_run(spec))
    model.save(tmp_path / "model")
    loaded = type(model).load(tmp_path / "model")
    count = sum(isinstance(m, EntityPolarExtractor) for m in model.policy.modules())
    assert count and sum(isinstance(m, EntityPolarExtractor) for m in loaded.policy.modules()) == count
    obs = model.get_env().reset()
    actions, loaded_actions = (
        model.predict(obs, deterministic=True)[0],
        loaded.predict(obs, deterministic=True)[0],
    )
    np.testing.assert_array_equal(actions, loaded_actions)
