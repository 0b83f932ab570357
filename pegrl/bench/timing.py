"""What every benchmark shares: seeded action sequences, best-of-n timing and the machine
context (CPUs, load, date) printed beside each figure.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from pegrl.sim.phases import get_phase


def seeded_actions(phase: str, steps: int, num: int = 1, seed: int = 0) -> np.ndarray:
    dim = get_phase(phase).action_dim
    rng = np.random.RandomState(seed)
    return rng.uniform(-1.0, 1.0, size=(steps, num, dim)).astype(np.float32)


def best_of(fn, repeats: int) -> float:
    return min(fn() for _ in range(repeats))


def machine_context(load_before: Sequence[float], t_start: float) -> dict[str, Any]:
    """What a benchmark's figures were measured under: CPUs, load before and after, wall
    time since `t_start` and the start date."""
    return {
        "cpus": os.cpu_count(),
        "load_before": list(load_before),
        "load_after": list(os.getloadavg()),
        "wall_s": time.time() - t_start,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(t_start)),
    }
