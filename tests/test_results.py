"""Results as data (pegrl.runs.results, `pegrl results collect`) and the ablation driver around
it: skipping what results/ holds, collecting what it finishes, its log, parallel runs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from pegrl.cli import main
from pegrl.errors import PegrlError
from pegrl.experiments.ablations import PlannedRun, execute, plan
from pegrl.runs.results import DRIVER_LOG, collect_run, read_log

REPO = Path(__file__).resolve().parents[1]


def _finished_run(runs: Path, name: str = "abl-full-s0", seed: int = 0) -> Path:
    """A finished run folder: the small files, and the big ones results/ must not copy."""
    d = runs / name
    (d / "robustness").mkdir(parents=True)
    (d / "wandb" / "offline-run").mkdir(parents=True)
    (d / "config.yaml").write_text(yaml.safe_dump({"name": name, "seed": seed}))
    (d / "run.yaml").write_text("sessions: []\n")
    (d / "metrics.csv").write_text("step,updates,episodes,wall_time,key,value\n0,0,0,0.1,x,1\n")
    (d / "final_eval.json").write_text(json.dumps({"success_rate": 1.0, "episodes": 100}))
    (d / "checkpoint.pt").write_bytes(b"\0" * 4096)
    (d / "wandb" / "offline-run" / "run.wandb").write_bytes(b"w")
    (d / ".lock").write_text("123")
    return d


def _tree(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def test_collect_copies_the_small_files_only(tmp_path: Path):
    run = _finished_run(tmp_path / "runs")
    (run / "robustness" / "actor.json").write_text('{"settings": []}')
    (run / "robustness" / "actor-none.csv").write_text("step,time_s\n1,0.005\n")
    done = collect_run(run, tmp_path / "results")
    assert done.action == "new" and done.path == tmp_path / "results" / "abl-full-s0"
    copied = _tree(done.path)
    assert sorted(copied) == [
        "config.yaml", "final_eval.json", "metrics.csv", "robustness/actor-none.csv",
        "robustness/actor.json", "run.yaml",
    ]  # fmt: skip
    assert all(copied[k] == (run / k).read_bytes() for k in copied)
    # no temporary folder left beside it
    assert [p.name for p in (tmp_path / "results").iterdir()] == ["abl-full-s0"]
    assert oct(done.path.stat().st_mode & 0o777) == oct(0o777 & ~0o022)


def test_collect_the_same_run_again_adds_refreshes_and_keeps(tmp_path: Path):
    run = _finished_run(tmp_path / "runs")
    results = tmp_path / "results"
    collect_run(run, results)
    assert collect_run(run, results).action == "unchanged"
    # a noise evaluation made later is added; the copy keeps what the folder lost
    (run / "robustness" / "actor.json").write_text('{"settings": [1]}')
    (run / "run.yaml").unlink()
    done = collect_run(run, results)
    assert done.action == "updated"
    copy = results / "abl-full-s0"
    assert (copy / "robustness" / "actor.json").read_text() == '{"settings": [1]}'
    assert (results / "abl-full-s0" / "run.yaml").read_text() == "sessions: []\n"


def test_collect_refuses_another_run_without_force(tmp_path: Path, capsys):
    run = _finished_run(tmp_path / "runs")
    results = tmp_path / "results"
    collect_run(run, results)
    before = _tree(results / "abl-full-s0")
    # the same name trained again (e.g. on another machine): other metrics
    other = _finished_run(tmp_path / "elsewhere")
    (other / "metrics.csv").write_text("step,updates,episodes,wall_time,key,value\n0,0,0,0.1,x,2\n")
    with pytest.raises(PegrlError, match=r"holds another run \(metrics.csv differ"):
        collect_run(other, results)
    assert _tree(results / "abl-full-s0") == before
    argv = ["results", "collect", str(other), "--results-dir", str(results)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--force" in err
    assert main([*argv, "--force"]) == 0
    assert "replaced" in capsys.readouterr().out
    assert (results / "abl-full-s0" / "metrics.csv").read_bytes() == (
        other / "metrics.csv"
    ).read_bytes()


def test_collect_refuses_an_unfinished_run(tmp_path: Path, capsys):
    run = _finished_run(tmp_path / "runs")
    (run / "final_eval.json").unlink()
    assert main(["results", "collect", str(run), "--results-dir", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip()
    assert "not finished" in err and "\n" not in err
    assert not (tmp_path / "r" / "abl-full-s0").exists()


def test_plan_skips_results_collects_finished_and_adds_threads_for_jobs(tmp_path: Path):
    runs, results = tmp_path / "runs", tmp_path / "results"
    collect_run(_finished_run(runs, "abl-full-s0", 0), results)
    _finished_run(runs, "abl-full-s1", 1)  # finished here, not yet in results/
    planned = plan(["full"], [0, 1, 2], runs, results_dir=results, jobs=2)
    assert [p.action for p in planned] == ["skip", "collect", "train"]
    assert planned[2].command[-3:] == ["train.threads=1", "--runs-dir", str(runs)]
    one = plan(["full"], [2], runs, results_dir=results, jobs=1)[0]
    assert "train.threads=1" not in one.command
    # a run in results/ is skipped even where no run folder exists (another machine)
    assert plan(["full"], [0], tmp_path / "empty", results_dir=results)[0].action == "skip"


def test_driver_collects_finished_runs_and_logs_the_session(tmp_path: Path):
    runs, results = tmp_path / "runs", tmp_path / "results"
    done = _finished_run(runs, "abl-full-s1", 1)
    _finished_run(runs, "abl-full-s2", 2)
    planned = [
        PlannedRun("full", 0, "abl-full-s0", runs / "abl-full-s0", "skip"),
        # a child that exits 0 at once stands in for the training run of a finished folder
        PlannedRun("full", 1, "abl-full-s1", done, "train", ["--version"]),
        PlannedRun("full", 2, "abl-full-s2", runs / "abl-full-s2", "collect"),
        # exit 0 but nothing finished: not collected, counted as failed
        PlannedRun("full", 3, "abl-full-s3", runs / "abl-full-s3", "train", ["--version"]),
    ]
    rc = execute(planned, runs, progress=False, results_dir=results, jobs=2, argv=["pegrl", "x"])
    assert rc == 1
    assert sorted(p.name for p in results.iterdir()) == ["abl-full-s1", "abl-full-s2", DRIVER_LOG]
    log = read_log(results)
    assert [r["event"] for r in log] == ["session-start", "run", "run", "session-end"]
    start, end = log[0], log[-1]
    assert start["jobs"] == 2 and start["command"] == "pegrl x" and start["machine"]["cpu"]
    assert end["returncode"] == 1 and end["session"] == start["session"]
    runs_logged = {r["run"]: r for r in log if r["event"] == "run"}
    assert set(runs_logged) == {"abl-full-s1", "abl-full-s3"}
    for r in runs_logged.values():
        assert r["returncode"] == 0 and r["wall_s"] >= 0 and r["ended"] >= r["started"]


def test_driver_rejects_zero_jobs(tmp_path: Path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["ablations", "--jobs", "0", "--dry-run"])
    assert exit_.value.code == 2 and "--jobs: must be >= 1" in capsys.readouterr().err
    with pytest.raises(PegrlError, match="--jobs 0: must be >= 1"):
        execute([], tmp_path, results_dir=tmp_path, jobs=0)


@pytest.mark.slow
def test_two_jobs_give_the_same_runs_as_one(tmp_path: Path):
    """Two tiny synchronous runs trained two at a time end with the same final_eval.json
    as when trained one after the other (sync mode is bit-reproducible per seed)."""
    recipes = tmp_path / "recipes"
    recipes.mkdir()
    tiny = {
        "base": str(REPO / "recipes" / "smoke.yaml"),
        "train": {
            "collector": {"sync": True, "total_frames": 300},
            "pretrain": {"steps": 20},
            "threads": 1,
        },
    }
    for variant in ("full", "uniform-replay"):
        (recipes / f"{variant}.yaml").write_text(yaml.safe_dump(tiny))
    finals = {}
    for jobs in (1, 2):
        runs, results = tmp_path / f"runs{jobs}", tmp_path / f"results{jobs}"
        variants = ["full", "uniform-replay"]
        planned = plan(variants, [0], runs, recipes, results_dir=results, jobs=jobs)
        assert execute(planned, runs, progress=False, results_dir=results, jobs=jobs) == 0
        finals[jobs] = {
            p.name: json.loads((p / "final_eval.json").read_text())
            for p in sorted(results.glob("abl-*"))
        }
    assert sorted(finals[1]) == ["abl-full-s0", "abl-uniform-replay-s0"]
    assert finals[2] == finals[1]
    # with 2 jobs the runs overlapped: each started before the other ended
    a, b = (r for r in read_log(tmp_path / "results2") if r["event"] == "run")
    assert a["started"] <= b["ended"] and b["started"] <= a["ended"]
    commands = " ".join(r["command"] for r in read_log(tmp_path / "results2") if "run" in r)
    assert commands.count("train.threads=1") == 2
