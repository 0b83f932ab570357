"""From a directory that holds no recipes/ or models/, the names the README gives
(`recipes/smoke.yaml`, `recipes/grids/nominal.yaml`, `models/insert`) resolve to the packaged
files (`pegrl.core.resources.locate`); a file of the working directory wins, and a name that
is nowhere stays a one-line error."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from pegrl.core.resources import data_root, locate

ROOT = Path(__file__).resolve().parent.parent


def _pegrl(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PEGRL_PROGRESS": "off"}
    return subprocess.run([sys.executable, "-m", "pegrl", *args], capture_output=True,
                          text=True, timeout=120, env=env, cwd=cwd)  # fmt: skip


def test_locate_prefers_the_working_directory(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert locate("recipes/smoke.yaml") == data_root() / "recipes" / "smoke.yaml"
    assert locate("models/insert") == data_root() / "models" / "insert"
    (tmp_path / "recipes").mkdir()
    (tmp_path / "recipes" / "smoke.yaml").write_text("name: mine\n")
    assert locate("recipes/smoke.yaml") == Path("recipes/smoke.yaml")  # the user's own
    assert locate("recipes/none.yaml") == Path("recipes/none.yaml")  # nowhere: as given
    assert locate("smoke.yaml") == Path("smoke.yaml")  # not inside a data folder


def test_load_recipe_and_grid_by_packaged_name(tmp_path: Path, monkeypatch) -> None:
    from pegrl.config import load_recipe
    from pegrl.evaluation.grid import load_grid

    monkeypatch.chdir(tmp_path)
    cfg = load_recipe("recipes/smoke.yaml")
    assert (cfg.name, cfg.train.collector.total_frames) == ("smoke", 1200)
    grid = load_grid("recipes/grids/nominal.yaml")
    assert (grid.episodes, grid.seed, [c.name for c in grid.conditions]) == (
        200,
        500000,
        ["nominal"],
    )


def test_train_finds_the_packaged_smoke_recipe(tmp_path: Path) -> None:
    """The recipe loads (its name is `smoke`): the existing run folder is what is refused."""
    (tmp_path / "runs" / "smoke").mkdir(parents=True)
    (tmp_path / "runs" / "smoke" / "config.yaml").write_text("name: smoke\n")
    done = _pegrl(["train", "recipes/smoke.yaml"], tmp_path)
    assert done.returncode == 2
    assert done.stderr == (
        "pegrl: error: runs/smoke already exists: resume it with `pegrl train --resume "
        "runs/smoke`, pick another name=..., or pass --overwrite\n"
    )


def test_missing_recipe_is_still_one_line(tmp_path: Path) -> None:
    done = _pegrl(["train", "recipes/nosuch.yaml"], tmp_path)
    assert (done.returncode, done.stderr) == (
        2,
        "pegrl: error: recipe file not found: recipes/nosuch.yaml\n",
    )


@pytest.mark.slow
def test_grid_run_of_packaged_policy_and_grid(tmp_path: Path) -> None:
    """`pegrl grid run models/insert recipes/grids/nominal.yaml` from an empty folder (two
    episodes of the shipped actor, about 6 s)."""
    args = ["grid", "run", "models/insert", "recipes/grids/nominal.yaml", "--out", "out",
            "--episodes", "2", "--controllers", "policy"]  # fmt: skip
    done = _pegrl(args, tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == (
        "pegrl: 1 condition(s) x 1 controller(s) x 2 episodes in out/ (grid.json, grid.md, "
        "grid.png)"
    )
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "grid.json",
        "grid.md",
        "grid.png",
    ]
