"""The chain of TorchRL transforms a recipe asks for (method §3), built in one place.

The recipe chooses the chain (`cfg.env.transforms`, names in `TRANSFORMS`, applied in list
order after the raw env); `build_transforms(cfg, phase)` is the one place that turns names
into transforms. With the default recipe the chain per phase is:

1. `action_noise`: `ActionNoise(env.action_noise)` on the 3 (search) or 5 (insert) axes.
2. `sensor_noise`: one `SensorNoise` on all six channels, each with its group's values
   (`NOISE_GROUP_OF`, raw units): px, py, pz `env.position_noise` (m), Fx, Fy, Fz
   `env.force_noise` (N), Tx, Ty `env.torque_noise` (N m).
3. `deadband`: search `Deadband(env.deadband)` on px, py; insert: left out (its
   observation has no px, py, method §2). After the noise, so that it removes small
   (vision) position errors, which is its purpose (method §3, paper Fig. 1).
4. `scale`: `ObservationScale(search.observation_scale / insert.observation_scale)`.

With `env.tare: true` (a switch, not a name in `env.transforms`) a `SensorTare` joins the
chain after the sensor noise and before the scale. With `env.history: N > 1` (a switch too)
TorchRL's `CatFrames(N, dim=-1)` ends the chain: the observation becomes the last N
processed observations, oldest first, the current one in the last `channels` entries
(`current_frame`); at reset every slot holds the reset observation (CatFrames' "same"
padding). With `train.network.memory: gru` the chain ends with what a recurrent actor
needs from the env (`memory_transforms`): an `InitTracker` and a
`TensorDictPrimer` of the actor's hidden state; the observation itself is unchanged.

A noise transform whose values are all zero changes nothing and is left out (each
transform costs tens of microseconds per step), so the default recipe, which has no
noise, runs search as Deadband -> ObservationScale and insert as ObservationScale.

"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import torch
from torchrl.data import Unbounded
from torchrl.envs.transforms import CatFrames, InitTracker, TensorDictPrimer, Transform

from pegrl.envs.channels import NOISE_GROUP_OF, OBSERVATION_KEY
from pegrl.envs.privileged import PrivilegedState
from pegrl.envs.transforms import ActionNoise, Deadband, ObservationScale, SensorNoise, SensorTare
from pegrl.errors import PegrlError
from pegrl.sim.phases import get_phase

if TYPE_CHECKING:
    from pegrl.config import RecipeConfig

TRANSFORMS = ("deadband", "sensor_noise", "action_noise", "scale")
"""Names a recipe may list in `env.transforms`."""


def _noise_values(layout: tuple[str, ...], cfg: RecipeConfig) -> dict[str, list[float]]:
    """Per-channel `SensorNoise` values of `layout`, each from its `NOISE_GROUP_OF` group."""
    out: dict[str, list[float]] = {"gaussian_std": [], "uniform_half_width": [], "bias": []}
    for name in layout:
        group = getattr(cfg.env, NOISE_GROUP_OF[name])
        for field in out:
            out[field].append(float(getattr(group, field)))
    return out


def observation_scale(cfg: RecipeConfig, phase: str) -> np.ndarray:
    """The phase's per-channel `observation_scale` (float64), whether or not it is used."""
    return np.asarray(cfg.phase_config(phase).observation_scale, dtype=np.float64)


def network_scale(cfg: RecipeConfig, phase: str) -> np.ndarray | None:
    """The per-channel scale between physical observations and what the networks see:
    the phase's `observation_scale` when the recipe's chain has `scale`, else None."""
    return observation_scale(cfg, phase) if "scale" in cfg.env.transforms else None


def build_transforms(cfg: RecipeConfig, phase: str) -> list[Transform]:
    """The recipe's transform chain for `phase` (see the table in this module's docstring).

    Raises `PegrlError` for an unknown name or a bad value (naming it).
    """
    spec = get_phase(phase, cfg)
    layout = spec.observation_names
    action_dim = spec.action_dim
    out: list[Transform] = []
    for name in cfg.env.transforms:
        if name not in TRANSFORMS:
            raise PegrlError(
                f"unknown transform {name!r} in env.transforms: "
                f"expected one of {', '.join(TRANSFORMS)}"
            )
        if name == "deadband":
            xy = [c for c in ("px", "py") if c in layout]
            if xy:  # insert observes no px, py (method §2): nothing to deadband
                out.append(Deadband(cfg.env.deadband, channels=xy, layout=layout))
        elif name == "sensor_noise":
            # the channels a sensor reads (a part channel, insert.observe_part, is a scene
            # constant: no noise); every channel of a plain layout
            sensed = tuple(c for c in layout if c in NOISE_GROUP_OF)
            sensor = SensorNoise(sensed, layout=layout, **_noise_values(sensed, cfg))
            if not sensor.is_identity:
                out.append(sensor)
        elif name == "action_noise":
            n = cfg.env.action_noise
            act = ActionNoise(
                gaussian_std=n.gaussian_std,
                uniform_half_width=n.uniform_half_width,
                bias=n.bias,
                action_dim=action_dim,
                low=-1.0,
                high=1.0,
            )
            if not act.is_identity:
                out.append(act)
        elif name == "scale":
            out.append(ObservationScale(cfg.phase_config(phase).observation_scale, layout=layout))
    if cfg.env.tare:
        _insert_tare(out, layout)
    if cfg.env.history > 1:
        # last, after the scale: every frame of the stack is what the memoryless policy sees
        out.append(CatFrames(cfg.env.history, dim=-1, in_keys=[OBSERVATION_KEY]))
    if cfg.train.network.critic_privileged:
        # the asymmetric critics' input beside the observation (pegrl.envs.privileged)
        out.append(PrivilegedState(cfg.sim.geometry.radial_clearance))
    if cfg.train.network.recurrent:
        # the recurrent actor's hidden state and episode-start flag (pegrl.agents.memory)
        net = cfg.train.network
        out.extend(memory_transforms(net.memory_hidden, net.memory_window, stacked_dim(cfg, phase)))
    return out


MEMORY_STATE_KEY = "memory_state"
"""A recurrent actor's GRU hidden state in the env's TensorDict, [..., 1, hidden]
(pegrl.agents.memory)."""

MEMORY_KEY = "memory"
"""The recurrent actor's GRU output at the current step, its head's second input."""

MEMORY_WINDOW_KEY = "memory_window"
"""With `train.network.memory_window: K`: the episode's last K observations in the env's
TensorDict, [..., K, obs + 1] (each row's last entry 1 once observed; pegrl.agents.memory)."""


def memory_transforms(hidden: int, window: int = 0, obs_dim: int = 0) -> list[Transform]:
    """What an env needs for a recurrent actor (`train.network.memory`,
    pegrl.agents.memory.RecurrentActor): an `InitTracker` (`is_init`: true on an episode's
    first step, where the GRU restarts from zero) and a `TensorDictPrimer` of what the actor
    carries, zeros at every reset: `MEMORY_STATE_KEY` ([1, hidden], as
    `GRUModule.make_tensordict_primer` makes it) or, with a `window` of K steps,
    `MEMORY_WINDOW_KEY` ([K, obs_dim + 1])."""
    if window:
        spec = {MEMORY_WINDOW_KEY: Unbounded(shape=(int(window), int(obs_dim) + 1))}
    else:
        spec = {MEMORY_STATE_KEY: Unbounded(shape=(1, int(hidden)))}
    return [InitTracker(), TensorDictPrimer(spec, expand_specs=True)]


def current_frame(observation: torch.Tensor, channels: int) -> torch.Tensor:
    """The current frame of an observation (stacked by `env.history` or not): its last
    `channels` entries (`CatFrames` puts the newest frame last)."""
    return observation[..., observation.shape[-1] - channels :]


def stacked_dim(cfg: RecipeConfig, phase: str) -> int:
    """The width of the observation the networks take: `env.history` frames of the phase's
    channels (method §2)."""
    return cfg.env.history * get_phase(phase, cfg).obs_dim


def _insert_tare(chain: list[Transform], layout: tuple[str, ...]) -> None:
    """Put a `SensorTare` into `chain` after every sensor noise (so that it removes a
    constant bias) and before the observation scale (so that the tare is in raw units)."""
    after = max((i + 1 for i, t in enumerate(chain) if isinstance(t, SensorNoise)), default=0)
    scale = [i for i, t in enumerate(chain) if isinstance(t, ObservationScale)]
    chain.insert(max(after, scale[0]) if scale else len(chain), SensorTare(layout))
