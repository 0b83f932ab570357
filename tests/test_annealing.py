"""Adaptive epsilon annealing (method §6, Algorithm 3) on a scripted sequence of tests, and
the periodic test that feeds it (with a scripted episode runner)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from pegrl.collection.annealing import EpsilonAnnealer, first_test_seed, run_annealing_test
from pegrl.config import load_recipe
from pegrl.core.seeding import derive_seed

# (completions, then expected epsilon, N, pass count, halved) after each test, derived by
# hand from method §6 with epsilon0 = 0.5, N0 = 5, 3 passes to halve, 10 test episodes.
SCRIPT = [
    (6, 0.5, 5, 1, False),  # 6 > 5: pass
    (5, 0.5, 5, 0, False),  # 5 is not > 5: fail resets the count
    (7, 0.5, 5, 1, False),
    (8, 0.5, 5, 2, False),
    (10, 0.25, 6, 0, True),  # third consecutive pass: halve, N = 6
    (6, 0.25, 6, 0, False),  # 6 is not > 6
    (7, 0.25, 6, 1, False),
    (7, 0.25, 6, 2, False),
    (9, 0.125, 7, 0, True),
    (8, 0.125, 7, 1, False),
    (8, 0.125, 7, 2, False),
    (8, 0.0625, 8, 0, True),
    (9, 0.0625, 8, 1, False),
    (3, 0.0625, 8, 0, False),  # a bad test in the middle resets
    (9, 0.0625, 8, 1, False),
    (9, 0.0625, 8, 2, False),
    (10, 0.03125, 9, 0, True),
    (10, 0.03125, 9, 1, False),
    (10, 0.03125, 9, 2, False),
    (10, 0.015625, 10, 0, True),  # N reaches test_episodes = 10
    (10, 0.015625, 10, 0, False),  # 10 completions can never exceed N = 10: halving stops
    (10, 0.015625, 10, 0, False),
    (10, 0.015625, 10, 0, False),
    (10, 0.015625, 10, 0, False),
]


def test_scripted_sequence() -> None:
    annealer = EpsilonAnnealer(load_recipe())
    assert (annealer.epsilon, annealer.threshold, annealer.count) == (0.5, 5, 0)
    for i, (completions, eps, n, count, halved) in enumerate(SCRIPT, start=1):
        assert annealer.record_test(completions) is halved, f"test {i}"
        assert (annealer.epsilon, annealer.threshold, annealer.count) == (eps, n, count), i
        assert annealer.tests_done == i
    assert annealer.halvings == 5


def test_due_every_100_episodes() -> None:
    annealer = EpsilonAnnealer(load_recipe())
    assert [annealer.due(e) for e in (0, 1, 99)] == [False, False, False]
    assert annealer.due(100)
    annealer.record_test(0)
    assert not annealer.due(100) and not annealer.due(199)
    assert annealer.due(205)  # the loop checks between batches: 200 was passed
    annealer.record_test(0)
    assert not annealer.due(299) and annealer.due(300)


def test_state_dict_round_trip_and_bad_input() -> None:
    cfg = load_recipe(None, ["train.guidance.epsilon=0.4", "train.guidance.threshold=2"])
    a = EpsilonAnnealer(cfg)
    for completions in (3, 3, 3, 4):
        a.record_test(completions)
    assert (a.epsilon, a.threshold, a.count) == (0.2, 3, 1)
    b = EpsilonAnnealer(cfg)
    b.load_state_dict(a.state_dict())
    assert b.state_dict() == a.state_dict()
    assert b.record_test(4) == a.record_test(4)
    assert b.state_dict() == a.state_dict()
    with pytest.raises(ValueError):
        a.record_test(11)


def test_annealing_test_seeds_completions_and_metrics() -> None:
    """One Algorithm 3 test: episodes from derive_seed(seed, "test") + tests_done *
    test_episodes, their completions recorded, the pass/halve outcome logged."""
    cfg = load_recipe(
        None, ["seed=3", "train.guidance.test_episodes=4", "train.guidance.threshold=2",
               "train.guidance.passes_to_halve=2"],
    )  # fmt: skip
    annealer = EpsilonAnnealer(cfg)
    calls: list[tuple[int, int]] = []
    outcomes = iter([[True, True, True, False], [True, True, True, True], [False] * 4])

    def run_episodes(first: int, n: int) -> list[SimpleNamespace]:
        calls.append((first, n))
        return [SimpleNamespace(success=s) for s in next(outcomes)]

    def summarize(episodes: list[SimpleNamespace]) -> dict:
        wins = sum(e.success for e in episodes)
        return {
            "success_rate": wins / len(episodes),
            "mean_reward_per_step": -0.5,
            "mean_steps": 40.0 if wins else None,
            "peak_force_n": 12.0,
            "mean_abs_force_n": 3.0,
        }

    first = run_annealing_test(annealer, cfg.seed, run_episodes, summarize)
    assert first == {
        "eval/completion_rate": 0.75, "eval/completions": 3, "eval/mean_reward_per_step": -0.5,
        "eval/steps_to_complete": 40.0, "eval/peak_force_n": 12.0, "eval/mean_abs_force_n": 3.0,
        "eval/passed": 1.0, "eval/halved": 0.0, "train/epsilon": 0.5, "train/threshold": 2,
        "train/passes": 1,
    }  # fmt: skip
    second = run_annealing_test(annealer, cfg.seed, run_episodes, summarize)
    assert (second["eval/passed"], second["eval/halved"]) == (1.0, 1.0)  # 4 > N = 2, twice
    assert (second["train/epsilon"], second["train/threshold"], second["train/passes"]) == (
        0.25, 3, 0,
    )  # fmt: skip
    third = run_annealing_test(annealer, cfg.seed, run_episodes, summarize)
    assert third["eval/passed"] == 0.0 and math.isnan(third["eval/steps_to_complete"])
    base = derive_seed(3, "test")
    assert calls == [(base, 4), (base + 4, 4), (base + 8, 4)]
    assert first_test_seed(3, annealer.tests_done, 4) == base + 12  # a resume goes on there
