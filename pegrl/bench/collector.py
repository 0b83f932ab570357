"""`pegrl bench collector` (pegrl.train): collection alone, frames/s of the trainer's collector
with 1, 2, ... workers (`bench_collector`, docs/scaling.md).
"""

from __future__ import annotations

import copy
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import torch
from torch import nn

from pegrl.agents.networks import make_actor
from pegrl.bench.timing import machine_context
from pegrl.config import RecipeConfig, load_recipe, with_overrides
from pegrl.core.threads import torch_threads
from pegrl.envs.factory import make_env
from pegrl.train.factories import make_collector, make_exploration_policy
from pegrl.train.workers import worker_weights


def _cpu_seconds(pids: Sequence[int]) -> float:
    """CPU seconds (user + system) used so far by this process and the processes `pids`."""
    total = time.process_time()
    tick = os.sysconf("SC_CLK_TCK")
    for pid in pids:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / tick  # utime, stime (fields 14, 15)
    return total


def _time_collector(
    cfg: RecipeConfig, actor: nn.Module, workers: int, batches: int, seed: int
) -> dict[str, Any]:
    """`bench_collector`'s figures for one worker count."""
    wcfg = with_overrides(cfg, {"train.collector.workers": workers})
    cc = wcfg.train.collector
    explore = make_exploration_policy(
        wcfg, copy.deepcopy(actor), torch.Generator().manual_seed(seed)
    )
    remote = workers > 1 or cc.backend != "local"
    t0 = time.perf_counter()
    collector = make_collector(wcfg, explore, (batches + 1) * cc.frames_per_batch, session=0)
    try:
        batch_iter = iter(collector)
        next(batch_iter)  # start-up and the first episode's reset
        startup = time.perf_counter() - t0
        pids = [p.pid for p in getattr(collector, "procs", [])]  # local worker processes
        cpu0, t1 = _cpu_seconds(pids), time.perf_counter()
        collected = 0
        for _ in range(batches):
            if remote:
                collector.update_policy_weights_(worker_weights(explore))
            collected += next(batch_iter).numel()
        seconds, cpu = time.perf_counter() - t1, _cpu_seconds(pids) - cpu0
    finally:
        collector.shutdown()
    return {
        "workers": workers,
        "frames": collected,
        "seconds": seconds,
        "frames_per_s": collected / seconds,
        # CPU time of this process and the local workers: the cost of a frame whatever
        # else the machine runs (Ray actors are not counted: None)
        "cpu_ms_per_frame": 1e3 * cpu / collected if cc.backend == "local" else None,
        "startup_s": startup,
    }


def bench_collector(
    recipe: RecipeConfig | None = None,
    workers: Sequence[int] = (1, 2),
    frames: int = 2000,
    seed: int = 0,
) -> dict[str, Any]:
    """Collection alone, frames/s against the number of collector workers (docs/scaling.md).

    For each count in `workers`, the trainer's own collector (`pegrl.train.factories.
    make_collector` on the recipe with `train.collector.workers` set, on the recipe's
    `train.collector.backend`) with the trainer's guided exploration policy (a fresh actor,
    the recipe's epsilon) collects `frames` steps (whole batches) after one warm-up batch,
    at `train.threads` torch threads as in training; before every batch the weights go to
    the workers as in training (`update_policy_weights_`), so the figure includes the
    weight sync. Nothing learns: this is the collection ceiling, what a learner fast
    enough would be fed. `startup_s` is the time to build the collector and collect its
    first batch (worker start-up included); `cpu_ms_per_frame` the CPU time a frame cost
    (this process and the local workers): on a shared machine frames/s follows the share
    of the cores the run gets, the CPU cost per frame much less."""
    cfg = recipe or load_recipe()
    batches = max(1, -(-frames // cfg.train.collector.frames_per_batch))
    env = make_env(cfg.phase, cfg, seed=seed)
    actor = make_actor(cfg, env.observation_spec["observation"].shape[-1], env.action_spec)
    env.close()
    load_before = os.getloadavg()
    t_start = time.time()
    figures = []
    for count in workers:
        with torch_threads(cfg.train.threads):  # as the training loop collects
            figures.append(_time_collector(cfg, actor, int(count), batches, seed))
    for f in figures:
        f["speedup"] = f["frames_per_s"] / figures[0]["frames_per_s"]
    return {
        "phase": cfg.phase,
        "recipe": cfg.name,
        "backend": cfg.train.collector.backend,
        "frames_per_batch": cfg.train.collector.frames_per_batch,
        "epsilon": cfg.train.guidance.epsilon,
        "figures": figures,
        **machine_context(load_before, t_start),
    }
