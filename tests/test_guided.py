"""Guided exploration (method §6): guide with probability epsilon, else actor + noise."""

from __future__ import annotations

import math

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Bounded

from pegrl.agents.networks import make_actor
from pegrl.collection.guided import GuidedExplorationPolicy
from pegrl.config import load_recipe
from pegrl.envs.guide_policy import GuidePolicy

N_ENVS, STEPS = 10, 1000  # 10,000 env steps


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def _policy(epsilon: float, std: float = 0.1, seed: int = 0) -> GuidedExplorationPolicy:
    cfg = load_recipe(None, ["train.network.actor_hidden=[16,16]"])
    torch.manual_seed(0)
    actor = make_actor(cfg, 6, Bounded(-1.0, 1.0, shape=(5,)))
    guide = GuidePolicy("insert", cfg)
    return GuidedExplorationPolicy(actor, guide, epsilon, std, torch.Generator().manual_seed(seed))


def _observations(n: int, seed: int) -> torch.Tensor:
    """Scaled insert observations of order 1 (forces up to ~60 N, so the guide saturates)."""
    return torch.randn(n, 6, generator=torch.Generator().manual_seed(seed)) * 1.2


def test_guided_fraction_and_guide_rows_exact() -> None:
    eps = 0.3
    policy = _policy(eps)
    guided_total = 0
    for step in range(STEPS):
        td = TensorDict({"observation": _observations(N_ENVS, step)}, [N_ENVS])
        policy(td)
        g = td["guided"]
        assert g.shape == (N_ENVS, 1) and g.dtype == torch.bool
        assert td["action"].shape == (N_ENVS, 5)
        guided_total += int(g.sum())
        rows = g.squeeze(-1)
        if rows.any():
            expected = policy.guide(TensorDict({"observation": td["observation"]}, [N_ENVS]))
            assert torch.equal(td["action"][rows], expected["action"][rows])
    n = N_ENVS * STEPS
    se = math.sqrt(eps * (1 - eps) / n)  # 0.00458
    assert abs(guided_total / n - eps) < 3 * se, guided_total / n


def test_actor_rows_are_actor_plus_clipped_noise() -> None:
    std = 0.1
    policy = _policy(0.0, std=std)
    obs = _observations(20000, 1)
    td = policy(TensorDict({"observation": obs}, [20000]))
    assert not td["guided"].any()
    mean = policy.actor(TensorDict({"observation": obs}, [20000]))["action"]
    assert td["action"].abs().max() <= 1.0
    delta = (td["action"] - mean)[(mean.abs() < 0.5)]  # far from the bounds: never clipped
    assert delta.mean().abs() < 4 * std / math.sqrt(delta.numel())
    assert delta.std().item() == pytest.approx(std, rel=0.03)
    # std 0: exactly the actor's action.
    td0 = _policy(0.0, std=0.0)(TensorDict({"observation": obs}, [20000]))
    torch.testing.assert_close(td0["action"], mean)
    # Clipping: with std 10, P(|mu + n| > 1) ~ 1 - 2 / (10 sqrt(2 pi)) = 0.92 on the bound.
    wide = _policy(0.0, std=10.0)(TensorDict({"observation": obs}, [20000]))["action"]
    assert wide.abs().max() == 1.0
    on_bound = float((wide.abs() == 1.0).float().mean())
    assert on_bound == pytest.approx(1 - 2 / (10 * math.sqrt(2 * math.pi)), abs=0.01)


def test_deterministic_given_generator_and_set_epsilon() -> None:
    obs = _observations(64, 5)
    a = _policy(0.5, seed=11)(TensorDict({"observation": obs}, [64]))
    b = _policy(0.5, seed=11)(TensorDict({"observation": obs}, [64]))
    c = _policy(0.5, seed=12)(TensorDict({"observation": obs}, [64]))
    assert torch.equal(a["action"], b["action"]) and torch.equal(a["guided"], b["guided"])
    assert not torch.equal(a["guided"], c["guided"])
    policy = _policy(0.5)
    policy.set_epsilon(1.0)
    assert policy(TensorDict({"observation": obs}, [64]))["guided"].all()
    policy.set_epsilon(0.0)
    assert not policy(TensorDict({"observation": obs}, [64]))["guided"].any()
    with pytest.raises(ValueError):
        policy.set_epsilon(1.5)


def test_unbatched_and_two_batch_dims() -> None:
    policy = _policy(0.5)
    td = policy(TensorDict({"observation": torch.zeros(6)}, []))
    assert td["guided"].shape == (1,) and td["action"].shape == (5,)
    td = policy(TensorDict({"observation": torch.zeros(3, 4, 6)}, [3, 4]))
    assert td["guided"].shape == (3, 4, 1) and td["action"].shape == (3, 4, 5)
