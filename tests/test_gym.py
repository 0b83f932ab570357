"""pegrl.gym: the gymnasium ids, the same episodes as pegrl's TorchRL env, gymnasium's own
checker, terminated vs truncated, and stable-baselines3 TD3 training on it."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

import pegrl.gym  # noqa: F401  (registers the ids)
from pegrl.envs.factory import make_env
from pegrl.gym import ENV_IDS, PegrlGymEnv
from pegrl.sim.phases import get_phase


@pytest.mark.parametrize("phase", ["insert", "search"])
def test_spaces_from_the_phase(phase: str) -> None:
    env = gym.make(ENV_IDS[phase])
    spec = get_phase(phase)
    try:
        assert env.observation_space.shape == (spec.obs_dim,)
        assert env.observation_space.dtype == np.float32
        assert env.action_space.shape == (spec.action_dim,)
        assert (env.action_space.low == -1).all() and (env.action_space.high == 1).all()
        assert env.unwrapped.phase == phase
    finally:
        env.close()


@pytest.mark.parametrize("phase", ["insert", "search"])
def test_same_episode_as_the_torchrl_env(phase: str) -> None:
    """One episode, same seed and actions: equal observations, rewards and end flags."""
    overrides = {f"{phase}.max_steps": 25, "env.deadband": 0.0005}
    genv = gym.make(ENV_IDS[phase], **overrides)
    tenv = make_env(phase, **overrides)
    rng = np.random.default_rng(0)
    try:
        obs, info = genv.reset(seed=7)
        tenv.set_seed(7)
        td = tenv.reset()
        np.testing.assert_array_equal(obs, td["observation"].numpy())
        steps = 0
        while True:
            action = rng.uniform(-1, 1, get_phase(phase).action_dim).astype(np.float32)
            obs, reward, terminated, truncated, info = genv.step(action)
            td["action"] = torch.from_numpy(action)
            out, td = tenv.step_and_maybe_reset(td)
            nxt = out["next"]
            steps += 1
            np.testing.assert_array_equal(obs, nxt["observation"].numpy())
            assert reward == pytest.approx(float(nxt["reward"]), abs=0)
            assert terminated == bool(nxt["terminated"]) and truncated == bool(nxt["truncated"])
            assert info["success"] == bool(nxt["success"])
            if terminated or truncated:
                break
        assert 1 <= steps <= 25
    finally:
        genv.close()
        tenv.close()


def test_observation_is_the_scaled_vector() -> None:
    env = PegrlGymEnv("insert")
    try:
        obs, info = env.reset(seed=0)
        scale = env.recipe.insert.observation_scale[0]
        assert obs[0] == pytest.approx(info["position"][2] * scale, rel=1e-6)
    finally:
        env.close()


def test_check_env_passes() -> None:
    env = gym.make(ENV_IDS["insert"], **{"insert.max_steps": 20})
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env.unwrapped)  # (also renders through an rgb_array copy)
        # the only complaint allowed: the observation vector has no hard bounds
        others = [str(w.message) for w in caught if "infinity" not in str(w.message)]
        assert others == []
    finally:
        env.close()


def test_truncated_at_the_step_limit_and_terminated_on_abort() -> None:
    env = PegrlGymEnv("insert", **{"insert.max_steps": 3})
    try:
        env.reset(seed=0)
        flags = [env.step(np.zeros(5, np.float32))[2:4] for _ in range(3)]
        assert flags == [(False, False), (False, False), (False, True)]
    finally:
        env.close()
    env = PegrlGymEnv("insert")
    try:
        env.reset(seed=0)
        up = np.array([0, 0, 1, 0, 0], np.float32)  # withdraw: the insert HEIGHT abort
        for _ in range(200):
            _, reward, terminated, truncated, info = env.step(up)
            if terminated or truncated:
                break
        assert terminated and not truncated
        assert info["abort_reason"] == "HEIGHT" and not info["success"] and reward == -1.0
    finally:
        env.close()


def test_reset_seed_gives_the_same_start() -> None:
    env = PegrlGymEnv("search")
    try:
        a, _ = env.reset(seed=5)
        env.reset()
        b, _ = env.reset(seed=5)
        c, _ = env.reset(seed=6)
        np.testing.assert_array_equal(a, b)
        assert not np.array_equal(a, c)
    finally:
        env.close()


def test_stable_baselines3_td3_trains() -> None:
    from stable_baselines3 import TD3

    env = gym.make(ENV_IDS["insert"], **{"insert.max_steps": 50})
    try:
        model = TD3(
            "MlpPolicy",
            env,
            learning_starts=100,
            buffer_size=1000,
            batch_size=32,
            policy_kwargs={"net_arch": [16, 16]},
            seed=0,
            device="cpu",
        )
        model.learn(total_timesteps=300)
        assert model.num_timesteps == 300
        assert model.replay_buffer.size() == 300
        assert model._n_updates > 0
        action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
        assert action.shape == (5,) and np.all(np.abs(action) <= 1)
    finally:
        env.close()


def test_a_part_and_yaw_control_reach_the_gym_spaces() -> None:
    # hexagon-18 with yaw control: seven channels (Tz last) and six actions (wz last);
    # the part's geometry is the catalogue's (17.96 mm across flats in 18.00 mm)
    env = gym.make(ENV_IDS["insert"], part="hexagon-18", **{"insert.yaw_control": True})
    assert env.observation_space.shape == (7,) and env.action_space.shape == (6,)
    geometry = env.unwrapped.recipe.sim.geometry
    assert (geometry.shape, geometry.peg_diameter, geometry.hole_diameter) == (
        "hexagon",
        0.01796,
        0.018,
    )
    obs, _ = env.reset(seed=2)
    assert obs.shape == (7,)
    env.close()
