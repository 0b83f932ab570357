"""Adaptive annealing of the guide probability epsilon (method §6, paper Algorithm 3): the
schedule (`EpsilonAnnealer`) and the periodic test of the deterministic actor that feeds it
(`run_annealing_test`).

The test's episodes are run by a callable the caller injects (the training layer passes
`pegrl.evaluation.episodes.run_episodes` on its test env), because the evaluation code sits
above this layer; everything else of the test (its seeds, the pass/halve decision, its
metrics) is here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

from pegrl.config import RecipeConfig
from pegrl.core.seeding import derive_seed

__all__ = [
    "EpsilonAnnealer",
    "convergence",
    "stays_stopped",
    "EpisodeOutcome",
    "fine_tuning",
    "run_annealing_test",
    "first_test_seed",
]


def fine_tuning(cfg: RecipeConfig, frames: int) -> bool:
    """Whether a run that has collected `frames` frames is in its fine-tuning stage
    (`train.guidance.finetune_frames`: its last frames, where epsilon and the anchor are 0)."""
    stage = cfg.train.guidance.finetune_frames
    return stage > 0 and frames >= cfg.train.collector.total_frames - stage


class EpsilonAnnealer:
    """Algorithm 3 as method §6 reads it.

    epsilon starts at `guidance.epsilon` (0.5) and the completion threshold N at
    `guidance.threshold` (5). Every `guidance.test_every_episodes` (100) training episodes
    the loop runs `guidance.test_episodes` (10) deterministic test episodes and reports the
    number completed to `record_test`:

    - completions > N counts a pass; anything else resets the pass count to 0;
    - after `guidance.passes_to_halve` (3) consecutive passes: epsilon <- epsilon / 2,
      N <- N + 1, pass count <- 0.

    Once N reaches the number of test episodes no test can exceed it, so halving stops
    by itself (method §6).
    """

    def __init__(self, cfg: RecipeConfig) -> None:
        g = cfg.train.guidance
        self.epsilon: float = float(g.epsilon)
        """Current probability of taking the guide's action."""
        self.threshold: int = int(g.threshold)
        """Current completion threshold N."""
        self.count: int = 0
        """Consecutive passed tests since the last halving or failure."""
        self.tests_done: int = 0
        """Tests recorded so far."""
        self.halvings: int = 0
        """Times epsilon was halved."""
        self.perfect: int = 0
        """Consecutive tests, up to the last, that completed every test episode."""
        self.test_every: int = int(g.test_every_episodes)
        self.test_episodes: int = int(g.test_episodes)
        self.passes_to_halve: int = int(g.passes_to_halve)

    def due(self, episodes_done: int) -> bool:
        """True when test number `tests_done + 1` is due: `episodes_done` training episodes
        have reached `(tests_done + 1) * test_every_episodes`. A loop that only checks now
        and then (after each collector batch) thus still tests once per 100 episodes; if it
        jumped past several multiples at once, it stays due until the tests catch up."""
        return episodes_done >= (self.tests_done + 1) * self.test_every

    def record_test(self, completions: int) -> bool:
        """Record one test's number of completed episodes (0..test_episodes). Returns True
        when this test halved epsilon."""
        if not 0 <= completions <= self.test_episodes:
            raise ValueError(f"completions must be in [0, {self.test_episodes}], got {completions}")
        self.tests_done += 1
        self.perfect = self.perfect + 1 if completions == self.test_episodes else 0
        if completions > self.threshold:
            self.count += 1
        else:
            self.count = 0
        if self.count >= self.passes_to_halve:
            self.epsilon /= 2.0
            self.threshold += 1
            self.count = 0
            self.halvings += 1
            return True
        return False

    def state_dict(self) -> dict[str, Any]:
        """The annealing state (for checkpoints)."""
        return {
            "epsilon": self.epsilon,
            "threshold": self.threshold,
            "count": self.count,
            "tests_done": self.tests_done,
            "halvings": self.halvings,
            "perfect": self.perfect,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore `state_dict()`; the schedule settings stay those of the recipe."""
        self.epsilon = float(state["epsilon"])
        self.threshold = int(state["threshold"])
        self.count = int(state["count"])
        self.tests_done = int(state["tests_done"])
        self.halvings = int(state["halvings"])
        self.perfect = int(state.get("perfect", 0))  # absent from checkpoints before it


def convergence(cfg: RecipeConfig, annealer: EpsilonAnnealer, frames: int) -> str:
    """Why a run that has `frames` frames may stop before total_frames, or "" where it
    may not (`guidance.converged_tests`, `converged_min_frames`; 0 tests: never)."""
    g = cfg.train.guidance
    if g.converged_tests <= 0 or frames < g.converged_min_frames:
        return ""
    if annealer.perfect < g.converged_tests:
        return ""
    return (
        f"converged: the last {annealer.perfect} tests completed {annealer.test_episodes} of "
        f"{annealer.test_episodes} each (train.guidance.converged_tests={g.converged_tests})"
    )


def stays_stopped(cfg: RecipeConfig, stopped: str) -> bool:
    """Whether a run the convergence stop ended (`stopped`: its reason, "" if it was not)
    stays ended: while the stop is on; a resume with `train.guidance.converged_tests=0`
    trains it on to total_frames."""
    return bool(stopped) and cfg.train.guidance.converged_tests > 0


class EpisodeOutcome(Protocol):
    """What the test needs of one episode's record (`pegrl.evaluation.EpisodeRecord`)."""

    success: bool


def first_test_seed(seed: int, tests_done: int, test_episodes: int) -> int:
    """The first episode seed of test number `tests_done + 1` of a run seeded `seed`: the
    tests walk one fixed sequence of start states, `test_episodes` further per test, so a
    resumed run continues it where it stopped."""
    return derive_seed(seed, "test") + tests_done * test_episodes


def run_annealing_test(
    annealer: EpsilonAnnealer,
    seed: int,
    run_episodes: Callable[[int, int], Sequence[EpisodeOutcome]],
    summarize: Callable[[Sequence[EpisodeOutcome]], Mapping[str, Any]],
) -> dict[str, float]:
    """One Algorithm 3 test: `annealer.test_episodes` deterministic episodes from
    `first_test_seed(seed, ...)`, their completion count recorded in `annealer` (which may halve
    epsilon and raise N). Returns the test's metrics (`eval/`, and the schedule's state
    after the test under `train/`).

    `run_episodes(first_seed, n)` runs episodes `first_seed .. first_seed + n - 1` of the
    actor; `summarize(episodes)` gives their figures (`pegrl.evaluation.summarize` keys:
    success_rate, mean_reward_per_step, mean_steps, peak_force_n, mean_abs_force_n).
    """
    first = first_test_seed(seed, annealer.tests_done, annealer.test_episodes)
    episodes = run_episodes(first, annealer.test_episodes)
    summary = summarize(episodes)
    completions = sum(e.success for e in episodes)
    threshold = annealer.threshold  # N before this test
    halved = annealer.record_test(completions)
    steps = summary["mean_steps"]
    return {
        "eval/completion_rate": summary["success_rate"],
        "eval/completions": completions,
        "eval/mean_reward_per_step": summary["mean_reward_per_step"],
        "eval/steps_to_complete": math.nan if steps is None else steps,
        "eval/peak_force_n": summary["peak_force_n"],
        "eval/mean_abs_force_n": summary["mean_abs_force_n"],
        "eval/passed": float(completions > threshold),
        "eval/halved": float(halved),
        "train/epsilon": annealer.epsilon,
        "train/threshold": annealer.threshold,
        "train/passes": annealer.count,
    }
