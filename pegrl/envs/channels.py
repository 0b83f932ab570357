"""The observation vector's channels (method §2 order) and what every observation transform
is built on: channel lookup by name, per-channel values, and a transform's own seeded
generator.

| phase  | observation channels                |
|--------|-------------------------------------|
| search | px, py, pz, Fx, Fy, Fz              |
| insert | pz, Fx, Fy, Fz, Tx, Ty              |

(insert: then Tz with `insert.yaw_control`, then the part channels with
`insert.observe_part`, scene constants in no `NOISE_GROUP_OF` group: no noise, no tare.)
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, Composite, TensorSpec, Unbounded
from torchrl.envs.transforms import Transform

from pegrl.errors import PegrlError
from pegrl.sim.phases import PHASE_SPECS

OBSERVATION_KEY = "observation"

ACTION_KEY = "action"

TARE_KEY = "observation_tare"
"""Where `SensorTare` keeps the episode's tare (the reset F/T reading, raw units)."""

# The observation vector of each phase, channel by channel (pegrl.sim.phases).
OBSERVATION_CHANNELS: dict[str, tuple[str, ...]] = {
    name: spec.observation_names for name, spec in PHASE_SPECS.items()
}

POSITION_CHANNELS = ("px", "py", "pz")

FORCE_CHANNELS = ("Fx", "Fy", "Fz")

TORQUE_CHANNELS = ("Tx", "Ty", "Tz")

FT_CHANNELS = FORCE_CHANNELS + TORQUE_CHANNELS

NOISE_GROUP_OF: dict[str, str] = {
    **dict.fromkeys(POSITION_CHANNELS, "position_noise"),
    **dict.fromkeys(FORCE_CHANNELS, "force_noise"),
    **dict.fromkeys(TORQUE_CHANNELS, "torque_noise"),
}
"""Observation channel -> the `env` noise group (`NoiseConfig`) of its sensor noise: each
group in its channel's unit (m, N, N m)."""


def channel_layout(layout: str | Sequence[str]) -> tuple[str, ...]:
    if isinstance(layout, str):
        if layout not in OBSERVATION_CHANNELS:
            raise PegrlError(
                f"unknown observation layout {layout!r}: expected a phase "
                f"({', '.join(OBSERVATION_CHANNELS)}) or a sequence of channel names"
            )
        return OBSERVATION_CHANNELS[layout]
    return tuple(layout)


def channel_indices(channels: Sequence[str], layout: tuple[str, ...]) -> list[int]:
    out = []
    for name in channels:
        if name not in layout:
            raise PegrlError(
                f"unknown observation channel {name!r}: this observation has {', '.join(layout)}"
            )
        out.append(layout.index(name))
    if len(set(out)) != len(out):
        raise PegrlError(f"observation channels repeated in {list(channels)}")
    return out


def per_channel(value: float | Sequence[float], n: int, what: str) -> torch.Tensor:
    """A float32 tensor of `n` values from a scalar or a length-`n` sequence."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise PegrlError(f"{what} needs 1 or {n} values, got {list(np.atleast_1d(arr))}")
    if not np.all(np.isfinite(arr)):
        raise PegrlError(f"{what} must be finite, got {arr.tolist()}")
    return torch.as_tensor(arr, dtype=torch.float32)


def check_nonnegative(t: torch.Tensor, what: str) -> None:
    if bool((t < 0).any()):
        raise PegrlError(f"{what} must be >= 0, got {t.tolist()}")


class ObservationChannels(Transform):
    """Base of the transforms that change some channels of the observation vector.

    Parameters are held as full-length per-channel vectors (identity values on the
    channels not selected), so each step is a few whole-vector tensor ops (no indexing;
    this runs at every env step). Subclasses implement `_apply_full(obs)` and, for
    Bounded specs, `_transform_bounds(low, high)`. Reset observations go through the
    same code (`_reset` calls `_call`; TorchRL's default `_reset` would leave them raw,
    method §8).
    """

    def __init__(
        self,
        channels: Sequence[str],
        layout: str | Sequence[str],
        in_key: str = OBSERVATION_KEY,
    ) -> None:
        super().__init__(in_keys=[in_key], out_keys=[in_key])
        self.layout = channel_layout(layout)
        self.channels = tuple(channels)
        self.indices = channel_indices(self.channels, self.layout)

    def _full(self, values: torch.Tensor, fill: float) -> torch.Tensor:
        """A layout-length vector: `values` on the selected channels, `fill` elsewhere."""
        out = torch.full((len(self.layout),), float(fill), dtype=torch.float32)
        out[self.indices] = values
        return out

    # the transform itself ------------------------------------------------------------
    def _apply_full(self, obs: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def _apply_transform(self, obs: torch.Tensor) -> torch.Tensor:
        if obs.shape[-1] != len(self.layout):
            raise PegrlError(
                f"{type(self).__name__}: observation has {obs.shape[-1]} channels, "
                f"the layout {self.layout} has {len(self.layout)}"
            )
        return self._apply_full(obs)

    def _reset(
        self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
    ) -> TensorDictBase:
        return self._call(tensordict_reset)

    # specs -------------------------------------------------------------------------
    def _transform_bounds(
        self, low: torch.Tensor, high: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor] | None:
        """New (low, high) of the whole vector, or None for an unbounded result."""
        return low, high

    def _transform_leaf_spec(self, spec: TensorSpec) -> TensorSpec:
        if not isinstance(spec, Bounded):
            return spec
        new = self._transform_bounds(spec.space.low.clone(), spec.space.high.clone())
        if new is None:
            return Unbounded(shape=spec.shape, dtype=spec.dtype, device=spec.device)
        return Bounded(
            low=new[0].to(spec.dtype),
            high=new[1].to(spec.dtype),
            shape=spec.shape,
            dtype=spec.dtype,
            device=spec.device,
        )

    def transform_observation_spec(self, observation_spec: TensorSpec) -> TensorSpec:
        key = self.in_keys[0]
        if isinstance(observation_spec, Composite):
            if key in observation_spec.keys(True, True):
                observation_spec[key] = self._transform_leaf_spec(observation_spec[key].clone())
            return observation_spec
        return self._transform_leaf_spec(observation_spec)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(channels={list(self.channels)}, key={self.in_keys[0]!r})"


class SeededTransform:
    """A private torch.Generator, seeded by `seed()` (from the env seed, see factory.py)."""

    def _init_generator(self, seed: int | None) -> None:
        self.__dict__["_generator"] = torch.Generator()
        self.seed(0 if seed is None else seed)

    def seed(self, seed: int) -> None:
        """Restart the noise sequence from `seed`."""
        self.__dict__["_seed"] = int(seed)
        self._generator.manual_seed(int(seed) & 0xFFFFFFFFFFFFFFFF)

    def _set_noise(self, std: torch.Tensor, half_width: torch.Tensor, bias: torch.Tensor) -> None:
        self.__dict__["_noise"] = (std, half_width, bias)
        self.__dict__["_noise_on"] = (
            bool((std > 0).any()),
            bool((half_width > 0).any()),
            bool((bias != 0).any()),
        )

    @property
    def is_identity(self) -> bool:
        """True when every noise value is zero (the transform changes nothing)."""
        return not any(self._noise_on)

    def _add_noise(self, x: torch.Tensor) -> torch.Tensor:
        """x + bias + std * N(0, 1) + half_width * U(-1, 1), per channel (last dim)."""
        std, half_width, bias = self._noise
        has_std, has_hw, has_bias = self._noise_on
        if has_std:
            x = x + std.to(x.dtype) * torch.randn(x.shape, generator=self._generator).to(x.dtype)
        if has_hw:
            u = torch.rand(x.shape, generator=self._generator).to(x.dtype)
            x = x + half_width.to(x.dtype) * (2.0 * u - 1.0)
        if has_bias:
            x = x + bias.to(x.dtype)
        return x
