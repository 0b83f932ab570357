"""Experiments through `pegrl.core.dispatch`: the units of an ablation matrix, an evaluation grid
and a noise sweep give the same results wherever they run.

On a local Ray instance of two CPUs (`ray.init(num_cpus=2)`, module-scoped; skipped without
the ray package), `--ray auto` joining it:
- an ablation pair (two tiny synchronous runs, train.device=cpu) trained as Ray tasks ends
  with the same final_eval.json and the same learning curve (metrics.csv without its
  timings) as the same pair trained here one after the other;
- an evaluation grid (2 conditions x the shipped insert policy and the guide) gives, cell
  by cell, the same per-episode records on Ray as in this process, and `pegrl eval --grid
  --ray` writes the figures those records give;
- a noise sweep through Ray, and through two local worker processes (`--jobs 2`), writes
  the same JSON and force traces as in this process;
- a unit that raises is one line naming the unit (`PegrlError`; exit 2 from the CLI).
"""

from __future__ import annotations

import csv
import functools
import json
import sys
import time
from pathlib import Path

import pytest
import yaml

from pegrl.cli import main
from pegrl.core.dispatch import HERE, Placement, dispatch, one_line, runtime_env
from pegrl.errors import PegrlError
from pegrl.evaluation.grid import Cell, condition_policies, grid_summary, load_grid, play_cell
from pegrl.experiments.ablations import execute, plan
from pegrl.policies.sources import load_policy

REPO = Path(__file__).resolve().parents[1]
RAY = Placement(ray="auto")
SHORT = "insert.max_steps=12"  # a few steps per episode: the tests are about where units run
GRID = """\
episodes: 2
seed: 31
conditions:
  - name: nominal
  - name: friction-0.2
    overrides: {sim.contact.friction: 0.2}
"""


def test_placement_options_are_checked_in_one_line() -> None:
    with pytest.raises(PegrlError, match=r"--jobs 0: must be >= 1"):
        Placement(jobs=0)
    with pytest.raises(PegrlError, match="--jobs is for this machine, --ray for Ray"):
        Placement(jobs=2, ray="auto")
    with pytest.raises(PegrlError, match="--ray needs local, auto or a cluster address"):
        Placement(ray=" ")
    assert (HERE.describe(), Placement(jobs=3).describe(), RAY.describe()) == (
        "this process",
        "3 local workers",
        "Ray (auto)",
    )


def test_ray_without_the_package_is_one_line_naming_the_extra(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` fails as when not installed
    with pytest.raises(PegrlError, match=r"--ray needs the ray package \(pip install"):
        dispatch(int, ["1"], ["one"], RAY, desc="test", progress=False)


def test_units_in_this_process_keep_their_order_and_a_failure_names_its_unit() -> None:
    ended = []
    out = dispatch(
        int, ["3", "-4"], ["three", "minus four"], desc="test", progress=False,
        on_result=lambda i, r: ended.append((i, r)),
    )  # fmt: skip
    assert out == [3, -4] and ended == [(0, 3), (1, -4)]
    with pytest.raises(PegrlError) as err:
        dispatch(int, ["3", "x"], ["three", "unit x"], desc="test", progress=False)
    assert str(err.value) == (
        "test: unit x failed: ValueError: invalid literal for int() with base 10: 'x'"
    )
    assert one_line(PegrlError("a\nb")) == "a"


def test_a_stop_from_on_result_starts_nothing_more_and_keeps_the_units_in_flight() -> None:
    # the ablation driver's answer to an interrupted run: KeyboardInterrupt from on_result.
    # Units sleep 0.2 s and 0.5 s in two threads: the first ends while the second runs.
    ended = []

    def stop(i: int, result: None) -> None:
        ended.append(i)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        dispatch(
            time.sleep, [0.2, 0.5, 0.0], ["a", "b", "c"], Placement(jobs=2), desc="test",
            on_result=stop, in_threads=True, progress=False,
        )  # fmt: skip
    assert ended == [0, 1]  # the one in flight waited for and recorded, the third not started


def test_the_ray_runtime_env_leads_with_this_pegrl(monkeypatch) -> None:
    monkeypatch.setenv("PYTHONPATH", "/elsewhere")
    monkeypatch.setenv("WANDB_MODE", "offline")
    env = runtime_env()["env_vars"]
    assert env["PYTHONPATH"].split(":") == [str(REPO), "/elsewhere"]
    assert env["WANDB_MODE"] == "offline"


@pytest.mark.slow
def test_a_ray_task_that_raises_is_one_line_naming_the_unit(local_ray) -> None:
    with pytest.raises(PegrlError) as err:
        dispatch(int, ["3", "x"], ["three", "unit x"], RAY, desc="test", progress=False)
    assert str(err.value) == (
        "test: unit x failed: ValueError: invalid literal for int() with base 10: 'x'"
    )


def _tiny_variants(folder: Path) -> Path:
    """Two ablation variants as tiny synchronous runs (bit-reproducible on the CPU)."""
    folder.mkdir()
    tiny = {
        "base": str(REPO / "recipes" / "smoke.yaml"),
        "train": {
            "collector": {"sync": True, "total_frames": 240},
            "pretrain": {"steps": 20},
            "threads": 1,
            "device": "cpu",
            "logger": {"backend": "none"},
        },
    }
    for variant in ("full", "uniform-replay"):
        (folder / f"{variant}.yaml").write_text(yaml.safe_dump(tiny))
    return folder


def _learning(run: Path) -> list[tuple[str, ...]]:
    """metrics.csv without its timings: step, updates, episodes, key, value."""
    with (run / "metrics.csv").open() as f:
        rows = list(csv.DictReader(f))
    keep = ("step", "updates", "episodes", "key", "value")
    return [tuple(r[k] for k in keep) for r in rows if not r["key"].startswith("time/")]


@pytest.mark.slow
def test_an_ablation_pair_on_ray_trains_what_it_trains_here(local_ray, tmp_path) -> None:
    recipes = _tiny_variants(tmp_path / "recipes")
    finals, curves = {}, {}
    for where, ray in (("here", None), ("ray", "auto")):
        runs, results = tmp_path / f"runs-{where}", tmp_path / f"results-{where}"
        planned = plan(["full", "uniform-replay"], [0], runs, recipes, results_dir=results, ray=ray)
        assert execute(planned, runs, progress=False, results_dir=results, ray=ray) == 0
        finals[where] = {
            p.name: json.loads((p / "final_eval.json").read_text())
            for p in sorted(results.glob("abl-*"))
        }
        curves[where] = {p.name: _learning(p) for p in sorted(results.glob("abl-*"))}
        if ray is not None:  # on Ray the commands name absolute paths, one learner thread each
            assert all(str(p.run_dir).startswith(str(runs.resolve())) for p in planned)
            assert all("train.threads=1" in p.command for p in planned)
    assert sorted(finals["here"]) == ["abl-full-s0", "abl-uniform-replay-s0"]
    # the runs learned (updates past pretraining)
    assert all(final["updates"] > 0 for final in finals["here"].values())
    assert finals["ray"] == finals["here"]
    assert curves["ray"] == curves["here"]
    assert len(curves["here"]["abl-full-s0"]) > 10


def _grid_cells(tmp_path: Path) -> tuple[list[Cell], str]:
    path = tmp_path / "grid.yaml"
    path.write_text(GRID)
    grid = load_grid(path)
    policy = load_policy("models/insert", "insert").with_overrides([SHORT])
    pairs = condition_policies(grid, policy)
    return [Cell(c.name, k, p) for c, p in pairs for k in ("policy", "guide")], str(path)


@pytest.mark.slow
def test_a_grid_on_ray_plays_the_episodes_it_plays_here(local_ray, tmp_path) -> None:
    cells, path = _grid_cells(tmp_path)
    play = functools.partial(play_cell, episodes=2, seed=31)
    here = [play(cell) for cell in cells]
    remote = dispatch(play, cells, [c.name for c in cells], RAY, desc="grid", progress=False)
    assert [[r.seed for r in records] for records in here] == [[31, 32]] * 4
    assert remote == here  # every field of every episode record
    # the policy and the guide act differently (the cells are not all one cell)
    assert here[0] != here[1]

    out = tmp_path / "out"
    argv = ["grid", "run", "models/insert", path, "--out", str(out), SHORT, "--ray", "auto"]
    assert main(argv) == 0
    written = json.loads((out / "grid.json").read_text())
    assert [c["name"] for c in written["conditions"]] == ["nominal", "friction-0.2"]
    for k, cell in enumerate(cells):
        condition = written["conditions"][k // 2]
        assert condition["results"][cell.controller] == grid_summary(here[k])


def _sweep(out: Path, *extra: str) -> int:
    argv = ["eval", "guide", "--phase", "insert", "--episodes", "2", "--seed", "7", SHORT]
    return main([*argv, "--out", str(out), *extra, "--noise-sweep", "gaussian:force:0,2"])


def _written(out: Path) -> dict[str, str]:
    folder = out / "robustness"
    return {p.name: p.read_text() for p in sorted(folder.iterdir())}


@pytest.mark.slow
def test_a_noise_sweep_on_ray_or_local_workers_equals_this_process(local_ray, tmp_path) -> None:
    assert _sweep(tmp_path / "here") == 0
    assert _sweep(tmp_path / "ray", "--ray", "auto") == 0
    assert _sweep(tmp_path / "jobs", "--jobs", "2") == 0
    here = _written(tmp_path / "here")
    assert sorted(here) == ["guide-gaussian-force-2.csv", "guide-none.csv", "guide.json"]
    settings = json.loads(here["guide.json"])["settings"]
    assert [s["setting"] for s in settings] == ["none", "gaussian-force-2"]
    # the sensor noise reaches the guide's actions, so the two settings' episodes differ
    assert here["guide-none.csv"] != here["guide-gaussian-force-2.csv"]
    assert _written(tmp_path / "ray") == here
    assert _written(tmp_path / "jobs") == here


@pytest.mark.slow
def test_a_setting_that_fails_on_ray_is_one_line_and_exit_2(local_ray, tmp_path, capsys) -> None:
    # without the sensor-noise transform a force-noise setting cannot be built: the
    # setting's unit raises in its Ray task, after the noise-free one ran
    rc = _sweep(tmp_path / "bad", "--set", "env.transforms=[scale]", "--ray", "auto")
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("pegrl: error: robustness: setting gaussian-force-2 failed: ")
    assert "needs 'sensor_noise' in env.transforms" in err


def test_jobs_and_ray_go_with_units_only(capsys) -> None:
    assert main(["eval", "models/insert", "--jobs", "2"]) == 2
    assert "--jobs goes with --noise" in capsys.readouterr().err
    assert main(["ablations", "--ray", "auto", "--jobs", "2", "--dry-run"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--jobs is for this machine, --ray for Ray" in err and "\n" not in err
