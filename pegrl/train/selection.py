"""Keeping the best tested actor instead of the last (`train.selection`; docs/method.md,
"Where pegrl departs from the paper").

A run's tested completion rate can fall from 1.0 to 0.0 within a few batches and recover
later (docs/journal/, "Why seed 0 differs"): the actor a run ends with is one draw of a
bimodal outcome. `ActorSelection` tests the deterministic actor every
`train.selection.every_frames` frames on one fixed set of start states (the same seeds
every time, so the candidates are compared on equal terms) and keeps a copy of the best
one's weights. The ranking is lexicographic: more successes, then fewer aborts; a tie
keeps the later, longer-trained actor. Steps to complete are recorded but not ranked: on
five seeds of the paper scene (`recipes/history/insert-paper-scene.yaml`) a ranking that
broke ties by fewer steps kept an earlier, faster actor that did worse on held-out seeds in
two of five runs (90 % vs the last
actor's 95 %, with a 71 N peak; docs/journal/, "Seed reliability"). The test runs after
the batch's learning, so it scores the actor the collector acts with next, and the run's
last test scores the last actor itself. The final evaluation then runs on held-out seeds
(`train.eval.seed`), which the selection never saw.

The selection tests feed nothing back into training: the annealer has its own tests
(Algorithm 3), so a run's learning is the same with the selection on or off.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from torch import nn

from pegrl.config import SelectionConfig
from pegrl.evaluation.episodes import EpisodeRecord, summarize

__all__ = ["ActorSelection", "SelectionScore"]


@dataclass(frozen=True)
class SelectionScore:
    """One selection test of one actor."""

    frames: int
    """Training frames when the actor was tested."""
    updates: int
    """TD3 updates the actor had had."""
    successes: int
    aborts: int
    mean_steps: float
    """Mean steps to complete over the successes (inf when none succeeded)."""

    @classmethod
    def of(cls, frames: int, updates: int, records: Sequence[EpisodeRecord]) -> SelectionScore:
        summary = summarize(records)
        steps = summary["mean_steps"]
        return cls(
            frames=frames,
            updates=updates,
            successes=sum(r.success for r in records),
            aborts=sum(summary["aborts"].values()),
            mean_steps=math.inf if steps is None else float(steps),
        )

    def key(self) -> tuple[int, int]:
        """Larger is better: successes, then fewer aborts."""
        return (self.successes, -self.aborts)


class ActorSelection:
    """The best tested actor of a run so far (its weights and its score)."""

    def __init__(self, cfg: SelectionConfig) -> None:
        self.cfg = cfg
        self.best: SelectionScore | None = None
        self.best_actor: dict[str, Any] | None = None
        """The best actor's state_dict (a detached copy)."""
        self.last_frames: int = -1
        """Frames at the last selection test (-1: none yet)."""
        self.last_updates: int = -1
        """Updates of the actor the last selection test scored (-1: none yet)."""

    @property
    def enabled(self) -> bool:
        return self.cfg.every_frames > 0

    def due(self, frames: int) -> bool:
        """A test is due once `every_frames` frames have passed since the last one (the
        first after `every_frames` frames)."""
        if not self.enabled:
            return False
        since = frames - max(self.last_frames, 0)
        return since >= self.cfg.every_frames

    def consider(
        self, actor: nn.Module, frames: int, updates: int, records: Sequence[EpisodeRecord]
    ) -> dict[str, float]:
        """Score `actor` (after `updates` TD3 updates) on its test episodes `records` (of
        `cfg.episodes` episodes from `cfg.seed`); keep it when it is at least as good as the
        best so far (a tie keeps this later one). Returns the test's metrics
        (`eval/select_*`)."""
        score = SelectionScore.of(frames, updates, records)
        self.last_frames, self.last_updates = frames, updates
        kept = self.best is None or score.key() >= self.best.key()
        if kept:
            self.best = score
            self.best_actor = copy.deepcopy(actor.state_dict())
        return {
            "eval/select_successes": float(score.successes),
            "eval/select_aborts": float(score.aborts),
            "eval/select_steps": score.mean_steps if math.isfinite(score.mean_steps) else math.nan,
            "eval/select_kept": float(kept),
            "eval/select_best_frames": float(self.best.frames),
            "eval/select_best_successes": float(self.best.successes),
        }

    def state_dict(self) -> dict[str, Any]:
        return {
            "best": None if self.best is None else asdict(self.best),
            "best_actor": self.best_actor,
            "last_frames": self.last_frames,
            "last_updates": self.last_updates,
        }

    def load_state_dict(self, state: dict[str, Any] | None) -> None:
        """Restore `state_dict()` (None: a checkpoint written before selection existed)."""
        if not state:
            return
        best = state["best"]
        self.best = None if best is None else SelectionScore(**{"updates": -1, **best})
        self.best_actor = state["best_actor"]
        self.last_frames = int(state["last_frames"])
        self.last_updates = int(state.get("last_updates", -1))
