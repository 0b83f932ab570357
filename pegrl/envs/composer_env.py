"""`ComposerEnv`: a TorchRL `EnvBase` over a dm_control composer environment.

TorchRL's `DMControlWrapper` refuses `composer.Environment` (it expects
`dm_control.rl.control.Environment` and seeds through `env.task._random`, method §8), so
this small wrapper does the job. Seeding goes through the composer env's `random_state`
(one `np.random.RandomState` shared by the task, re-seeded in place).

Tensordict keys (docs/architecture.md), all with batch size `()`:

- `observation` float32 (6,): the method §2 vector, SI units;
  search `[px, py, pz, Fx, Fy, Fz]`, insert `[pz, Fx, Fy, Fz, Tx, Ty]`.
- `position`, `orientation` float32 (3,): true tool pose, tip centre (m), roll/pitch/yaw (rad).
- `force`, `torque` float32 (3,): raw F/T on the peg in the task frame (N, N m).
- `friction` float32 (1,): the episode's sliding friction of the peg-hole contact, as
  compiled (randomised or not): a scene fact no sensor gives, read only by a privileged
  teacher (`insert.guide.low_friction_below`).
- `action` float32 (3,) search `[vx, vy, vz]` / (5,) insert `[vx, vy, vz, wx, wy]`, in [-1, 1].
- `reward` float32 (1,): method §4 step reward.
- `done`, `terminated`, `truncated` bool (1,): terminated on success or abort, truncated at
  the step limit.
- `success` bool (1,): method §2 success test of this step.
- `abort_reason` int64 (1,): an `ABORT_REASONS` code (0 = none).
- `("reward_terms", name)` float32 (1,): each method §4 term of this step's reward (0 at reset).
- `("randomized", name)` float32 (1,), or (3,) for `force_bias` / `torque_bias` (tool frame):
  the episode's value of each randomised quantity (`sim.randomize`, `pegrl.sim.randomize`),
  the same at reset and at every step of the episode; absent when nothing is randomised.

Bootstrapping: a truncated step keeps `terminated = False`, so a value target that masks
with `terminated` bootstraps through the step limit but not through success or abort
(method §4).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from pegrl.errors import PegrlError
from pegrl.sim.phases import FRICTION_KEY, AbortReason, get_phase

_NO_BATCH = torch.Size([])

# The raw (true) state entries, beside the phase's observation vector, in packing order.
STATE_OBSERVATIONS: tuple[tuple[str, int], ...] = (
    ("position", 3),
    ("orientation", 3),
    ("force", 3),
    ("torque", 3),
    (FRICTION_KEY, 1),
)

ABORT_REASONS: dict[int, str] = {int(r): f"{r.name}: {r.description}" for r in AbortReason}
"""The `abort_reason` codes and what each means (`pegrl.sim.phases.AbortReason`)."""


def _observable_index(obs_spec: dict[str, Any], name: str) -> str:
    """The composer observation key of observable `name` (bare, or `<prefix>/name`)."""
    if name in obs_spec:
        return name
    matches = [k for k in obs_spec if k.split("/")[-1] == name]
    if len(matches) != 1:
        raise PegrlError(
            f"composer env has {'no' if not matches else 'several'} observable {name!r} "
            f"(has {', '.join(sorted(obs_spec))})"
        )
    return matches[0]


class ComposerEnv(EnvBase):
    """TorchRL env over a `composer.Environment` built by `pegrl.sim.tasks`.

    Args:
        env: the composer environment (its task exposes `success`, `abort_reason`,
            `reward_terms`, `steps`).
        phase: "search" or "insert" (sets the action size, method §2).
        reward_terms: names of the reward terms (default: the phase's).
    """

    batch_locked = True

    def __init__(
        self,
        env: Any,
        phase: str,
        reward_terms: Sequence[str] | None = None,
        device: torch.device | str = "cpu",
    ) -> None:
        # the phase as the task's recipe plays it (insert.yaw_control: wz and Tz)
        spec = get_phase(phase, getattr(getattr(env, "task", None), "cfg", None))
        super().__init__(device=device, batch_size=torch.Size([]))
        self._env = env
        self.phase = phase
        self.action_dim = spec.action_dim
        self._float_entries = (("observation", spec.obs_dim), *STATE_OBSERVATIONS)
        dm_obs_spec = env.observation_spec()
        self._obs_keys = [_observable_index(dm_obs_spec, k) for k, _ in self._float_entries]
        self._ravel = False
        for (_, size), dm_key in zip(self._float_entries, self._obs_keys, strict=True):
            shape = tuple(dm_obs_spec[dm_key].shape)
            if int(np.prod(shape)) != size:
                raise PegrlError(f"observable {dm_key!r} has shape {shape}, expected {size} values")
            self._ravel |= shape != (size,)
        dm_act = env.action_spec()
        if tuple(dm_act.shape) != (self.action_dim,):
            raise PegrlError(
                f"{phase} composer env takes actions of shape {dm_act.shape}, "
                f"expected ({self.action_dim},)"
            )
        self.reward_term_names = tuple(
            spec.reward_term_names if reward_terms is None else reward_terms
        )
        self._float_keys = [k for k, _ in self._float_entries]
        task = env.task
        self.randomized_names = tuple(getattr(task, "randomized_names", ()))
        randomized_sizes = list(getattr(task, "randomized_sizes", ()))
        n_terms = len(self.reward_term_names)
        # observation entries, the randomised values (if any), reward and its terms
        self._sizes = [n for _, n in self._float_entries] + randomized_sizes + [1] * (1 + n_terms)
        self._randomized_sizes = randomized_sizes
        self._zero_tail = np.zeros(1 + n_terms)
        self._episode_over = False
        """The last step ended the episode: the next call must be a reset."""
        self._make_specs(dm_act)

    # ----------------------------------------------------------------------------------
    @property
    def composer_env(self) -> Any:
        """The wrapped `composer.Environment`."""
        return self._env

    @property
    def task(self) -> Any:
        return self._env.task

    def _make_specs(self, dm_act: Any) -> None:
        f32 = torch.float32
        flag = Categorical(n=2, shape=(1,), dtype=torch.bool, device=self.device)
        obs = {
            key: Unbounded(shape=(n,), dtype=f32, device=self.device)
            for key, n in self._float_entries
        }
        obs["success"] = flag.clone()
        obs["abort_reason"] = Categorical(
            n=len(ABORT_REASONS), shape=(1,), dtype=torch.int64, device=self.device
        )
        obs["reward_terms"] = Composite(
            {
                name: Unbounded(shape=(1,), dtype=f32, device=self.device)
                for name in self.reward_term_names
            },
            device=self.device,
        )
        if self.randomized_names:
            obs["randomized"] = Composite(
                {
                    name: Unbounded(shape=(n,), dtype=f32, device=self.device)
                    for name, n in zip(self.randomized_names, self._randomized_sizes, strict=True)
                },
                device=self.device,
            )
        self.observation_spec = Composite(obs, device=self.device)
        low = np.broadcast_to(np.asarray(dm_act.minimum, dtype=np.float32), (self.action_dim,))
        high = np.broadcast_to(np.asarray(dm_act.maximum, dtype=np.float32), (self.action_dim,))
        self.action_spec = Bounded(
            low=torch.tensor(low),
            high=torch.tensor(high),
            shape=(self.action_dim,),
            dtype=f32,
            device=self.device,
        )
        self.reward_spec = Unbounded(shape=(1,), dtype=f32, device=self.device)
        self.done_spec = Composite(
            done=flag.clone(), terminated=flag.clone(), truncated=flag.clone(), device=self.device
        )

    # ----------------------------------------------------------------------------------
    def _pack(self, timestep: Any, first: bool) -> TensorDictBase:
        """One tensordict from a dm_env TimeStep and the task status (hot path: one
        float32 buffer and one bool buffer, split into views)."""
        obs = timestep.observation
        parts = [obs[k] for k in self._obs_keys]
        if self._ravel:
            parts = [np.ravel(p)[-n:] for p, (_, n) in zip(parts, self._float_entries, strict=True)]
        n_random = len(self.randomized_names)
        if n_random:
            parts.append(self._env.task.randomized_vector)
        if first:
            parts.append(self._zero_tail)
            flags = np.zeros(4, dtype=bool)  # fresh: reset outputs must not share memory
            abort = 0
        else:
            task = self._env.task
            terms = task.reward_terms
            parts.append(
                np.array([timestep.reward, *(terms.get(k, 0.0) for k in self.reward_term_names)])
            )
            success = bool(task.success)
            abort = int(task.abort_reason)
            last = timestep.last()
            # terminated: success or abort (discount 0); truncated: step limit (discount 1).
            terminated = last and (success or abort != 0 or timestep.discount == 0.0)
            flags = np.array([last, terminated, last and not terminated, success], dtype=bool)
        floats = torch.from_numpy(np.concatenate(parts, dtype=np.float32)).split(self._sizes)
        done, terminated_, truncated, success_ = torch.from_numpy(flags).split(1)
        n_obs = len(self._float_entries)
        out: dict[str, Any] = dict(zip(self._float_keys, floats[:n_obs], strict=True))
        if n_random:
            out["randomized"] = TensorDict._new_unsafe(
                dict(zip(self.randomized_names, floats[n_obs : n_obs + n_random], strict=True)),
                batch_size=_NO_BATCH,
                device=self.device,
            )
        n_obs += n_random
        if not first:
            out["reward"] = floats[n_obs]
        out["reward_terms"] = TensorDict._new_unsafe(
            dict(zip(self.reward_term_names, floats[n_obs + 1 :], strict=True)),
            batch_size=_NO_BATCH,
            device=self.device,
        )
        out["done"] = done
        out["terminated"] = terminated_
        out["truncated"] = truncated
        out["success"] = success_
        out["abort_reason"] = torch.from_numpy(np.array([abort], dtype=np.int64))
        # device set: else TorchRL moves the whole tensordict to the env device each step
        return TensorDict._new_unsafe(out, batch_size=_NO_BATCH, device=self.device)

    def _step_proc_data(self, next_tensordict_out: TensorDictBase) -> TensorDictBase:
        # `_pack` writes the reward as (1,) and every done key: TorchRL's generic reshape
        # and completion pass is only needed for its optional type checks.
        if self.run_type_checks:
            return super()._step_proc_data(next_tensordict_out)
        return next_tensordict_out

    @classmethod
    def _complete_done(cls, done_spec: Composite, data: TensorDictBase) -> TensorDictBase:
        # `_pack` always writes done, terminated and truncated with shape (1,): nothing to
        # complete (TorchRL's generic version costs tens of microseconds per step).
        return data

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        self._episode_over = False
        return self._pack(self._env.reset(), first=True)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self._episode_over:
            # dm_control would silently start a new episode (a FIRST timestep without a
            # reward); TorchRL's step_and_maybe_reset / rollout reset on done instead.
            raise PegrlError("step after the episode ended (done): reset the env first")
        action = tensordict.get("action").detach().cpu().numpy().astype(np.float64)
        timestep = self._env.step(action)
        self._episode_over = timestep.last()
        return self._pack(timestep, first=False)

    def _set_seed(self, seed: int | None) -> None:
        # Composer draws every episode's start from env.random_state (a RandomState the
        # task shares): re-seed it in place, so the same seed gives the same episodes.
        if seed is not None:
            self._env.random_state.seed(int(seed) % (2**32))

    def close(self, *, raise_if_closed: bool = True) -> None:
        env = self.__dict__.get("_env")
        if env is not None and getattr(env, "_physics", None) is not None:
            env.close()
        super().close(raise_if_closed=raise_if_closed)

    def __repr__(self) -> str:
        return f"ComposerEnv(phase={self.phase!r}, action_dim={self.action_dim})"
