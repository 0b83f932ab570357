"""Pretraining before RL (method §6): (a) the actor regresses the guide's actions, (b) the
critics regress the immediate reward (gamma = 0), both on states drawn uniformly over the
phase's state ranges.

States are drawn in physical units (SI, the observation order of method §2), because the
guide, reward and done functions are written on physical observations; the networks see
them multiplied by the phase's `observation_scale` when the recipe's transform chain
scales (`"scale" in env.transforms`, method §3), exactly as they will in the environment.

Order in the training loop: pretrain the actor and both critic modules first, then build
the loss (`make_loss(cfg, actor, [critic1, critic2], spec)`): its target networks are
copies of the networks at that moment.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModule

from pegrl.agents.networks import learner_actor
from pegrl.config import RecipeConfig
from pegrl.envs.chain import network_scale
from pegrl.envs.privileged import PRIVILEGED_DIM
from pegrl.sim.phases import get_phase

__all__ = [
    "StateFn",
    "network_observation",
    "observation_done",
    "observation_reward",
    "pretrain",
    "pretrain_actor",
    "pretrain_critic",
    "sample_states",
    "state_ranges",
    "still_slice",
]

StepHook = Callable[[], None]
"""Called before every pretraining step (a progress display; raising stops pretraining)."""
StateFn = Callable[[np.ndarray], np.ndarray]
"""A function of physical-unit observations, float64 array (n, obs_dim) -> array (n, ...)."""


# --------------------------------------------------------------------------------------
# State ranges and sampling
# --------------------------------------------------------------------------------------


def state_ranges(cfg: RecipeConfig, phase: str) -> tuple[np.ndarray, np.ndarray]:
    """(low, high), float64 (obs_dim,), of the uniform pretraining distribution
    (`pegrl.sim.phases.Phase.state_ranges`: the allowed region, the unsaturated forces)."""
    return get_phase(phase, cfg).state_ranges(cfg)


def sample_states(
    cfg: RecipeConfig, phase: str, n: int, generator: torch.Generator
) -> torch.Tensor:
    """`n` states drawn uniformly over `state_ranges(cfg, phase)`: float64 (n, obs_dim), SI.
    Part channels (`insert.observe_part`) are whole rows of a part the recipe plays, drawn
    per state after the uniform draw (a one-hot stays one-hot; without them the draws are
    as they were)."""
    low, high = (torch.as_tensor(b) for b in state_ranges(cfg, phase))
    u = torch.rand(n, low.numel(), generator=generator, dtype=torch.float64)
    states = low + u * (high - low)
    rows = get_phase(phase, cfg).part_rows(cfg)
    if rows is not None:
        pick = torch.randint(len(rows), (n,), generator=generator)
        states[:, low.numel() - rows.shape[1] :] = torch.as_tensor(rows)[pick]
    return states


def network_observation(cfg: RecipeConfig, phase: str, states: torch.Tensor) -> torch.Tensor:
    """Physical states -> what the networks see: times the observation scale when the
    recipe's chain scales (`pegrl.envs.chain.network_scale`), float32; with an
    observation history (`env.history` N > 1) each state repeated N times, a still
    history, which is what the env's stack holds at reset (CatFrames' "same" padding).
    The guide, reward and done labels depend on the current frame alone, so they hold
    for the repeated state as for the single one."""
    scale = network_scale(cfg, phase)
    if scale is not None:
        states = states * torch.as_tensor(scale, dtype=torch.float64)
    obs = states.to(torch.float32)
    return obs if cfg.env.history == 1 else torch.cat([obs] * cfg.env.history, dim=-1)


def still_slice(cfg: RecipeConfig, x: torch.Tensor, length: int | None = None) -> torch.Tensor:
    """The networks' input for rows [n, D] (observations, or a critic's actions): themselves,
    or for a recurrent learner (`train.network.memory`) a still slice [n, length, D], each
    row repeated (the memory's analogue of the still history above: the labels hold at
    every step of it). `length` defaults to `train.replay.slice_len` (the observations); a
    critic's actions cover only the trained steps, slice_len - burn_in."""
    if not cfg.train.network.recurrent:
        return x
    n = cfg.train.replay.slice_len if length is None else int(length)
    return x.unsqueeze(-2).expand(-1, n, -1)


def _per_step(label: torch.Tensor, out: torch.Tensor) -> torch.Tensor:
    """A label [n, k] broadcast to a sequence output [n, T, k] (unchanged for [n, k])."""
    return label.unsqueeze(-2).expand_as(out) if out.dim() == label.dim() + 1 else label


# --------------------------------------------------------------------------------------
# Reward and done on observation vectors (from pegrl.sim.rewards, method §4 / §2)
# --------------------------------------------------------------------------------------


def observation_reward(cfg: RecipeConfig, phase: str, states: np.ndarray) -> np.ndarray:
    """The per-step reward computed from observations alone (n,), by the same reward
    functions as the task (`pegrl.sim.phases.Phase.observation_reward`)."""
    return get_phase(phase, cfg).observation_reward(cfg, states)


def observation_done(cfg: RecipeConfig, phase: str, states: np.ndarray) -> np.ndarray:
    """Which states count as done for critic pretraining (n,) bool: the phase's success
    test on observations. Abort states are not drawn (`state_ranges` lies inside the
    allowed region), and must not get the done reward of 0.7 anyway."""
    return get_phase(phase, cfg).observation_done(cfg, states)


# --------------------------------------------------------------------------------------
# Regression
# --------------------------------------------------------------------------------------


def _minibatches(
    n: int, batch_size: int, steps: int, generator: torch.Generator
) -> list[torch.Tensor]:
    return [torch.randint(n, (min(batch_size, n),), generator=generator) for _ in range(steps)]


def pretrain_actor(
    cfg: RecipeConfig,
    phase: str,
    actor: TensorDictModule,
    guide_fn: StateFn,
    generator: torch.Generator,
    on_step: StepHook | None = None,
) -> list[float]:
    """method §6 (a): regress the actor on the guide's actions. Draws
    `pretrain.samples` states, labels them with `guide_fn` (physical states -> actions in
    [-1, 1], clipped), then takes `pretrain.steps` Adam steps (lr `pretrain.lr`) of MSE on
    minibatches of `pretrain.batch_size`. `on_step()` runs before each step. Returns the loss
    of every step."""
    pc = cfg.train.pretrain
    states = sample_states(cfg, phase, pc.samples, generator)
    target = torch.as_tensor(np.asarray(guide_fn(states.numpy())), dtype=torch.float32)
    target = target.clamp(-1.0, 1.0)
    obs = network_observation(cfg, phase, states)
    optim = torch.optim.Adam(actor.parameters(), lr=pc.lr)
    losses: list[float] = []
    for idx in _minibatches(len(obs), pc.batch_size, pc.steps, generator):
        if on_step is not None:
            on_step()
        out = actor(TensorDict({"observation": still_slice(cfg, obs[idx])}, [len(idx)]))
        out = out["action"]
        loss = torch.nn.functional.mse_loss(out, _per_step(target[idx], out))
        optim.zero_grad(set_to_none=True)
        loss.backward()
        optim.step()
        losses.append(float(loss.detach()))
    return losses


def pretrain_critic(
    cfg: RecipeConfig,
    phase: str,
    critic: TensorDictModule | Sequence[TensorDictModule],
    reward_fn: StateFn,
    done_fn: StateFn,
    generator: torch.Generator,
    on_step: StepHook | None = None,
) -> list[float]:
    """method §6 (b): regress each critic on the immediate reward (gamma = 0) of uniformly
    drawn (state, action) pairs: Q(s, a) ~ reward_fn(s), or `pretrain.done_reward` (0.7)
    where done_fn(s); asymmetric critics also get privileged channels uniform in [-1, 1]
    (the reward does not depend on them). Actions are uniform in [-1, 1]^action_dim
    (action_dim read from the critic's input width). `critic` is one module or both
    twins; every given critic takes `pretrain.steps` Adam steps on the same minibatches;
    `on_step()` runs before each.
    Returns, per step, the mean of the critics' MSE losses."""
    pc = cfg.train.pretrain
    critics = [critic] if isinstance(critic, TensorDictModule) else list(critic)
    states = sample_states(cfg, phase, pc.samples, generator)
    reward = torch.as_tensor(np.asarray(reward_fn(states.numpy())), dtype=torch.float32)
    done = torch.as_tensor(np.asarray(done_fn(states.numpy())), dtype=torch.bool)
    target = torch.where(done, torch.tensor(pc.done_reward), reward.reshape(done.shape))
    target = target.reshape(-1, 1)
    obs = network_observation(cfg, phase, states)
    action_dim = get_phase(phase, cfg).action_dim
    actions = torch.rand(len(obs), action_dim, generator=generator) * 2.0 - 1.0
    if cfg.train.network.critic_privileged:
        # asymmetric critics: the privileged channels uniform over their scaled box too
        # (drawn after the actions, so that the other draws are a plain run's)
        privileged = torch.rand(len(obs), PRIVILEGED_DIM, generator=generator) * 2.0 - 1.0
        obs = torch.cat([obs, privileged.to(obs.dtype)], -1)
    trained = cfg.train.replay.slice_len - cfg.train.replay.burn_in
    optims = [torch.optim.Adam(c.parameters(), lr=pc.lr) for c in critics]
    losses: list[float] = []
    for idx in _minibatches(len(obs), pc.batch_size, pc.steps, generator):
        if on_step is not None:
            on_step()
        td = TensorDict(
            {
                "observation": still_slice(cfg, obs[idx]),
                "action": still_slice(cfg, actions[idx], trained),
            },
            [len(idx)],
        )
        step_losses = []
        for c, optim in zip(critics, optims, strict=True):
            q = c(td.clone(False))["state_action_value"]
            loss = torch.nn.functional.mse_loss(q, _per_step(target[idx], q))
            optim.zero_grad(set_to_none=True)
            loss.backward()
            optim.step()
            step_losses.append(float(loss.detach()))
        losses.append(sum(step_losses) / len(step_losses))
    return losses


def pretrain(
    cfg: RecipeConfig,
    phase: str,
    actor: TensorDictModule,
    critic: TensorDictModule | Sequence[TensorDictModule],
    generator: torch.Generator,
    on_step: StepHook | None = None,
) -> dict[str, list[float]]:
    """Both pretrainings with the real guide (the phase's `guide_action`: eq. 5, or the
    recipe's insert law) and the real reward / success tests, each skipped when
    `pretrain.actor` / `pretrain.critic` is off.
    `on_step()` runs before every step of either (progress; it may raise to stop).
    Returns {"actor": losses, "critic": losses} (an empty list for a skipped part)."""
    spec = get_phase(phase, cfg)
    pc = cfg.train.pretrain
    out: dict[str, list[float]] = {"actor": [], "critic": []}
    if pc.actor:
        out["actor"] = pretrain_actor(
            cfg,
            phase,
            learner_actor(actor),
            lambda s: spec.guide_action(cfg, s),
            generator,
            on_step,
        )
    if pc.critic:
        out["critic"] = pretrain_critic(
            cfg,
            phase,
            critic,
            lambda s: observation_reward(cfg, phase, s),
            lambda s: observation_done(cfg, phase, s),
            generator,
            on_step,
        )
    return out
