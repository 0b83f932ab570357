"""The trainer's torch thread counts, fitted to what the machine has free.

torch's intra-op threads spin while they wait: on a 2-core machine beside another busy
process, a learner at 2 threads made 1.3 updates/s against 34 at 1 thread (25x slower,
docs/results.md, "Torch threads per stage"). So a stage's count (`train.threads`,
`train.pretrain.threads`, `train.eval.threads`) above the machine's cores is refused in one
line, and one above its free cores (its cores less the load average, less the core of the
background collector while learning) is lowered to them for this session and said in the
run's first line. The recipe and its config.yaml keep the count asked for; a count that
fits (the default, 1) is never touched, so the same seed gives the same run.
"""

from __future__ import annotations

from pegrl.config import RecipeConfig, with_overrides
from pegrl.core.threads import free_cores
from pegrl.errors import PegrlError

LEARNER = "train.threads"
"""The learner's key: while it learns, the background collector holds a core."""


def _asked(cfg: RecipeConfig) -> dict[str, int]:
    """Each stage's thread count by its recipe key (pretraining, learning, evaluation)."""
    t = cfg.train
    return {"train.pretrain.threads": t.pretrain.threads, LEARNER: t.threads,
            "train.eval.threads": t.eval.threads}  # fmt: skip


def fit_threads(cfg: RecipeConfig) -> tuple[RecipeConfig, str | None]:
    """`cfg` with every stage's thread count at most the free cores, and the line that
    says what was lowered (None: nothing was). A count above the machine's cores is a
    one-line `PegrlError`."""
    collector = 0 if cfg.train.collector.sync else 1  # the background collector's core
    cores, load, free = free_cores()
    asked = _asked(cfg)
    for key, n in asked.items():
        if n > cores:
            raise PegrlError(f"{key}={n}: this machine has {cores} cores; use at most {cores}")
    room = {key: max(1, free - collector) if key == LEARNER else free for key in asked}
    lowered = {key: room[key] for key, n in asked.items() if n > room[key]}
    if not lowered:
        return cfg, None
    for_collector = ", one for the collector" if collector and LEARNER in lowered else ""
    note = (
        f"threads: {', '.join(f'{k} {asked[k]} -> {v}' for k, v in lowered.items())} "
        f"({cores} cores, load {load:.1f}: {free} free{for_collector}; more threads than free "
        "cores spin and slow every update)"
    )
    return with_overrides(cfg, lowered), note
