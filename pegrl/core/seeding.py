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
from typing import Any

import numpy as np
import torch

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
