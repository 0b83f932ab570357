"""Guided exploration (method §6): at each step, with probability epsilon the guide's action,
otherwise the actor's action plus Gaussian exploration noise. Which one acted is written
to `guided`, so that the data records it."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

__all__ = ["GuidedExplorationPolicy"]


class GuidedExplorationPolicy(TensorDictModuleBase):
    """The collector's policy (method §6, guided exploration).

    Per environment row (any leading batch dims, including none):
    `guided ~ Bernoulli(epsilon)`; `action = guide(obs)` where guided, else
    `clip(actor(obs) + N(0, exploration_std^2), low, high)`.

    Args:
        actor: TensorDictModule `observation` -> `action` (the deterministic TD3 actor).
        guide: TensorDictModule `observation` -> `action` (`pegrl.envs.guide_policy.
            GuidePolicy`); may be None while epsilon is 0 (the no-guidance ablation).
        epsilon: initial guide probability (`EpsilonAnnealer.epsilon`); `set_epsilon`.
        exploration_std: std of the Gaussian noise on the actor's action (a recipe value,
            `train.collector.exploration_std`, checked by `pegrl.config.validate`).
        generator: the only source of randomness: the same generator state gives the
            same guided flags and noise. Every call draws one uniform per row and one
            normal per action entry, whatever epsilon is.
        low, high: the action bounds the noisy action is clipped to ([-1, 1]).

    Writes `action` (float32, [..., action_dim]) and `guided` (bool, [..., 1]), and a
    recurrent actor's other outputs (its next hidden state) whoever acted.
    Runs without gradients: what it writes is data, not part of a loss.
    """

    def __init__(
        self,
        actor: TensorDictModuleBase,
        guide: TensorDictModuleBase | None,
        epsilon: float,
        exploration_std: float,
        generator: torch.Generator,
        *,
        low: float = -1.0,
        high: float = 1.0,
        observation_key: str = "observation",
        action_key: str = "action",
        guided_key: str = "guided",
    ) -> None:
        super().__init__()
        self.actor = actor
        self.guide = guide
        self.generator = generator
        self.low, self.high = float(low), float(high)
        self.observation_key = observation_key
        self.action_key = action_key
        self.guided_key = guided_key
        # a recurrent actor also reads its hidden state and `is_init`, and writes its next
        # hidden state: those go with the step whoever acts (the GRU sees every step)
        # a privileged guide also reads scene entries (`GuidePolicy.in_keys`: `friction`)
        self.guide_keys = list(guide.in_keys) if guide is not None else [observation_key]
        self.in_keys = list(dict.fromkeys([observation_key, *actor.in_keys, *self.guide_keys]))
        self.actor_extra_out = [k for k in actor.out_keys if k != action_key]
        self.out_keys = [action_key, guided_key, *self.actor_extra_out]
        # A buffer, not a float: the collectors' weight sync (TorchRL's weight-update
        # schemes, `TensorDict.from_module`) carries it to every worker with the actor.
        self.register_buffer("epsilon", torch.zeros((), dtype=torch.float64))
        self.exploration_std = float(exploration_std)
        self.set_epsilon(epsilon)

    def set_epsilon(self, epsilon: float) -> None:
        """Change the guide probability (the annealer halves it at run time, Algorithm 3).

        Checked here, not only in the recipe: callers pass run-time values."""
        if not 0.0 <= epsilon <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], got {epsilon}")
        if epsilon > 0 and self.guide is None:
            raise ValueError("epsilon > 0 needs a guide module")
        self.epsilon.fill_(float(epsilon))

    @torch.no_grad()
    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        batch = tensordict.batch_size
        source = tensordict.select(*self.guide_keys, strict=False)
        acted = self.actor(tensordict.select(*self.actor.in_keys, strict=False))
        actor_action = acted.get(self.action_key)
        for key in self.actor_extra_out:
            tensordict.set(key, acted.get(key))
        dtype, device = actor_action.dtype, actor_action.device
        # Draw in a fixed order and amount, so that the stream depends on the seed only.
        u = torch.rand((*batch, 1), generator=self.generator, dtype=torch.float64)
        noise = torch.randn(actor_action.shape, generator=self.generator, dtype=dtype)
        guided = (u < self.epsilon).to(device)
        explore = (actor_action + self.exploration_std * noise.to(device)).clamp(
            self.low, self.high
        )
        if self.epsilon > 0 and bool(guided.any()):
            guide_action = self.guide(source.clone(False)).get(self.action_key)
            action = torch.where(guided, guide_action.to(dtype=dtype, device=device), explore)
        else:
            action = explore
        tensordict.set(self.action_key, action)
        tensordict.set(self.guided_key, guided)
        return tensordict
