"""What a run records of its environment, and `pegrl runs diff A B` (fast, no training):

- config.yaml stays a recipe that loads back equal, with the recipe's hash on its first
  line; the hash ignores the run's name and follows any other key;
- each session appends one record to run.yaml (commit, packages, CPU, threads);
- the diff names the recipe and environment keys that differ with both values, and the
  first (step, key) of metrics.csv whose values differ beyond --rtol (time/ rows, which
  measure the machine, never count), with the number of rows that agreed before it;
- missing folders are one-line errors; --json is one object.
"""

from __future__ import annotations

import json
from importlib import metadata
from pathlib import Path

import pytest
import yaml

from pegrl.cli import main
from pegrl.config import load_recipe
from pegrl.errors import PegrlError
from pegrl.runs.folder import CONFIG_FILE, MetricsSink
from pegrl.runs.info import (
    RUN_FILE,
    diff_runs,
    read_sessions,
    recipe_hash,
    record_session,
    save_run_config,
)

SMOKE = "recipes/smoke.yaml"


def test_config_yaml_keeps_loading_and_names_the_hash(tmp_path, tiny_recipe):
    cfg = tiny_recipe()
    save_run_config(cfg, tmp_path)
    text = (tmp_path / CONFIG_FILE).read_text()
    assert text.splitlines()[0].startswith(f"# pegrl run recipe (sha256 {recipe_hash(cfg)} ")
    assert RUN_FILE in text.splitlines()[0]
    assert load_recipe(tmp_path / CONFIG_FILE) == cfg
    assert recipe_hash(tiny_recipe(["name=other"])) == recipe_hash(cfg)
    assert recipe_hash(tiny_recipe(["seed=1"])) != recipe_hash(cfg)
    assert recipe_hash(tiny_recipe(["train.threads=2"])) != recipe_hash(cfg)


def test_each_session_appends_its_environment(tmp_path, tiny_recipe):
    cfg = tiny_recipe(["train.threads=2", "train.eval.threads=1"])
    first = record_session(tmp_path, cfg, 0)
    record_session(tmp_path, cfg, 600)
    sessions = read_sessions(tmp_path)
    assert [s["frames"] for s in sessions] == [0, 600]
    assert sessions[0] == first
    assert first["recipe_sha256"] == recipe_hash(cfg)
    assert first["packages"]["torch"] == metadata.version("torch")
    assert first["packages"]["mujoco"] == metadata.version("mujoco")
    assert set(first["packages"]) >= {"torchrl", "tensordict", "dm-control", "numpy", "python"}
    assert first["threads"]["train"] == 2 and first["threads"]["eval"] == 1
    assert isinstance(first["threads"]["torch_intra_op"], int)
    assert first["cpu"]["model"] and first["cpu"]["cores"] >= 1
    # the code's commit as pegrl.runs.folder.git_commit gives it (None outside a checkout)
    assert first["commit"] is None or len(first["commit"].removesuffix("-dirty")) == 40


def _fake_run(path: Path, overrides: list[str], rows: list[tuple[int, str, float]]) -> Path:
    path.mkdir()
    cfg = load_recipe(SMOKE, overrides)
    save_run_config(cfg, path)
    record_session(path, cfg, 0)
    sink = MetricsSink(path / "metrics.csv")
    for step, key, value in rows:
        sink.log({key: value}, step=step, updates=0, episodes=0)
    sink.close()
    return path


ROWS = [
    (0, "train/pretrain_actor_loss_first", 0.8),
    (0, "time/pretrain_s", 1.0),
    (60, "reward/total", -0.38),
    (60, "train/q_mean", -0.35),
    (120, "reward/total", -0.30),
    (120, "train/q_mean", -0.3509),
    (120, "train/loss_qvalue", 7e-4),
]


def _pair(tmp_path):
    changed = [
        (s, k, v * (1 + 2e-4) if (s, k) == (120, "train/q_mean") else v + (k == "time/pretrain_s"))
        for s, k, v in ROWS
    ]
    a = _fake_run(tmp_path / "a", [], ROWS)
    b = _fake_run(tmp_path / "b", ["train.threads=2", "seed=3"], changed)
    record = yaml.safe_load((b / RUN_FILE).read_text())
    record["sessions"][0]["cpu"]["model"] = "AMD EPYC 7B13"
    (b / RUN_FILE).write_text(yaml.safe_dump(record))
    return a, b


def test_diff_names_recipe_environment_and_first_divergence(tmp_path):
    a, b = _pair(tmp_path)
    d = diff_runs(a, b)
    recipe = {k: (x, y) for k, x, y in d.recipe}
    assert recipe == {"seed": (0, 3), "train.threads": (1, 2)}
    env = {k: (x, y) for k, x, y in d.environment}
    assert env["cpu.model"][1] == "AMD EPYC 7B13"
    assert env["threads.train"] == (1, 2)
    assert "started" not in env
    # (120, reward/total) sorts before (120, train/loss_qvalue) and (120, train/q_mean);
    # time/pretrain_s differs but is not compared: 4 rows agree first
    assert d.divergence is not None
    assert (d.divergence.step, d.divergence.key) == (120, "train/q_mean")
    assert d.rows_compared == 5
    assert d.divergence.relative == pytest.approx(2e-4, rel=1e-3)
    loose = diff_runs(a, b, rtol=1e-3)
    assert loose.divergence is None and loose.rows_compared == 6
    assert loose.last_steps == (120, 120)


def test_diff_stops_at_the_shorter_run_and_flags_missing_rows(tmp_path):
    a = _fake_run(tmp_path / "a", [], ROWS)
    b = _fake_run(tmp_path / "b", [], [r for r in ROWS if r[1] != "reward/total" or r[0] != 60])
    d = diff_runs(a, b)
    assert (d.divergence.step, d.divergence.key) == (60, "reward/total")
    assert d.divergence.a == -0.38 and d.divergence.b is None
    c = _fake_run(tmp_path / "c", [], [r for r in ROWS if r[0] < 120])
    d = diff_runs(a, c)
    assert d.divergence is None and d.rows_compared == 3 and d.last_steps == (120, 60)


def test_cli_text_json_and_errors(tmp_path, capsys):
    a, b = _pair(tmp_path)
    assert main(["runs", "diff", str(a), str(b)]) == 0
    out = capsys.readouterr().out
    assert "  seed: 0 | 3\n" in out
    assert "  train.threads: 1 | 2\n" in out
    assert "  cpu.model: " in out and "| AMD EPYC 7B13\n" in out
    assert "first divergence (exact) at step 120, train/q_mean: -0.3509 | " in out
    assert "; 5 rows agreed before it" in out
    assert main(["runs", "diff", str(a), str(b), "--rtol", "1e-3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["metrics"] == {
        "rtol": 1e-3, "rows_compared": 6, "last_steps": [120, 120], "divergence": None,
    }  # fmt: skip
    assert {"key": "train.threads", "a": 1, "b": 2} in data["recipe"]
    assert main(["runs", "diff", str(a), str(tmp_path / "nope")]) == 2
    err = capsys.readouterr().err
    assert err == f"pegrl: error: {tmp_path / 'nope'}: no such run folder\n"
    with pytest.raises(SystemExit):
        main(["runs", "diff", str(a), str(b), "--rtol", "-1"])
    with pytest.raises(PegrlError, match="not a pegrl run folder"):
        diff_runs(a, tmp_path)


def test_a_session_one_run_lacks_is_one_line(tmp_path, capsys):
    """Runs with 1 and 2 sessions: the common session compared key by key, the extra one a
    single `session2` entry (not one `| None` line per key)."""
    a = _fake_run(tmp_path / "a", [], ROWS)
    b = _fake_run(tmp_path / "b", [], ROWS)
    record_session(b, load_recipe(SMOKE), 60)
    d = diff_runs(a, b)
    assert d.sessions == (1, 2)
    assert d.environment == [("session2", "none", "from 60 frames")]
    assert main(["runs", "diff", str(a), str(b)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[3:5] == [
        "environment: 1 key(s) differ (1 | 2 session(s))",
        "  session2: none | from 60 frames",
    ]


def test_no_divergence_says_where_the_shorter_run_stops(tmp_path, capsys):
    a = _fake_run(tmp_path / "a", [], ROWS)
    c = _fake_run(tmp_path / "c", [], [r for r in ROWS if r[0] < 120])
    assert main(["runs", "diff", str(a), str(c)]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == (
        "metrics: no divergence (exact) in 3 rows up to step 60, where B's metrics stop; A goes "
        "on to step 120, not compared"
    )
