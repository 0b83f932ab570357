"""Sensor tare (`env.tare`, pegrl.envs.transforms.SensorTare): the reset observation's F/T
channels become exactly 0, every later observation is exactly raw - reset raw (against the
same env without tare, same seed), a constant sensor bias disappears, and batched envs and
partial resets keep one tare per episode."""

from __future__ import annotations

import pytest
import torch
from torchrl.envs import SerialEnv, TransformedEnv
from torchrl.envs.utils import check_env_specs

from pegrl.envs.channels import TARE_KEY
from pegrl.envs.factory import make_batched_env, make_env
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.envs.transforms import ObservationScale, SensorNoise, SensorTare

BIAS = {"sim.randomize.force_bias": [1.0], "sim.randomize.torque_bias": [0.05]}
RAW = {"env.transforms": []}  # no scale: observations in SI units, compared exactly
DOWN = torch.tensor([0.0, 0.0, -0.4, 0.0, 0.0])  # straight down onto the chamfer, 20 mm/s
FT = slice(1, 6)  # insert: pz, then Fx Fy Fz Tx Ty


def _play(env, steps: int = 60) -> tuple[torch.Tensor, torch.Tensor]:
    """The reset observation and the next observations under the DOWN action (up to
    `steps`, or to the end of the episode)."""
    td = env.reset()
    first, later = td["observation"].clone(), []
    for _ in range(steps):
        td = env.step(td.set("action", DOWN))["next"]
        later.append(td["observation"])
        if td["done"]:
            break
    return first, torch.stack(later)


def test_the_chain_places_tare_after_the_noise_and_before_the_scale() -> None:
    env = make_env("insert", seed=0, **{"env.tare": True, "env.force_noise.bias": 0.5})
    kinds = [type(t) for t in env.transform]
    assert kinds == [SensorNoise, SensorTare, ObservationScale]
    assert [type(t) for t in make_env("insert", seed=0).transform] == [ObservationScale]


def test_tare_subtracts_exactly_the_reset_reading() -> None:
    tared = make_env("insert", seed=11, **{"env.tare": True}, **RAW, **BIAS)
    plain = make_env("insert", seed=11, **RAW, **BIAS)
    t_first, t_later = _play(tared)
    p_first, p_later = _play(plain)
    assert bool(p_first[FT].abs().min() > 0)  # the biased raw reading is not 0 ...
    assert torch.equal(t_first[FT], torch.zeros(5))  # ... the tared one is exactly 0
    assert t_first[0] == p_first[0]  # pz is not tared
    torch.testing.assert_close(t_later[:, FT], p_later[:, FT] - p_first[FT], rtol=0, atol=0)
    torch.testing.assert_close(t_later[:, 0], p_later[:, 0], rtol=0, atol=0)
    assert float(p_later[:, 3].abs().max()) > 5.0  # the episode reached contact


def test_tare_removes_a_constant_sensor_bias() -> None:
    # The start is in free space (true F/T = 0 at reset), so the tared observation is the
    # true wrench (the env's raw `force`, `torque`) up to float32 rounding of the bias.
    env = make_env("insert", seed=12, **{"env.tare": True}, **RAW, **BIAS)
    td = env.reset()
    assert torch.equal(td["force"], torch.zeros(3)) and torch.equal(td["torque"], torch.zeros(3))
    bias = td[TARE_KEY][FT]
    assert float(bias[:3].norm()) == pytest.approx(1.0, abs=1e-6)
    peak = 0.0
    for _ in range(60):
        td = env.step(td.set("action", DOWN))["next"]
        true = torch.cat([td["force"], td["torque"][:2]])
        torch.testing.assert_close(td["observation"][FT], true, rtol=0, atol=1e-5)
        peak = max(peak, float(td["force"].norm()))
        if td["done"]:
            break
    assert peak > 5.0  # the episode reached contact


def test_tare_in_the_scaled_chain_and_the_search_phase() -> None:
    env = make_env("insert", seed=13, **{"env.tare": True}, **BIAS)
    check_env_specs(env)
    assert torch.equal(env.reset()["observation"][FT], torch.zeros(5))
    search = make_env("search", seed=13, **{"env.tare": True}, **BIAS)
    td = search.reset()
    assert torch.equal(td["observation"][3:], torch.zeros(3))  # Fx Fy Fz; px py pz kept
    assert bool(td["observation"][:3].abs().sum() > 0)


def test_batched_envs_tare_each_worker() -> None:
    env = make_batched_env("insert", 2, None, parallel=False, seed=14, **{"env.tare": True}, **BIAS)
    check_env_specs(env)
    td = env.rollout(4)
    assert torch.equal(td["observation"][:, 0, FT], torch.zeros(2, 5))
    tare = td[TARE_KEY]
    assert not torch.equal(tare[0, 0], tare[1, 0])  # each worker its own bias direction
    assert torch.equal(tare[:, 1:], tare[:, :1].expand_as(tare[:, 1:]))  # kept all episode


def test_a_partial_reset_keeps_the_other_workers_tare() -> None:
    def worker():
        return make_env("insert", seed=15, **RAW, **BIAS)

    env = TransformedEnv(SerialEnv(2, worker), SensorTare("insert"))
    env.set_seed(15)
    td = env.reset()
    for _ in range(5):
        td = env.step(td.set("action", DOWN.expand(2, 5)))["next"]
    before = td[TARE_KEY].clone()
    td["_reset"] = torch.tensor([[True], [False]])
    td = env.reset(td)
    assert torch.equal(td[TARE_KEY][1], before[1])  # not reset: same episode, same tare
    assert not torch.equal(td[TARE_KEY][0], before[0])  # a new episode, a new bias
    assert torch.equal(td["observation"][0, FT], torch.zeros(5))


def test_the_guide_acts_on_the_tared_observation() -> None:
    # The guide reads the same observation (the cell's zeroed sensor): with a 1 N force
    # bias it sees exactly 0 force at the start, so it starts with its bias-free action.
    cfg_env = make_env("insert", seed=16, **{"env.tare": True}, **BIAS)
    guide = GuidePolicy("insert", cfg_env.recipe)
    td = guide(cfg_env.reset())
    clean = make_env("insert", seed=16)
    clean_td = guide(clean.reset())
    # same start height, zero F/T in both: the same guide action
    assert torch.equal(td["observation"][FT], clean_td["observation"][FT])
    torch.testing.assert_close(td["action"], clean_td["action"], rtol=0, atol=0)


def test_env_tare_is_a_recipe_switch() -> None:
    from pegrl.config import load_recipe
    from pegrl.errors import PegrlError

    assert load_recipe().env.tare is False
    assert load_recipe("recipes/insert.yaml").env.tare is True
    with pytest.raises(PegrlError, match="env.tare"):
        load_recipe(None, ["env.tare=maybe"])
