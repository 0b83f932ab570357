"""The privileged scene state an asymmetric critic reads (`train.network.critic_privileged`,
method §6): what the simulator knows and no sensor of the cell gives.

    PrivilegedState(clearance=cfg.sim.geometry.radial_clearance)   # a TorchRL transform

writes `privileged` = PRIVILEGED_CHANNELS, each divided by its scale so that the training
box spans about [-1, 1]:

| channel      | what                                            | scale        |
|--------------|-------------------------------------------------|--------------|
| px, py, pz   | the tip's true position in the task frame       | 2 mm         |
| roll, pitch  | the peg's true tilt                             | 4 deg        |
| Fx, Fy, Fz   | the true contact force at the tip (no bias, no  | 50 N         |
|              | noise, no tare): the contact state              |              |
| friction     | the episode's contact friction                  | 0.5          |
| clearance    | the episode's radial clearance                  | 0.1 mm       |

Only the critics read it (their input is cat(observation, privileged)); the actor, the
exported controller and the guide never do, so a policy trained with it still acts on
pz and the wrist's force and torque alone (tests/test_privileged.py).
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase
from torchrl.data import TensorSpec, Unbounded
from torchrl.envs.transforms import Transform

PRIVILEGED_KEY = "privileged"
"""Where the privileged vector is, beside `observation`."""
PRIVILEGED_CHANNELS = (
    "px", "py", "pz", "roll", "pitch", "Fx", "Fy", "Fz", "friction", "clearance",
)  # fmt: skip
PRIVILEGED_DIM = len(PRIVILEGED_CHANNELS)
PRIVILEGED_SCALE = (2e-3,) * 3 + (math.radians(4.0),) * 2 + (50.0,) * 3 + (0.5, 1e-4)
"""The physical value of 1 on each channel."""


class PrivilegedState(Transform):
    """Writes `PRIVILEGED_KEY` from the raw env's true entries: `position`,
    `orientation` (roll, pitch), `force`, `friction` and the episode's drawn clearance
    (`randomized/clearance`), or `clearance` when the recipe does not randomise it."""

    def __init__(self, clearance: float) -> None:
        super().__init__(in_keys=[], out_keys=[PRIVILEGED_KEY])
        self.clearance = float(clearance)
        self.register_buffer(
            "_inv_scale", 1.0 / torch.tensor(PRIVILEGED_SCALE, dtype=torch.float32)
        )

    def _vector(self, td: TensorDictBase) -> torch.Tensor:
        position = td.get("position")
        clearance = td.get(("randomized", "clearance"), None)
        if clearance is None:
            clearance = torch.full_like(position[..., :1], self.clearance)
        parts = [
            position,
            td.get("orientation")[..., :2],
            td.get("force"),
            td.get("friction"),
            clearance,
        ]
        return torch.cat([p.to(torch.float32) for p in parts], -1) * self._inv_scale

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        next_tensordict.set(PRIVILEGED_KEY, self._vector(next_tensordict))
        return next_tensordict

    def _reset(
        self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
    ) -> TensorDictBase:
        return self._call(tensordict_reset)

    def transform_observation_spec(self, observation_spec: TensorSpec) -> TensorSpec:
        shape = (*observation_spec.shape, PRIVILEGED_DIM)
        observation_spec[PRIVILEGED_KEY] = Unbounded(
            shape=shape, dtype=torch.float32, device=observation_spec.device
        )
        return observation_spec

    def __repr__(self) -> str:
        return f"PrivilegedState(clearance={self.clearance})"
