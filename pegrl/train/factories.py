"""The pieces of a training run, one small factory each (TorchRL sota-implementations
style): the envs, the networks, the TD3 updater, the guided exploration policy, the
collector and the logger (method §6)."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import torch
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.collectors import BaseCollector, Collector
from torchrl.data import TensorSpec
from torchrl.envs import EnvBase
from torchrl.record.loggers import CSVLogger, Logger, TensorboardLogger, WandbLogger

from pegrl.agents.loss import make_loss
from pegrl.agents.networks import make_actor, make_critic
from pegrl.agents.updater import TD3Updater
from pegrl.collection.guided import GuidedExplorationPolicy
from pegrl.config import RecipeConfig, to_dict
from pegrl.core.extras import require
from pegrl.core.seeding import derive_seed
from pegrl.envs.factory import make_env
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.envs.privileged import PRIVILEGED_DIM
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import composer_env_of
from pegrl.sim.curriculum import SceneCurriculum
from pegrl.sim.family import tasks_of
from pegrl.train.workers import make_worker_collector

__all__ = [
    "close_logger",
    "learner_device",
    "make_agent",
    "make_collector",
    "make_tagged_env",
    "make_exploration_policy",
    "make_logger",
    "make_updater",
]


def make_tagged_env(cfg: RecipeConfig, tag: str) -> EnvBase:
    """The phase's TorchRL env, seeded from `cfg.seed` for one consumer `tag` ("test",
    "collect:<session>"): each consumer gets its own stream (pegrl.core.seeding)."""
    return make_env(cfg.phase, recipe=cfg, seed=derive_seed(cfg.seed, tag))


def make_agent(cfg: RecipeConfig, env: EnvBase) -> tuple[TensorDictModule, nn.ModuleList]:
    """The actor and the two critics (an `nn.ModuleList`, both pretrained, method §6), sized
    from `env`'s specs (pegrl.agents.networks)."""
    obs_dim = env.observation_spec["observation"].shape[-1]
    action_spec = env.action_spec
    actor = make_actor(cfg, obs_dim, action_spec)
    # asymmetric critics read cat(observation, privileged) (pegrl.envs.privileged)
    seen = obs_dim + (PRIVILEGED_DIM if cfg.train.network.critic_privileged else 0)
    critics = nn.ModuleList([make_critic(cfg, seen, action_spec.shape[-1]) for _ in range(2)])
    return actor, critics


def make_updater(
    cfg: RecipeConfig, actor: TensorDictModule, critic: nn.ModuleList, action_spec: TensorSpec
) -> TD3Updater:
    """TorchRL TD3Loss (with the normalised-return estimator, method §6) and its updater, with
    the guide for the TD3+BC anchor when `train.loss.guide_bc` (this is the one place that
    reads the switch: the updater anchors whenever it is given a guide). Built after
    pretraining, so that the target networks start from the pretrained ones."""
    loss = make_loss(cfg, actor, list(critic), action_spec)
    guide = GuidePolicy(cfg.phase, cfg) if cfg.train.loss.guide_bc else None
    return TD3Updater(cfg, loss, guide)


def make_exploration_policy(
    cfg: RecipeConfig, actor: TensorDictModule, generator: torch.Generator
) -> GuidedExplorationPolicy:
    """Guided exploration (method §6): the guide with probability epsilon, else actor + noise."""
    return GuidedExplorationPolicy(
        actor,
        GuidePolicy(cfg.phase, cfg),
        epsilon=cfg.train.guidance.epsilon,
        exploration_std=cfg.train.collector.exploration_std,
        generator=generator,
    )


def make_collector(
    cfg: RecipeConfig,
    policy: GuidedExplorationPolicy,
    total_frames: int,
    session: int,
    curriculum: SceneCurriculum | None = None,
) -> BaseCollector:
    """The session's collector. One local worker (`train.collector.workers: 1`, the
    default): TorchRL's single-env `Collector` in this process, acting with `policy`, on an
    env seeded for "collect:<session>". More, or backend ray: `pegrl.train.workers`
    (TorchRL's multi-process or Ray collector, each worker seeded on its own, `policy`'s
    weights sent to them). `init_random_frames` is not passed on: the first steps come
    from the guided policy (pretrained actor + guide), the learner just waits. A
    `curriculum` (`train.curriculum`, one local worker) is what the env draws scenes from."""
    cc = cfg.train.collector
    if cc.workers > 1 or cc.backend != "local":
        return make_worker_collector(cfg, policy, total_frames, session)
    env = make_tagged_env(cfg, f"collect:{session}")
    if curriculum is not None:
        composer = composer_env_of(env)
        for task in tasks_of(composer):  # every part of a family
            task.use_curriculum(curriculum)
        if curriculum.parts:  # validated: the recipe's family
            composer.use_curriculum(curriculum)
    return Collector(
        env,
        policy,
        frames_per_batch=cc.frames_per_batch,
        total_frames=total_frames,
        reset_at_each_iter=False,
        auto_register_policy_transforms=False,
    )


def learner_device(cfg: RecipeConfig) -> torch.device:
    """`train.device` resolved: auto is cuda when torch sees a GPU, else cpu; cuda without
    one (or `train.cuda_graph` off cuda) is a one-line error."""
    name = cfg.train.device
    if name == "auto":
        name = "cuda" if torch.cuda.is_available() else "cpu"
    if name == "cuda" and not torch.cuda.is_available():
        raise PegrlError("train.device=cuda but torch sees no GPU (torch.cuda.is_available())")
    if cfg.train.cuda_graph and name != "cuda":
        raise PegrlError("train.cuda_graph=true needs a GPU (train.device resolved to cpu)")
    return torch.device(name)


def close_logger(logger: Logger | None) -> None:
    """End a logger's session: wandb's run `finish()`es, tensorboard's SummaryWriter
    `close()`s (flushing its last scalars to the file); csv needs nothing."""
    experiment = getattr(logger, "experiment", None)
    for name in ("finish", "close"):
        end = getattr(experiment, name, None)
        if callable(end):
            end()
            return


WANDB_OTEL_WARNING = r"The opentelemetry\._logs module is deprecated"
"""The DeprecationWarning wandb's import raises (opentelemetry's, not pegrl's)."""


def make_logger(cfg: RecipeConfig, run_dir: Path, run_id: str) -> Logger | None:
    """TorchRL logger for `train.logger.backend` (checked at recipe load). csv, tensorboard
    and none never import wandb; wandb runs offline unless WANDB_MODE=online, with its files
    inside the run folder; tensorboard writes `RUN/tensorboard/<name>/events.out.tfevents.*`
    (`tensorboard --logdir RUN/tensorboard`)."""
    backend = cfg.train.logger.backend
    if backend == "none":
        return None
    if backend == "csv":
        return CSVLogger(exp_name=cfg.name, log_dir=str(run_dir / "csv"))
    if backend == "tensorboard":
        require("train.logger.backend=tensorboard", "tensorboard")  # pegrl.train checked it
        return TensorboardLogger(exp_name=cfg.name, log_dir=str(run_dir / "tensorboard"))
    assert backend == "wandb", backend  # config.validate admits only LOGGER_BACKENDS
    # TorchRL's WandbLogger imports wandb when built, so csv/none runs never load it.
    with warnings.catch_warnings():
        # wandb 0.31 imports opentelemetry._logs, deprecated since opentelemetry 1.46: two
        # lines at every start that say nothing about the run
        warnings.filterwarnings("ignore", WANDB_OTEL_WARNING, DeprecationWarning)
        return WandbLogger(
            exp_name=cfg.name,
            offline=os.environ.get("WANDB_MODE", "offline") != "online",
            save_dir=str(run_dir),
            id=run_id,
            project=cfg.train.logger.project,
            config=to_dict(cfg),
            log_env_packages=False,
        )
