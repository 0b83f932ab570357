"""TD3 building blocks (method §6): actor and critic networks, the normalised-return critic
target (paper eq. 13 / Algorithm 2), TorchRL's `TD3Loss` and an updater that owns the
optimisers, the delayed actor update and the soft target update.

Typical use (the training loop, `pegrl.train`, whose `make_updater` does the last steps):

    actor = make_actor(cfg, obs_dim, action_spec)
    critics = [make_critic(cfg, obs_dim, act_dim) for _ in range(2)]
    ...pretrain actor / critics (pegrl.agents.pretrain)...
    loss = make_loss(cfg, actor, critics, action_spec)   # targets = copies of current nets
    guide = GuidePolicy(cfg.phase, cfg) if cfg.train.loss.guide_bc else None
    updater = TD3Updater(cfg, loss, guide)                # a guide adds the TD3+BC anchor
    figures = updater.update_from(replay)                 # sample, step, write priorities

or, on a TensorDict batch from `replay.sample()`:

    metrics = updater.update(batch)                       # writes batch["td_error"]
    replay.update_tensordict_priority(batch)

The hot path (`TD3Updater.step`, `PegrlTD3Loss.value_loss_tensors` / `actor_loss_tensors`)
runs on plain tensors (`pegrl.collection.replay.LearnerBatch`) with TorchRL's modules,
parameters and formulas; the TensorDict methods give the same numbers.

The actor module passed to `make_loss` shares its parameters with the loss, so every
update changes that module in place. The collector does not act with it: `pegrl.train`
gives the collector its own copy of the actor and copies the learner's weights into it
after each batch (so the collector thread never reads weights while they are written).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import CudaGraphModule, TensorDictModule, TensorDictModuleBase
from torch import nn
from torchrl.data import Bounded, Composite, TensorSpec
from torchrl.modules import MLP
from torchrl.objectives import SoftUpdate, TD3Loss, ValueEstimators
from torchrl.objectives.utils import distance_loss
from torchrl.objectives.value import TD0Estimator
from torchrl.objectives.value.functional import td0_return_estimate

from pegrl.agents.layers import CatThen, ThenTanh
from pegrl.agents.memory import RecurrentActor, SequenceActor, SequenceCritic
from pegrl.collection.replay import LearnerBatch, sample_learner_batch, write_priorities
from pegrl.config import RecipeConfig
from pegrl.envs.composer_env import FRICTION_KEY
from pegrl.sim.phases import get_phase

__all__ = [
    "NormalizedTD0Estimator",
    "PegrlTD3Loss",
    "TD3Updater",
    "action_bounds",
    "descent_anchor_weights",
    "guide_anchor_scale",
    "learner_actor",
    "make_actor",
    "make_critic",
    "make_loss",
]

# --------------------------------------------------------------------------------------
# Networks
# --------------------------------------------------------------------------------------


def action_bounds(action_spec: TensorSpec) -> tuple[torch.Tensor, torch.Tensor]:
    """(low, high) of a Bounded action spec (or of the `action` entry of a Composite)."""
    spec = action_spec
    if isinstance(spec, Composite):
        spec = spec["action"]
    if not isinstance(spec, Bounded):
        raise TypeError(f"the action spec must be Bounded, got {type(spec).__name__}")
    low = spec.space.low.reshape(-1)[-spec.shape[-1] :].to(torch.float32)
    high = spec.space.high.reshape(-1)[-spec.shape[-1] :].to(torch.float32)
    return low, high


class BoundedTanh(nn.Module):
    """`low + (tanh(x) + 1) / 2 * (high - low)`: identity-scaled tanh for [-1, 1] specs."""

    def __init__(self, low: torch.Tensor, high: torch.Tensor) -> None:
        super().__init__()
        self.register_buffer("loc", (high + low) / 2)
        self.register_buffer("scale", (high - low) / 2)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.loc + self.scale * torch.tanh(x)


def make_actor(cfg: RecipeConfig, obs_dim: int, action_spec: TensorSpec) -> TensorDictModule:
    """Deterministic TD3 actor mu(s) (method §6): MLP (ReLU, widths
    `cfg.train.network.actor_hidden`) with a tanh output bounded to the action spec.

    in_keys ["observation"] (the scaled observation), out_keys ["action"].

    With `train.network.memory: gru` a `RecurrentActor` (pegrl.agents.memory): a GRU of
    `memory_hidden` units over the observations, the MLP on cat(observation, memory);
    in_keys then add the hidden state (or, with `memory_window`, the observation window)
    and `is_init` (the env's `memory_transforms`).
    """
    low, high = action_bounds(action_spec)
    net_cfg = cfg.train.network
    memory = net_cfg.memory_hidden if net_cfg.recurrent else 0
    net = nn.Sequential(
        MLP(
            in_features=obs_dim + memory,
            out_features=int(low.numel()),
            num_cells=list(net_cfg.actor_hidden),
            activation_class=nn.ReLU,
        ),
        BoundedTanh(low, high),
    )
    if memory:
        gru = nn.GRU(obs_dim, memory, batch_first=True)
        sequence = SequenceActor(gru, net, cfg.train.replay.burn_in)
        return RecurrentActor(sequence, net_cfg.memory_window)
    return TensorDictModule(net, in_keys=["observation"], out_keys=["action"])


def learner_actor(actor: TensorDictModuleBase) -> TensorDictModule:
    """The module the TD3 loss and the actor's pretraining train: the actor itself, or for
    a `RecurrentActor` its slice unroll (`SequenceActor`, the same weights) as a
    TensorDictModule `observation [B, L, D]` -> `action [B, L - burn_in, A]`."""
    if isinstance(actor, RecurrentActor):
        return TensorDictModule(actor.sequence, in_keys=["observation"], out_keys=["action"])
    return actor


def make_critic(cfg: RecipeConfig, obs_dim: int, action_dim: int) -> TensorDictModule:
    """One critic Q(s, a) (method §6): MLP over cat(observation, action), ReLU hidden layers
    of widths `cfg.train.network.critic_hidden`, one linear output.

    Output squashing: with the normalised target (eq. 13) every target is a convex
    combination of rewards in [-1, 1), so Q stays in (-1, 1) without any squashing. A tanh
    head would enforce that, but abort transitions have the target exactly -1 (method §4),
    which tanh only reaches at -inf: its gradient vanishes there and the pre-activation is
    pushed without bound. So the output is linear by default; `network.critic_tanh=true`
    adds tanh, and only when `loss.normalized_return` is on (the plain-TD3 ablation has
    targets far outside (-1, 1) and is never squashed).

    in_keys ["observation", "action"], out_keys ["state_action_value"].

    With `train.network.memory: gru` a `SequenceCritic` (pegrl.agents.memory): its own GRU
    over the observation slice [B, L, D], the MLP on cat(observation, memory, action) for
    the slice's last T steps' actions [B, T, A].
    """
    net_cfg = cfg.train.network
    if net_cfg.recurrent:
        critic = SequenceCritic(
            obs_dim, action_dim, net_cfg.memory_hidden, list(net_cfg.critic_hidden)
        )
        module: nn.Module = critic
        if net_cfg.critic_tanh and cfg.train.loss.normalized_return:
            module = ThenTanh(critic)
        return TensorDictModule(
            module, in_keys=["observation", "action"], out_keys=["state_action_value"]
        )
    mlp = MLP(
        in_features=obs_dim + action_dim,
        out_features=1,
        num_cells=list(net_cfg.critic_hidden),
        activation_class=nn.ReLU,
    )
    module: nn.Module = mlp
    if net_cfg.critic_tanh and cfg.train.loss.normalized_return:
        module = CatThen(nn.Sequential(mlp, nn.Tanh()))
    return TensorDictModule(
        module, in_keys=["observation", "action"], out_keys=["state_action_value"]
    )


def _reinitialised_copy(module: nn.Module) -> nn.Module:
    """A deep copy whose layers are re-drawn with PyTorch's default initialisation."""
    twin = copy.deepcopy(module)
    for sub in twin.modules():
        if hasattr(sub, "reset_parameters") and sub is not twin:
            sub.reset_parameters()
    return twin


# --------------------------------------------------------------------------------------
# Normalised long-term return (method §6, eq. 13, Algorithm 2)
# --------------------------------------------------------------------------------------


def normalized_td0_return_estimate(
    gamma: torch.Tensor,
    next_state_value: torch.Tensor,
    reward: torch.Tensor,
    terminated: torch.Tensor,
) -> torch.Tensor:
    """y of eq. 13 (method §6) on tensors shaped like the reward:

        y = (r + (1 - terminated) * gamma * Q') / (1 + (1 - terminated) * gamma)

    The numerator is TorchRL's TD(0) target (`td0_return_estimate`), so with the
    denominator dropped this is the plain-TD3 ablation's target."""
    numerator = td0_return_estimate(
        gamma=gamma, next_state_value=next_state_value, reward=reward, terminated=terminated
    )
    return numerator / _eq13_denominator(gamma, terminated, numerator.dtype)


def _eq13_denominator(gamma: torch.Tensor, terminated: torch.Tensor, dtype: torch.dtype):
    """1 + (1 - terminated) * gamma: the sum of eq. 13's weights."""
    return 1.0 + (~terminated).to(dtype) * gamma


class NormalizedTD0Estimator(TD0Estimator):
    """TorchRL's TD(0) estimator with the paper's normalised target (eq. 13,
    `normalized_td0_return_estimate`), where TD3Loss supplies
    Q'(s', a') = min_j Q'_j(s', a'~) as ("next", value key). For a terminal step y = r;
    otherwise y is the convex combination of r and Q' with weights 1/(1+gamma),
    gamma/(1+gamma), so rewards and Q in (-1, 1) keep y in (-1, 1).

    The mask is `terminated`, not `done` (method §8): a step-limit truncation bootstraps
    with the full weight gamma, like any non-terminal step (method §4).
    """

    def value_estimate(
        self,
        tensordict: TensorDictBase,
        target_params: TensorDictBase | None = None,
        next_value: torch.Tensor | None = None,
        **kwargs: Any,
    ) -> torch.Tensor:
        """Return y of eq. 13 for each transition of `tensordict`, shape like the reward."""
        # The numerator r + (1 - terminated) gamma Q' is exactly TorchRL's TD(0) target.
        numerator = super().value_estimate(
            tensordict, target_params=target_params, next_value=next_value, **kwargs
        )
        reward = tensordict.get(("next", self.tensor_keys.reward))
        gamma = self.gamma.to(reward.device)
        steps_to_next_obs = tensordict.get(self.tensor_keys.steps_to_next_obs, None)
        if steps_to_next_obs is not None:
            gamma = gamma ** steps_to_next_obs.view_as(reward)
        done = tensordict.get(("next", self.tensor_keys.done))
        terminated = tensordict.get(("next", self.tensor_keys.terminated), default=done)
        return numerator / _eq13_denominator(gamma, terminated, numerator.dtype)


class PegrlTD3Loss(TD3Loss):
    """TorchRL's `TD3Loss` (its modules, parameters, target parameters, value estimator and
    settings) with a hot path on plain tensors.

    `value_loss_tensors` and `actor_loss_tensors` compute what `TD3Loss.value_loss` and
    `TD3Loss.actor_loss` compute, with the same modules called on the loss's parameters
    (functional calls, `_call`), on a `LearnerBatch` instead of a TensorDict: TorchRL's
    versions clone the batch, build the next step (`step_mdp`), select and expand it for
    the twin critics and swap each network's parameters in and out through tensordict
    contexts, about 4 ms of a 10 ms update at batch 256 (docs/results.md, "Learner
    speed"). The numbers are TorchRL's to the bit: the same ops in the same order (tests
    compare both on one batch, the smoothing noise from one seed).

    The actor loss evaluates the first critic only: TD3's actor follows Q1 (Fujimoto et
    al. 2018); TorchRL's `actor_loss` evaluates both critics on pi(s) and keeps the first,
    a critic forward and backward wasted per actor step. It also returns the actor's
    action, so that the TD3+BC anchor (`TD3Updater._guide_bc_loss`) needs no second actor
    forward. The loss is the same number: -mean(w * Q1(s, pi(s))) with the
    prioritised-replay weights w.
    """

    def actor_loss(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, dict]:
        """`actor_loss_tensors` on a TensorDict batch (TorchRL's signature)."""
        batch = LearnerBatch.from_tensordict(tensordict)
        return self.actor_loss_tensors(batch.observation, batch.weight)

    def actor_loss_tensors(
        self, observation: torch.Tensor, weight: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """-mean(w * Q1(s, pi(s))) and {"state_action_value_actor": Q1 [B], "action": pi(s)}."""
        # Q1 with its parameters detached: the actor step must not move the critic.
        return self._actor_loss(
            observation,
            weight,
            self._tensors(self.actor_network_params),
            self._tensors(self._cached_detach_qvalue_network_params),
        )

    def value_loss_tensors(
        self, batch: LearnerBatch
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """TorchRL's `TD3Loss.value_loss` on tensors: the twin critics' loss against
        y = target(r, terminated, min_j Q'_j(s', clamp(mu'(s') + clip(noise)))) (eq. 13 or
        TD(0), from the loss's value estimator), and its metadata: td_error (delta^2, [2, B]),
        next_state_value, pred_value ([2, B]), target_value."""
        return self._value_loss(
            batch,
            self._tensors(self.target_actor_network_params),
            self._tensors(self.target_qvalue_network_params),
            self._tensors(self.qvalue_network_params),
        )

    def compile_tensor_losses(self) -> None:
        """`train.compile`: run both tensor losses (forward and backward) through
        `torch.compile` from now on. They are pure functions of the batch and the
        parameters (`_actor_loss`, `_value_loss`), so the graphs are traced once."""
        self._actor_loss = torch.compile(self._actor_loss)
        self._value_loss = torch.compile(self._value_loss)

    def _actor_loss(
        self,
        observation: torch.Tensor,
        weight: torch.Tensor | None,
        actor: dict[str, torch.Tensor],
        critics: dict[str, torch.Tensor],
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """`actor_loss_tensors` on explicit parameters (`critics` stacked [2, ...])."""
        action = self._call(self.actor_network, actor, observation)
        q1 = {name: stacked[0] for name, stacked in critics.items()}
        q = self._call(self.qvalue_network, q1, observation, action).squeeze(-1)
        loss = self._reduce_loss(-q, weights=self._weight(weight))
        return loss, {"state_action_value_actor": q.detach(), "action": action}

    def _value_loss(
        self,
        batch: LearnerBatch,
        target_actor: dict[str, torch.Tensor],
        target_critics: dict[str, torch.Tensor],
        critics: dict[str, torch.Tensor],
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """`value_loss_tensors` on explicit parameters (the critics' stacked [2, ...])."""
        weight = self._weight(batch.weight)
        # drawn first, as TorchRL does (the same global generator, the same draw)
        noise = (torch.randn_like(batch.action) * self.policy_noise).clamp(
            -self.noise_clip, self.noise_clip
        )
        with torch.no_grad():
            next_action = self._call(self.actor_network, target_actor, batch.next_observation)
            next_action = (next_action + noise).clamp(self.min_action, self.max_action)
            next_q1q2 = self._twin_q(target_critics, batch.next_observation, next_action)
        next_value = next_q1q2.min(0)[0]
        current = self._twin_q(critics, batch.observation, batch.action)
        target = self.target_value(batch.reward, batch.terminated, next_value.unsqueeze(-1))
        target = target.squeeze(-1)
        td_error = (current - target).pow(2)
        loss = distance_loss(
            current, target.expand_as(current), loss_function=self.loss_function
        ).sum(0)
        loss = self._reduce_loss(loss, weights=weight)
        return loss, {
            "td_error": td_error,
            "next_state_value": next_value.detach(),
            "pred_value": current.detach(),
            "target_value": target.detach(),
        }

    def target_value(
        self, reward: torch.Tensor, terminated: torch.Tensor, next_value: torch.Tensor
    ) -> torch.Tensor:
        """The critic target of the loss's value estimator (shapes like the reward): eq. 13
        for `NormalizedTD0Estimator`, TorchRL's TD(0) for `TD0Estimator`."""
        estimator = self.value_estimator
        if type(estimator) not in (NormalizedTD0Estimator, TD0Estimator) or (
            estimator.average_rewards
        ):
            raise TypeError(f"no tensor path for the value estimator {estimator!r}")
        gamma = estimator.gamma.to(reward.device)
        if isinstance(estimator, NormalizedTD0Estimator):
            return normalized_td0_return_estimate(gamma, next_value, reward, terminated)
        return td0_return_estimate(
            gamma=gamma, next_state_value=next_value, reward=reward, terminated=terminated
        )

    def _weight(self, weight: torch.Tensor | None) -> torch.Tensor | None:
        """The batch's importance weights when the loss uses them (TorchRL's
        `use_prioritized_weights`), else None."""
        return weight if self.use_prioritized_weights in (True, "auto") else None

    def _twin_q(
        self, critics: dict[str, torch.Tensor], observation: torch.Tensor, action: torch.Tensor
    ) -> torch.Tensor:
        """[2, B]: each critic on (s, a) with its slice of the stacked [2, ...] parameters."""
        slices = {name: stacked.unbind(0) for name, stacked in critics.items()}
        q = [
            self._call(
                self.qvalue_network, {n: s[j] for n, s in slices.items()}, observation, action
            )
            for j in range(2)
        ]
        return torch.stack(q).squeeze(-1)

    def _call(
        self, module: TensorDictModule, params: dict[str, torch.Tensor], *inputs: torch.Tensor
    ) -> torch.Tensor:
        """`module`'s network (a TensorDictModule's inner module) on `inputs`, with `params`
        in place of its own tensors for the call: `torch.func.functional_call`, which
        writes each tensor into its submodule's `_parameters` / `_buffers` entry and puts
        the module's own back after. Eager, the entries are looked up once per network
        (`_slots`) instead of on every call (that search cost about 10 us a call here)."""
        net = module.module
        if torch.compiler.is_compiling():
            return torch.func.functional_call(net, params, inputs, tie_weights=False)
        slots = self._slots(net, params)
        own = [entries[name] for entries, name, _ in slots]
        try:
            for entries, name, key in slots:
                entries[name] = params[key]
            return net(*inputs)
        finally:
            for (entries, name, _), tensor in zip(slots, own, strict=True):
                entries[name] = tensor

    def _slots(
        self, net: nn.Module, params: dict[str, torch.Tensor]
    ) -> list[tuple[dict, str, str]]:
        """(the submodule's `_parameters` or `_buffers`, attribute, key in `params`) for
        each of `params`' names ("0.weight": submodule "0", attribute "weight"), per
        network; a name the network lacks raises, as functional_call's strict mode."""
        cache = self.__dict__.setdefault("_slots_cache", {})
        hit = cache.get(id(net))
        if hit is not None and hit[0] is net and hit[1] == params.keys():
            return hit[2]
        slots = []
        for key in params:
            path, _, name = key.rpartition(".")
            sub = net.get_submodule(path)
            entries = sub._parameters if name in sub._parameters else sub._buffers
            if name not in entries:
                raise KeyError(f"{type(net).__name__} has no parameter or buffer {key!r}")
            slots.append((entries, name, key))
        cache[id(net)] = (net, params.keys(), slots)
        return slots

    def _tensors(self, params: TensorDictBase) -> dict[str, torch.Tensor]:
        """`params`'s tensors by name relative to a TensorDictModule's inner module
        ("0.weight" for the key ("module", "0", "weight")), kept per TensorDict: walking a
        nested TensorDict costs more than a small layer's matmul. Reused while its first
        tensor is still the same object (in-place updates keep it: Adam, the soft update,
        `load_state_dict`; `.to(device)` replaces it, and the dict is rebuilt)."""
        cache = self.__dict__.setdefault("_tensors_cache", {})
        hit = cache.get(id(params))
        if hit is not None and hit[0] is params and params.get(hit[1]) is hit[2]:
            return hit[3]
        keys = list(params.keys(True, True))
        tensors = {".".join(key[1:]): params.get(key) for key in keys}
        cache[id(params)] = (params, keys[0], params.get(keys[0]), tensors)
        return tensors


def make_loss(
    cfg: RecipeConfig,
    actor: TensorDictModuleBase,
    critic: TensorDictModule | Sequence[TensorDictModule],
    action_spec: TensorSpec,
) -> TD3Loss:
    """TorchRL `TD3Loss` (method §6) with twin critics, target policy smoothing
    (`policy_noise`, `noise_clip`), target networks for both actor and critics, and the
    critic target of eq. 13 (`NormalizedTD0Estimator`) when
    `cfg.train.loss.normalized_return`, else TorchRL's plain TD(0) target; gamma from cfg.

    `critic` is either one critic module, whose twin is a freshly initialised deep copy, or
    a list of two critic modules (e.g. both pretrained). Passing a list also keeps TorchRL
    from re-drawing the second critic's weights as `uniform(min, max)` of the first.
    The target networks are copies of the networks as they are now: pretrain first.
    A `RecurrentActor` enters the loss as its slice unroll (`learner_actor`), the same
    weights: the batches are then slices (`LearnerBatch`, [B, L, ...]).
    """
    lc = cfg.train.loss
    if isinstance(critic, TensorDictModule):
        twin = TensorDictModule(
            _reinitialised_copy(critic.module),
            in_keys=list(critic.in_keys),
            out_keys=list(critic.out_keys),
        )
        critics = [critic, twin]
    else:
        critics = list(critic)
    if len(critics) != 2:
        raise ValueError(f"TD3 needs exactly 2 critics, got {len(critics)}")
    loss = PegrlTD3Loss(
        learner_actor(actor),
        critics,
        action_spec=action_spec,
        num_qvalue_nets=2,
        policy_noise=lc.policy_noise,
        noise_clip=lc.noise_clip,
        loss_function=lc.loss_function,
        delay_actor=True,
        delay_qvalue=True,
        # The twin critics as a plain loop, not a vmapped ensemble: on CPU the batched
        # matmul of the vmapped pair costs more than two matmuls (docs/results.md).
        deactivate_vmap=True,
    )
    if lc.normalized_return:
        estimator = NormalizedTD0Estimator(gamma=lc.normalized_gamma, value_network=None)
        # The instance path of make_value_estimator does not forward the loss's keys.
        keys = loss.tensor_keys
        estimator.set_keys(
            value=keys.state_action_value,
            reward=keys.reward,
            done=keys.done,
            terminated=keys.terminated,
        )
        loss.make_value_estimator(estimator)
    else:
        loss.make_value_estimator(ValueEstimators.TD0, gamma=lc.gamma)
    return loss


# --------------------------------------------------------------------------------------
# Updater
# --------------------------------------------------------------------------------------


def _soft_update_pairs(loss: TD3Loss) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
    """(target tensors, online tensors) that `SoftUpdate` averages: the trained ones (the
    buffers, e.g. the actor's output scale, are the same in both and stay out)."""
    targets, sources = [], []
    for name in ("actor_network_params", "qvalue_network_params"):
        online, target = getattr(loss, name), getattr(loss, f"target_{name}")
        for key, source in online.items(True, True):
            if source.requires_grad:
                targets.append(target.get(key))
                sources.append(source)
    return targets, sources


def guide_anchor_scale(cfg: RecipeConfig, epsilon: float) -> float:
    """The TD3+BC anchor's weight at guide probability `epsilon` under
    `train.loss.guide_bc_schedule`: constant 1, or epsilon / `train.guidance.epsilon`
    (the anchor loosens as the annealing test halves epsilon)."""
    if cfg.train.loss.guide_bc_schedule == "epsilon":
        return float(epsilon) / float(cfg.train.guidance.epsilon)
    return 1.0


def descent_anchor_weights(
    weights: torch.Tensor,
    pi: torch.Tensor,
    guide: torch.Tensor,
    axis: int,
    slower_weight: float,
) -> torch.Tensor:
    """Per-transition TD3+BC anchor weights [B, A] with a one-sided descent weight:
    `weights` on every axis, except on the descent axis where the actor descends slower than
    the guide (pi_vz > guide_vz; descending is negative), which weighs `slower_weight`.

    Why one-sided (docs/results.md, "Why the robust recipe collapsed"): the loose descent
    weight is there so that the critic may make the descent faster than the guide's; the
    other side lets Q slopes at the critic's noise level turn the descent into a stop or a
    withdrawal, which tanh then saturates at vz = +1, where no gradient reaches the actor."""
    slower = (pi[..., axis] > guide[..., axis]).detach()
    out = weights.expand_as(pi).clone()
    out[..., axis] = torch.where(slower, slower_weight, weights[axis])
    return out


class TD3Updater:
    """One TD3 learner step per `step` / `update` / `update_from` call (method §6):

    - critic step: Adam on both critics, loss `TD3Loss.value_loss` (its tensor path
      `PegrlTD3Loss.value_loss_tensors`; priority weighted when the batch carries the
      prioritised buffer's importance weights);
    - every `policy_delay`-th call: actor step (Adam, `PegrlTD3Loss.actor_loss_tensors`)
      followed by the soft target update of `SoftUpdate(loss, tau)` on actor and critic
      targets (eq. 16).

    The batch's new priorities are `td_error` (shape [B]: max over the two critics of
    |Q_j(s, a) - y|, the proportional priority of Schaul et al.): `step` returns them,
    `update` writes them into its TensorDict batch for
    `replay.update_tensordict_priority(batch)`, `update_from` writes them to the buffer.
    """

    def __init__(self, cfg: RecipeConfig, loss: TD3Loss, guide: Any | None = None) -> None:
        """`guide`: a module writing the guide's `action` from `observation`. Given, the actor
        loss gets the TD3+BC anchor (`_guide_bc_loss`); None, it is TD3's alone. The caller
        decides (`pegrl.train.make_updater` passes one when `train.loss.guide_bc`).

        `train.cuda_graph` (a learner on cuda): the critic step and the actor step are each
        captured in a CUDA graph (TensorDict's `CudaGraphModule`, with capturable Adam), and
        replayed on every later batch of the same shape; what stays in Python (the update
        counter, the delayed actor, the guide's numpy law, the target update) runs outside
        the graphs. `train.compile`: the two losses through `torch.compile`."""
        lc = cfg.train.loss
        self.guide = guide
        self.bc_alpha = float(lc.guide_bc_alpha)
        spec = get_phase(cfg.phase)
        self.loss = loss
        # on the learner's device (`train.device`), where the loss's networks are
        self.bc_weights = torch.ones(spec.action_dim, device=loss.min_action.device)
        self.bc_weights[spec.descent_axis] = lc.guide_bc_descent_weight
        self.descent_axis = int(spec.descent_axis)
        self.bc_slower_weight = lc.guide_bc_slower_weight
        """vz's anchor weight where pi descends slower than the guide (None: both sides
        weigh `guide_bc_descent_weight`; `descent_anchor_weights`)."""
        self.anchor_scale = torch.ones((), device=loss.min_action.device)
        """The TD3+BC anchor's weight (`set_anchor_scale`); a tensor, so that a captured
        CUDA graph reads its current value."""
        self.burn_in = int(cfg.train.replay.burn_in) if cfg.train.network.recurrent else 0
        """Steps of each sampled slice that only warm the GRUs up (a recurrent learner)."""
        self.policy_delay = int(lc.policy_delay)
        self.actor_warmup_updates = int(lc.actor_warmup_updates)
        self.actor_params = list(loss.actor_network_params.values(True, True))
        self.critic_params = list(loss.qvalue_network_params.values(True, True))
        graphs = bool(cfg.train.cuda_graph)
        # fused: one kernel for all parameters instead of a loop of small ops per tensor;
        # capturable: its step counters live on the GPU, as a CUDA graph needs
        self.actor_optim = torch.optim.Adam(
            self.actor_params, lr=lc.actor_lr, fused=True, capturable=graphs
        )
        self.critic_optim = torch.optim.Adam(
            self.critic_params, lr=lc.critic_lr, fused=True, capturable=graphs
        )
        self.target_updater = SoftUpdate(loss, tau=lc.tau)
        """TorchRL's soft update; it made the targets copies of the networks. Its `step`
        walks the parameter TensorDicts on every call (0.3 ms an actor step against 0.1 ms
        for the arithmetic), so `_soft_update` does its step on the same tensors."""
        self._targets, self._sources = _soft_update_pairs(loss)
        self._soft_weight = 1.0 - self.target_updater.eps
        self.num_updates = 0
        """Critic steps done so far (the actor steps on every policy_delay-th)."""
        self._flags = torch.tensor([0.0, 1.0], device=loss.min_action.device).unbind(0)
        """actor_updated's two values, made once (a figure, not a new tensor per step)."""
        if cfg.train.compile:
            # the losses' forward and backward graphs; zero_grad, backward and the fused
            # Adam step break torch.compile's graphs, so they stay eager
            loss.compile_tensor_losses()
        self._critic_step: Any = self._critic_step_eager
        self._actor_step: Any = self._actor_step_eager
        if graphs:
            # tensor functions (no in_keys): their arguments and outputs are pytrees of tensors
            self._critic_step = CudaGraphModule(self._critic_step_eager)
            self._actor_step = CudaGraphModule(self._actor_step_eager)

    def _critic_step_eager(self, batch: LearnerBatch) -> dict[str, torch.Tensor]:
        """Adam on both critics (`PegrlTD3Loss.value_loss_tensors`); tensors only (CUDA-graph
        safe). Returns the step's figures and `td_error` [B] = |delta|, worst of the two
        critics (the loss gives delta^2)."""
        loss_q, meta = self.loss.value_loss_tensors(batch)
        self.critic_optim.zero_grad(set_to_none=True)
        loss_q.backward()
        self.critic_optim.step()
        return {
            "loss_qvalue": loss_q.detach(),
            "q_mean": meta["pred_value"].mean(),
            "target_mean": meta["target_value"].mean(),
            "td_error": meta["td_error"].detach().sqrt().max(0)[0],
        }

    def _actor_step_eager(
        self, observation: torch.Tensor, weight: torch.Tensor | None, guide_action: torch.Tensor
    ) -> dict[str, torch.Tensor]:
        """Adam on the actor (`PegrlTD3Loss.actor_loss_tensors`, with the TD3+BC anchor on
        `guide_action` when a guide is given; unused otherwise)."""
        loss_a, meta_a = self.loss.actor_loss_tensors(observation, weight)
        out = {}
        if self.guide is not None:
            loss_a, out["loss_actor_bc"] = self._guide_bc_loss(
                loss_a, meta_a["state_action_value_actor"], meta_a["action"], guide_action
            )
        self.actor_optim.zero_grad(set_to_none=True)
        loss_a.backward()
        self.actor_optim.step()
        out["loss_actor"] = loss_a.detach()
        return out

    def step(self, batch: LearnerBatch) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """One critic step, and on every `policy_delay`-th call the actor step and the soft
        target update, on a batch of tensors. Returns the batch's new priorities (`td_error`
        [B], |delta|) and the step's figures as 0-d tensors, read by nobody here (no
        device sync on the hot path): loss_qvalue, q_mean, target_mean, td_error_mean,
        actor_updated (0/1) and, on actor steps, loss_actor (and loss_actor_bc)."""
        critic = self._critic_step(batch)
        td_error = critic.pop("td_error")
        self.num_updates += 1
        critic["td_error_mean"] = td_error.mean()
        critic["actor_updated"] = self._flags[0]
        if self.num_updates % self.policy_delay == 0:
            if self.num_updates > self.actor_warmup_updates:
                guide_action = batch.observation  # a placeholder of the same device
                if self.guide is not None:
                    # the guide is a numpy law: evaluated here, outside any CUDA graph,
                    # on the observations the batch's actions were taken in
                    acted = batch.acted_observation()
                    flat = acted.reshape(-1, acted.shape[-1])
                    obs = TensorDict(observation=flat, batch_size=flat.shape[:1])
                    if batch.friction is not None:  # a privileged guide's scene entry
                        obs[FRICTION_KEY] = batch.friction.reshape(-1, 1)
                    with torch.no_grad():
                        guide_action = self.guide(obs)["action"].reshape(batch.action.shape)
                critic.update(self._actor_step(batch.observation, batch.weight, guide_action))
                critic["actor_updated"] = self._flags[1]
            self._soft_update()
        return td_error, critic

    @torch.no_grad()
    def _soft_update(self) -> None:
        """`SoftUpdate.step` (eq. 16): target <- target + (1 - eps) (online - target), eps =
        1 - tau, for every trained tensor (the actor's and the twin critics'), as one op."""
        torch._foreach_lerp_(self._targets, self._sources, self._soft_weight)

    def update(self, batch: TensorDictBase) -> dict[str, float]:
        """`step` on a TensorDict batch in TorchRL's layout (`ReplayBuffer.sample`): writes
        `td_error` into it (for `replay.update_tensordict_priority(batch)`) and returns the
        figures as floats."""
        td_error, out = self.step(LearnerBatch.from_tensordict(batch))
        batch.set(self.loss.tensor_keys.priority, td_error)
        return {k: float(v) for k, v in out.items()}

    def update_from(self, replay: Any) -> dict[str, torch.Tensor]:
        """The learner's step as the training loop runs it: `step` on a batch drawn from
        `replay` (`sample_learner_batch`), then the batch's new priorities written back
        (`write_priorities`: prioritised buffers; a uniform one has nothing to write).
        Returns `step`'s figures, 0-d tensors."""
        batch = sample_learner_batch(replay, burn_in=self.burn_in)
        td_error, out = self.step(batch)
        write_priorities(replay, batch.index, td_error)
        return out

    def set_anchor_scale(self, scale: float) -> None:
        """Weigh the TD3+BC anchor by `scale` >= 0 from the next actor step on (the
        training loop sets `guide_anchor_scale(cfg, epsilon)` wherever it sets epsilon)."""
        if not scale >= 0:
            raise ValueError(f"the anchor scale must be >= 0, got {scale}")
        self.anchor_scale.fill_(float(scale))

    def _guide_bc_loss(
        self,
        loss_q: torch.Tensor,
        q: torch.Tensor,
        pi: torch.Tensor,
        guide: torch.Tensor,
        sample_weight: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """TD3+BC: lambda * (-Q) + c * mean_b [v_b sum_i w_i (pi_i(s_b) - guide_i(s_b))^2],
        with lambda = alpha / mean|Q(s, pi(s))|, w_vz = `guide_bc_descent_weight` (or
        `guide_bc_slower_weight` where pi descends slower than the guide,
        `descent_anchor_weights`), others 1, c the anchor scale (`set_anchor_scale`, 1
        unless scheduled) and v an optional per-sample weight [B] (None: 1 for every
        sample). `loss_q` is TD3's actor loss -mean(w Q), `q` = Q1(s, pi(s)) [B], `pi` the
        actor's actions and `guide` the guide's [B, act_dim]. Returns the loss and the
        weighted anchor term c * mean(...)."""
        lam = self.bc_alpha / q.abs().mean().clamp_min(1e-6)
        weights = self.bc_weights
        if self.bc_slower_weight is not None:
            weights = descent_anchor_weights(
                weights, pi, guide, self.descent_axis, float(self.bc_slower_weight)
            )
        per_sample = (weights * (pi - guide) ** 2).sum(-1)
        if sample_weight is not None:
            per_sample = sample_weight * per_sample
        bc = self.anchor_scale * per_sample.mean()
        return lam * loss_q + bc, bc.detach()

    def state_dict(self) -> dict[str, Any]:
        """Networks and target networks (the loss's state), both optimisers, the counter."""
        return {
            "loss": self.loss.state_dict(),
            "actor_optim": self.actor_optim.state_dict(),
            "critic_optim": self.critic_optim.state_dict(),
            "num_updates": self.num_updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what `state_dict` saved (in place: the actor module stays shared).

        The optimiser states are deep-copied first: torch's `Optimizer.load_state_dict`
        keeps the given moment tensors, so loading another live updater's state would
        otherwise make both share (and double-step) them."""
        self.loss.load_state_dict(state["loss"])
        self.actor_optim.load_state_dict(copy.deepcopy(state["actor_optim"]))
        self.critic_optim.load_state_dict(copy.deepcopy(state["critic_optim"]))
        self.num_updates = int(state["num_updates"])
