"""Pretraining before RL (SPEC §6): (a) the actor regresses the guide's actions, (b) the
critics regress the immediate reward (gamma = 0), both on states drawn uniformly over the
phase's state ranges.

States are drawn in physical units (SI, the observation order of SPEC §2), because the
guide, reward and done functions are written on physical observations; the networks see
them multiplied by the phase's `observation_scale` when the recipe's transform chain
scales (`"scale" in env.transforms`, SPEC §3), exactly as they will in the environment.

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

from pegrl.config import RecipeConfig, check_phase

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
]

StateFn = Callable[[np.ndarray], np.ndarray]
"""A function of physical-unit observations, float64 array (n, 6) -> array (n, ...)."""


# --------------------------------------------------------------------------------------
# State ranges and sampling
# --------------------------------------------------------------------------------------


def state_ranges(cfg: RecipeConfig, phase: str) -> tuple[np.ndarray, np.ndarray]:
    """(low, high), float64 (6,), of the uniform pretraining distribution (SPEC §6).

    - search, `[px, py, pz, Fx, Fy, Fz]`: px, py in +-limit_xy, pz in limit_z (the allowed
      region of SPEC §2), each force in +-force_abort (the largest |Fz| that does not
      abort; Fx, Fy use the same bound).
    - insert, `[pz, Fx, Fy, Fz, Tx, Ty]`: pz from `success_z - pretrain.insert_z_margin`
      (a little past full insertion, so that some states count as done) up to limit_z;
      forces in +-reward.force_max and torques in +-reward.torque_max, the ranges over
      which the reward limiters of SPEC §4 are not saturated.
    """
    check_phase(phase)
    if phase == "search":
        pc = cfg.search
        f = pc.force_abort
        low = [-pc.limit_xy, -pc.limit_xy, pc.limit_z[0], -f, -f, -f]
        high = [pc.limit_xy, pc.limit_xy, pc.limit_z[1], f, f, f]
    else:
        pc = cfg.insert
        f, t = pc.reward.force_max, pc.reward.torque_max
        z_low = pc.success_z - cfg.train.pretrain.insert_z_margin
        low = [z_low, -f, -f, -f, -t, -t]
        high = [pc.limit_z, f, f, f, t, t]
    return np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)


def sample_states(
    cfg: RecipeConfig, phase: str, n: int, generator: torch.Generator
) -> torch.Tensor:
    """`n` states drawn uniformly over `state_ranges(cfg, phase)`: float64 (n, 6), SI."""
    low, high = (torch.as_tensor(b) for b in state_ranges(cfg, phase))
    u = torch.rand(n, low.numel(), generator=generator, dtype=torch.float64)
    return low + u * (high - low)


def network_observation(cfg: RecipeConfig, phase: str, states: torch.Tensor) -> torch.Tensor:
    """Physical states -> what the networks see: times `observation_scale` when the
    recipe's chain scales (SPEC §3), float32."""
    if "scale" in cfg.env.transforms:
        scale = torch.as_tensor(cfg.phase_config(phase).observation_scale, dtype=torch.float64)
        states = states * scale
    return states.to(torch.float32)


# --------------------------------------------------------------------------------------
# Reward and done on observation vectors (from pegrl.sim.rewards, SPEC §4 / §2)
# --------------------------------------------------------------------------------------


def observation_reward(cfg: RecipeConfig, phase: str, states: np.ndarray) -> np.ndarray:
    """The per-step reward of SPEC §4 computed from observations alone (n,).

    Insert observes only Tx, Ty: |T| is taken over those two (Tz = 0)."""
    from pegrl.sim import rewards

    s = np.asarray(states, dtype=np.float64)
    if check_phase(phase) == "search":
        handover = np.array([0.0, 0.0, cfg.search.success_z])
        terms = rewards.search_reward_terms(s[:, 3:6], s[:, 0:3], handover, cfg.search.reward)
    else:
        torque = np.concatenate([s[:, 4:6], np.zeros((len(s), 1))], axis=1)
        terms = rewards.insert_reward_terms(s[:, 1:4], torque, s[:, 0], cfg.insert.reward)
    return np.asarray(terms["total"], dtype=np.float64)


def observation_done(cfg: RecipeConfig, phase: str, states: np.ndarray) -> np.ndarray:
    """Which states count as done for critic pretraining (n,) bool: the success test of
    `pegrl.sim.tasks` on observations (search: pz <= success_z with |px|, |py| <=
    handover_lateral; insert: pz <= success_z). Abort states are not drawn (`state_ranges` lies
    inside the allowed region), and must not get the done reward of 0.7 anyway."""
    from pegrl.sim import rewards

    s = np.asarray(states, dtype=np.float64)
    if check_phase(phase) == "search":
        pc = cfg.search
        return rewards.handover_reached(s[:, 0:3], pc.success_z, pc.handover_lateral)
    return s[:, 0] <= cfg.insert.success_z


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
) -> list[float]:
    """SPEC §6 (a): regress the actor on the guide's actions. Draws
    `pretrain.samples` states, labels them with `guide_fn` (physical states -> actions in
    [-1, 1], clipped), then takes `pretrain.steps` Adam steps (lr `pretrain.lr`) of MSE on
    minibatches of `pretrain.batch_size`. Returns the loss of every step."""
    pc = cfg.train.pretrain
    states = sample_states(cfg, phase, pc.samples, generator)
    target = torch.as_tensor(np.asarray(guide_fn(states.numpy())), dtype=torch.float32)
    target = target.clamp(-1.0, 1.0)
    obs = network_observation(cfg, phase, states)
    optim = torch.optim.Adam(actor.parameters(), lr=pc.lr)
    losses: list[float] = []
    for idx in _minibatches(len(obs), pc.batch_size, pc.steps, generator):
        out = actor(TensorDict({"observation": obs[idx]}, [len(idx)]))["action"]
        loss = torch.nn.functional.mse_loss(out, target[idx])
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
) -> list[float]:
    """SPEC §6 (b): regress each critic on the immediate reward (gamma = 0) of uniformly
    drawn (state, action) pairs: Q(s, a) ~ reward_fn(s), or `pretrain.done_reward` (0.7)
    where done_fn(s). Actions are uniform in [-1, 1]^action_dim (action_dim read from the
    critic's input width). `critic` is one module or both twins; every given critic takes
    `pretrain.steps` Adam steps on the same minibatches. Returns, per step, the mean of
    the critics' MSE losses."""
    pc = cfg.train.pretrain
    critics = [critic] if isinstance(critic, TensorDictModule) else list(critic)
    states = sample_states(cfg, phase, pc.samples, generator)
    reward = torch.as_tensor(np.asarray(reward_fn(states.numpy())), dtype=torch.float32)
    done = torch.as_tensor(np.asarray(done_fn(states.numpy())), dtype=torch.bool)
    target = torch.where(done, torch.tensor(pc.done_reward), reward.reshape(done.shape))
    target = target.reshape(-1, 1)
    obs = network_observation(cfg, phase, states)
    action_dim = _critic_input_width(critics[0]) - obs.shape[-1]
    actions = torch.rand(len(obs), action_dim, generator=generator) * 2.0 - 1.0
    optims = [torch.optim.Adam(c.parameters(), lr=pc.lr) for c in critics]
    losses: list[float] = []
    for idx in _minibatches(len(obs), pc.batch_size, pc.steps, generator):
        td = TensorDict({"observation": obs[idx], "action": actions[idx]}, [len(idx)])
        step_losses = []
        for c, optim in zip(critics, optims, strict=True):
            q = c(td.clone(False))["state_action_value"]
            loss = torch.nn.functional.mse_loss(q, target[idx])
            optim.zero_grad(set_to_none=True)
            loss.backward()
            optim.step()
            step_losses.append(float(loss.detach()))
        losses.append(sum(step_losses) / len(step_losses))
    return losses


def _critic_input_width(critic: TensorDictModule) -> int:
    first = next(m for m in critic.modules() if isinstance(m, torch.nn.Linear))
    return int(first.in_features)


def pretrain(
    cfg: RecipeConfig,
    phase: str,
    actor: TensorDictModule,
    critic: TensorDictModule | Sequence[TensorDictModule],
    generator: torch.Generator,
) -> dict[str, list[float]]:
    """Both pretrainings with the real guide (`pegrl.sim.guide.guide_action`) and the real
    reward / success tests, each skipped when `pretrain.actor` / `pretrain.critic` is off.
    Returns {"actor": losses, "critic": losses} (an empty list for a skipped part)."""
    from pegrl.sim.guide import guide_action

    pc = cfg.train.pretrain
    out: dict[str, list[float]] = {"actor": [], "critic": []}
    if pc.actor:
        out["actor"] = pretrain_actor(
            cfg, phase, actor, lambda s: guide_action(phase, s, cfg), generator
        )
    if pc.critic:
        out["critic"] = pretrain_critic(
            cfg,
            phase,
            critic,
            lambda s: observation_reward(cfg, phase, s),
            lambda s: observation_done(cfg, phase, s),
            generator,
        )
    return out
