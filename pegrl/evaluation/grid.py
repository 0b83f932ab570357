"""Evaluation grids (`pegrl grid run SRC FILE`): named conditions of the scene, each one a
set of recipe overrides, played by the policy and by the guide on the same seeds.

A grid file is YAML:

    episodes: 100            # per condition and controller (default 100)
    seed: 500000             # episode i of every condition starts from seed + i
    overrides: [sim.randomize.friction=null]         # optional: under every condition
    conditions:
      - name: nominal
        overrides: []
      - name: friction-0.2
        overrides: [sim.contact.friction=0.2]        # `pegrl train`'s key=value ...
      - name: force-bias+1N
        overrides: {env.force_noise.bias: 1.0}       # ... or a mapping
      - name: hexagon-18
        part: hexagon-18         # a part of the family (`pegrl parts`), before overrides

Every condition is checked before any episode runs (`load_grid` for the file's shape,
`condition_policies` for the overrides: keys, values and what a learned policy may not
change, `pegrl.policies.sources.LoadedPolicy.with_overrides`); a bad one is a one-line
`PegrlError` naming the file, the condition and the key.

Per condition and controller (a `Cell`, the unit `pegrl.core.dispatch` places: this process,
`--jobs N` local workers or `--ray` tasks), one env is built from the policy's recipe with
the condition's overrides, and the controller plays episodes `seed .. seed + episodes - 1`
on it: the policy, or the guide on the same observation chain (`GuidePolicy.from_env`: a
sensor bias reaches the guide too). The figures come from the one `run_episode` /
`summarize` / Wilson interval of `pegrl.evaluation.episodes`, plus `wilson_high` and
`peak_force_mean_n` (the mean over episodes of each episode's peak step-mean |F|;
`peak_force_n` is their max).

The default seed, `GRID_SEED` = 500000, is held out: training's final evaluation uses
10000 + i (`train.eval.seed`), the selection tests 20000 + i (`train.selection.seed`),
the annealing tests hashed seeds (`pegrl.core.seeding.derive_seed`), the guide
baselines and the tests small seeds (0-20); none of them reaches 500000-500999.

Results go to one JSON file (`GRID_JSON`), written by this process, atomically, after
every condition whose cells are all in, so that `--resume` skips the conditions it already
holds (same source, phase, episodes and seed, and the same overrides, else a one-line
error).
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from pegrl.config import normalise_override, override_keys
from pegrl.config.parts import get_part
from pegrl.config.recipes import read_yaml_file
from pegrl.core.dispatch import HERE, Placement, dispatch
from pegrl.core.resources import locate
from pegrl.core.seeding import seed_range
from pegrl.core.threads import torch_threads
from pegrl.envs.factory import make_env
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.errors import PegrlError
from pegrl.evaluation.bound import PrivilegedServo
from pegrl.evaluation.episodes import EpisodeRecord, run_episodes, summarize, wilson_interval
from pegrl.io import atomic_write_json, portable_path
from pegrl.policies.sources import LoadedPolicy
from pegrl.sim.phases import INSERT, get_phase

GRID_SEED = 500_000
"""Default seed of a grid: held out from training, its evaluations and the tests."""
GRID_EPISODES = 100
"""Default episodes per condition and controller."""
GRID_JSON = "grid.json"
GRID_KEYS = ("episodes", "seed", "overrides", "conditions")
"""The keys of a grid file."""
CONDITION_KEYS = ("name", "part", "overrides")
"""The keys of one condition (`part`: a part of the family, `pegrl parts`, whose
`sim.geometry` overrides come before the condition's own)."""
SEED_LIMIT = 2**31
NOISE_TRANSFORM = {
    "env.position_noise": "sensor_noise",
    "env.force_noise": "sensor_noise",
    "env.torque_noise": "sensor_noise",
    "env.action_noise": "action_noise",
}
"""Noise groups -> the `env.transforms` entry without which they would change nothing."""


@dataclass(frozen=True)
class Condition:
    """One named scene: recipe overrides on top of the policy's recipe."""

    name: str
    overrides: tuple[str, ...] | Mapping[str, Any]
    """`key=value` strings (normalised) or a mapping of dotted keys."""

    def as_json(self) -> list[str] | dict[str, Any]:
        return dict(self.overrides) if isinstance(self.overrides, Mapping) else list(self.overrides)


@dataclass(frozen=True)
class Grid:
    """A grid file, checked for its shape (`load_grid`)."""

    path: str
    episodes: int
    seed: int
    conditions: tuple[Condition, ...]
    overrides: tuple[str, ...] = ()
    """`key=value`s (normalised) applied under every condition's own, e.g. a grid of
    fixed scenes that switches the recipe's scene randomisation off once."""

    def with_run(self, episodes: int | None, seed: int | None) -> Grid:
        """The grid with the command line's `--episodes` / `--seed` (None: the file's)."""
        episodes = self.episodes if episodes is None else episodes
        seed = self.seed if seed is None else seed
        _check_seeds(self.path, episodes, seed)
        return replace(self, episodes=episodes, seed=seed)


def _check_seeds(where: str, episodes: int, seed: int) -> None:
    if seed + episodes > SEED_LIMIT:
        raise PegrlError(f"{where}: seeds {seed} + {episodes} episodes pass 2**31")


def _int(value: Any, key: str, where: str, low: int, high: int | None = None) -> int:
    ok = isinstance(value, int) and not isinstance(value, bool)
    if not ok or value < low or (high is not None and value >= high):
        span = f">= {low}" if high is None else f"in [{low}, {high})"
        raise PegrlError(f"{where}: {key} must be an integer {span}, got {value!r}")
    return value


def _unknown(data: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    extra = [str(k) for k in data if k not in allowed]
    if extra:
        raise PegrlError(f"{where}: unknown key {extra[0]!r} (expected {', '.join(allowed)})")


def _condition(item: Any, index: int, path: str, seen: set[str]) -> Condition:
    where = f"{path}: condition {index + 1}"
    if not isinstance(item, dict):
        raise PegrlError(f"{where}: a condition is a mapping with name and overrides")
    name = item.get("name")
    if not isinstance(name, str) or not name.strip() or "\n" in name:
        raise PegrlError(f"{where}: needs a name (a one-line string), got {name!r}")
    where = f"{path}: condition {name!r}"
    _unknown(item, CONDITION_KEYS, where)
    if name in seen:
        raise PegrlError(f"{where}: the name is used twice")
    seen.add(name)
    part = None
    if item.get("part") is not None:
        if not isinstance(item["part"], str):
            raise PegrlError(f"{where}: part must be a part's name, got {item['part']!r}")
        try:
            part = get_part(item["part"])
        except PegrlError as exc:
            raise PegrlError(f"{where}: {exc}") from None
    overrides = item.get("overrides")
    if overrides is None:
        return Condition(name, part.override_values() if part else ())
    if isinstance(overrides, dict):
        if not all(isinstance(k, str) for k in overrides):
            raise PegrlError(f"{where}: override keys must be strings")
        return Condition(name, {**(part.override_values() if part else {}), **overrides})
    if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
        raise PegrlError(
            f"{where}: overrides must be a list of key=value strings or a mapping, "
            f"got {overrides!r}"
        )
    own = part.overrides() if part else []
    try:
        return Condition(name, tuple(normalise_override(o) for o in [*own, *overrides]))
    except PegrlError as exc:
        raise PegrlError(f"{where}: {exc}") from None


def load_grid(path: str | Path) -> Grid:
    """A grid file checked for its shape: a mapping with `conditions` (a non-empty list of
    `{name, overrides}`, names unique) and optional `episodes` (>= 1, default
    `GRID_EPISODES`), `seed` (default `GRID_SEED`) and `overrides` (under every
    condition). One-line `PegrlError`s naming the file, the condition and the key."""
    path = locate(path)  # recipes/grids/nominal.yaml: the packaged one outside a checkout
    where = str(path)
    data = read_yaml_file(path, "grid file")
    if not isinstance(data, dict):
        raise PegrlError(f"{where}: a grid file is a mapping with conditions, episodes, seed")
    _unknown(data, GRID_KEYS, where)
    items = data.get("conditions")
    if not isinstance(items, list) or not items:
        raise PegrlError(f"{where}: conditions must be a non-empty list, got {items!r}")
    episodes = _int(data.get("episodes", GRID_EPISODES), "episodes", where, 1)
    seed = _int(data.get("seed", GRID_SEED), "seed", where, 0, SEED_LIMIT)
    _check_seeds(where, episodes, seed)
    common = data.get("overrides") or []
    if not isinstance(common, list) or not all(isinstance(o, str) for o in common):
        raise PegrlError(f"{where}: overrides must be a list of key=value strings, got {common!r}")
    try:
        common = tuple(normalise_override(o) for o in common)
    except PegrlError as exc:
        raise PegrlError(f"{where}: overrides: {exc}") from None
    seen: set[str] = set()
    conditions = tuple(_condition(item, i, where, seen) for i, item in enumerate(items))
    return Grid(where, episodes, seed, conditions, common)


def _check_noise_transforms(policy: LoadedPolicy, condition: Condition) -> None:
    """A noise override whose transform is not in the chain would change nothing."""
    chain = policy.cfg.env.transforms
    for key in override_keys(condition.overrides):
        group = key.rpartition(".")[0]
        transform = NOISE_TRANSFORM.get(group)
        if transform is not None and transform not in chain:
            raise PegrlError(
                f"{key} needs {transform!r} in env.transforms (the recipe has {', '.join(chain)})"
            )


def condition_policies(grid: Grid, policy: LoadedPolicy) -> list[tuple[Condition, LoadedPolicy]]:
    """Each condition's policy (`policy.with_overrides`), all of them built before any
    episode runs: a bad key or value, or an override a learned policy refuses, is a
    one-line `PegrlError` naming the grid file and the condition."""
    out = []
    try:
        policy = policy.with_overrides(grid.overrides)
    except PegrlError as exc:
        raise PegrlError(f"{grid.path}: overrides: {exc}") from None
    for condition in grid.conditions:
        try:
            moved = policy.with_overrides(condition.overrides)
            _check_noise_transforms(moved, condition)
        except PegrlError as exc:
            raise PegrlError(f"{grid.path}: condition {condition.name!r}: {exc}") from None
        out.append((condition, moved))
    return out


CONTROLLERS = ("policy", "guide")
"""The grid's default columns, in order: the learned policy and the recipe's guide law."""
BOUND = "bound"
"""The optional column of the feasibility bound (`pegrl.evaluation.bound.PrivilegedServo`,
the true state's servo), played when `--controllers` names it."""


def controllers_of(policy: LoadedPolicy, only: Sequence[str] | None = None) -> tuple[str, ...]:
    """The grid's columns: the policy and the guide (the guide alone for SRC `guide`), or
    those of them and of the feasibility bound (`bound`, an insert grid's) named in `only`
    (`--controllers`: e.g. the policy alone, when the guide's cells of the same grid, seeds
    and recipe are already in another result); a name that is not a column, or the policy
    of SRC `guide`, is a one-line `PegrlError`."""
    columns = ("guide",) if policy.kind == "guide" else CONTROLLERS
    if only is None:
        return columns
    if get_phase(policy.phase) is INSERT:  # the bound servoes an insert
        columns = (*columns, BOUND)
    if not only:
        raise PegrlError(f"--controllers: name at least one of {', '.join(columns)}")
    for name in only:
        if name not in columns:
            raise PegrlError(
                f"--controllers: {name!r} is not a controller of this grid "
                f"(choose from {', '.join(columns)})"
            )
    return tuple(c for c in columns if c in only)


def grid_summary(records: Sequence[EpisodeRecord]) -> dict[str, Any]:
    """`summarize` plus the Wilson interval's upper end and the mean of the episodes' peak
    step-mean |F| (`summarize`'s `peak_force_n` is their max)."""
    out = summarize(records)
    wins = sum(r.success for r in records)
    out["wilson_high"] = wilson_interval(wins, len(records))[1]
    out["peak_force_mean_n"] = math.fsum(r.peak_force_n for r in records) / len(records)
    return out


@dataclass(frozen=True)
class Cell:
    """One unit of a grid: a condition's policy played by one controller (`play_cell`)."""

    condition: str
    controller: str
    """`policy`, `guide` or `bound` (`controllers_of`)."""
    policy: LoadedPolicy
    """The condition's policy (`condition_policies`)."""

    @property
    def name(self) -> str:
        return f"condition {self.condition!r} x {self.controller}"


def play_cell(cell: Cell, episodes: int, seed: int) -> list[EpisodeRecord]:
    """The episodes `seed + i` of `cell`'s controller under its condition's recipe, on one
    env built for the cell. Each episode is decided by its seed alone (the env reseeds the
    scene and its noise streams at every `set_seed`), so a cell gives the same records in
    this process, a local worker or a Ray task; the torch threads are the recipe's
    (`train.eval.threads`) wherever it runs, and the caller's again afterwards (a grid
    with `--jobs 1` plays its cells in the command's own process)."""
    cfg = cell.policy.recipe
    with (
        torch_threads(cfg.train.eval.threads),
        contextlib.closing(make_env(cfg.phase, recipe=cfg, seed=seed)) as env,
    ):
        if cell.controller == "guide":
            module = GuidePolicy.from_env(env)
        elif cell.controller == BOUND:
            module = PrivilegedServo.from_env(env)
        else:
            module = cell.policy.module
        return run_episodes(env, module, episodes, seed, cfg.phase_config().max_steps)


def _header(
    grid: Grid, policy: LoadedPolicy, controllers: Sequence[str], overrides: Sequence[str]
) -> dict[str, Any]:
    """What a resumed grid must share with the file it continues. `command_overrides`: the
    command line's `key=value`s, applied under every condition's own (a grid of a guide
    variant or of a scene without randomisation says so in its file)."""
    return {
        "source": portable_path(policy.source),  # no machine path in a committed file
        "phase": policy.phase,
        "episodes": grid.episodes,
        "seed": grid.seed,
        "controllers": list(controllers),
        "command_overrides": list(overrides),
        "grid_overrides": list(grid.overrides),
    }


def read_grid_result(path: Path, flag: str) -> dict[str, Any]:
    """The grid result a `grid.json` at `path` holds (evaluated or merged); a one-line
    `PegrlError` naming `flag` when the file cannot be read or holds no named conditions."""
    try:
        data = json.loads(path.read_text())
        if not all(isinstance(c["name"], str) for c in data["conditions"]):
            raise TypeError
    except (OSError, ValueError, KeyError, TypeError):
        raise PegrlError(f"{flag}: {path} is not a grid result") from None
    return data


def read_previous(
    path: Path,
    grid: Grid,
    policy: LoadedPolicy,
    controllers: Sequence[str],
    overrides: Sequence[str],
) -> dict[str, dict[str, Any]]:
    """The conditions an earlier run of this grid left in `path`, by name; a one-line
    `PegrlError` when it ran another source, phase, episodes or seed, or a condition of the
    same name with other overrides."""
    data = read_grid_result(path, "--resume")
    done = {c["name"]: c for c in data["conditions"]}
    for key, value in _header(grid, policy, controllers, overrides).items():
        # a file written before the overrides were recorded ran none it knows of
        if data.get(key, [] if key.endswith("_overrides") else None) != value:
            raise PegrlError(
                f"--resume: {path} has {key} {data.get(key)!r}, this run {value!r} "
                "(use another --out, or --force to start again)"
            )
    for condition in grid.conditions:
        old = done.get(condition.name)
        if old is not None and old.get("overrides") != condition.as_json():
            raise PegrlError(
                f"--resume: condition {condition.name!r} in {path} ran other overrides "
                f"({old.get('overrides')!r}); rename it or use --force"
            )
    return done


def run_grid(
    grid: Grid,
    policy: LoadedPolicy,
    out_dir: str | Path,
    *,
    resume: bool = False,
    progress: bool | None = None,
    on_condition: Callable[[dict[str, Any]], None] | None = None,
    placement: Placement = HERE,
    controllers: Sequence[str] | None = None,
    overrides: Sequence[str] = (),
) -> dict[str, Any]:
    """Every condition of `grid` for `policy` and the guide (or the `controllers` named,
    `controllers_of`); the result (also written to
    `out_dir/GRID_JSON` once all of a condition's cells are in, atomically, then
    `on_condition(result)`) lists the conditions in the grid's order. `resume` keeps the
    conditions an earlier run wrote there (`read_previous`). The cells (condition x
    controller, `play_cell`) run where `placement` says (`pegrl.core.dispatch`: this process,
    local workers, Ray tasks), with one progress display over the cells. `overrides`: the
    command line's `key=value`s, already applied to `policy`, written down as the file's
    `command_overrides` (and a resume with others is refused)."""
    pairs = condition_policies(grid, policy)  # every condition checked before any episode
    controllers = controllers_of(policy, controllers)
    path = Path(out_dir) / GRID_JSON
    done = (
        read_previous(path, grid, policy, controllers, overrides)
        if resume and path.is_file()
        else {}
    )
    result: dict[str, Any] = {
        "grid": portable_path(grid.path),
        "seed_range": seed_range(grid.seed, grid.episodes),  # docs/method.md, "Seed ranges"
        **_header(grid, policy, controllers, overrides),
        "policy": policy.describe(),
        "conditions": [],
    }

    def save() -> None:
        """The grid's conditions in its order (others an earlier file held after them)."""
        names = [c.name for c, _ in pairs]
        ordered = [done[n] for n in names if n in done]
        result["conditions"] = ordered + [v for n, v in done.items() if n not in names]
        atomic_write_json(path, result)
        if on_condition is not None:
            on_condition(result)

    todo = [(c, p) for c, p in pairs if c.name not in done]
    cells = [Cell(c.name, k, p) for c, p in todo for k in controllers]
    figures: dict[str, dict[str, Any]] = {c.name: {} for c, _ in todo}

    def gather(i: int, records: list[EpisodeRecord]) -> dict[str, Any]:
        """A cell's figures; a condition with all its cells is saved."""
        cell = cells[i]
        figures[cell.condition][cell.controller] = grid_summary(records)
        if len(figures[cell.condition]) == len(controllers):
            condition = next(c for c, _ in todo if c.name == cell.condition)
            done[cell.condition] = {
                "name": cell.condition,
                "overrides": condition.as_json(),
                "results": {k: figures[cell.condition][k] for k in controllers},
            }
            save()
        return {"success_rate": round(figures[cell.condition][cell.controller]["success_rate"], 3)}

    play = functools.partial(play_cell, episodes=grid.episodes, seed=grid.seed)
    dispatch(
        play, cells, [c.name for c in cells], placement,
        desc="grid", unit="cell", on_result=gather, progress=progress,
    )  # fmt: skip
    if not todo:  # everything resumed: the outputs still say what the grid holds
        save()
    return result
