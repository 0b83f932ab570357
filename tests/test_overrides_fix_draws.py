"""An override of a value the recipe randomises takes effect (`pegrl.config.with_overrides`,
`RANDOMIZED_BY`): `sim.contact.friction=0.3` on a recipe with a `sim.randomize.friction`
range plays friction 0.3 in every episode (read back from the compiled physics), the other
draws go on, and one warning line says so; `--nominal` draws nothing; the evaluation JSON
records the scene it played."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from pegrl.cli import main
from pegrl.config import load_recipe, with_overrides
from pegrl.envs.factory import make_env
from pegrl.errors import PegrlWarning
from pegrl.sim.randomize import scene_of

SHIPPED = "recipes/insert.yaml"
"""Randomises friction [0.02, 0.45], clearance [10, 100] um, tilt, offset, mass, biases."""


def _frictions(env, episodes: int) -> tuple[list[float], list[float]]:
    """Per episode: the peg geom's compiled sliding friction and the drawn clearance."""
    task = env.base_env.task
    friction, clearance = [], []
    for _ in range(episodes):
        env.reset()
        physics = env.base_env.composer_env.physics
        friction.append(float(physics.bind(task._peg.geom).friction[0]))
        clearance.append(float(task.randomized.get("clearance", np.nan)))
    return friction, clearance


def test_the_shipped_recipe_redraws_friction_without_an_override() -> None:
    env = make_env("insert", SHIPPED, seed=61000)
    friction, _ = _frictions(env, 4)
    assert len(set(friction)) == 4 and all(0.02 <= f <= 0.45 for f in friction)


def test_a_friction_override_plays_that_friction_in_every_episode() -> None:
    with pytest.warns(PegrlWarning) as caught:
        env = make_env("insert", SHIPPED, seed=61000, **{"sim.contact.friction": 0.3})
    (message,) = [str(w.message) for w in caught]
    assert message == (
        "sim.contact.friction=0.3 fixes a quantity the recipe randomises: "
        "sim.randomize.friction (drawn from [0.02, 0.45]) is off for this run"
    )
    assert "\n" not in message
    friction, clearance = _frictions(env, 4)
    assert friction == [0.3] * 4  # MuJoCo's geom value, every episode
    # only friction's draw is off: the clearance still draws in [10, 100] um
    assert len(set(clearance)) == 4 and all(1e-5 <= c <= 1e-4 for c in clearance)
    assert env.recipe.sim.randomize.friction is None
    assert env.recipe.sim.randomize.clearance == [1e-5, 1e-4]


def test_an_override_of_the_draw_itself_is_taken_as_given() -> None:
    cfg = load_recipe(SHIPPED)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning
        both = with_overrides(
            cfg, ["sim.contact.friction=0.3", "sim.randomize.friction=[0.1, 0.2]"]
        )
        paper = load_recipe("recipes/paper/insert.yaml")
        plain = with_overrides(paper, ["sim.contact.friction=0.3"])
    assert both.sim.randomize.friction == [0.1, 0.2]
    assert plain.sim.contact.friction == 0.3 and plain.sim.randomize.friction is None


@pytest.mark.parametrize(
    ("override", "field"),
    [
        ("sim.geometry.hole_diameter=0.02502", "clearance"),
        ("sim.holder.peg_mass=0.3", "peg_mass"),
        ("insert.start_tilt_deg=4", "start_tilt_deg"),
        ("insert.start_lateral=0.002", "start_lateral"),
    ],
)
def test_every_randomised_scene_value_is_fixed_by_its_override(override: str, field: str) -> None:
    with pytest.warns(PegrlWarning, match=f"sim.randomize.{field} "):
        cfg = load_recipe(SHIPPED, [override])
    assert getattr(cfg.sim.randomize, field) is None
    kept = {"friction", "clearance", "peg_mass", "start_tilt_deg", "start_lateral"} - {field}
    assert all(getattr(cfg.sim.randomize, k) is not None for k in kept)


def test_two_diameters_fix_the_clearance_once() -> None:
    with pytest.warns(PegrlWarning) as caught:
        cfg = load_recipe(
            SHIPPED, ["sim.geometry.hole_diameter=0.02502", "sim.geometry.peg_diameter=0.02496"]
        )
    assert len(caught) == 1
    assert cfg.sim.geometry.radial_clearance == pytest.approx(3e-5)
    assert cfg.sim.randomize.clearance is None


def test_a_rigid_holder_override_turns_the_stiffness_draw_off() -> None:
    # the scale needs a compliant holder (a load error otherwise): the override wins
    with pytest.warns(PegrlWarning, match="holder_stiffness_scale"):
        cfg = load_recipe(SHIPPED, ["sim.holder.compliant=false"])
    assert cfg.sim.randomize.holder_stiffness_scale is None
    assert scene_of(cfg)["holder_stiffness_scale"] == "rigid"


def test_the_scene_record_names_fixed_values_and_drawn_ranges() -> None:
    cfg = load_recipe("recipes/paper/insert.yaml")
    # the paper scene, by hand: friction 0.3 (sim.contact), (25.00 - 24.95) / 2 mm
    assert scene_of(cfg) == {
        "friction": cfg.sim.contact.friction,
        "clearance": pytest.approx(2.5e-5),
        "holder_stiffness_scale": 1.0,
        "peg_mass": 0.2,
        "start_tilt_deg": {"per_axis": cfg.insert.start_tilt_deg},
        "start_lateral": {"per_axis": cfg.insert.start_lateral},
        "force_bias": 0.0,
        "torque_bias": 0.0,
    }
    shipped = scene_of(load_recipe(SHIPPED))
    assert shipped["friction"] == [0.02, 0.45] and shipped["start_tilt_deg"] == [0.0, 3.5]


def _eval_json(capsys, *args: str) -> tuple[dict, str]:
    code = main(["eval", "guide", "--phase", "insert", "--recipe", SHIPPED, "--episodes", "2",
                 "--seed", "61000", "--json", *args])  # fmt: skip
    assert code == 0
    out, err = capsys.readouterr()
    return json.loads(out), err


@pytest.mark.slow
def test_eval_records_the_scene_and_says_what_it_fixed(capsys) -> None:
    summary, err = _eval_json(capsys, "sim.contact.friction=0.3")
    assert summary["scene"]["friction"] == 0.3
    assert summary["scene"]["clearance"] == [1e-5, 1e-4]
    warnings_ = [line for line in err.splitlines() if line.startswith("pegrl: warning:")]
    assert warnings_ == [
        "pegrl: warning: sim.contact.friction=0.3 fixes a quantity the recipe randomises: "
        "sim.randomize.friction (drawn from [0.02, 0.45]) is off for this run"
    ]
    nominal, err = _eval_json(capsys, "--nominal")
    assert "warning" not in err
    scene = nominal["scene"]
    assert not any(isinstance(v, list) for v in scene.values())  # nothing drawn
    assert scene["friction"] == load_recipe(SHIPPED).sim.contact.friction


def test_nominal_draws_nothing() -> None:
    """`--nominal`'s overrides: no quantity drawn, the compiled model bit-identical over
    episodes (the randomiser writes nothing), friction the recipe's own."""
    from pegrl.config.sim import nominal_overrides

    cfg = with_overrides(load_recipe(SHIPPED), nominal_overrides())
    assert not any(isinstance(v, list) for v in scene_of(cfg).values())
    env = make_env("insert", cfg, seed=61000)
    env.reset()
    model = env.base_env.composer_env.physics.model
    before = {k: np.array(getattr(model, k)) for k in ("geom_friction", "geom_pos", "body_mass",
                                                       "jnt_stiffness", "dof_damping")}  # fmt: skip
    for _ in range(3):
        td = env.reset()
        assert env.base_env.task.randomized == {}
        assert "randomized" not in td.keys()  # noqa: SIM118
    model = env.base_env.composer_env.physics.model
    for key, value in before.items():
        np.testing.assert_array_equal(getattr(model, key), value, err_msg=key)
    friction, _ = _frictions(env, 2)
    assert friction == [cfg.sim.contact.friction] * 2
