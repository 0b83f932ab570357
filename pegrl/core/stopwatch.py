"""Seconds and counts per named stage of a session, the trainer's one clock.

In the spirit of TorchRL's `timeit` blocks (sota-implementations), but one object per
session instead of a process-wide registry: a resumed session, a test that trains twice in
one process, or a benchmark beside a run each count their own time.

    clock = Stopwatch()
    with clock("test") as lap:
        ...
    lap.seconds                       # this block's seconds
    clock.add("collect", 0.8, 300)    # time measured elsewhere (the collector thread)
    clock.rate("collect")             # 300 / 0.8 per second over the session
"""

from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass


@dataclass
class Lap:
    """One timed block; `seconds` is set when the block ends."""

    seconds: float = 0.0


class Stopwatch:
    """Total seconds and item counts per stage (`collect`, `learn`, `test`, ...)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.counts: dict[str, int] = defaultdict(int)

    @contextmanager
    def __call__(self, stage: str, count: int = 0) -> Iterator[Lap]:
        """Time the block as `stage` (adding `count` items to it)."""
        lap = Lap()
        t0 = time.perf_counter()
        try:
            yield lap
        finally:
            lap.seconds = time.perf_counter() - t0
            self.add(stage, lap.seconds, count)

    def add(self, stage: str, seconds: float, count: int = 0) -> None:
        """Count `seconds` and `count` items measured elsewhere to `stage`."""
        self.seconds[stage] += seconds
        self.counts[stage] += count

    def rate(self, stage: str) -> float:
        """Items per second of `stage` over the session (0 before any time is counted)."""
        return self.counts[stage] / max(self.seconds[stage], 1e-9)

    def total(self, *stages: str) -> float:
        """The seconds of `stages` together."""
        return sum(self.seconds[s] for s in stages)

    def session_timings(self, wall_s: float) -> dict[str, float]:
        """A training session's timing figures (logged as `time/<key>`): its collected
        frames, the collector's and learner's rates, the tests' seconds, every stage's
        seconds (`pegrl runs profile` reads `stage_<stage>_s`) and the wall time."""
        return {
            "session_frames": float(self.counts["collect"]),
            "collect_fps": self.rate("collect"),
            "learn_updates_per_s": self.rate("learn"),
            "tests_total_s": self.total("test", "select"),
            **{f"stage_{k}_s": v for k, v in self.seconds.items()},
            "wall_s": wall_s,
        }
