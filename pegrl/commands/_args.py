"""The one argument grammar of the sub-commands: argument types, shared options and the
checks of output paths, used by every command's `add_parser` / `run`.

The grammar, the same in every command:

- a policy source `SRC` where a command runs a policy (`eval SRC`, `render SRC`,
  `assemble --search SRC --insert SRC`): a run folder, a policy folder (`models/<phase>`,
  `pegrl export`), `pretrained` (the shipped `models/<phase>/`) or `guide`;
- `--recipe FILE`: the recipe of a guide (a learned policy carries its own recipe, so
  `--recipe` with no guide among the policies is an error, never silently ignored);
- positional `key=value` recipe overrides (also `--key=value`, the form a wandb sweep agent
  passes, accepted for recipe keys only, and `--set key=value ...`, the same in every
  command that takes overrides): they apply to every policy's recipe, learned ones included
  (`pegrl.policies.sources.LoadedPolicy.with_overrides`);
- `--seed S` (an integer in [0, 2**31)): episode i starts from seed S + i in every command;
- `--jobs N` / `--ray ADDRESS` where a command has independent units (ablation runs, grid
  cells, noise settings): N at a time on this machine, or Ray tasks (`pegrl.core.dispatch`).
"""

from __future__ import annotations

import argparse

SRC_HELP = (
    "policy source: a run folder, a policy folder (models/<phase>, pegrl export), "
    "'pretrained' (the shipped models/<phase>/) or 'guide'"
)
RECIPE_HELP = "recipe YAML of a guide (a learned policy carries its own recipe)"
OVERRIDES_HELP = (
    "recipe overrides key=value (also --key=value), applied to every policy's recipe; "
    "`pegrl train --help-config` lists the keys"
)
NOMINAL_HELP = (
    "the recipe's nominal scene: every sim.randomize draw off (before the overrides, which "
    "may set one again); sensor noise and the start rule stay the recipe's"
)
REPORT_HELP = (
    "the seeds are in the reporting range (800000-899999), played only to report a choice "
    'already made (docs/method.md, "Seed ranges"): needed there, refused elsewhere'
)
SET_HELP = "the same as positional key=value overrides (the form of every command)"
SEED_LIMIT = 2**31
"""Seeds are in [0, 2**31), like the recipe's `seed`."""


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


MAX_EPISODES = 100_000
"""The most episodes a command plays (`--episodes`): at the 0.2-2 s an episode takes here,
a day or more of one core; a larger count is a typo more often than a plan."""
MAX_BENCH_STEPS = 1_000_000
"""The most `pegrl bench --steps` (the inference bench holds every input in memory)."""


def episode_count(text: str) -> int:
    """argparse type: an episode count, an integer in [1, `MAX_EPISODES`]."""
    value = positive_int(text)
    if value > MAX_EPISODES:
        raise argparse.ArgumentTypeError(f"must be <= {MAX_EPISODES:,}, got {value:,}")
    return value


def bench_steps(text: str) -> int:
    """argparse type: `pegrl bench --steps`, an integer in [1, `MAX_BENCH_STEPS`]."""
    value = positive_int(text)
    if value > MAX_BENCH_STEPS:
        raise argparse.ArgumentTypeError(f"must be <= {MAX_BENCH_STEPS:,}, got {value:,}")
    return value


def comma_list(text: str) -> list[str]:
    """argparse type: `a,b` -> ["a", "b"] (one argument, so that key=value overrides may
    follow the option; empty items dropped)."""
    return [t for t in text.split(",") if t]


def seed_int(text: str) -> int:
    """argparse type: a seed, an integer in [0, 2**31) (NumPy's generators take no negative
    seed; episode i of a command runs from seed + i)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 0 <= value < SEED_LIMIT:
        raise argparse.ArgumentTypeError(f"must be in [0, 2**31), got {value}")
    return value


def add_seed(p: argparse.ArgumentParser, default: int | None, what: str = "") -> None:
    """`--seed S`: episode i starts from seed S + i (the same starts in every command)."""
    text = "episode i starts from seed S + i, as in every pegrl command"
    p.add_argument("--seed", type=seed_int, default=default, metavar="S",
                   help=f"{text}{what}")  # fmt: skip


RAY_HELP = (
    "ADDRESS is 'local' (a Ray instance started on this machine), 'auto' (the running "
    "cluster: RAY_ADDRESS, else the instance on this machine) or a cluster's address "
    "(HEAD:6379); the results come back here (docs/scaling.md)"
)


def add_report_arg(p: argparse.ArgumentParser) -> None:
    """`--report`: the command's seeds are in the reporting range (`pegrl.core.seeding`),
    played only to report a choice already made; needed there, refused elsewhere."""
    p.add_argument("--report", action="store_true", help=REPORT_HELP)


def add_ray_arg(p: argparse.ArgumentParser, what: str) -> None:
    """`--ray ADDRESS`: the command's independent units as Ray tasks (`pegrl.core.dispatch`)."""
    p.add_argument("--ray", default=None, metavar="ADDRESS", help=f"{what} on Ray; {RAY_HELP}")


def add_recipe_args(
    p: argparse.ArgumentParser, *, recipe_help: str | None = RECIPE_HELP, nominal: bool = True
) -> None:
    """`[--recipe FILE] [key=value ...] [--set key=value ...] [--nominal]`: the same options
    in every command that builds a recipe (`recipe_help=None`: no --recipe; `nominal=False`:
    no --nominal, for the commands that train)."""
    if recipe_help is not None:
        p.add_argument("--recipe", default=None, metavar="FILE", help=recipe_help)
    p.add_argument("overrides", nargs="*", default=[], metavar="KEY=VALUE", help=OVERRIDES_HELP)
    add_set_arg(p)
    add_part_arg(p)
    if nominal:
        p.add_argument("--nominal", action="store_true", help=NOMINAL_HELP)


PART_HELP = (
    "play a part of the family (`pegrl parts`): its sim.geometry overrides, before the "
    "key=value ones"
)


def add_part_arg(p: argparse.ArgumentParser) -> None:
    """`--part NAME`: a part of the family (`pegrl.config.parts`), as its overrides."""
    p.add_argument("--part", default=None, metavar="NAME", help=PART_HELP)


def part_overrides_of(args: argparse.Namespace) -> list[str]:
    """The overrides of `--part NAME` (none without it); an unknown name is a one-line
    `PegrlError`."""
    name = getattr(args, "part", None)
    if name is None:
        return []
    from pegrl.config.parts import get_part

    return get_part(name).overrides()


def add_set_arg(p: argparse.ArgumentParser) -> None:
    """`--set key=value ...`, the same as positional overrides, in every command that takes
    them (`pegrl train` has its own positionals)."""
    p.add_argument("--set", nargs="+", action="extend", default=None, metavar="KEY=VALUE",
                   help=SET_HELP)  # fmt: skip


def overrides_of(args: argparse.Namespace) -> list[str]:
    """The recipe overrides of a command line (`--part`'s, then positional, `--key=value`
    and `--set`), in the normalised `key=value` form, after `--nominal`'s; a malformed
    one is a one-line `PegrlError`."""
    from pegrl.config import normalise_override

    given = [*(getattr(args, "overrides", None) or []), *(getattr(args, "set", None) or [])]
    given = [*part_overrides_of(args), *(normalise_override(text) for text in given)]
    if getattr(args, "nominal", False):  # first: an override may set a draw again
        from pegrl.config.sim import nominal_overrides

        return [*nominal_overrides(), *given]
    return given


def recipe_key_names() -> frozenset[str]:
    """Every recipe key and section (`seed`, `train`, `train.loss`, `train.loss.gamma`, ...),
    the keys a `--key=value` argument may name."""
    from pegrl.config.docs import field_docs

    names: set[str] = set()
    for f in field_docs():
        parts = f.key.split(".")
        names.update(".".join(parts[: i + 1]) for i in range(len(parts)))
    return frozenset(names)


def split_extra_args(extra: list[str], takes_overrides: bool) -> tuple[list[str], list[str]]:
    """(overrides, unrecognized) of the arguments argparse left over: `key=value` and
    `--key=value` where `key` is a recipe key are overrides (when the command takes them);
    everything else, a mistyped flag above all, is unrecognized."""
    if not takes_overrides:
        return [], list(extra)
    keys: frozenset[str] | None = None
    overrides, unknown = [], []
    for text in extra:
        flag = text.startswith("--")
        key, eq, _ = (text[2:] if flag else text).partition("=")
        if not eq or not key or key.startswith("-"):
            unknown.append(text)
            continue
        if flag:
            keys = recipe_key_names() if keys is None else keys
            if key.replace("__", ".") not in keys:
                unknown.append(text)
                continue
        overrides.append(text)
    return overrides, unknown
