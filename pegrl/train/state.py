"""The training state of a run, as one object that saves and loads itself (the checkpoint's
contents, method §6 resume).

`TrainState` holds what a resumed run needs to continue: the networks, the TD3 updater (its
target networks and optimisers), the annealer (epsilon, N, pass count), the counters, the
global RNG states, the exploration generator and the replay buffer (the filled rows, the
FIFO cursor, the priority trees and the sampling generator). The episode in flight is not
part of it: a resumed session starts a fresh episode. Checkpoints hold CPU tensors whatever
`train.device` trained them (`pegrl.runs.folder.load_checkpoint` maps to the CPU; loading copies
into the networks wherever they are), so a run trained on a GPU resumes on a CPU and back.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import torch
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.envs import EnvBase

from pegrl.agents.updater import TD3Updater
from pegrl.collection.annealing import EpsilonAnnealer
from pegrl.collection.replay import load_replay_state, make_replay_buffer, replay_state
from pegrl.config import RecipeConfig, to_dict
from pegrl.core.seeding import derive_seed, rng_state, set_rng_state
from pegrl.sim.curriculum import SceneCurriculum
from pegrl.train.factories import learner_device, make_agent, make_updater
from pegrl.train.selection import ActorSelection

__all__ = ["Counters", "TrainState"]


@dataclass
class Counters:
    """Progress counters (checkpointed)."""

    frames: int = 0
    """Environment (training) steps stored in the replay buffer."""
    episodes: int = 0
    """Finished training episodes."""
    batches: int = 0
    updates: int = 0
    updates_target: int = 0
    """Updates owed so far: updates_per_batch per batch once init_random_frames are in."""
    tests: int = 0
    """Annealing tests run (method §6 Algorithm 3)."""
    resumes: int = 0
    pretrained: bool = False
    wall_time: float = 0.0
    last_completion: float = math.nan
    """Completion rate of the last test."""
    run_id: str = ""
    """Logger run id (wandb resumes into the same run)."""
    stopped: str = ""
    """Why the run ended before total_frames (`annealing.convergence`); "" if it did not."""
    metrics_bytes: int | None = None
    """Length of metrics.csv when the checkpoint was written: a resume cuts the file back
    to it, so rows logged after the checkpoint are not logged twice (None: a checkpoint
    written before pegrl recorded it; the file is kept whole)."""


class TrainState:
    """The run's learner-side state, built from the recipe and sized from `env`'s specs.

    The updater is None until pretraining is done (`build_updater`): its target networks
    start as copies of the pretrained networks.
    """

    def __init__(self, cfg: RecipeConfig, env: EnvBase) -> None:
        self.cfg = cfg
        self.counters = Counters()
        self.actor: TensorDictModule
        self.critic: nn.ModuleList
        self.actor, self.critic = make_agent(cfg, env)
        self.action_spec = env.action_spec
        self.device = learner_device(cfg)
        """Where the learner runs (`train.device`): the networks move there when the
        updater is built (pretraining runs on the CPU, like the guide it regresses)."""
        self.annealer = EpsilonAnnealer(cfg)
        cur = cfg.train.curriculum
        self.curriculum = SceneCurriculum(cfg) if cur.bins or cur.parts else None
        """The scene (and part) curriculum the collector's env draws from (`train.curriculum`)."""
        self.selection = ActorSelection(cfg.train.selection)
        """The best tested actor so far (`train.selection`; off by default)."""
        self.replay = make_replay_buffer(cfg, device=self.device)
        self.explore_generator = torch.Generator().manual_seed(derive_seed(cfg.seed, "explore"))
        """The guided exploration policy's only source of randomness."""
        self.updater: TD3Updater | None = None

    def build_updater(self) -> TD3Updater:
        """Move the networks to the learner's device and build the TD3 updater on them as
        they are now (after pretraining)."""
        self.actor.to(self.device)
        self.critic.to(self.device)
        self.updater = make_updater(self.cfg, self.actor, self.critic, self.action_spec)
        return self.updater

    def state_dict(self) -> dict[str, Any]:
        """Everything a resume needs (the checkpoint's contents, with the recipe)."""
        return {
            "config": to_dict(self.cfg),
            "counters": dataclasses.asdict(self.counters),
            "actor": self.actor.state_dict(),
            "critic": self.critic_state_dict(),
            "updater": self.updater.state_dict() if self.updater is not None else None,
            "annealer": self.annealer.state_dict(),
            "curriculum": None if self.curriculum is None else self.curriculum.state_dict(),
            "selection": self.selection.state_dict(),
            "rng": {**rng_state(), "explore": self.explore_generator.get_state()},
            "replay": replay_state(self.replay),
        }

    def critic_state_dict(self) -> dict[str, torch.Tensor]:
        """The twin critics as they are now, as `self.critic.state_dict()` keys them
        ("<j>.<param>"). Once the updater is built, the learning critics are TorchRL's
        copies in the loss (`qvalue_network_params`, stacked [2, ...]): the modules in
        `self.critic` keep the pretrained weights, and a checkpoint of theirs would hand
        any reader the critics of before RL."""
        if self.updater is None:
            return self.critic.state_dict()
        params = self.updater.loss.qvalue_network_params
        return {
            f"{j}.{key}": value.detach().clone()
            for j in range(len(self.critic))
            for key, value in params[j].flatten_keys(".").items()
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore a state written by `state_dict` (into a freshly built `TrainState`). The
        global RNG states are restored after the updater is built, which may draw from
        them."""
        self.counters = Counters(**state["counters"])
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        if state["updater"] is not None:
            self.build_updater().load_state_dict(state["updater"])
        self.annealer.load_state_dict(state["annealer"])
        if self.curriculum is not None:
            self.curriculum.load_state_dict(state["curriculum"])
        self.selection.load_state_dict(state.get("selection"))
        load_replay_state(self.replay, state["replay"])
        set_rng_state(state["rng"])
        self.explore_generator.set_state(state["rng"]["explore"])
