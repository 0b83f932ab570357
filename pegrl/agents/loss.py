"""TD3's loss (method §6): TorchRL's `TD3Loss` with the normalised-return critic target (paper
eq. 13 / Algorithm 2) and a hot path on plain tensors.

    loss = make_loss(cfg, actor, critics, action_spec)   # targets = copies of current nets
    value, meta = loss.value_loss_tensors(batch)          # a LearnerBatch

The hot path (`PegrlTD3Loss.value_loss_tensors` / `actor_loss_tensors`) runs on plain tensors
(`pegrl.collection.replay.LearnerBatch`) with TorchRL's modules, parameters and formulas; the
TensorDict methods give the same numbers. The actor module passed to `make_loss` shares its
parameters with the loss, so every update changes that module in place.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase
from torchrl.data import TensorSpec
from torchrl.objectives import TD3Loss, ValueEstimators
from torchrl.objectives.utils import distance_loss
from torchrl.objectives.value import TD0Estimator
from torchrl.objectives.value.functional import td0_return_estimate

from pegrl.agents.networks import learner_actor, reinitialised_copy
from pegrl.collection.replay import LearnerBatch
from pegrl.config import RecipeConfig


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


def critic_input(observation: torch.Tensor, privileged: torch.Tensor | None) -> torch.Tensor:
    """What the critics read: the observation, or cat(observation, privileged) for
    asymmetric critics (`train.network.critic_privileged`; the actor reads the observation
    alone)."""
    return observation if privileged is None else torch.cat([observation, privileged], -1)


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
        return self.actor_loss_tensors(batch.observation, batch.weight, batch.privileged)

    def actor_loss_tensors(
        self,
        observation: torch.Tensor,
        weight: torch.Tensor | None = None,
        privileged: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """-mean(w * Q1(s, pi(s))) and {"state_action_value_actor": Q1 [B], "action": pi(s)};
        with `privileged` (asymmetric critics) Q1 reads cat(s, privileged), pi still s."""
        # Q1 with its parameters detached: the actor step must not move the critic.
        return self._actor_loss(
            observation,
            weight,
            self._tensors(self.actor_network_params),
            self._tensors(self._cached_detach_qvalue_network_params),
            privileged,
        )

    def q1_tensors(
        self,
        observation: torch.Tensor,
        action: torch.Tensor,
        privileged: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Q1(s, a) [B] with the first critic's parameters detached (no gradient reaches the
        critic or, through `action`, anything upstream): the Q-filter's rating of the
        teacher's action (`TD3Updater._guide_bc_loss`)."""
        critics = self._tensors(self._cached_detach_qvalue_network_params)
        q1 = {name: stacked[0] for name, stacked in critics.items()}
        seen = critic_input(observation, privileged)
        with torch.no_grad():
            return self._call(self.qvalue_network, q1, seen, action).squeeze(-1)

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
        privileged: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """`actor_loss_tensors` on explicit parameters (`critics` stacked [2, ...])."""
        action = self._call(self.actor_network, actor, observation)
        q1 = {name: stacked[0] for name, stacked in critics.items()}
        seen = critic_input(observation, privileged)
        q = self._call(self.qvalue_network, q1, seen, action).squeeze(-1)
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
            next_seen = critic_input(batch.next_observation, batch.next_privileged)
            next_q1q2 = self._twin_q(target_critics, next_seen, next_action)
        next_value = next_q1q2.min(0)[0]
        seen = critic_input(batch.observation, batch.privileged)
        current = self._twin_q(critics, seen, batch.action)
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
        in place of its own tensors for the call: torch's public `functional_call`. (Until
        December 2026 this swapped the submodules' `_parameters` entries by hand to save the
        lookup, about 10 us a call: measured 1.0x on the learner, docs/results.md, "Learner
        speed".)"""
        return torch.func.functional_call(module.module, params, inputs, tie_weights=False)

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
            reinitialised_copy(critic.module),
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
