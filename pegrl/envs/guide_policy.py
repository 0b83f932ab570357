"""The guide controller (method §5) as a TorchRL policy module.

`GuidePolicy` reads the same observation key as the actor (`observation`, after the
recipe's transforms) and writes `action`, so evaluation, guided collection and actor
pretraining (method §6) all use one guide. It calls the pure laws of `pegrl.sim.guide`,
which work on physical-unit observations: when the recipe's chain scales the observation
(`scale` in `env.transforms`, method §3), the module divides by the phase's
`observation_scale` first. Deadband and sensor noise are not undone: the guide sees what
the agent sees. With an observation history (`env.history`) it acts on the current
frame only (the last `channels` entries, `pegrl.envs.chain.current_frame`), so its
action is the memoryless guide's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs.transforms import Compose

from pegrl.config import RecipeConfig, check_phase, resolve_recipe
from pegrl.envs.chain import current_frame, network_scale, observation_scale
from pegrl.envs.transforms import ObservationScale
from pegrl.errors import PegrlError
from pegrl.sim.phases import FRICTION_KEY, get_phase


class GuidePolicy(TensorDictModuleBase):
    """`observation` -> guide `action` in [-1, 1] (method §5, eqs. 5 and 10).

    Args:
        phase: "search" or "insert".
        recipe: the recipe the env was built from (gains, control speeds, observation
            scale and whether the chain scales); a `RecipeConfig`, a YAML path or None.
        scaled: override whether the observation arrives scaled (default: `"scale" in
            recipe.env.transforms`).
    """

    def __init__(
        self,
        phase: str,
        recipe: RecipeConfig | str | Path | None = None,
        *,
        scaled: bool | None = None,
        in_key: str = "observation",
        out_key: str = "action",
    ) -> None:

        super().__init__()
        self.phase = check_phase(phase)
        self.cfg = resolve_recipe(recipe)
        self.spec = get_phase(phase, self.cfg)
        self.privileged = FRICTION_KEY in self.spec.guide_scene_keys(self.cfg)
        """The teacher reads the scene's `friction` entry (`Phase.guide_scene_keys`)."""
        self.in_keys = [in_key, *self.spec.guide_scene_keys(self.cfg)]
        self.out_keys = [out_key]
        self.scaled = network_scale(self.cfg, phase) is not None if scaled is None else bool(scaled)
        self._inv_scale = (
            1.0 / observation_scale(self.cfg, phase) if self.scaled else np.ones(self.spec.obs_dim)
        )

    @classmethod
    def from_env(cls, env: object) -> GuidePolicy:
        """The guide of an env built by `pegrl.make_env`: its phase and recipe, and
        whether its chain really holds an `ObservationScale`."""
        chain = env.transform  # type: ignore[attr-defined]
        items = list(chain.transforms) if isinstance(chain, Compose) else [chain]
        scaled = any(isinstance(t, ObservationScale) for t in items)
        return cls(env.base_env.phase, env.recipe, scaled=scaled)  # type: ignore[attr-defined]

    def physical_observation(self, observation: torch.Tensor) -> np.ndarray:
        """The current frame of the observation in SI units (float64), un-scaled if the
        chain scales it."""
        frame = current_frame(observation, self.spec.obs_dim)
        return frame.detach().cpu().double().numpy() * self._inv_scale

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        obs = tensordict.get(self.in_keys[0])
        friction = None
        if self.privileged:
            friction = tensordict.get(FRICTION_KEY, None)
            if friction is None:
                raise PegrlError(
                    "insert.guide.low_friction_below: the privileged guide needs the scene's "
                    f"{FRICTION_KEY!r} entry beside the observation (an env of pegrl.make_env)"
                )
            friction = friction.detach().cpu().double().numpy()
        action = self.spec.guide_action(self.cfg, self.physical_observation(obs), friction)
        tensordict.set(
            self.out_keys[0], torch.as_tensor(action, dtype=torch.float32, device=obs.device)
        )
        return tensordict

    def __repr__(self) -> str:
        return f"GuidePolicy(phase={self.phase!r}, scaled={self.scaled})"
