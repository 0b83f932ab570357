"""wandb sweeps over recipe keys (docs/sweeps.md).

A sweep file in `recipes/sweeps/` is a plain wandb sweep configuration: `program`,
`command` (`pegrl train <recipe> ${args}`: the agent passes each parameter as
`--<recipe key>=<value>`, which `pegrl train` reads as a recipe override), `method`,
`metric` and `parameters` named by dotted recipe keys. wandb's own agent runs the
trials; nothing here schedules runs.

Two small helpers:

- `sweep_run_overrides()`: under a sweep agent (`WANDB_SWEEP_ID` and `WANDB_RUN_ID` set),
  a `name=` override that gives every trial its own `runs/<name>/` folder (the recipe's
  fixed name would collide). `pegrl train` puts it first, so an explicit `name=` wins.
- `check_sweep_file(path)`: the parameters of a sweep file are recipe keys whose values
  load and validate (used by the tests).
"""

from __future__ import annotations

import itertools
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from pegrl.config import load_recipe
from pegrl.core.resources import recipes_dir
from pegrl.errors import PegrlError

SWEEPS_DIR = recipes_dir() / "sweeps"
METHODS = ("grid", "random", "bayes")


def sweep_run_overrides(environ: Mapping[str, str] | None = None) -> list[str]:
    """`["name=sweep-<sweep id>-<run id>"]` under a wandb sweep agent, else `[]`."""
    env = os.environ if environ is None else environ
    sweep, run = env.get("WANDB_SWEEP_ID"), env.get("WANDB_RUN_ID")
    if not sweep or not run:
        return []
    safe = re.sub(r"[^A-Za-z0-9_.-]", "_", f"sweep-{sweep}-{run}")
    return [f"name={safe}"]


def read_sweep(path: str | Path) -> dict[str, Any]:
    """A sweep YAML as a dict, with the keys `wandb sweep` needs checked."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise PegrlError(f"{path}: unreadable sweep file ({type(exc).__name__})") from None
    if not isinstance(data, dict):
        raise PegrlError(f"{path}: a sweep file must be a mapping")
    for key in ("program", "method", "metric", "parameters"):
        if key not in data:
            raise PegrlError(f"{path}: missing {key!r}")
    if data["method"] not in METHODS:
        raise PegrlError(f"{path}: method must be one of {', '.join(METHODS)}")
    metric = data["metric"]
    if not isinstance(metric, dict) or metric.get("goal") not in ("maximize", "minimize"):
        raise PegrlError(f"{path}: metric needs a name and goal maximize|minimize")
    if not isinstance(data["parameters"], dict) or not data["parameters"]:
        raise PegrlError(f"{path}: no parameters")
    return data


def parameter_values(spec: dict[str, Any]) -> list[Any]:
    """Representative values of one sweep parameter (values, value, or the range ends)."""
    if "values" in spec:
        return list(spec["values"])
    if "value" in spec:
        return [spec["value"]]
    if "min" in spec and "max" in spec:
        return [spec["min"], spec["max"]]
    raise PegrlError(f"sweep parameter {spec!r} has no values, value or min/max")


def agent_args(params: Mapping[str, Any]) -> list[str]:
    """The arguments a wandb agent passes for one trial (`${args}`: `--key=value`)."""
    return [f"--{k}={v}" for k, v in params.items()]


def check_sweep_file(path: str | Path, recipe: str | Path | None = None) -> int:
    """Load the recipe with every parameter at each of its representative values (one
    parameter at a time, the others at their first value); returns the trials checked.
    An unknown key or a bad value is a PegrlError naming it."""
    data = read_sweep(path)
    params = data["parameters"]
    values = {k: parameter_values(v) for k, v in params.items()}
    base = {k: v[0] for k, v in values.items()}
    checked = 0
    for key, options in itertools.chain([("", [None])], values.items()):
        for value in options:
            trial = dict(base)
            if key:
                trial[key] = value
            load_recipe(recipe, [a.removeprefix("--") for a in agent_args(trial)])
            checked += 1
    return checked
