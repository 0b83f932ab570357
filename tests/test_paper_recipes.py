"""recipes/paper/: the paper's scene and method, standing alone (method §1-§7).

The paper recipes must not move when recipes/insert.yaml (the shipped recipe) does:
they have no `base:` on it, and they write out every scene and method value, so that a
changed default of pegrl/config/schema.py does not move them either.
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import pytest
import yaml

from pegrl.config import load_recipe, to_dict
from pegrl.config.schema import RecipeConfig
from pegrl.runs.folder import flatten

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "recipes" / "paper"
WRITTEN_OUT = (
    "sim.geometry.",
    "sim.holder.",
    "sim.contact.",
    "sim.physics.",
    "sim.arm.",
    "sim.control.",
    "search.",
    "insert.",
    "train.network.",
    "train.loss.",
    "train.replay.",
    "train.guidance.",
    "train.pretrain.",
    "train.selection.",
)
"""The recipe sections the paper recipe must set key by key (the scene, the task and the
learning method); noise levels (0 in the paper's training) stay at their defaults."""


def _schema_defaults(cls: type, prefix: str = "") -> dict:
    """Every leaf key of the schema with its declared default (None: derived from the
    geometry at load), read from the dataclass fields themselves."""
    out: dict = {}
    for f in dataclasses.fields(cls):
        if dataclasses.is_dataclass(f.type if isinstance(f.type, type) else None):
            out.update(_schema_defaults(f.type, f"{prefix}{f.name}."))
            continue
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        if dataclasses.is_dataclass(default):
            out.update(_schema_defaults(type(default), f"{prefix}{f.name}."))
        else:
            out[f"{prefix}{f.name}"] = default
    return out


def test_paper_recipes_stand_alone():
    insert = yaml.safe_load((PAPER / "insert.yaml").read_text())
    assert "base" not in insert
    # the search recipe builds on its sibling only, never on recipes/insert.yaml
    assert yaml.safe_load((PAPER / "search.yaml").read_text())["base"] == "insert.yaml"
    for variant in (REPO / "recipes" / "ablations").glob("*.yaml"):
        assert yaml.safe_load(variant.read_text())["base"] == "../paper/insert.yaml", variant


def test_paper_recipe_writes_out_every_scene_and_method_value():
    written = set(flatten(yaml.safe_load((PAPER / "insert.yaml").read_text())))
    wanted = {
        key
        for key, default in _schema_defaults(RecipeConfig).items()
        if key.startswith(WRITTEN_OUT) and default is not None  # None: derived from geometry
    }
    missing = sorted(wanted - written)
    assert not missing, (
        f"recipes/paper/insert.yaml leaves {missing} to the schema's defaults: write the "
        "paper's value (a new scene or method key must be decided for the reproduction)"
    )


def test_paper_recipe_does_not_move_with_insert_yaml(tmp_path: Path):
    """A copy of recipes/ beside a changed insert.yaml (other friction, budget, anchor,
    no pretraining): the paper recipes and the ablation variants resolve as before."""
    shutil.copytree(REPO / "recipes", tmp_path / "recipes")
    changed = tmp_path / "recipes" / "insert.yaml"
    changed.write_text(
        "name: insert\nsim:\n  contact:\n    friction: 0.3\ntrain:\n  collector:\n"
        "    total_frames: 30000\n  loss:\n    guide_bc_descent_weight: 1.0\n"
        "  pretrain:\n    actor: false\n"
    )
    assert load_recipe(changed).sim.contact.friction == 0.3  # the change is real
    for rel in ("paper/insert.yaml", "paper/search.yaml", "ablations/full.yaml",
                "ablations/no-guidance-strict.yaml"):  # fmt: skip
        before = load_recipe(REPO / "recipes" / rel)
        after = load_recipe(tmp_path / "recipes" / rel)
        assert to_dict(after) == to_dict(before), rel


def test_paper_recipe_values_are_the_method_sections():
    """A few numbers as docs/method.md states them (§1 scene, §2 insert task, §6 learning,
    §7 budget)."""
    cfg = load_recipe(PAPER / "insert.yaml")
    g = cfg.sim.geometry
    assert (g.peg_diameter, g.hole_diameter, g.hole_depth) == (0.02495, 0.025, 0.036)
    assert (g.chamfer_depth, g.chamfer_top_diameter, g.goal_depth) == (0.002, 0.04, 0.0285)
    assert (g.hole_diameter - g.peg_diameter) / 2 == pytest.approx(25e-6)  # 0.025 mm
    assert cfg.sim.contact.friction == 0.05 and cfg.sim.control.max_linear_speed == 0.05
    assert cfg.phase == "insert"
    assert (cfg.insert.control_period, cfg.insert.max_steps) == (0.005, 450)  # 2.25 s
    assert (cfg.insert.start_lateral, cfg.insert.start_tilt_deg) == (0.001, 2.0)
    assert cfg.insert.start_z == pytest.approx(0.0285)  # derived: the chamfer top
    loss, replay, guidance = cfg.train.loss, cfg.train.replay, cfg.train.guidance
    assert loss.normalized_return and loss.normalized_gamma == 99.0
    assert loss.guide_bc and loss.guide_bc_descent_weight == 0.02
    assert loss.loss_function == "smooth_l1"
    assert (replay.capacity, replay.batch_size) == (1_000_000, 1024)
    assert (guidance.epsilon, guidance.threshold, guidance.passes_to_halve) == (0.5, 5, 3)
    assert guidance.test_episodes == 10
    assert cfg.train.pretrain.actor and cfg.train.pretrain.critic
    assert cfg.train.pretrain.samples == 50_000 and cfg.train.pretrain.done_reward == 0.7
    assert cfg.train.collector.total_frames == 36_000 and cfg.train.eval.episodes == 100
    assert cfg.train.selection.every_frames == 0  # the paper's final actor is evaluated
    search = load_recipe(PAPER / "search.yaml")
    assert search.phase == "search" and (search.search.control_period, search.search.max_steps) == (
        0.05,
        20,
    )
    assert search.train.loss.guide_bc_descent_weight == 1.0
    assert search.sim == cfg.sim  # the same scene


def test_no_guidance_variants_differ_only_in_the_anchor():
    def cfg(v: str) -> RecipeConfig:
        return load_recipe(REPO / "recipes" / "ablations" / f"{v}.yaml")

    kept, strict = cfg("no-guidance"), cfg("no-guidance-strict")
    assert kept.train.guidance.epsilon == strict.train.guidance.epsilon == 0.0
    assert kept.train.loss.guide_bc and not strict.train.loss.guide_bc
    a = flatten(to_dict(dataclasses.replace(kept, name="x")))
    b = flatten(to_dict(dataclasses.replace(strict, name="x")))
    assert {k for k in a if a[k] != b[k]} == {"train.loss.guide_bc"}
