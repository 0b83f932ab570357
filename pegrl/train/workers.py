"""Collection by several workers (`train.collector.workers` > 1 or `backend: ray`): TorchRL's
multi-process collector on this machine, or its Ray collector on a cluster (docs/scaling.md).

Every worker holds its own environment and its own copy of the guided exploration policy
(method §6), each seeded from the recipe for that worker alone (`worker_tag`): the
environment with `derive_seed(seed, "collect:<session>:worker<i>")`, the policy's generator
with `derive_seed(seed, "explore:<session>:worker<i>")`. Workers thus draw different
episodes, and the same recipe gives each worker the same stream again.

Both backends gather a batch synchronously: each of the W workers collects
frames_per_batch / W steps with the weights it was last sent, and the batch is their stack,
shape [W, frames_per_batch / W]. pegrl's own `SyncCollector` / `BackgroundCollector`
(`pegrl.train.collector`) then decide whether the learner waits for it or learns from the
previous batch meanwhile, exactly as with one worker. TorchRL's asynchronous collectors
(first worker ready, first served) were not used: with W workers each running ahead, a
batch may come from weights W batches old, and the order of batches depends on timing,
whereas the synchronous gathering keeps the one-batch lag of the single-worker background
mode and, with `sync: true`, a reproducible order.

Weights reach the workers through TorchRL's weight-sync schemes
(`collector.update_policy_weights_`): shared memory for local workers, Ray's object store
for Ray actors. What is sent is the main process's exploration policy as a TensorDict
(`TensorDict.from_module`): the actor's parameters and the policy's `epsilon` buffer, so
the annealer's epsilon (set on the main process's policy after each test) reaches every
worker with the next weights.
"""

from __future__ import annotations

import copy
import functools
import os
import warnings

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.collectors import BaseCollector, MultiSyncCollector
from torchrl.weight_update import SharedMemWeightSyncScheme

from pegrl.collection.guided import GuidedExplorationPolicy
from pegrl.config import RecipeConfig
from pegrl.core.extras import require
from pegrl.core.seeding import derive_seed
from pegrl.envs.factory import make_env

__all__ = [
    "describe",
    "make_worker_collector",
    "ray_address",
    "worker_lost",
    "worker_policy",
    "worker_tag",
    "worker_weights",
]


def worker_tag(session: int, worker: int) -> str:
    """The seed tag suffix of one worker in one session (`pegrl.core.seeding.derive_seed`)."""
    return f"{session}:worker{worker}"


def worker_policy(policy: GuidedExplorationPolicy, seed: int) -> GuidedExplorationPolicy:
    """One worker's exploration policy: a copy of `policy` (a policy factory of TorchRL's
    collectors, called in the worker) drawing from its own generator seeded with `seed`."""
    own = copy.deepcopy(policy)
    own.generator = torch.Generator().manual_seed(seed)
    return own


def _worker_parts(
    cfg: RecipeConfig, policy: GuidedExplorationPolicy, session: int
) -> tuple[list[functools.partial], list[functools.partial]]:
    """Per worker: an environment constructor and a policy factory, each seeded for it
    (partials of module-level functions: picklable for spawned processes and Ray)."""
    envs, policies = [], []
    for i in range(cfg.train.collector.workers):
        tag = worker_tag(session, i)
        seed = derive_seed(cfg.seed, f"collect:{tag}")
        envs.append(functools.partial(make_env, cfg.phase, recipe=cfg, seed=seed))
        policies.append(
            functools.partial(worker_policy, policy, derive_seed(cfg.seed, f"explore:{tag}"))
        )
    return envs, policies


def make_worker_collector(
    cfg: RecipeConfig, policy: GuidedExplorationPolicy, total_frames: int, session: int
) -> BaseCollector:
    """The collector of `train.collector.workers` workers on `train.collector.backend`;
    `policy` is the main process's exploration policy, whose weights the workers get."""
    cc = cfg.train.collector
    envs, policies = _worker_parts(cfg, policy, session)
    if cc.backend == "ray":
        return _ray_collector(cfg, envs, policies, total_frames)
    return MultiSyncCollector(
        envs,
        policy,  # only read for its weights: the workers build theirs from the factories
        policy_factory=policies,
        weight_sync_schemes={"policy": SharedMemWeightSyncScheme()},
        frames_per_batch=cc.frames_per_batch,
        total_frames=total_frames,
        cat_results="stack",
        reset_at_each_iter=False,
        auto_register_policy_transforms=False,
        # keep the trainer's thread count (TorchRL would set it to cores - workers); each
        # worker runs one thread (num_sub_threads)
        num_threads=torch.get_num_threads(),
    )


def ray_address(cfg: RecipeConfig) -> str | None:
    """`train.collector.ray_address`, else RAY_ADDRESS, else None (a local Ray instance)."""
    return cfg.train.collector.ray_address or os.environ.get("RAY_ADDRESS") or None


def _ray_collector(
    cfg: RecipeConfig,
    envs: list[functools.partial],
    policies: list[functools.partial],
    total_frames: int,
) -> BaseCollector:
    """TorchRL's `RayCollector`: one Ray actor (one CPU, no GPU) per worker."""
    require("train.collector.backend=ray", "ray")  # pegrl.train checked it before the run
    with warnings.catch_warnings():
        # as in pegrl.train: TorchRL's deprecated weight updaters warn at import
        warnings.filterwarnings(
            "ignore", message=r"Creating \w+ which inherits from WeightUpdaterBase"
        )
        # the distributed collectors, loaded only for Ray (they import its RPC machinery)
        from torchrl.collectors.distributed import RayCollector
    cc = cfg.train.collector
    init = {
        "address": ray_address(cfg),
        "include_dashboard": False,
        # Ray prefixes each worker log line with the actor's repr, here the whole
        # collector, dozens of lines each; a worker's failure reaches the trainer as an
        # exception anyway (its logs stay in Ray's session folder, /tmp/ray/session_latest)
        "log_to_driver": False,
    }
    with warnings.catch_warnings():
        # policy=None (each actor builds its policy from a factory): TorchRL warns that it
        # cannot read weights from it; they are sent explicitly (update_policy_weights_).
        warnings.filterwarnings("ignore", message="The policy is not an nn.Module")
        return RayCollector(
            envs,
            policy_factory=policies,
            frames_per_batch=cc.frames_per_batch,
            total_frames=total_frames,
            sync=True,
            # one dict per worker: RayCollector writes each worker's policy factory into
            # its collector_kwargs, and a single dict would be shared (measured: every
            # worker then got the last worker's factory, hence the same noise stream)
            collector_kwargs=[
                {"reset_at_each_iter": False, "auto_register_policy_transforms": False}
                for _ in envs
            ],
            remote_configs={"num_cpus": 1, "num_gpus": 0},
            ray_init_config=init,
        )


def worker_lost(exc: BaseException) -> bool:
    """Whether `exc` says a collector worker died: a Ray actor gone (`RayActorError`), a
    local worker process that exited (TorchRL's health check), or the weight sync to a Ray
    worker cut off mid-send (gloo's transport error, raised when the worker dies while
    TorchRL's Ray scheme sends it the weights: any error of gloo's TCP transport, since the
    pair's other end is the worker; it reads "Connection closed by peer" or "Read error ...
    Connection reset by peer" by when in the send the worker died)."""
    text = str(exc)
    if "At least one process failed" in text:  # torchrl._utils._check_for_faulty_process
        return True
    if "gloo/transport/tcp" in text:  # torchrl/weight_update/_ray.py, the worker's end gone
        return True
    return any(cls.__name__ in ("RayActorError", "ActorDiedError") for cls in type(exc).__mro__)


def describe(exc: BaseException) -> str:
    """The first line of `exc`, for a one-line report."""
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


def worker_weights(policy: GuidedExplorationPolicy) -> TensorDictBase:
    """What the workers are sent: `policy`'s parameters and buffers (epsilon included)."""
    return TensorDict.from_module(policy).data
