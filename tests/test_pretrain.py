"""Pretraining (method §6): state ranges, observation reward / done, and that the actor and
both critics fit the real guide and reward functions."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Bounded

from pegrl.agents.networks import make_actor, make_critic
from pegrl.agents.pretrain import (
    network_observation,
    observation_done,
    observation_reward,
    pretrain,
    pretrain_actor,
    sample_states,
    state_ranges,
)
from pegrl.config import RecipeConfig, load_recipe
from pegrl.sim.phases import get_phase

ACTION_DIM = {"search": 3, "insert": 5}
FAST = [
    "train.network.actor_hidden=[64,64]",
    "train.network.critic_hidden=[64,64]",
    "train.pretrain.samples=20000",
    "train.pretrain.steps=600",
    "train.pretrain.batch_size=256",
    "train.pretrain.lr=0.003",
]


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def _gen(seed: int = 0) -> torch.Generator:
    return torch.Generator().manual_seed(seed)


def test_state_ranges_from_phase_config() -> None:
    cfg = load_recipe()
    low, high = state_ranges(cfg, "search")
    # px, py in +-9 mm, pz in (27, 40.5) mm, forces +-50 N (method §2).
    np.testing.assert_allclose(low, [-0.009, -0.009, 0.027, -50, -50, -50])
    np.testing.assert_allclose(high, [0.009, 0.009, 0.0405, 50, 50, 50])
    low, high = state_ranges(cfg, "insert")
    # pz from 1 mm past the goal to the 29.5 mm withdrawal limit; F +-50 N, T +-2 N m.
    np.testing.assert_allclose(low, [-0.001, -50, -50, -50, -2, -2])
    np.testing.assert_allclose(high, [0.0295, 50, 50, 50, 2, 2])


@pytest.mark.parametrize("phase", ["search", "insert"])
def test_sample_states_uniform_and_deterministic(phase: str) -> None:
    cfg = load_recipe()
    s = sample_states(cfg, phase, 20000, _gen(3))
    assert s.shape == (20000, 6) and s.dtype == torch.float64
    low, high = (torch.as_tensor(b) for b in state_ranges(cfg, phase))
    assert (s >= low).all() and (s <= high).all()
    # Uniform: mean (low + high) / 2 within 4 standard errors, sd = width / sqrt(12).
    se = (high - low) / np.sqrt(12) / np.sqrt(len(s))
    assert ((s.mean(0) - (low + high) / 2).abs() < 4 * se).all()
    torch.testing.assert_close(s, sample_states(cfg, phase, 20000, _gen(3)))


def test_network_observation_scales_like_the_env() -> None:
    cfg = load_recipe()
    s = torch.tensor([[0.0285, 50.0, -25.0, 10.0, 2.0, -1.0]], dtype=torch.float64)
    obs = network_observation(cfg, "insert", s)
    assert obs.dtype == torch.float32
    assert obs.tolist()[0] == pytest.approx([1.0, 1.0, -0.5, 0.2, 1.0, -0.5])
    unscaled = load_recipe(None, ["env.transforms=[deadband]"])
    assert network_observation(unscaled, "insert", s).tolist()[0] == pytest.approx(s.tolist()[0])


def test_observation_reward_and_done_by_hand() -> None:
    cfg = load_recipe()  # K = 0.5, force_max 50 N, position_max 15 mm, hmax 28.5 mm
    # Hand-over (search.handover_lateral = 1 mm): pz <= 28.5 mm and |px|, |py| <= 1 mm.
    search = np.array(
        [
            [0.003, 0.004, 0.0285, 0.0, 0.0, 25.0],  # 5 mm off axis at 28.5 mm
            [0.001, -0.001, 0.0285, 0.0, 0.0, 0.0],  # on the corner of the 1 mm box: done
            [0.0011, 0.0, 0.028, 0.0, 0.0, 0.0],  # 1.1 mm off in x, below 28.5 mm
            [0.0, 0.0, 0.029, 0.0, 0.0, 0.0],  # centred, above the hand-over height
        ]
    )
    r = observation_reward(cfg, "search", search)
    assert r[0] == pytest.approx(0.5 * (-25 / 50) + 0.5 * (-5 / 15))
    assert observation_done(cfg, "search", search).tolist() == [False, True, False, False]
    wide = load_recipe(None, ["search.handover_lateral=0.006"])
    assert observation_done(wide, "search", search).tolist() == [True, True, True, False]
    insert = np.array(
        [
            [0.01425, 30.0, 40.0, 0.0, 0.0, 0.0],  # |F| = 50 N: f = -1; h = hmax / 2: f1 = 0
            [0.0, 0.0, 0.0, 0.0, 0.25, 0.0],  # |T| = 0.25: g = -(1/8)^(1/3) = -0.5
            [0.0001, 0.0, 0.0, 0.0, 0.0, 0.0],
        ]
    )
    r = observation_reward(cfg, "insert", insert)
    assert r[0] == pytest.approx(0.5 * (-1.0 + 0.0) / 2 + 0.5 * 0.0)
    assert r[1] == pytest.approx(0.5 * (0.0 - 0.5) / 2 + 0.5 * 0.6)
    assert observation_done(cfg, "insert", insert).tolist() == [False, True, False]


def _nets(cfg: RecipeConfig, phase: str):
    torch.manual_seed(0)
    spec = Bounded(-1.0, 1.0, shape=(ACTION_DIM[phase],))
    actor = make_actor(cfg, 6, spec)
    critics = [make_critic(cfg, 6, ACTION_DIM[phase]) for _ in range(2)]
    return actor, critics


def _held_out_errors(cfg: RecipeConfig, phase: str, actor, critics) -> list[float]:
    """MSE on fresh states: actor vs guide, each critic vs reward (0.7 where done)."""
    s = sample_states(cfg, phase, 5000, _gen(99))
    obs = network_observation(cfg, phase, s)
    guide = torch.as_tensor(get_phase(phase).guide_action(cfg, s.numpy()), dtype=torch.float32)
    done = observation_done(cfg, phase, s.numpy())
    r = np.where(done, cfg.train.pretrain.done_reward, observation_reward(cfg, phase, s.numpy()))
    target = torch.as_tensor(r, dtype=torch.float32).view(-1, 1)
    a = torch.rand(len(s), ACTION_DIM[phase], generator=_gen(98)) * 2 - 1
    with torch.no_grad():
        errors = [
            float(
                ((actor(TensorDict({"observation": obs}, [len(s)]))["action"] - guide) ** 2).mean()
            )
        ]
        for c in critics:
            q = c(TensorDict({"observation": obs, "action": a}, [len(s)]))["state_action_value"]
            errors.append(float(((q - target) ** 2).mean()))
    return errors


@pytest.mark.parametrize("phase", ["search", "insert"])
def test_pretraining_fits_real_guide_and_reward(phase: str) -> None:
    cfg = load_recipe(None, FAST)
    actor, critics = _nets(cfg, phase)
    before = _held_out_errors(cfg, phase, actor, critics)
    losses = pretrain(cfg, phase, actor, critics, _gen(0))
    after = _held_out_errors(cfg, phase, actor, critics)
    for name in ("actor", "critic"):
        curve = losses[name]
        assert len(curve) == cfg.train.pretrain.steps
        assert np.mean(curve[-20:]) < 0.2 * curve[0], (name, curve[0], np.mean(curve[-20:]))
    # Held out: actor and each of the two critics at < 20% of their untrained error.
    for b, a in zip(before, after, strict=True):
        assert a < 0.2 * b, (before, after)


def test_pretraining_switches_and_custom_functions() -> None:
    cfg = load_recipe(None, [*FAST, "train.pretrain.actor=false", "train.pretrain.steps=5"])
    actor, critics = _nets(cfg, "insert")
    actor_before = [p.clone() for p in actor.parameters()]
    out = pretrain(cfg, "insert", actor, critics, _gen(0))
    assert out["actor"] == [] and len(out["critic"]) == 5
    assert all(torch.equal(p, q) for p, q in zip(actor.parameters(), actor_before, strict=True))
    # Any guide function on physical states works; here a constant one.
    cfg = load_recipe(None, [*FAST, "train.pretrain.steps=100"])
    losses = pretrain_actor(cfg, "insert", actor, lambda s: np.full((len(s), 5), 0.25), _gen(0))
    assert len(losses) == 100 and losses[-1] < 0.05 * losses[0]
    out = actor(TensorDict({"observation": torch.zeros(1, 6)}, [1]))["action"]
    assert out.tolist()[0] == pytest.approx([0.25] * 5, abs=0.05)
