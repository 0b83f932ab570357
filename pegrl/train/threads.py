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

import dataclasses

from pegrl.config import RecipeConfig
from pegrl.core.threads import free_cores
from pegrl.errors import PegrlError

STAGES = ("train.pretrain.threads", "train.threads", "train.eval.threads")
"""The recipe keys of the stages' thread counts (pretraining, learning, evaluation)."""


def _count(cfg: RecipeConfig, key: str) -> int:
    node = cfg
    for part in key.split("."):
        node = getattr(node, part)
    return int(node)  # type: ignore[call-overload]


def fit_threads(cfg: RecipeConfig) -> tuple[RecipeConfig, str | None]:
    """`cfg` with every stage's thread count at most the free cores, and the line that
    says what was lowered (None: nothing was). A count above the machine's cores is a
    one-line `PegrlError`."""
    collector = 0 if cfg.train.collector.sync else 1  # the background collector's core
    cores, load, free = free_cores()
    asked = {key: _count(cfg, key) for key in STAGES}
    for key, n in asked.items():
        if n > cores:
            raise PegrlError(f"{key}={n}: this machine has {cores} cores; use at most {cores}")
    fitted = dict(asked)
    for key, n in asked.items():
        room = max(1, free - collector) if key == "train.threads" else free
        fitted[key] = min(n, room)
    lowered = [f"{k} {asked[k]} -> {fitted[k]}" for k in STAGES if fitted[k] != asked[k]]
    if not lowered:
        return cfg, None
    train = cfg.train
    train = dataclasses.replace(
        train,
        threads=fitted["train.threads"],
        pretrain=dataclasses.replace(train.pretrain, threads=fitted["train.pretrain.threads"]),
        eval=dataclasses.replace(train.eval, threads=fitted["train.eval.threads"]),
    )
    learner_lowered = fitted["train.threads"] != asked["train.threads"]
    for_collector = ", one for the collector" if collector and learner_lowered else ""
    note = (
        f"threads: {', '.join(lowered)} ({cores} cores, load {load:.1f}: {free} free"
        f"{for_collector}; more threads than free cores spin and slow every update)"
    )
    return dataclasses.replace(cfg, train=train), note
