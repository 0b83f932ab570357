"""The one recipe API: load a YAML (with `base:` inheritance), apply overrides, build from a
plain dict, save. Every path ends in `validate`, so a `RecipeConfig` handed out here is
checked and consumers neither copy nor re-validate it.

Loading goes through OmegaConf structured configs, so an unknown key or a wrong type is
caught at load time and reported with the key and where it came from (`PegrlError`).
"""

from __future__ import annotations

import copy
import dataclasses
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pegrl.config.schema import RecipeConfig
from pegrl.config.sim import RANDOMIZED_BY
from pegrl.config.validation import validate
from pegrl.core.resources import locate
from pegrl.errors import PegrlError, PegrlWarning
from pegrl.io import atomic_write_text

RecipeLike = RecipeConfig | str | Path | None
"""What the library accepts as a recipe: a loaded one, a YAML path, or None (defaults)."""

LEGACY_FT_NOISE = "ft_noise"
"""The old `env` noise group of forces and torques together (N and N m alike)."""
FT_NOISE_GROUPS = ("force_noise", "torque_noise")
"""What `env.ft_noise` became: the force (N) and the torque (N m) channels apart."""
LEGACY_FT_NOISE_WARNING = (
    "env.ft_noise is the old name of env.force_noise and env.torque_noise: its values "
    "were applied to both (forces in N, torques in N m); name the two groups to silence this"
)


def read_yaml_file(path: str | Path, what: str) -> Any:
    """The YAML contents of the user's file `path` (a recipe, a grid file, ...); a missing
    file, a non-UTF-8 one or invalid YAML is a one-line `PegrlError` (`what`: the kind of
    file, for the not-found message)."""
    path = Path(path)
    if not path.is_file():
        raise PegrlError(f"{what} not found: {path}")
    try:
        return yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise PegrlError(f"{path}: not a UTF-8 text file") from None
    except yaml.YAMLError as exc:
        raise PegrlError(f"{path}: {yaml_problem(exc)}") from None


def yaml_problem(exc: yaml.YAMLError) -> str:
    """`not valid YAML at line L, column C (what the parser found)`, lines and columns
    counted from 1 as an editor does; without a position where the parser gave none."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return f"not valid YAML{where} ({problem})"


def _read_yaml(path: Path, chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    if path in chain:
        raise PegrlError(f"{path}: `base:` chain loops back to itself")
    data = read_yaml_file(path, "recipe file")
    if data is None:
        raise PegrlError(f"{path}: the recipe is empty")
    if not isinstance(data, dict):
        raise PegrlError(f"{path}: a recipe must be a mapping of keys")
    base = data.pop("base", None)
    if base is not None:
        parent = _read_yaml((path.parent / base).resolve(), (*chain, path))
        data = _deep_merge(parent, data)
    return data


def _deep_merge(a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
    out = dict(a)
    for key, value in b.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def _translate_legacy(data: dict[str, Any], source: str) -> dict[str, Any]:
    """A recipe layer with `env.ft_noise` (a recipe, override or saved run config.yaml from
    before forces and torques were separated) rewritten to `env.force_noise` and
    `env.torque_noise` with the same values; a new group named in the same layer wins
    over it, field by field. Warns once per process (`PegrlWarning`)."""
    env = data.get("env")
    if not isinstance(env, dict) or LEGACY_FT_NOISE not in env:
        return data
    env = dict(env)
    old = env.pop(LEGACY_FT_NOISE)
    if old is None:
        old = {}
    if not isinstance(old, dict):
        raise PegrlError(f"{source}: env.ft_noise must be a mapping of noise values, got {old!r}")
    for group in FT_NOISE_GROUPS:
        own = env.get(group)
        env[group] = _deep_merge(old, own) if isinstance(own, dict) else own or dict(old)
    # one fixed text: Python's default filter shows it once per process
    warnings.warn(LEGACY_FT_NOISE_WARNING, PegrlWarning, stacklevel=2)
    return {**data, "env": env}


def normalise_override(arg: str) -> str:
    """Accept `key=value` and the `--key=value` form a wandb sweep agent passes."""
    arg = arg.removeprefix("--")
    if "=" not in arg or arg.startswith("="):
        raise PegrlError(f"override {arg!r} must look like key=value")
    return arg


def parse_overrides(overrides: Mapping[str, Any] | Sequence[str] | None) -> dict[str, Any]:
    """`["a.b=1", ...]` (values parsed as YAML) or `{"a.b": 1}` / `{"a__b": 1}` -> a nested
    dict to merge into a recipe."""
    if not overrides:
        return {}
    if not isinstance(overrides, Mapping):
        # OmegaConf's own dotlist grammar, as `pegrl train key=value` always parsed it.
        dotlist = [normalise_override(text) for text in overrides]
        try:
            return OmegaConf.to_container(OmegaConf.from_dotlist(dotlist))  # type: ignore[return-value]
        except OmegaConfBaseException as exc:
            raise PegrlError(f"override: {str(exc).splitlines()[0]}") from None
    items = list(overrides.items())
    nested: dict[str, Any] = {}
    for key, value in items:
        parts = key.replace("__", ".").split(".")
        node = nested
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise PegrlError(f"override {key!r} conflicts with another override")
        node[parts[-1]] = value
    return nested


def override_keys(overrides: Mapping[str, Any] | Sequence[str] | None) -> list[str]:
    """The dotted keys `overrides` set, leaf by leaf (`["a.b=1", "c={d: 2}"]` ->
    `["a.b", "c.d"]`), in the order given."""

    def leaves(node: Any, prefix: str) -> list[str]:
        if isinstance(node, dict) and node:
            return [k for name, v in node.items() for k in leaves(v, f"{prefix}{name}.")]
        return [prefix[:-1]]

    return leaves(parse_overrides(overrides), "") if overrides else []


def _draws_fixed(base: Mapping[str, Any], nested: dict[str, Any]) -> dict[str, Any]:
    """`nested` (overrides over the recipe `base`, both nested dicts) with the draw of each
    randomised quantity it sets turned off: `sim.contact.friction=0.3` on a recipe with a
    `sim.randomize.friction` range adds `sim.randomize.friction=null`, so every episode
    plays friction 0.3 (`RANDOMIZED_BY`), and says so in one `PegrlWarning` per quantity.
    An override that also names the `sim.randomize` field itself is taken as it is."""
    keys = override_keys(nested)
    randomize = (base.get("sim") or {}).get("randomize") or {}
    out = nested
    for key, name in RANDOMIZED_BY.items():
        field = f"sim.randomize.{name}"
        drawn = randomize.get(name)
        if key not in keys or field in keys or drawn is None:
            continue
        if out is nested:
            out = copy.deepcopy(nested)
        out.setdefault("sim", {}).setdefault("randomize", {})[name] = None
        keys.append(field)  # one warning per quantity (two diameters: one clearance)
        value = nested
        for part in key.split("."):
            value = value[part]
        warnings.warn(
            f"{key}={value} fixes a quantity the recipe randomises: {field} (drawn from "
            f"{list(drawn)}) is off for this run",
            PegrlWarning,
            stacklevel=3,
        )
    return out


def _section_problem(data: Mapping[str, Any], section: Any, prefix: str = "") -> str | None:
    """`train is a section of keys, got [1, 2]` for the first value of `data` given where
    the schema (`section`, a config dataclass instance) has a section; None if there is none
    (OmegaConf names no key for such a value)."""
    for key, value in data.items():
        child = getattr(section, str(key), None)
        if not dataclasses.is_dataclass(child):
            continue
        if not isinstance(value, Mapping):
            return f"{prefix}{key} is a section of keys ({prefix}{key}.*), got {value!r}"
        inner = _section_problem(value, child, f"{prefix}{key}.")
        if inner:
            return inner
    return None


def _merge_problem(exc: OmegaConfBaseException, source: str, data: dict[str, Any]) -> str:
    """The one line of an OmegaConf merge error: an unknown key, a list or a section given
    something else (said in the recipe's words, not OmegaConf's node types), or OmegaConf's
    own first line with the key."""
    key = getattr(exc, "full_key", None)
    if type(exc).__name__ == "ConfigKeyError":
        return f"{source}: unknown key {key!r}"
    msg = str(exc).splitlines()[0]
    if not key:
        problem = _section_problem(data, RecipeConfig())
        if problem:
            return f"{source}: {problem}"
    elif "is not a ListConfig" in msg:
        value = getattr(exc, "value", None)
        return f"{source}: bad value for {key!r}: expected a list such as [64, 64], got {value!r}"
    return f"{source}: bad value for {key or '?'!r}: {msg}"


def _build(layers: Sequence[tuple[str, dict[str, Any]]]) -> RecipeConfig:
    """Merge `(source, data)` layers into the schema, in order, then validate. An OmegaConf
    error becomes a one-line `PegrlError` naming the key and the layer it came from."""
    merged = OmegaConf.structured(RecipeConfig)
    for source, data in layers:
        data = _translate_legacy(data, source)
        try:
            merged = OmegaConf.merge(merged, OmegaConf.create(data))
        except OmegaConfBaseException as exc:
            raise PegrlError(_merge_problem(exc, source, data)) from None
    try:
        cfg: RecipeConfig = OmegaConf.to_object(merged)  # type: ignore[assignment]
    except OmegaConfBaseException as exc:
        raise PegrlError(f"{layers[-1][0] if layers else 'recipe'}: {exc}") from None
    return validate(cfg)


def load_recipe(
    path: str | Path | None = None,
    overrides: Mapping[str, Any] | Sequence[str] | None = None,
) -> RecipeConfig:
    """Load a recipe YAML (or the defaults when `path` is None), apply overrides and
    validate. Errors name the key and the file (or "command line" for an override). An
    override of a value the recipe randomises turns that draw off, as `with_overrides`. A
    relative `path` not found in the working directory is looked up among the packaged
    recipes (`pegrl.core.resources.locate`)."""
    layers: list[tuple[str, dict[str, Any]]] = []
    if path is not None:
        path = locate(path)  # recipes/smoke.yaml: the packaged one outside a checkout
        layers.append((str(path), _read_yaml(path)))
    if overrides:
        base = layers[0][1] if layers else {}
        layers.append(("command line", _draws_fixed(base, parse_overrides(overrides))))
    return _build(layers)


def to_dict(cfg: RecipeConfig) -> dict[str, Any]:
    """Plain-dict form (for YAML dumps, wandb config and checkpoints)."""
    return dataclasses.asdict(cfg)


def recipe_from_dict(data: Any, source: str) -> RecipeConfig:
    """A validated `RecipeConfig` from a plain dict (e.g. a shipped policy's `recipe`)."""
    if not isinstance(data, dict):
        raise PegrlError(f"{source}: no recipe mapping")
    return _build([(source, data)])


def with_overrides(
    cfg: RecipeConfig, overrides: Mapping[str, Any] | Sequence[str] | None
) -> RecipeConfig:
    """A validated copy of `cfg` with overrides applied (`["a.b=1"]`, `{"a.b": 1}` or
    `{"a__b": 1}`); `cfg` itself is returned when there are none. Values `cfg` derived
    from the geometry are derived again, so `sim.geometry.goal_depth=...` moves them. A
    value the recipe randomises (`sim.contact.friction` under a `sim.randomize.friction`
    range) is fixed: its draw is turned off for this copy, with a one-line warning."""
    nested = parse_overrides(overrides)
    if not nested:
        return cfg
    base = to_dict(cfg)
    for key in cfg.derived_keys:
        section, _, name = key.rpartition(".")
        node = base
        for part in section.split("."):
            node = node[part]
        node[name] = None
    return _build([("recipe", base), ("override", _draws_fixed(base, nested))])


def resolve_recipe(recipe: RecipeLike) -> RecipeConfig:
    """A `RecipeConfig` from what a caller passed: itself, a YAML path, or the defaults."""
    if recipe is None:
        return load_recipe()
    if isinstance(recipe, RecipeConfig):
        return recipe
    if isinstance(recipe, (str, Path)):
        return load_recipe(recipe)
    raise PegrlError(f"recipe must be a RecipeConfig or a YAML path, got {type(recipe).__name__}")


def for_phase(cfg: RecipeConfig, phase: str) -> RecipeConfig:
    """`cfg` with `phase` set (a copy when it differs)."""
    if cfg.phase == phase:
        return cfg
    out = copy.deepcopy(cfg)
    out.phase = phase
    return validate(out)


def save_recipe(cfg: RecipeConfig, path: str | Path) -> None:
    """Write the resolved recipe atomically."""
    atomic_write_text(Path(path), yaml.safe_dump(to_dict(cfg), sort_keys=False))
