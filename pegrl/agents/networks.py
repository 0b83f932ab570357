"""The actor and critic networks of TD3 (method §6): a bounded-tanh MLP actor (or the GRU
memory's recurrent actor, `pegrl.agents.memory`) and twin MLP critics on (s, a).
"""

from __future__ import annotations

import copy

import torch
from tensordict.nn import TensorDictModule, TensorDictModuleBase
from torch import nn
from torchrl.data import Bounded, Composite, TensorSpec
from torchrl.modules import MLP

from pegrl.agents.layers import CatThen, ThenTanh
from pegrl.agents.memory import RecurrentActor, SequenceActor, SequenceCritic
from pegrl.agents.symmetry import HalfTurn, HalfTurnAveraged
from pegrl.config import RecipeConfig
from pegrl.sim.phases import get_phase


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
    turn = None
    if net_cfg.equivariant:  # the half-turn average (pegrl.agents.symmetry)
        phase = get_phase(cfg.phase, cfg)
        turn = HalfTurn(phase.observation_names, phase.action_names, obs_dim)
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
        sequence = SequenceActor(gru, net, cfg.train.replay.burn_in, turn)
        return RecurrentActor(sequence, net_cfg.memory_window)
    if turn is not None:
        net = HalfTurnAveraged(net, turn)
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


def reinitialised_copy(module: nn.Module) -> nn.Module:
    """A deep copy whose layers are re-drawn with PyTorch's default initialisation."""
    twin = copy.deepcopy(module)
    for sub in twin.modules():
        if hasattr(sub, "reset_parameters") and sub is not twin:
            sub.reset_parameters()
    return twin
