"""Observation and action processing (method §3) as TorchRL transforms.

All observation transforms act on channels of the one observation vector
(`observation`, method §2 order, see `OBSERVATION_CHANNELS`); the raw per-channel keys
(`position`, `force`, ...) stay raw and true, for logs and figures. Channels are named:

| phase  | observation channels                |
|--------|-------------------------------------|
| search | px, py, pz, Fx, Fy, Fz              |
| insert | pz, Fx, Fy, Fz, Tx, Ty              |

Transforms
----------
- `Deadband(a)`: px, py -> 0 inside [-a, a], x - a above, x + a below (method §3, Fig. 1).
- `SensorNoise(keys, gaussian_std=, uniform_half_width=, bias=)`: additive noise per channel.
- `ActionNoise(gaussian_std=, uniform_half_width=, bias=)`: additive noise on the command
  that reaches the env (an inverse transform: the policy's `action` in the data stays the
  policy's), clipped to the action bounds.
- `ObservationScale(scales)`: fixed per-channel multiplication (not running statistics).
- `SensorTare(layout)`: subtracts the reset observation's F/T channels from every
  observation of the episode (the reset one becomes 0), as a cell zeroes its sensor.

Noise transforms draw from their own `torch.Generator`; `PegrlEnv.set_seed` (factory.py)
seeds each one from the env seed, so a seeded env gives the same noise sequence.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, TensorSpec, Unbounded
from torchrl.envs.transforms import Transform

from pegrl.envs.channels import (
    ACTION_KEY,
    FT_CHANNELS,
    OBSERVATION_KEY,
    TARE_KEY,
    ObservationChannels,
    SeededTransform,
    channel_indices,
    channel_layout,
    check_nonnegative,
    per_channel,
)
from pegrl.errors import PegrlError


class Deadband(ObservationChannels):
    """Position deadband (method §3, paper Fig. 1) on px, py:

    `p' = 0` for `|p| <= a`, `p - a` for `p > a`, `p + a` for `p < -a`.

    Args:
        a: half width, in the units of the channel (m for the raw env), >= 0.
        channels: the channels it acts on (default px, py).
        layout: a phase name or the channel names of the observation vector.
    """

    def __init__(
        self,
        a: float,
        channels: Sequence[str] = ("px", "py"),
        layout: str | Sequence[str] = "search",
        in_key: str = OBSERVATION_KEY,
    ) -> None:
        a = float(a)
        if not np.isfinite(a) or a < 0:
            raise PegrlError(f"deadband a must be >= 0, got {a}")
        super().__init__(channels, layout, in_key)
        self.a = a
        self._width = self._full(torch.full((len(self.indices),), a), 0.0)

    def _apply_full(self, obs: torch.Tensor) -> torch.Tensor:
        # x - clip(x, -a, a): 0 for |x| <= a (exactly +0, x - x), x - a above, x + a
        # below; a width of 0 leaves the other channels exactly as they are.
        w = self._width.to(obs.dtype)
        return obs - torch.clamp(obs, -w, w)

    def _transform_bounds(self, low, high):
        return self._apply_full(low), self._apply_full(high)  # monotone

    def __repr__(self) -> str:
        return f"Deadband(a={self.a}, channels={list(self.channels)})"


class SensorNoise(ObservationChannels, SeededTransform):
    """Additive sensor noise (method §3) on some observation channels:

    `x' = x + bias + gaussian_std * N(0, 1) + uniform_half_width * U(-1, 1)`, drawn
    independently per channel and per step (reset observations included).

    Args:
        keys: channel names (e.g. `("Fx", "Fy", "Fz")`) of the observation vector.
        gaussian_std, uniform_half_width, bias: a scalar or one value per channel, in the
            units of the channel (>= 0 for the first two).
        layout: a phase name or the channel names of the observation vector.
        seed: initial seed of the private generator (the env reseeds it in `set_seed`).
    """

    def __init__(
        self,
        keys: Sequence[str],
        gaussian_std: float | Sequence[float] = 0.0,
        uniform_half_width: float | Sequence[float] = 0.0,
        bias: float | Sequence[float] = 0.0,
        layout: str | Sequence[str] = "search",
        in_key: str = OBSERVATION_KEY,
        seed: int | None = None,
    ) -> None:
        n = len(keys)
        std = per_channel(gaussian_std, n, "sensor noise gaussian_std")
        hw = per_channel(uniform_half_width, n, "sensor noise uniform_half_width")
        check_nonnegative(std, "sensor noise gaussian_std")
        check_nonnegative(hw, "sensor noise uniform_half_width")
        super().__init__(keys, layout, in_key)
        self.gaussian_std = std
        self.uniform_half_width = hw
        self.bias = per_channel(bias, n, "sensor noise bias")
        self._set_noise(self._full(std, 0.0), self._full(hw, 0.0), self._full(self.bias, 0.0))
        self._init_generator(seed)

    def _apply_full(self, obs: torch.Tensor) -> torch.Tensor:
        return self._add_noise(obs)

    def _transform_bounds(self, low, high):
        std, hw, bias = self._noise
        if bool((std > 0).any()):
            return None
        return low + bias - hw, high + bias + hw

    def __repr__(self) -> str:
        return (
            f"SensorNoise(keys={list(self.channels)}, gaussian_std={self.gaussian_std.tolist()}, "
            f"uniform_half_width={self.uniform_half_width.tolist()}, bias={self.bias.tolist()})"
        )


class ObservationScale(ObservationChannels):
    """Fixed per-channel scaling `x' = scale * x` (method §3) of the observation vector, so
    the networks see values of order 1. Not running statistics: the scales are recipe
    values (`search/insert.observation_scale`); `unscale` inverts it (the guide uses that).
    """

    def __init__(
        self,
        scales: Sequence[float],
        layout: str | Sequence[str] = "search",
        in_key: str = OBSERVATION_KEY,
    ) -> None:
        names = channel_layout(layout)
        scale = per_channel(scales, len(names), "observation scale")
        if bool((scale == 0).any()):
            raise PegrlError(f"observation scale must be non-zero, got {scale.tolist()}")
        super().__init__(names, names, in_key)
        self.scales = scale

    def _apply_full(self, obs: torch.Tensor) -> torch.Tensor:
        return obs * self.scales.to(obs.dtype)

    def unscale(self, x: torch.Tensor) -> torch.Tensor:
        """Back to raw units (the inverse of the forward transform)."""
        return x / self.scales.to(x.dtype)

    def _transform_bounds(self, low, high):
        a, b = low * self.scales, high * self.scales
        return torch.minimum(a, b), torch.maximum(a, b)

    def __repr__(self) -> str:
        return f"ObservationScale(scales={self.scales.tolist()})"


class ActionNoise(Transform, SeededTransform):
    """Control noise (method §3) on the command that reaches the env:

    `a_env = clip(a + bias + gaussian_std * N(0, 1) + uniform_half_width * U(-1, 1), low, high)`

    It is an inverse transform: the tensordict keeps the policy's action (what the
    learner trains on), the base env steps with the noisy one. Values are in normalised
    action units; the bounds come from the action spec (or `low`, `high`).
    """

    def __init__(
        self,
        gaussian_std: float | Sequence[float] = 0.0,
        uniform_half_width: float | Sequence[float] = 0.0,
        bias: float | Sequence[float] = 0.0,
        action_dim: int | None = None,
        low: float | Sequence[float] | None = None,
        high: float | Sequence[float] | None = None,
        in_key: str = ACTION_KEY,
        seed: int | None = None,
    ) -> None:
        super().__init__(in_keys=[], out_keys=[], in_keys_inv=[in_key], out_keys_inv=[in_key])
        self._raw = {"gaussian_std": gaussian_std, "uniform_half_width": uniform_half_width}
        for name, value in self._raw.items():
            if bool((np.asarray(value, dtype=np.float64) < 0).any()):
                raise PegrlError(f"action noise {name} must be >= 0, got {value}")
        self._raw["bias"] = bias
        self._bounds = (low, high)
        self._params: tuple[torch.Tensor, ...] | None = None
        if action_dim is not None:
            self._build(action_dim)
        self._init_generator(seed)

    def _build(self, n: int) -> tuple[torch.Tensor, ...]:
        std = per_channel(self._raw["gaussian_std"], n, "action noise gaussian_std")
        hw = per_channel(self._raw["uniform_half_width"], n, "action noise uniform_half_width")
        bias = per_channel(self._raw["bias"], n, "action noise bias")
        low, high = self._bounds
        if low is None or high is None:
            spec = None
            if self.parent is not None:
                spec = self.parent.full_action_spec[self.in_keys_inv[0]]
            if isinstance(spec, Bounded):
                lo, hi = spec.space.low.float(), spec.space.high.float()
            else:
                lo, hi = torch.full((n,), -1.0), torch.full((n,), 1.0)  # method §1: [-1, 1]
        else:
            lo = per_channel(low, n, "action low")
            hi = per_channel(high, n, "action high")
        self._params = (std, hw, bias, lo, hi)
        self._set_noise(std, hw, bias)
        return self._params

    @property
    def is_identity(self) -> bool:
        """True when every noise value is zero (the transform changes nothing)."""
        return not any(
            bool(np.any(np.asarray(v, dtype=np.float64) != 0)) for v in self._raw.values()
        )

    @property
    def gaussian_std(self) -> torch.Tensor:
        return self._params[0] if self._params else torch.as_tensor(self._raw["gaussian_std"])

    @property
    def uniform_half_width(self) -> torch.Tensor:
        return self._params[1] if self._params else torch.as_tensor(self._raw["uniform_half_width"])

    @property
    def bias(self) -> torch.Tensor:
        return self._params[2] if self._params else torch.as_tensor(self._raw["bias"])

    def _inv_apply_transform(self, action: torch.Tensor) -> torch.Tensor:
        params = self._params or self._build(action.shape[-1])
        lo, hi = params[3], params[4]
        return torch.clamp(self._add_noise(action), lo.to(action.dtype), hi.to(action.dtype))

    def transform_action_spec(self, action_spec: TensorSpec) -> TensorSpec:
        # The policy's action keeps its bounds: noise is clipped into them.
        return action_spec

    def __repr__(self) -> str:
        return (
            f"ActionNoise(gaussian_std={self._raw['gaussian_std']}, "
            f"uniform_half_width={self._raw['uniform_half_width']}, bias={self._raw['bias']})"
        )


class SensorTare(Transform):
    """Sensor tare: zero the F/T channels at reset, as a robot cell zeroes its wrist
    sensor in free space before each insertion (docs/method.md, "Beyond the paper").

    At reset the F/T channels of the observation are recorded under `tare_key` (a
    layout-length vector, 0 on the other channels) and subtracted, so the reset
    observation's forces and torques are exactly 0; every later observation of the
    episode is `raw - tare`, so a constant sensor bias (`sim.randomize.force_bias`, a
    noise bias) disappears. The recorded tare travels in the tensordict from step to step
    (like TorchRL's `StepCounter`), so batched envs and partial resets need no state in
    the transform. Place it after the sensor noise and before the observation scale
    (`build_transforms` does); `tare_key` stays in raw units.

    Args:
        layout: a phase name or the channel names of the observation vector.
        channels: the channels to tare (default: the layout's force/torque channels).
        in_key: the observation key.
        tare_key: where the episode's tare is kept.
    """

    def __init__(
        self,
        layout: str | Sequence[str] = "insert",
        channels: Sequence[str] | None = None,
        in_key: str = OBSERVATION_KEY,
        tare_key: str = TARE_KEY,
    ) -> None:
        super().__init__(in_keys=[in_key], out_keys=[in_key])
        self.layout = channel_layout(layout)
        if channels is None:
            channels = [c for c in self.layout if c in FT_CHANNELS]
        self.channels = tuple(channels)
        indices = channel_indices(self.channels, self.layout)
        mask = torch.zeros(len(self.layout), dtype=torch.bool)
        mask[indices] = True
        self._mask = mask
        self.tare_key = tare_key

    def _tared(self, obs: torch.Tensor, tare: torch.Tensor) -> torch.Tensor:
        if obs.shape[-1] != len(self.layout):
            raise PegrlError(
                f"SensorTare: observation has {obs.shape[-1]} channels, the layout "
                f"{self.layout} has {len(self.layout)}"
            )
        return obs - tare

    def _reset(
        self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
    ) -> TensorDictBase:
        # TorchRL merges a partial reset's rows into the batch by its reset mask, so the
        # rows that did not reset keep their own tare.
        obs = tensordict_reset.get(self.in_keys[0])
        tare = torch.where(self._mask, obs, torch.zeros((), dtype=obs.dtype))
        tensordict_reset.set(self.tare_key, tare)
        tensordict_reset.set(self.in_keys[0], self._tared(obs, tare))
        return tensordict_reset

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        tare = tensordict.get(self.tare_key)
        key = self.in_keys[0]
        next_tensordict.set(key, self._tared(next_tensordict.get(key), tare))
        next_tensordict.set(self.tare_key, tare)
        return next_tensordict

    def transform_observation_spec(self, observation_spec: TensorSpec) -> TensorSpec:
        spec = observation_spec[self.in_keys[0]]
        unbounded = Unbounded(shape=spec.shape, dtype=spec.dtype, device=spec.device)
        observation_spec[self.in_keys[0]] = unbounded  # a tared reading has no fixed bounds
        observation_spec[self.tare_key] = unbounded.clone()
        return observation_spec

    def __repr__(self) -> str:
        return f"SensorTare(channels={list(self.channels)}, tare_key={self.tare_key!r})"
