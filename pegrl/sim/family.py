"""`PartFamilyEnvironment`: one composer environment per part, the part drawn per episode.

A part changes the compiled model (the peg's and the hole's geoms, `pegrl.sim.sections`),
and a composer environment compiles its MJCF once, so a recipe that names several parts
(`sim.parts`, docs/parts.md) is played by one `PegEnvironment` per part. They share one
`np.random.RandomState`: every reset first draws the part (uniformly), then the chosen
part's task draws its scene from the same stream, so one seed gives one sequence of parts
and scenes (the synchronous mode's reproducibility, docs/method.md §8).

The family looks like a composer environment to what wraps it (`ComposerEnv`, the
evaluation's episode records): `reset`, `step`, the specs, and `task` / `physics` of the
part now played. Every part has the same observation and action specs (the phase's), which
is checked when the family is built.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import dm_env
import numpy as np

from pegrl.config import with_overrides
from pegrl.config.parts import get_part
from pegrl.errors import PegrlError

if TYPE_CHECKING:
    from pegrl.config import RecipeConfig
    from pegrl.sim.curriculum import SceneCurriculum


class PartFamilyEnvironment:
    """Several composer environments over one random state; `reset` draws which one plays.

    Args:
        members: one environment per part, built with `random_state` as their own.
        names: the parts' names (`pegrl parts`), in `members` order.
        random_state: the stream the members share (the part draw comes first).
    """

    def __init__(
        self,
        members: Sequence[Any],
        names: Sequence[str],
        random_state: np.random.RandomState,
    ) -> None:
        if not members or len(members) != len(names):
            raise PegrlError(f"a part family needs one environment per part, got {len(members)}")
        if any(m.random_state is not random_state for m in members):
            raise PegrlError("every part's environment must share the family's random state")
        first = _spec_shapes(members[0])
        for name, member in zip(names[1:], members[1:], strict=True):
            if _spec_shapes(member) != first:
                raise PegrlError(f"part {name!r} has other observation or action specs")
        self._members = tuple(members)
        self.part_names: tuple[str, ...] = tuple(names)
        self._random_state = random_state
        self._current = 0
        self._curriculum: SceneCurriculum | None = None
        for name, member in zip(self.part_names, self._members, strict=True):
            member.task.part_name = name  # what an episode record names (pegrl.evaluation)

    # -- the part now played ------------------------------------------------------------
    @property
    def part_index(self) -> int:
        """Index (in `part_names`) of the part of the current episode."""
        return self._current

    @property
    def part_name(self) -> str:
        return self.part_names[self._current]

    @property
    def current(self) -> Any:
        """The composer environment of the current episode's part."""
        return self._members[self._current]

    @property
    def members(self) -> tuple[Any, ...]:
        return self._members

    @property
    def tasks(self) -> tuple[Any, ...]:
        """Every part's task (a scene curriculum is set on each)."""
        return tuple(m.task for m in self._members)

    @property
    def task(self) -> Any:
        return self.current.task

    @property
    def physics(self) -> Any:
        return self.current.physics

    @property
    def random_state(self) -> np.random.RandomState:
        return self._random_state

    @property
    def _physics(self) -> Any:
        # ComposerEnv.close asks for it: None once the members are closed
        return getattr(self._members[0], "_physics", None)

    # -- the composer environment's interface ---------------------------------------------
    def use_curriculum(self, curriculum: SceneCurriculum | None) -> None:
        """Draw each episode's part from `curriculum`'s part weights, and record each
        finished episode into it, from the next reset on (None: uniformly again;
        `train.curriculum.parts`, pegrl.sim.curriculum)."""
        if curriculum is not None and curriculum.parts != self.part_names:
            raise PegrlError(f"the curriculum's parts {curriculum.parts} are not the family's")
        self._curriculum = curriculum

    def reset(self) -> dm_env.TimeStep:
        """Draw the part (uniformly, or from the part curriculum; one draw from the shared
        stream), then reset it."""
        rs, cur = self._random_state, self._curriculum
        self._current = int(rs.randint(len(self._members))) if cur is None else cur.draw_part(rs)
        return self.current.reset()

    def step(self, action: np.ndarray) -> dm_env.TimeStep:
        timestep = self.current.step(action)
        if self._curriculum is not None and timestep.last():
            self._curriculum.record_part(self._current, bool(self.current.task.success))
        return timestep

    def observation_spec(self) -> Any:
        return self._members[0].observation_spec()

    def action_spec(self) -> Any:
        return self._members[0].action_spec()

    def close(self) -> None:
        for member in self._members:
            if getattr(member, "_physics", None) is not None:
                member.close()

    def __repr__(self) -> str:
        return f"PartFamilyEnvironment({', '.join(self.part_names)})"


def _spec_shapes(env: Any) -> tuple[dict[str, tuple[int, ...]], tuple[int, ...]]:
    """The shapes of a composer environment's observations (by key) and action."""
    return {k: v.shape for k, v in env.observation_spec().items()}, env.action_spec().shape


def part_recipe(cfg: RecipeConfig, name: str) -> RecipeConfig:
    """The recipe of one part of `cfg`'s family: the part's geometry (`pegrl parts`), with
    the part's own clearance (the recipe's clearance draw, if any, is off: a part fixes it).
    A part alone has no parts to weigh: the family owns the part curriculum."""
    values = {
        **get_part(name).override_values(),
        "sim.randomize.clearance": None,
        "train.curriculum.parts": False,
    }
    return with_overrides(cfg, values)


def make_family(
    cfg: RecipeConfig,
    build: Callable[[RecipeConfig], Any],
    random_state: np.random.RandomState,
) -> PartFamilyEnvironment:
    """The family of `cfg.sim.parts`: `build(part_recipe(cfg, name))` for each part, every
    one built over `random_state`."""
    names = list(cfg.sim.parts or ())
    return PartFamilyEnvironment([build(part_recipe(cfg, n)) for n in names], names, random_state)


def tasks_of(env: Any) -> tuple[Any, ...]:
    """The tasks of a composer environment: every part's for a family, else its one."""
    return tuple(getattr(env, "tasks", (env.task,)))
