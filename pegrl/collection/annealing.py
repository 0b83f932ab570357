"""Adaptive annealing of the guide probability epsilon (SPEC §6, paper Algorithm 3)."""

from __future__ import annotations

from typing import Any

from pegrl.config import RecipeConfig

__all__ = ["EpsilonAnnealer"]


class EpsilonAnnealer:
    """Algorithm 3 as SPEC §6 reads it.

    epsilon starts at `guidance.epsilon` (0.5) and the completion threshold N at
    `guidance.threshold` (5). Every `guidance.test_every_episodes` (100) training episodes
    the loop runs `guidance.test_episodes` (10) deterministic test episodes and reports the
    number completed to `record_test`:

    - completions > N counts a pass; anything else resets the pass count to 0;
    - after `guidance.passes_to_halve` (3) consecutive passes: epsilon <- epsilon / 2,
      N <- N + 1, pass count <- 0.

    Once N reaches the number of test episodes no test can exceed it, so halving stops
    by itself (SPEC §6).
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
        self.test_every: int = int(g.test_every_episodes)
        self.test_episodes: int = int(g.test_episodes)
        self.passes_to_halve: int = int(g.passes_to_halve)
        if self.test_every < 1 or self.test_episodes < 1 or self.passes_to_halve < 1:
            raise ValueError(
                "train.guidance: test_every_episodes, test_episodes and passes_to_halve "
                "must all be >= 1"
            )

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
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore `state_dict()`; the schedule settings stay those of the recipe."""
        self.epsilon = float(state["epsilon"])
        self.threshold = int(state["threshold"])
        self.count = int(state["count"])
        self.tests_done = int(state["tests_done"])
        self.halvings = int(state["halvings"])
