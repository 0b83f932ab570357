"""`pegrl bench threads` (pegrl.agents, pegrl.evaluation): what torch's intra-op thread count
does to the stages of a run: pretraining steps, learner updates at the recipe's batch
(alone, and while a second thread collects, as in training) and evaluation episodes, timed
at each count, interleaved and repeated (`bench_threads`); the trainer's defaults
(`train.pretrain.threads`, `train.threads`, `train.eval.threads`) come from it
(docs/results.md).
"""

from __future__ import annotations

import copy
import os
import statistics
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import torch
from torch import nn

from pegrl.agents.networks import make_actor, make_critic
from pegrl.agents.pretrain import pretrain
from pegrl.bench.timing import machine_context
from pegrl.collection.replay import make_replay_buffer, random_transitions
from pegrl.config import RecipeConfig, check_phase, load_recipe, with_overrides
from pegrl.core.threads import torch_threads
from pegrl.envs.factory import make_env
from pegrl.evaluation.episodes import run_episodes
from pegrl.train.factories import make_updater


def _filled_replay(cfg: RecipeConfig, obs_dim: int, act_dim: int, rows: int) -> Any:
    """The recipe's replay buffer holding `rows` random transitions (the learner's timing
    does not depend on the values)."""
    rb = make_replay_buffer(cfg)
    rb.extend(random_transitions(rows, obs_dim, act_dim, torch.Generator().manual_seed(0)))
    return rb


def bench_threads(
    phase: str = "insert",
    recipe: RecipeConfig | None = None,
    threads: Sequence[int] = (1, 2),
    repeats: int = 3,
    pretrain_steps: int = 100,
    updates: int = 30,
    episodes: int = 2,
    seed: int = 0,
) -> dict[str, Any]:
    """Seconds per unit of each training stage at each intra-op thread count in `threads`:

    - `pretrain`: one pretraining step (`pegrl.agents.pretrain.pretrain`: an Adam step of
      the actor and one of each twin critic at `train.pretrain.batch_size`), over
      `pretrain_steps` steps;
    - `learn`: one learner update as the training loop does it (sample the recipe's
      replay buffer at `train.replay.batch_size`, `TD3Updater.update`, write the
      priorities back), over `updates` updates;
    - `learn_collecting`: the same while a second thread steps an env with a copy of the
      actor, as `pegrl.train.collector.BackgroundCollector` does during training (the
      learner then shares the cores with the physics);
    - `eval`: one agent step of deterministic evaluation episodes of the pretrained actor
      (`run_episodes`), over `episodes` episodes.

    Each repeat times every stage at every count, the counts in alternating order, so a
    change in the machine's load hits all of them alike; the figures are the mean, the
    median, the best and the worst over `repeats`, with the load average before and
    after. `best_threads` is, per stage, the count with the lowest mean: the expected
    time, which counts the rounds where another process took a core (there, with two
    threads on two cores, every op waits for the descheduled thread).
    """
    check_phase(phase)
    cfg = with_overrides(recipe or load_recipe(), {"phase": phase})
    env = make_env(phase, cfg, seed=seed)
    obs_dim = env.observation_spec["observation"].shape[-1]
    action_spec = env.action_spec
    act_dim = action_spec.shape[-1]
    actor = make_actor(cfg, obs_dim, action_spec)
    critics = nn.ModuleList([make_critic(cfg, obs_dim, act_dim) for _ in range(2)])
    pcfg = with_overrides(
        cfg,
        {
            "train.pretrain.steps": pretrain_steps,
            "train.pretrain.samples": max(cfg.train.pretrain.batch_size * 20, 5000),
        },
    )
    parts = int(cfg.train.pretrain.actor) + int(cfg.train.pretrain.critic)
    gen = torch.Generator().manual_seed(seed)
    pretrain(pcfg, phase, actor, list(critics), gen)  # warm-up; the eval actor is pretrained
    updater = make_updater(cfg, actor, critics, action_spec)
    rb = _filled_replay(cfg, obs_dim, act_dim, max(4 * cfg.train.replay.batch_size, 4096))
    max_steps = cfg.phase_config(phase).max_steps

    def time_pretrain() -> float:
        t0 = time.perf_counter()
        pretrain(pcfg, phase, actor, list(critics), gen)
        return (time.perf_counter() - t0) / pretrain_steps

    def time_learn() -> float:
        t0 = time.perf_counter()
        for _ in range(updates):
            updater.update_from(rb)
        return (time.perf_counter() - t0) / updates

    collect_env = make_env(phase, cfg, seed=seed + 1)
    collect_actor = copy.deepcopy(actor)

    def time_learn_collecting() -> float:
        stop = threading.Event()

        def collect() -> None:
            with torch.no_grad():
                while not stop.is_set():
                    collect_env.rollout(20, collect_actor, break_when_any_done=False)

        thread = threading.Thread(target=collect, daemon=True)
        thread.start()
        try:
            time.sleep(0.05)  # the collector is stepping before the timing starts
            return time_learn()
        finally:
            stop.set()
            thread.join()

    def time_eval() -> float:
        t0 = time.perf_counter()
        records = run_episodes(env, actor, episodes, seed, max_steps)
        return (time.perf_counter() - t0) / sum(r.steps for r in records)

    stages: dict[str, Callable[[], float]] = {
        "pretrain": time_pretrain,
        "learn": time_learn,
        "learn_collecting": time_learn_collecting,
        "eval": time_eval,
    }
    for fn in stages.values():  # warm-up at the first count
        with torch_threads(threads[0]):
            fn()
    samples: dict[str, dict[int, list[float]]] = {k: {t: [] for t in threads} for k in stages}
    load_before = os.getloadavg()
    t_start = time.time()
    for r in range(repeats):
        order = list(threads) if r % 2 == 0 else list(reversed(threads))
        for name, fn in stages.items():
            for t in order:
                with torch_threads(t):
                    samples[name][t].append(fn())
    env.close()
    collect_env.close()
    figures = {
        name: {
            str(t): {
                "mean_s": statistics.fmean(v),
                "median_s": statistics.median(v),
                "best_s": min(v),
                "worst_s": max(v),
                "all_s": v,
            }
            for t, v in per.items()
        }
        for name, per in samples.items()
    }
    best = {
        name: min(threads, key=lambda t, per=per: statistics.fmean(per[t]))
        for name, per in samples.items()
    }
    return {
        "phase": phase,
        "recipe": cfg.name,
        "threads": list(threads),
        "repeats": repeats,
        "units": {
            "pretrain": f"per pretraining step (batch {cfg.train.pretrain.batch_size}, "
            f"{parts} regressions)",
            "learn": f"per learner update (batch {cfg.train.replay.batch_size})",
            "learn_collecting": f"per learner update (batch {cfg.train.replay.batch_size}) "
            "with a collector thread stepping the env",
            "eval": "per evaluation agent step",
        },
        "sizes": {
            "pretrain_steps": pretrain_steps,
            "updates": updates,
            "episodes": episodes,
            "actor_hidden": list(cfg.train.network.actor_hidden),
            "critic_hidden": list(cfg.train.network.critic_hidden),
        },
        "figures": figures,
        "best_threads": best,
        **machine_context(load_before, t_start),
        "torch": torch.__version__,
    }
