"""`make_env(phase, recipe=None, **overrides)`: the one way to build a pegrl TorchRL env.

    env = make_env("insert")                                   # default recipe, its seed
    env = make_env("search", "recipes/x.yaml", seed=3)
    env = make_env("insert", **{"env.deadband": 0.001})        # recipe overrides ...
    env = make_env("insert", env__force_noise__gaussian_std=0.5)  # ... "." or "__" paths
    env = make_batched_env("insert", num_workers=2)            # ParallelEnv (or SerialEnv)

The env is a `PegrlEnv` (a `TransformedEnv`) over a `ComposerEnv`, with the recipe's
transform chain (`pegrl.envs.chain.build_transforms`, documented there). Seeding:
`set_seed(s)` re-seeds the composer env's random state with `s` and every noise transform
with its own stream derived from `s`; a batched env seeds worker i with TorchRL's i-th
derived seed, so workers differ and a given seed reproduces the whole batch.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

from tensordict import TensorDictBase
from torchrl.envs import EnvBase, ParallelEnv, SerialEnv, TransformedEnv
from torchrl.envs.transforms import Compose, Transform

from pegrl.config import RecipeConfig, RecipeLike, check_phase, resolve_recipe, with_overrides
from pegrl.config.parts import get_part
from pegrl.core.seeding import noise_stream_seed
from pegrl.envs.chain import build_transforms
from pegrl.envs.channels import SeededTransform
from pegrl.envs.composer_env import ComposerEnv
from pegrl.errors import PegrlError
from pegrl.sim.tasks import make_composer_env


class PegrlEnv(TransformedEnv):
    """A `TransformedEnv` whose `set_seed` also seeds its noise transforms.

    (TorchRL's `TransformedEnv.set_seed` only seeds the base env, so transforms with
    their own generator would repeat the same noise across seeds.)
    """

    def set_seed(self, seed: int | None = None, static_seed: bool = False) -> int | None:
        out = self.base_env.set_seed(seed, static_seed=static_seed)
        if seed is not None:
            for i, t in enumerate(self.noise_transforms()):
                t.seed(noise_stream_seed(seed, i))
        return out

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        # TorchRL's TransformedEnv._step first clones the input for the inverse
        # transforms; when the chain has none (no action noise), the input is not
        # modified and that copy (tens of microseconds a step) can be skipped. Partial
        # steps and preset "next" entries keep TorchRL's general path.
        keys = tensordict.keys()  # (a TensorDict has no `in`)
        if self._has_inverse() or "_step" in keys or "next" in keys:  # noqa: SIM118
            return super()._step(tensordict)
        next_tensordict = self.base_env._step(tensordict)
        self.base_env._complete_done(self.base_env.full_done_spec, next_tensordict)
        return self.transform._step(tensordict, next_tensordict)

    def _has_inverse(self) -> bool:
        cached = self.__dict__.get("_pegrl_has_inverse")
        if cached is None:
            cached = any(t.in_keys_inv for t in self._chain())
            self.__dict__["_pegrl_has_inverse"] = cached
        return cached

    def _chain(self) -> list[Transform]:
        chain = self.transform
        return list(chain.transforms) if isinstance(chain, Compose) else [chain]

    def append_transform(self, transform: Transform) -> PegrlEnv:
        self.__dict__.pop("_pegrl_has_inverse", None)
        return super().append_transform(transform)

    def insert_transform(self, index: int, transform: Transform) -> PegrlEnv:
        self.__dict__.pop("_pegrl_has_inverse", None)
        return super().insert_transform(index, transform)

    def noise_transforms(self) -> list[Transform]:
        """The seeded transforms of the chain, in order."""
        return [t for t in self._chain() if isinstance(t, SeededTransform)]


def make_base_env(cfg: RecipeConfig, phase: str, seed: int) -> ComposerEnv:
    """The raw TorchRL env (no transforms) over `pegrl.sim.tasks.make_composer_env`."""
    check_phase(phase)
    return ComposerEnv(make_composer_env(cfg, phase, seed), phase)


def make_env(
    phase: str,
    recipe: RecipeLike = None,
    *,
    seed: int | None = None,
    part: str | None = None,
    **overrides: Any,
) -> PegrlEnv:
    """A TorchRL env for `phase` ("search" or "insert") built from `recipe`.

    Args:
        phase: method §2 phase.
        recipe: a `RecipeConfig`, a recipe YAML path, or None for the defaults.
        seed: env seed (default: the recipe's `seed`); applied with `set_seed`.
        part: a part of the family (`pegrl parts`): its `sim.geometry` values, under the
            overrides.
        **overrides: recipe overrides, dotted (`**{"env.deadband": 0.001}`) or with `__`
            (`env__deadband=0.001`).

    Raises:
        PegrlError: unknown phase or part, unknown transform name, bad recipe value.
    """
    check_phase(phase)
    if part is not None:
        overrides = {**get_part(part).override_values(), **overrides}
    cfg = with_overrides(resolve_recipe(recipe), overrides)
    seed = cfg.seed if seed is None else int(seed)
    transforms = build_transforms(cfg, phase)  # validates names and values first
    env = PegrlEnv(make_base_env(cfg, phase, seed), Compose(*transforms))
    env.recipe = cfg  # type: ignore[attr-defined]
    env.set_seed(seed)
    return env


def make_batched_env(
    phase: str,
    num_workers: int = 2,
    recipe: RecipeLike = None,
    *,
    parallel: bool = True,
    seed: int | None = None,
    mp_start_method: str = "fork",
    **overrides: Any,
) -> EnvBase:
    """`num_workers` copies of `make_env(phase, ...)` in a `ParallelEnv` (processes) or a
    `SerialEnv`; seeded with `seed` (default: the recipe's), worker i with TorchRL's
    i-th seed derived from it.

    `mp_start_method`: "fork" starts workers in well under a second; use "spawn" (TorchRL's
    own default, each worker re-imports torch and MuJoCo) when the calling process runs
    other threads at the time of the first reset.
    """
    check_phase(phase)
    if num_workers < 1:
        raise PegrlError(f"num_workers must be >= 1, got {num_workers}")
    cfg = with_overrides(resolve_recipe(recipe), overrides)
    seed = cfg.seed if seed is None else int(seed)
    build_transforms(cfg, phase)  # fail here, not in a worker
    fn = functools.partial(make_env, phase, dataclasses.replace(cfg), seed=seed)
    cls = ParallelEnv if parallel else SerialEnv
    kwargs: dict[str, Any] = {"mp_start_method": mp_start_method} if parallel else {}
    env = cls(num_workers, fn, **kwargs)
    env.set_seed(seed)
    return env
