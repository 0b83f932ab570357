"""Adaptive epsilon annealing (SPEC §6, Algorithm 3) on a scripted sequence of tests."""

from __future__ import annotations

import pytest

from pegrl.collection.annealing import EpsilonAnnealer
from pegrl.config import load_recipe

# (completions, then expected epsilon, N, pass count, halved) after each test, derived by
# hand from SPEC §6 with epsilon0 = 0.5, N0 = 5, 3 passes to halve, 10 test episodes.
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
