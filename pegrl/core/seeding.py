"""Every random stream of a run follows from the recipe's `seed`, each consumer on its own.

- `derive_seed(seed, tag)`: a named consumer's seed ("test", "explore", "pretrain",
  "collect:<session>", ...), by hashing, so that adding a consumer moves no other stream;
- `noise_stream_seed(seed, index)`: the `index`-th noise transform of an env seeded with
  `seed` (numpy `SeedSequence` children: independent streams per transform);
- `replay_seed(seed)`: the replay buffer's sampling generator;
- `seed_everything`, `rng_state`, `set_rng_state`: the global generators (Python, NumPy,
  torch: torch's drives TorchRL's samplers), seeded at the start of a run and saved in
  its checkpoints.
"""

from __future__ import annotations

import hashlib
import random
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from pegrl.errors import PegrlError

REPLAY_SEED_OFFSET = 7919
"""Added to the run seed for the replay buffer's generator, so that it does not replay the
stream of any other generator seeded with the run seed."""


def derive_seed(seed: int, tag: str) -> int:
    """A stable 31-bit seed for one consumer (`tag`) of the run seed."""
    digest = hashlib.sha256(f"{seed}:{tag}".encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF


def noise_stream_seed(seed: int, index: int) -> int:
    """A 63-bit seed for noise transform `index` of an env seeded with `seed`."""
    state = np.random.SeedSequence([int(seed) & 0xFFFFFFFFFFFFFFFF, index]).generate_state(
        2, dtype=np.uint32
    )
    return (int(state[0]) << 31) ^ int(state[1])


def replay_seed(seed: int) -> int:
    """The seed of the replay buffer's sampling generator."""
    return seed + REPLAY_SEED_OFFSET


def seed_everything(seed: int) -> None:
    """Seed Python, NumPy and torch's global generators."""
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


def rng_state() -> dict[str, Any]:
    """Global RNG states (Python, NumPy, torch) for a checkpoint."""
    return {
        "python": random.getstate(),
        "numpy": np.random.get_state(),
        "torch": torch.get_rng_state(),
    }


def set_rng_state(state: dict[str, Any]) -> None:
    """Restore the states saved by `rng_state`."""
    random.setstate(state["python"])
    np.random.set_state(state["numpy"])
    torch.set_rng_state(state["torch"])


# ---- the seed protocol: which episode seeds serve what (docs/method.md, "Seed ranges") ----


@dataclass(frozen=True)
class SeedRange:
    """Episode seeds `first .. stop - 1`, kept for one use."""

    name: str
    first: int
    stop: int
    use: str
    """What the range is for, in a few words (shown beside every figure measured on it)."""


SEED_RANGES: tuple[SeedRange, ...] = (
    SeedRange("training", 0, 10_000, "run seeds and the tests' episodes"),
    SeedRange("final-eval", 10_000, 20_000, "a run's own final evaluation (train.eval.seed)"),
    SeedRange("selection", 20_000, 30_000, "a run's selection tests (train.selection.seed)"),
    SeedRange("spent", 500_000, 700_000, "earlier grids, where choices were made: no claim"),
    SeedRange("screening", 700_000, 800_000, "every choice: a recipe value, a seed, a checkpoint"),
    SeedRange("reporting", 800_000, 900_000, "touched only to report a choice already made"),
)
"""The named ranges. A run derives its workers' and its annealing tests' seeds by hashing
(`derive_seed`), anywhere in [0, 2**31): one of them lands in the 200,000 seeds of the
screening and reporting ranges with a chance of about 1e-4 per seed."""

REPORTING = "reporting"
"""The range a command plays only when told it reports (`--report`)."""
_REPORT = next(r for r in SEED_RANGES if r.name == REPORTING)
_SCREEN = next(r for r in SEED_RANGES if r.name == "screening")


def seed_range(first: int, episodes: int) -> str:
    """The name of the range that holds episode seeds `first .. first + episodes - 1`:
    one of `SEED_RANGES`, "unnamed" (outside them all) or "mixed" (across a boundary)."""
    last = first + episodes - 1
    for r in SEED_RANGES:
        inside = (r.first <= first < r.stop, r.first <= last < r.stop)
        if all(inside):
            return r.name
        if any(inside) or (first < r.first and last >= r.stop):
            return "mixed"
    return "unnamed"


def check_reporting(first: int, episodes: int, report: bool) -> str:
    """The range of `first .. first + episodes - 1`; a `PegrlError` when it touches the
    reporting range without `report` (the protocol: a reporting seed is played only to
    report a decision already made), or when `report` is asked for elsewhere."""
    name = seed_range(first, episodes)
    touches = first < _REPORT.stop and first + episodes > _REPORT.first  # any seed inside
    if touches and not report:
        raise PegrlError(
            f"seeds {first}..{first + episodes - 1} are in the reporting range "
            f"({_REPORT.first}-{_REPORT.stop - 1}), played only to report a choice already "
            "made: pass --report to say this is that, or use the screening range "
            f"({_SCREEN.first}+) to choose"
        )
    if report and name != REPORTING:
        raise PegrlError(
            f"--report: seeds {first}..{first + episodes - 1} are not in the reporting range "
            f"({_REPORT.first}-{_REPORT.stop - 1}), they are {name}"
        )
    return name
