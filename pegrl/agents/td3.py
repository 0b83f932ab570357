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
    metrics = updater.update(batch)                       # writes batch["td_error"]
    replay.update_tensordict_priority(batch)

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
from tensordict.nn import CudaGraphModule, TensorDictModule
from torch import nn
from torchrl.data import Bounded, Composite, TensorSpec
from torchrl.modules import MLP
from torchrl.objectives import SoftUpdate, TD3Loss, ValueEstimators
from torchrl.objectives.value import TD0Estimator

from pegrl.config import RecipeConfig
from pegrl.sim.phases import get_phase

__all__ = [
    "NormalizedTD0Estimator",
    "PegrlTD3Loss",
    "TD3Updater",
    "action_bounds",
    "guide_anchor_scale",
    "make_actor",
    "make_critic",
    "make_loss",
]

GUIDE_ACTION_KEY = "guide_action"
"""Where `TD3Updater.update` puts the guide's action on a batch for the TD3+BC anchor."""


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
    """
    low, high = action_bounds(action_spec)
    net = nn.Sequential(
        MLP(
            in_features=obs_dim,
            out_features=int(low.numel()),
            num_cells=list(cfg.train.network.actor_hidden),
            activation_class=nn.ReLU,
        ),
        BoundedTanh(low, high),
    )
    return TensorDictModule(net, in_keys=["observation"], out_keys=["action"])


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
    """
    net_cfg = cfg.train.network
    mlp = MLP(
        in_features=obs_dim + action_dim,
        out_features=1,
        num_cells=list(net_cfg.critic_hidden),
        activation_class=nn.ReLU,
    )
    module: nn.Module = mlp
    if net_cfg.critic_tanh and cfg.train.loss.normalized_return:
        module = _CatThen(nn.Sequential(mlp, nn.Tanh()))
    return TensorDictModule(
        module, in_keys=["observation", "action"], out_keys=["state_action_value"]
    )


class _CatThen(nn.Module):
    """Concatenate the inputs along the last dim, then apply `net` (MLP does this itself)."""

    def __init__(self, net: nn.Module) -> None:
        super().__init__()
        self.net = net

    def forward(self, *inputs: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat(inputs, -1))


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


class NormalizedTD0Estimator(TD0Estimator):
    """TorchRL's TD(0) estimator with the paper's normalised target (eq. 13):

        y = (r + (1 - terminated) * gamma * Q'(s', a')) / (1 + (1 - terminated) * gamma)

    where TD3Loss supplies Q'(s', a') = min_j Q'_j(s', a'~) as ("next", value key). For a
    terminal step y = r; otherwise y is the convex combination of r and Q' with weights
    1/(1+gamma), gamma/(1+gamma), so rewards and Q in (-1, 1) keep y in (-1, 1).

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
        not_terminated = (~terminated).to(numerator.dtype)
        return numerator / (1.0 + not_terminated * gamma)


class PegrlTD3Loss(TD3Loss):
    """TorchRL's `TD3Loss` with an actor loss that evaluates the first critic only.

    TD3's actor follows Q1 (Fujimoto et al. 2018); TorchRL's `actor_loss` evaluates both
    critics on pi(s) and keeps the first, a critic forward and backward wasted per actor
    step. This one evaluates Q1 alone and also returns the actor's action, so that the
    TD3+BC anchor (`TD3Updater._guide_bc_loss`) needs no second actor forward. The loss is
    the same number: -mean(w * Q1(s, pi(s))) with the prioritised-replay weights w.
    """

    def actor_loss(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, dict]:
        weights = self._maybe_get_priority_weight(tensordict)
        actor_td = tensordict.select(*self.actor_network.in_keys, strict=False)
        with self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
            actor_td = self.actor_network(actor_td)
        q_td = actor_td.select(*self.qvalue_network.in_keys, strict=False)
        # Q1 with its parameters detached: the actor step must not move the critic.
        with self._cached_detach_qvalue_network_params[0].to_module(
            self.qvalue_network, preserve_module_state=False
        ):
            q = self.qvalue_network(q_td).get(self.tensor_keys.state_action_value).squeeze(-1)
        loss = self._reduce_loss(-q, tensordict=tensordict, weights=weights)
        return loss, {
            "state_action_value_actor": q.detach(),
            "action": actor_td.get(self.tensor_keys.action),
        }


def make_loss(
    cfg: RecipeConfig,
    actor: TensorDictModule,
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
        actor,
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


def guide_anchor_scale(cfg: RecipeConfig, epsilon: float) -> float:
    """The TD3+BC anchor's weight at guide probability `epsilon` under
    `train.loss.guide_bc_schedule`: constant 1, or epsilon / `train.guidance.epsilon`
    (the anchor loosens as the annealing test halves epsilon)."""
    if cfg.train.loss.guide_bc_schedule == "epsilon":
        return float(epsilon) / float(cfg.train.guidance.epsilon)
    return 1.0


class TD3Updater:
    """One TD3 learner step per `update` call (method §6):

    - critic step: Adam on both critics, loss `TD3Loss.value_loss` (priority weighted when
      the batch carries `priority_weight` from the prioritised buffer);
    - every `policy_delay`-th call: actor step (Adam, `TD3Loss.actor_loss`) followed by the
      soft target update `SoftUpdate(loss, tau)` of actor and critic targets (eq. 16).

    `update` writes `td_error` (shape [B]: max over the two critics of |Q_j(s, a) - y|, the
    proportional priority of Schaul et al.) into the batch for
    `replay.update_tensordict_priority(batch)`.
    """

    def __init__(self, cfg: RecipeConfig, loss: TD3Loss, guide: Any | None = None) -> None:
        """`guide`: a module writing the guide's `action` from `observation`. Given, the actor
        loss gets the TD3+BC anchor (`_guide_bc_loss`); None, it is TD3's alone. The caller
        decides (`pegrl.train.make_updater` passes one when `train.loss.guide_bc`).

        `train.cuda_graph` (a learner on cuda): the critic step and the actor step are each
        captured in a CUDA graph (TensorDict's `CudaGraphModule`, with capturable Adam), and
        replayed on every later batch of the same shape; what stays in Python (the update
        counter, the delayed actor, the guide's numpy law, the target update) runs outside
        the graphs."""
        lc = cfg.train.loss
        self.guide = guide
        self.bc_alpha = float(lc.guide_bc_alpha)
        spec = get_phase(cfg.phase)
        self.loss = loss
        # on the learner's device (`train.device`), where the loss's networks are
        self.bc_weights = torch.ones(spec.action_dim, device=loss.min_action.device)
        self.bc_weights[spec.descent_axis] = lc.guide_bc_descent_weight
        self.anchor_scale = torch.ones((), device=loss.min_action.device)
        """The TD3+BC anchor's weight (`set_anchor_scale`); a tensor, so that a captured
        CUDA graph reads its current value."""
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
        self.num_updates = 0
        """Critic steps done so far (the actor steps on every policy_delay-th)."""
        self._critic_step: Any = self._critic_step_eager
        self._actor_step: Any = self._actor_step_eager
        if graphs:
            self._critic_step = CudaGraphModule(self._critic_step_eager, in_keys=[], out_keys=[])
            self._actor_step = CudaGraphModule(self._actor_step_eager, in_keys=[], out_keys=[])

    def _critic_step_eager(self, batch: TensorDictBase) -> TensorDict:
        """Adam on both critics (`TD3Loss.value_loss`); tensors only (CUDA-graph safe)."""
        loss_q, meta = self.loss.value_loss(batch)
        self.critic_optim.zero_grad(set_to_none=True)
        loss_q.backward()
        self.critic_optim.step()
        # |delta| per transition, worst of the two critics (TD3Loss gives delta^2).
        td_error = meta["td_error"].detach().sqrt().max(0)[0]
        return TensorDict(
            loss_qvalue=loss_q.detach(),
            q_mean=meta["pred_value"].detach().mean(),
            target_mean=meta["target_value"].detach().mean(),
            td_error=td_error,
        )

    def _actor_step_eager(self, batch: TensorDictBase) -> TensorDict:
        """Adam on the actor (`PegrlTD3Loss.actor_loss`, with the TD3+BC anchor when a guide
        is given: its actions are in the batch already, `guide_action`)."""
        loss_a, meta_a = self.loss.actor_loss(batch)
        out = TensorDict()
        if self.guide is not None:
            loss_a, out["loss_actor_bc"] = self._guide_bc_loss(batch, loss_a, meta_a)
        self.actor_optim.zero_grad(set_to_none=True)
        loss_a.backward()
        self.actor_optim.step()
        out["loss_actor"] = loss_a.detach()
        return out

    def update(self, batch: TensorDictBase) -> dict[str, float]:
        """One critic step, and on every `policy_delay`-th call the actor step and the soft
        target update. Returns floats: loss_qvalue, q_mean, target_mean, td_error_mean,
        actor_updated (0/1) and, on actor steps, loss_actor."""
        critic = self._critic_step(batch)
        td_error = critic["td_error"]
        batch.set(self.loss.tensor_keys.priority, td_error)
        self.num_updates += 1
        out = {
            "loss_qvalue": float(critic["loss_qvalue"]),
            "q_mean": float(critic["q_mean"]),
            "target_mean": float(critic["target_mean"]),
            "td_error_mean": float(td_error.mean()),
            "actor_updated": 0.0,
        }
        if self.num_updates % self.policy_delay == 0:
            if self.num_updates > self.actor_warmup_updates:
                if self.guide is not None:
                    # the guide is a numpy law: evaluated here, outside any CUDA graph
                    obs = batch.select(*self.loss.actor_network.in_keys).clone()
                    with torch.no_grad():
                        batch.set(GUIDE_ACTION_KEY, self.guide(obs)["action"])
                actor = self._actor_step(batch)
                out.update({k: float(v) for k, v in actor.items()})
                out["actor_updated"] = 1.0
            self.target_updater.step()
        return out

    def update_from(self, replay: Any) -> dict[str, float]:
        """The learner's step as the training loop runs it: `update` on a batch sampled
        from `replay`, then the batch's new priorities written back (prioritised buffers;
        a uniform buffer has nothing to write)."""
        batch = replay.sample()
        out = self.update(batch)
        if hasattr(replay, "update_tensordict_priority"):
            replay.update_tensordict_priority(batch)
        return out

    def set_anchor_scale(self, scale: float) -> None:
        """Weigh the TD3+BC anchor by `scale` >= 0 from the next actor step on (the
        training loop sets `guide_anchor_scale(cfg, epsilon)` wherever it sets epsilon)."""
        if not scale >= 0:
            raise ValueError(f"the anchor scale must be >= 0, got {scale}")
        self.anchor_scale.fill_(float(scale))

    def _guide_bc_loss(
        self, batch: TensorDictBase, loss_q: torch.Tensor, meta: dict
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """TD3+BC: lambda * (-Q) + c * sum_i w_i (pi_i(s) - guide_i(s))^2, with
        lambda = alpha / mean|Q(s, pi(s))|, w_vz = `guide_bc_descent_weight`, others 1,
        c the anchor scale (`set_anchor_scale`, 1 unless scheduled); guide(s) is the
        batch's `guide_action` (written by `update`). Returns the loss and the weighted
        anchor term c * sum_i w_i (...)^2."""
        q, pi = meta["state_action_value_actor"], meta["action"]
        lam = self.bc_alpha / q.abs().mean().clamp_min(1e-6)
        target = batch.get(GUIDE_ACTION_KEY)
        bc = self.anchor_scale * (self.bc_weights * (pi - target) ** 2).sum(-1).mean()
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
