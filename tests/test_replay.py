"""Replay buffer factory (method §6): prioritised (TorchRL sum tree) and uniform modes, FIFO
capacity, seeding, and the checkpoint state (rows, FIFO cursor, priorities, generator)."""

from __future__ import annotations

import io
import math

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import TensorDictPrioritizedReplayBuffer, TensorDictReplayBuffer

from pegrl.collection.replay import (
    load_replay_state,
    make_replay_buffer,
    random_transitions,
    replay_state,
    sample_learner_batch,
    write_priorities,
)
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


@pytest.mark.parametrize("prioritized", [True, False])
def test_state_round_trip_restores_rows_cursor_priorities_and_rng(prioritized: bool) -> None:
    """A buffer rebuilt from `replay_state` (through torch.save, as a checkpoint) holds the
    same rows at the same indices, overwrites the same oldest row next (FIFO cursor), and
    samples the same indices with the same importance weights (priorities, generator)."""
    cfg = _cfg(prioritized, capacity=120, batch=16)
    rb = make_replay_buffer(cfg)
    rb.extend(_items(range(150)))  # wrapped: the cursor is at 30
    batch = rb.sample()
    batch["td_error"] = torch.rand(16) * 5
    rb.update_tensordict_priority(batch)
    rb.sample()
    state = replay_state(rb)
    assert state["len"] == 120 and state["data"].batch_size == torch.Size([120])
    buffer = io.BytesIO()
    torch.save(state, buffer)
    buffer.seek(0)
    twin = make_replay_buffer(cfg)
    load_replay_state(twin, torch.load(buffer, weights_only=False))
    assert torch.equal(twin[:]["id"], rb[:]["id"])
    for _ in range(3):
        a, b = rb.sample(), twin.sample()
        assert torch.equal(a["id"], b["id"])
        if prioritized:
            assert torch.equal(a["priority_weight"], b["priority_weight"])
    rb.extend(_items(range(150, 155)))
    twin.extend(_items(range(150, 155)))
    assert torch.equal(twin[:]["id"], rb[:]["id"])
    assert sorted(rb[:]["id"].tolist()) == list(range(35, 155))


def test_state_keeps_the_filled_rows_only() -> None:
    """The default capacity (1e6 rows) is allocated at the first write: the state holds the
    rows written, not the allocation."""
    rb = make_replay_buffer(_cfg(True, capacity=1_000_000, batch=8))
    rb.extend(_items(range(10)))
    state = replay_state(rb)
    assert state["len"] == 10 and state["data"].batch_size == torch.Size([10])
    assert replay_state(make_replay_buffer(_cfg(True)))["data"] is None


@pytest.mark.parametrize("prioritized", [True, False])
def test_learner_batch_is_the_draw_of_sample(prioritized: bool) -> None:
    """`sample_learner_batch` draws what `rb.sample()` draws from a twin buffer (same recipe
    seed, same rows, same priorities): the same indices, rows and importance weights; and
    `write_priorities` leaves the sum tree as `update_tensordict_priority` does, so the
    next draws agree too. A uniform buffer has no weights and nothing to write."""
    cfg = _cfg(prioritized, capacity=300, batch=64)
    data = random_transitions(250, 6, 5, torch.Generator().manual_seed(3), done_fraction=0.2)
    rb, twin = make_replay_buffer(cfg), make_replay_buffer(cfg)
    rb.extend(data.clone())
    twin.extend(data.clone())
    for draw in range(3):
        a, b = rb.sample(), sample_learner_batch(twin)
        assert torch.equal(a["index"], b.index)
        assert torch.equal(a["observation"], b.observation)
        assert torch.equal(a["action"], b.action)
        assert torch.equal(a["next", "observation"], b.next_observation)
        assert torch.equal(a["next", "reward"], b.reward)
        assert torch.equal(a["next", "terminated"], b.terminated)
        assert b.terminated.any() and not b.terminated.all()  # rows, not a constant
        if prioritized:
            assert torch.equal(a["priority_weight"], b.weight)
            assert b.weight.shape == (64,)
            assert draw == 0 or b.weight.min() < 1.0  # priorities written: unequal weights
        else:
            assert b.weight is None
        td_error = torch.rand(64, generator=torch.Generator().manual_seed(draw)) * 3
        a["td_error"] = td_error
        rb.update_tensordict_priority(a)
        write_priorities(twin, b.index, td_error)
    # the priorities written alike: the next draw is the same too
    a, b = rb.sample(), sample_learner_batch(twin)
    assert torch.equal(a["index"], b.index)
    if prioritized:
        assert torch.equal(a["priority_weight"], b.weight)
