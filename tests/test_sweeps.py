"""wandb sweep files (recipes/sweeps/*.yaml): valid for `wandb sweep`, parameters are recipe
keys, and the agent's `--key=value` arguments reach the recipe through `pegrl train`."""

from __future__ import annotations

from pathlib import Path

import pytest

from pegrl.cli import build_parser
from pegrl.config import load_recipe
from pegrl.errors import PegrlError
from pegrl.experiments.sweeps import (
    SWEEPS_DIR,
    agent_args,
    check_sweep_file,
    parameter_values,
    read_sweep,
    sweep_run_overrides,
)

SWEEP_FILES = sorted(SWEEPS_DIR.glob("*.yaml"))
RECIPES = Path(__file__).resolve().parent.parent / "recipes"


def _recipe_of(sweep: dict) -> Path:
    """The recipe file named in the sweep's command (`... train <recipe> ${args}`)."""
    command = [str(c) for c in sweep["command"]]
    recipe = command[command.index("train") + 1]
    return RECIPES.parent / recipe


@pytest.mark.parametrize("path", SWEEP_FILES, ids=lambda p: p.name)
def test_sweep_file_is_valid(path: Path) -> None:
    sweep = read_sweep(path)
    command = [str(c) for c in sweep["command"]]
    assert "${args}" in command and "pegrl.cli" in command and "train" in command
    assert sweep["metric"]["name"].startswith("eval/")
    recipe = _recipe_of(sweep)
    assert recipe.is_file()
    assert check_sweep_file(path, recipe) >= 1 + len(sweep["parameters"])


@pytest.mark.parametrize("path", SWEEP_FILES, ids=lambda p: p.name)
def test_agent_arguments_reach_the_recipe(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    sweep = read_sweep(path)
    trial = {k: parameter_values(v)[-1] for k, v in sweep["parameters"].items()}
    command = [str(c) for c in sweep["command"]]
    argv = command[command.index("train") :]
    # the flags exactly as wandb's agent expands ${args}
    from wandb.sdk.launch.sweeps.utils import create_sweep_command_args

    flags = create_sweep_command_args({"args": {k: {"value": v} for k, v in trial.items()}})
    assert flags["args"] == agent_args(trial)
    argv = argv[: argv.index("${args}")] + flags["args"]
    # as pegrl.cli.main: unknown `--key=value` arguments become recipe overrides
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    assert args.command == "train"
    monkeypatch.setenv("WANDB_SWEEP_ID", "abc123")
    monkeypatch.setenv("WANDB_RUN_ID", "run9")
    overrides = [*sweep_run_overrides(), *args.overrides, *extra]
    cfg = load_recipe(RECIPES.parent / args.recipe, overrides)
    assert cfg.name == "sweep-abc123-run9"
    for key, value in trial.items():
        node = cfg
        for part in key.split("."):
            node = getattr(node, part)
        assert node == pytest.approx(value) if isinstance(value, float) else node == value


def test_unknown_sweep_key_is_rejected(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "program: pegrl/cli.py\nmethod: grid\nmetric: {name: eval/x, goal: maximize}\n"
        "parameters:\n  train.loss.not_a_key:\n    values: [1]\n"
    )
    with pytest.raises(PegrlError, match="not_a_key"):
        check_sweep_file(bad)


def test_no_sweep_no_name_override() -> None:
    assert sweep_run_overrides({}) == []
    assert sweep_run_overrides({"WANDB_SWEEP_ID": "s", "WANDB_RUN_ID": "r/1"}) == [
        "name=sweep-s-r_1"
    ]
