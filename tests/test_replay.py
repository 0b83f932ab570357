"""Replay buffer factory (SPEC §6): prioritised (TorchRL sum tree) and uniform modes, FIFO
capacity, seeding."""

from __future__ import annotations

import math

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import TensorDictPrioritizedReplayBuffer, TensorDictReplayBuffer

from pegrl.collection.replay import make_replay_buffer
from pegrl.config import RecipeConfig, load_recipe

N_ITEMS, N_HIGH = 100, 10
ALPHA, BETA = 0.6, 0.4


def _cfg(prioritized: bool, capacity: int = 1000, batch: int = 500, seed: int = 0) -> RecipeConfig:
    return load_recipe(
        None,
        [
            f"train.replay.prioritized={str(prioritized).lower()}",
            f"train.replay.capacity={capacity}",
            f"train.replay.batch_size={batch}",
            f"train.replay.alpha={ALPHA}",
            f"train.replay.beta={BETA}",
            f"seed={seed}",
        ],
    )


def _items(ids: range) -> TensorDict:
    n = len(ids)
    return TensorDict({"id": torch.tensor(list(ids)), "observation": torch.zeros(n, 6)}, [n])


def _fill_and_prioritise(rb) -> None:
    """100 items; the first 10 get td_error 10, the rest 0.1 (as TD3Updater writes it)."""
    rb.extend(_items(range(N_ITEMS)))
    batch = rb[:]  # every item, in storage order (ids == storage indices)
    batch["index"] = torch.arange(N_ITEMS)
    batch["td_error"] = torch.where(batch["id"] < N_HIGH, 10.0, 0.1)
    rb.update_tensordict_priority(batch)


def _fraction_high(rb, draws: int = 40) -> tuple[float, int]:
    hits = total = 0
    for _ in range(draws):
        ids = rb.sample()["id"]
        hits += int((ids < N_HIGH).sum())
        total += ids.numel()
    return hits / total, total


def test_prioritised_buffer_samples_high_td_error_more() -> None:
    rb = make_replay_buffer(_cfg(prioritized=True))
    assert isinstance(rb, TensorDictPrioritizedReplayBuffer)
    _fill_and_prioritise(rb)
    # P(i) = p_i^alpha / sum_k p_k^alpha (Schaul et al., proportional):
    high, low = 10.0**ALPHA, 0.1**ALPHA  # 3.981, 0.2512
    p_group = N_HIGH * high / (N_HIGH * high + (N_ITEMS - N_HIGH) * low)  # 0.6378
    frac, n = _fraction_high(rb)
    se = math.sqrt(p_group * (1 - p_group) / n)
    assert abs(frac - p_group) < 3 * se, (frac, p_group, se)
    # Importance weights (p_i / p_min)^(-beta): 1 for low items, 100^(-0.24) for high ones.
    batch = rb.sample()
    w = batch["priority_weight"]
    is_high = batch["id"] < N_HIGH
    assert w[~is_high].tolist() == pytest.approx([1.0] * int((~is_high).sum()), rel=1e-5)
    want_high = (10.0 / 0.1) ** (-ALPHA * BETA)  # 0.3311
    assert w[is_high].tolist() == pytest.approx([want_high] * int(is_high.sum()), rel=1e-5)


def test_uniform_buffer_ignores_priorities() -> None:
    rb = make_replay_buffer(_cfg(prioritized=False))
    assert isinstance(rb, TensorDictReplayBuffer)
    assert not isinstance(rb, TensorDictPrioritizedReplayBuffer)
    _fill_and_prioritise(rb)  # a no-op for a uniform sampler
    frac, n = _fraction_high(rb)
    p_group = N_HIGH / N_ITEMS
    assert abs(frac - p_group) < 3 * math.sqrt(p_group * (1 - p_group) / n), frac
    assert "priority_weight" not in rb.sample()
    assert rb.sample().batch_size == torch.Size([500])


@pytest.mark.parametrize("prioritized", [True, False])
def test_capacity_is_fifo(prioritized: bool) -> None:
    rb = make_replay_buffer(_cfg(prioritized, capacity=5, batch=4))
    rb.extend(_items(range(8)))
    assert len(rb) == 5
    assert sorted(rb[:]["id"].tolist()) == [3, 4, 5, 6, 7]  # 0, 1, 2 were the oldest
    rb.extend(_items(range(8, 10)))
    assert sorted(rb[:]["id"].tolist()) == [5, 6, 7, 8, 9]
    assert set(rb.sample()["id"].tolist()) <= {5, 6, 7, 8, 9}


@pytest.mark.parametrize("prioritized", [True, False])
def test_buffer_is_seeded_from_the_recipe(prioritized: bool) -> None:
    def draws(seed: int) -> list[int]:
        rb = make_replay_buffer(_cfg(prioritized, seed=seed))
        rb.extend(_items(range(N_ITEMS)))
        return rb.sample()["id"].tolist() + rb.sample()["id"].tolist()

    assert draws(0) == draws(0)
    assert draws(0) != draws(1)
