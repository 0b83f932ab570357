"""The convergence stop (`train.guidance.converged_tests`, `converged_min_frames`): a run
ends before total_frames once that many annealing tests in a row completed every test
episode, says why, and stays ended on a resume while the stop is on."""

from __future__ import annotations

import json

import pytest

from pegrl.collection.annealing import EpsilonAnnealer, convergence
from pegrl.config import load_recipe, with_overrides
from pegrl.errors import PegrlError
from pegrl.runs.folder import read_metrics
from pegrl.train import resume, train

SMOKE = load_recipe("recipes/smoke.yaml")  # 2 test episodes per test


def _annealer(cfg, completions: list[int]) -> EpsilonAnnealer:
    annealer = EpsilonAnnealer(cfg)
    for k in completions:
        annealer.record_test(k)
    return annealer


def test_the_stop_counts_perfect_tests_in_a_row() -> None:
    cfg = with_overrides(SMOKE, ["train.guidance.converged_tests=2"])
    # 2 of 2, then 1 of 2 (the count restarts), then 2 of 2 twice: stop after the fourth
    assert [_annealer(cfg, [2, 1, 2, 2][:n]).perfect for n in range(1, 5)] == [1, 0, 1, 2]
    assert convergence(cfg, _annealer(cfg, [2, 1, 2]), frames=600) == ""
    reason = convergence(cfg, _annealer(cfg, [2, 1, 2, 2]), frames=600)
    assert reason == (
        "converged: the last 2 tests completed 2 of 2 each (train.guidance.converged_tests=2)"
    )


def test_the_stop_waits_for_its_minimum_frames_and_is_off_at_zero() -> None:
    cfg = with_overrides(
        SMOKE, ["train.guidance.converged_tests=1", "train.guidance.converged_min_frames=600"]
    )
    done = _annealer(cfg, [2])
    assert convergence(cfg, done, frames=599) == ""
    assert convergence(cfg, done, frames=600).startswith("converged")
    assert convergence(SMOKE, _annealer(SMOKE, [2, 2, 2]), frames=10**6) == ""  # 0: off


def test_a_negative_count_is_refused() -> None:
    with pytest.raises(PegrlError, match="train.guidance.converged_tests must be >= 0"):
        with_overrides(SMOKE, ["train.guidance.converged_tests=-1"])


def test_the_perfect_count_survives_a_checkpoint_and_reads_old_ones() -> None:
    cfg = with_overrides(SMOKE, ["train.guidance.converged_tests=2"])
    state = _annealer(cfg, [2]).state_dict()
    again = EpsilonAnnealer(cfg)
    again.load_state_dict(state)
    assert again.perfect == 1
    del state["perfect"]  # a checkpoint written before the count existed
    again.load_state_dict(state)
    assert again.perfect == 0


@pytest.mark.slow
def test_a_run_stops_when_its_tests_pass_and_a_resume_leaves_it(tmp_path, one_torch_thread):
    """The smoke recipe with a goal 0.5 mm below the start (insert.success_z): the
    guide-pretrained actor completes every test, so with converged_tests=1 the run ends at
    the batch of its first test, far before its 1,200 frames, and is evaluated there."""
    overrides = [
        "insert.success_z=0.028",
        "train.guidance.converged_tests=1",
        "train.collector.sync=true",
        "name=stop",
    ]
    cfg = load_recipe("recipes/smoke.yaml", overrides)
    result = train(cfg, runs_dir=tmp_path, progress=False)
    c = result.counters
    assert result.status == "complete" and c.stopped.startswith("converged: the last 1 tests")
    assert c.frames < cfg.train.collector.total_frames and c.tests == 1
    rows = read_metrics(tmp_path / "stop" / "metrics.csv")
    assert [r["value"] for r in rows if r["key"] == "train/stopped_at_frames"] == [c.frames]
    final = json.loads((tmp_path / "stop" / "final_eval.json").read_text())
    assert final["frames"] == c.frames
    again = resume(tmp_path / "stop", progress=False)
    assert again.status == "finished" and again.counters.frames == c.frames
    # with the stop off, the run trains on to its total_frames
    on = resume(tmp_path / "stop", progress=False, overrides=["train.guidance.converged_tests=0"])
    assert on.status == "complete" and on.counters.frames == cfg.train.collector.total_frames
    assert on.counters.stopped == ""
