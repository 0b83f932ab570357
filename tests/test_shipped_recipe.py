"""recipes/insert.yaml is the shipped insert recipe: written out whole, the one name that
`make train-insert` and `make seeds` train, and what the shipped policy was trained with."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from pegrl.config import load_recipe, to_dict
from pegrl.core.resources import SHIPPED_INSERT_RECIPE
from pegrl.runs.folder import flatten

REPO = Path(__file__).resolve().parents[1]
RECIPES = REPO / "recipes"
SHIPPED = RECIPES / "insert.yaml"
MAX_TOP_LEVEL_RECIPES = 5


def _make_variable(name: str) -> str:
    match = re.search(rf"^{name}\s*\?=\s*(\S+)", (REPO / "Makefile").read_text(), re.M)
    assert match, f"Makefile sets no {name}"
    return match.group(1)


def test_the_shipped_recipe_stands_alone() -> None:
    assert "base" not in yaml.safe_load(SHIPPED.read_text())


def test_make_trains_the_shipped_recipe_and_its_seeds_the_same() -> None:
    assert _make_variable("INSERT_RECIPE") == SHIPPED_INSERT_RECIPE == "recipes/insert.yaml"
    assert _make_variable("SEED_RECIPE") == "$(INSERT_RECIPE)"
    from pegrl.cli import build_parser
    from pegrl.commands.seeds import DEFAULT_SEEDS

    args = build_parser().parse_args(["seeds"])  # pegrl seeds with no recipe: the shipped one
    assert args.recipe == SHIPPED_INSERT_RECIPE and DEFAULT_SEEDS == [0, 1, 2, 3, 4]


def test_the_shipped_recipe_is_what_models_insert_was_trained_with() -> None:
    """Every value of models/insert/policy.yaml's resolved recipe but the run's name and
    seed (models/insert is seed 2 of this recipe, the median of the five seeds `make seeds`
    trains; the recipe keeps seed 0); a key the schema gained since (absent from the record)
    holds its default, which is how that run was trained."""
    shipped = flatten(to_dict(load_recipe(SHIPPED)))
    trained = flatten(yaml.safe_load((REPO / "models/insert/policy.yaml").read_text())["recipe"])
    defaults = flatten(to_dict(load_recipe(None)))
    newer = set(shipped) - set(trained)
    assert newer <= {
        "train.replay.mirror",
        "train.network.equivariant",
        "sim.geometry.shape",  # the part family: models/insert's part is round, aspect 1
        "sim.geometry.aspect",
        "insert.start_yaw_deg",  # and it started aligned, without yaw control
        "insert.yaw_control",
        "insert.observe_part",  # told no part (the part channels: off)
        "insert.lateral_travel",  # no travel wall
        "insert.guide.yaw_gain",
        "sim.parts",  # one part, not a family
        "train.curriculum.parts",  # and no part curriculum
        # the turning push (off: turn_torque, lateral_speed and lateral_hold_tz unset)
        *(
            f"insert.guide.{rim}.{key}"
            for rim in ("rim", "low_friction_rim")
            for key in ("turn_torque", "turn_descent", "lateral_speed", "lateral_hold_tz")
        ),
    }
    assert {k: shipped[k] for k in newer} == {k: defaults[k] for k in newer}
    differ = {k for k in (set(shipped) | set(trained)) - newer if shipped.get(k) != trained.get(k)}
    assert differ == {"name", "seed"}
    assert (shipped["seed"], trained["seed"]) == (0, 2)


def test_the_shipped_recipe_is_its_history_written_out() -> None:
    """recipes/history/insert-equi.yaml (the chain it was built as) resolves the same."""
    a = flatten(to_dict(load_recipe(SHIPPED)))
    b = flatten(to_dict(load_recipe(RECIPES / "history" / "insert-equi.yaml")))
    assert {k for k in a if a[k] != b[k]} == {"name"}


def test_the_recipe_folder_top_level_is_a_short_menu() -> None:
    top = sorted(p.name for p in RECIPES.glob("*.yaml"))
    assert top == ["insert.yaml", "search.yaml", "smoke.yaml"]
    assert len(top) <= MAX_TOP_LEVEL_RECIPES
