"""The recipe API: loading, overrides, geometry-derived defaults, validation at load, and the
field documentation behind `pegrl train --help-config`."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from pegrl.config import (
    RecipeConfig,
    load_recipe,
    recipe_from_dict,
    resolve_recipe,
    to_dict,
    with_overrides,
)
from pegrl.config.docs import field_docs, format_field_docs
from pegrl.config.recipes import LEGACY_FT_NOISE_WARNING
from pegrl.errors import PegrlError, PegrlWarning


def test_goal_depth_is_written_once_and_moves_what_depends_on_it() -> None:
    cfg = load_recipe()
    assert cfg.sim.geometry.goal_depth == 0.0285
    # the chamfer top sits at z = goal_depth in the task frame (origin at the goal)
    assert cfg.insert.start_z == cfg.search.success_z == 0.0285
    assert cfg.insert.reward.depth_max == 0.0285
    assert cfg.insert.observation_scale[0] == pytest.approx(1 / 0.0285)
    deeper = load_recipe(None, ["sim.geometry.goal_depth=0.03"])
    assert deeper.insert.start_z == deeper.search.success_z == 0.03
    assert deeper.insert.reward.depth_max == 0.03
    assert deeper.insert.observation_scale[0] == pytest.approx(1 / 0.03)
    # an override of a loaded recipe re-derives too, and leaves the original alone
    moved = with_overrides(cfg, {"sim.geometry.goal_depth": 0.03})
    assert moved.insert.start_z == 0.03 and cfg.insert.start_z == 0.0285


def test_an_explicit_value_wins_over_the_derived_one() -> None:
    cfg = load_recipe(None, ["insert.start_z=0.028", "sim.geometry.goal_depth=0.03"])
    assert cfg.insert.start_z == 0.028
    assert cfg.search.success_z == 0.03
    assert "insert.start_z" not in cfg.derived_keys


def test_saved_recipes_are_explicit() -> None:
    # a run's config.yaml (and a shipped policy's recipe) holds the numbers it ran with
    data = to_dict(load_recipe())
    assert data["insert"]["start_z"] == 0.0285
    assert recipe_from_dict(data, "test").insert.start_z == 0.0285
    # ... and a geometry override of a saved recipe moves the derived values along
    moved = with_overrides(recipe_from_dict(data, "test"), ["sim.geometry.goal_depth=0.03"])
    assert moved.insert.start_z == moved.search.success_z == 0.03
    assert moved.insert.observation_scale[0] == pytest.approx(1 / 0.03)


def test_overrides_as_strings_or_mapping_agree() -> None:
    cfg = load_recipe("recipes/insert.yaml")
    a = with_overrides(cfg, ["train.replay.batch_size=256", "env.force_noise.bias=0.5"])
    b = with_overrides(cfg, {"train.replay.batch_size": 256, "env__force_noise__bias": 0.5})
    assert to_dict(a) == to_dict(b)
    assert a.train.replay.batch_size == 256 and a.env.force_noise.bias == 0.5
    assert with_overrides(cfg, []) is cfg
    assert resolve_recipe(cfg) is cfg


@pytest.mark.parametrize(
    ("override", "named"),
    [
        ("train.guidance.passes_to_halve=0", "passes_to_halve"),
        ("train.loss.policy_delay=0", "policy_delay"),
        ("train.loss.actor_lr=-1", "actor_lr"),
        ("train.loss.gamma=2", "gamma"),
        ("train.network.actor_hidden=[]", "actor_hidden"),
        ("sim.contact.solref=[0.001]", "solref"),
        ("sim.contact.friction=nan", "friction"),
        ("sim.physics.cone=foo", "cone"),
        ("sim.physics.integrator=foo", "integrator"),
        ("insert.max_linear_speed=0", "insert.max_linear_speed"),
        ("search.max_linear_speed=-0.05", "search.max_linear_speed"),
        ("train.logger.backend=tensorboardx", "backend"),
        ("sim.geometry.goal_depth=0.04", "goal_depth"),
        ("train.no_such_key=1", "train.no_such_key"),
        ("train.collector.workers=0", "train.collector.workers"),
        # smoke's 60 frames per batch do not split into 7 equal worker shares
        ("train.collector.workers=7", "train.collector.frames_per_batch"),
        ("train.collector.backend=dask", "train.collector.backend"),
        ("train.collector.ray_address=''", "train.collector.ray_address"),
        ("train.device=tpu", "train.device"),
        ("train.cuda_graph=true train.device=cpu", "train.cuda_graph"),
        ("train.compile=true train.cuda_graph=true train.device=cuda", "train.compile"),
        ("env.history=0", "env.history"),
        ("env.history=17", "env.history"),
        ("train.loss.guide_bc_schedule=linear", "train.loss.guide_bc_schedule"),
        ("train.loss.guide_bc_slower_weight=-0.5", "train.loss.guide_bc_slower_weight"),
        # the epsilon schedule divides by the initial epsilon
        (
            "train.loss.guide_bc_schedule=epsilon train.guidance.epsilon=0",
            "train.loss.guide_bc_schedule",
        ),
    ],
)
def test_bad_values_fail_at_load_naming_the_key(override: str, named: str, tiny_recipe) -> None:
    with pytest.raises(PegrlError, match=named.replace(".", r"\.")):
        tiny_recipe(override.split())


def test_collector_workers_split_the_batch(tiny_recipe) -> None:
    """60 frames per batch: 2, 3, 4, 5 and 6 workers take equal shares, 7 cannot."""
    for workers in (2, 3, 4, 5, 6):
        cfg = tiny_recipe([f"train.collector.workers={workers}"])
        assert cfg.train.collector.frames_per_batch % cfg.train.collector.workers == 0
    cfg = load_recipe(None, ["train.collector.backend=ray", "train.collector.ray_address=auto"])
    assert (cfg.train.collector.backend, cfg.train.collector.ray_address) == ("ray", "auto")


def test_bad_recipe_files(tmp_path: Path) -> None:
    loop = tmp_path / "loop.yaml"
    loop.write_text("base: loop.yaml\nseed: 1\n")
    with pytest.raises(PegrlError, match="loops back"):
        load_recipe(loop)
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    with pytest.raises(PegrlError, match="empty"):
        load_recipe(empty)
    latin = tmp_path / "latin.yaml"
    latin.write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(PegrlError, match="UTF-8"):
        load_recipe(latin)


def test_a_rejected_recipe_leaves_no_run_folder(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "pegrl", "train", "recipes/smoke.yaml",
         "train.guidance.passes_to_halve=0", "--runs-dir", str(tmp_path)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2
    assert "passes_to_halve" in proc.stderr and "Traceback" not in proc.stderr
    assert not any(tmp_path.iterdir())


def test_every_recipe_key_is_documented() -> None:
    fields = field_docs()
    keys = [f.key for f in fields]
    assert len(keys) == len(set(keys))
    assert "train.replay.batch_size" in keys and "sim.geometry.goal_depth" in keys
    assert [f.key for f in fields if not f.doc] == []
    derived = {f.key for f in fields if f.derived}
    assert derived == set(RecipeConfig().derived_keys)
    assert all(f.default is None for f in fields if f.derived)
    text = format_field_docs(fields)
    assert "insert.start_z (float | None, default derived from the geometry)" in text
    assert "train.collector.ray_address (str | None, default None)" in text


def test_help_config_lists_every_key() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "pegrl", "train", "--help-config"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    listed = [line.split(" (")[0] for line in proc.stdout.splitlines() if not line.startswith(" ")]
    assert listed == [f.key for f in field_docs()]


# ---------------------------------------------------------------- env.ft_noise, the old name


def test_old_ft_noise_group_loads_as_force_and_torque_with_one_warning(tmp_path) -> None:
    # a run config.yaml written before forces and torques had their own groups
    old = tmp_path / "config.yaml"
    old.write_text(
        "env:\n  ft_noise:\n    gaussian_std: 0.5\n    uniform_half_width: 0.25\n    bias: 1.0\n"
    )
    with pytest.warns(PegrlWarning, match="env.ft_noise is the old name") as caught:
        cfg = load_recipe(old)
    assert len(caught) == 1
    for group in (cfg.env.force_noise, cfg.env.torque_noise):  # the same numbers, both
        assert (group.gaussian_std, group.uniform_half_width, group.bias) == (0.5, 0.25, 1.0)
    assert cfg.env.position_noise.bias == 0.0 and cfg.env.action_noise.bias == 0.0
    assert "ft_noise" not in to_dict(cfg)["env"]  # saved again under the new names


def test_old_ft_noise_override_yields_to_a_new_group_named_with_it() -> None:
    with pytest.warns(PegrlWarning):
        cfg = load_recipe(None, ["env.ft_noise.bias=1.0", "env.torque_noise.bias=0.05"])
    assert cfg.env.force_noise.bias == 1.0 and cfg.env.torque_noise.bias == 0.05
    with pytest.warns(PegrlWarning):
        moved = with_overrides(load_recipe(), {"env.ft_noise.gaussian_std": 2.0})
    assert moved.env.force_noise.gaussian_std == moved.env.torque_noise.gaussian_std == 2.0
    with pytest.raises(PegrlError, match="env.ft_noise must be a mapping"):
        load_recipe(None, ["env.ft_noise=3"])


def test_every_saved_run_config_loads(recwarn) -> None:
    # results/**/config.yaml predate the split: each loads, ft_noise on both groups
    import yaml

    paths = sorted(Path("results").glob("**/config.yaml"))
    assert paths
    for path in paths:
        old = yaml.safe_load(path.read_text())["env"].get("ft_noise")
        cfg = load_recipe(path)
        if old is not None:
            assert to_dict(cfg)["env"]["force_noise"] == old == to_dict(cfg)["env"]["torque_noise"]


def test_cli_prints_the_old_name_warning_on_one_line(capsys) -> None:
    from pegrl.cli import main

    argv = ["eval", "guide", "--phase", "insert", "--episodes", "1", "insert.max_steps=2"]
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        warnings.resetwarnings()  # the registry of earlier tests must not hide it
        assert main([*argv, "env.ft_noise.bias=0.5", "--json"]) == 0
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if "ft_noise" in line]
    assert lines == [f"pegrl: warning: {LEGACY_FT_NOISE_WARNING}"]
