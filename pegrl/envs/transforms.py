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

Noise transforms draw from their own `torch.Generator`; `PegrlEnv.set_seed` (factory.py)
seeds each one from the env seed, so a seeded env gives the same noise sequence.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, Composite, TensorSpec, Unbounded
from torchrl.envs.transforms import CatFrames, InitTracker, TensorDictPrimer, Transform

from pegrl.errors import PegrlError
from pegrl.sim.phases import PHASE_SPECS, get_phase

if TYPE_CHECKING:
    from pegrl.config import RecipeConfig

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

TRANSFORMS = ("deadband", "sensor_noise", "action_noise", "scale")
"""Names a recipe may list in `env.transforms`."""


# --------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------


def _layout(layout: str | Sequence[str]) -> tuple[str, ...]:
    if isinstance(layout, str):
        if layout not in OBSERVATION_CHANNELS:
            raise PegrlError(
                f"unknown observation layout {layout!r}: expected a phase "
                f"({', '.join(OBSERVATION_CHANNELS)}) or a sequence of channel names"
            )
        return OBSERVATION_CHANNELS[layout]
    return tuple(layout)


def _channel_indices(channels: Sequence[str], layout: tuple[str, ...]) -> list[int]:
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


def _per_channel(value: float | Sequence[float], n: int, what: str) -> torch.Tensor:
    """A float32 tensor of `n` values from a scalar or a length-`n` sequence."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise PegrlError(f"{what} needs 1 or {n} values, got {list(np.atleast_1d(arr))}")
    if not np.all(np.isfinite(arr)):
        raise PegrlError(f"{what} must be finite, got {arr.tolist()}")
    return torch.as_tensor(arr, dtype=torch.float32)


def _check_nonnegative(t: torch.Tensor, what: str) -> None:
    if bool((t < 0).any()):
        raise PegrlError(f"{what} must be >= 0, got {t.tolist()}")


class _ObservationChannels(Transform):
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
        self.layout = _layout(layout)
        self.channels = tuple(channels)
        self.indices = _channel_indices(self.channels, self.layout)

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


class _Seeded:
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


# --------------------------------------------------------------------------------------
# The transforms
# --------------------------------------------------------------------------------------


class Deadband(_ObservationChannels):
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


class SensorNoise(_ObservationChannels, _Seeded):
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
        std = _per_channel(gaussian_std, n, "sensor noise gaussian_std")
        hw = _per_channel(uniform_half_width, n, "sensor noise uniform_half_width")
        _check_nonnegative(std, "sensor noise gaussian_std")
        _check_nonnegative(hw, "sensor noise uniform_half_width")
        super().__init__(keys, layout, in_key)
        self.gaussian_std = std
        self.uniform_half_width = hw
        self.bias = _per_channel(bias, n, "sensor noise bias")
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


class ObservationScale(_ObservationChannels):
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
        names = _layout(layout)
        scale = _per_channel(scales, len(names), "observation scale")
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


class ActionNoise(Transform, _Seeded):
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
        std = _per_channel(self._raw["gaussian_std"], n, "action noise gaussian_std")
        hw = _per_channel(self._raw["uniform_half_width"], n, "action noise uniform_half_width")
        bias = _per_channel(self._raw["bias"], n, "action noise bias")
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
            lo = _per_channel(low, n, "action low")
            hi = _per_channel(high, n, "action high")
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
        self.layout = _layout(layout)
        if channels is None:
            channels = [c for c in self.layout if c in FT_CHANNELS]
        self.channels = tuple(channels)
        indices = _channel_indices(self.channels, self.layout)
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


# --------------------------------------------------------------------------------------
# Recipe -> transforms
# --------------------------------------------------------------------------------------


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
    spec = get_phase(phase)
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
            sensor = SensorNoise(layout, layout=layout, **_noise_values(layout, cfg))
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
    return cfg.env.history * get_phase(phase).obs_dim


def _insert_tare(chain: list[Transform], layout: tuple[str, ...]) -> None:
    """Put a `SensorTare` into `chain` after every sensor noise (so that it removes a
    constant bias) and before the observation scale (so that the tare is in raw units)."""
    after = max((i + 1 for i, t in enumerate(chain) if isinstance(t, SensorNoise)), default=0)
    scale = [i for i, t in enumerate(chain) if isinstance(t, ObservationScale)]
    chain.insert(max(after, scale[0]) if scale else len(chain), SensorTare(layout))
