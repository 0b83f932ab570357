"""The smaller messages of a stranger's third try, each as one line: bare `pegrl`, articles,
a section or a list given something else, YAML errors with their line and column, the
refusal of a finished run's folder, an unfinished run evaluated."""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path

import pytest

from pegrl.cli import main
from pegrl.errors import PegrlError, PegrlWarning

ROOT = Path(__file__).resolve().parent.parent
SMOKE = str(ROOT / "recipes" / "smoke.yaml")


def test_bare_pegrl_lists_the_commands(capsys) -> None:
    assert main([]) == 2
    out = capsys.readouterr().out
    assert out.startswith("usage: pegrl [-h] [--version] COMMAND ...")
    for command in ("train", "eval", "grid", "render", "export", "report", "results"):
        assert f"\n    {command} " in out, command


@pytest.mark.parametrize(
    ("text", "line"),
    [
        ("train: [1, 2]\n", "{f}: train is a section of keys (train.*), got [1, 2]"),
        ("train:\n  network: 3\n",
         "{f}: train.network is a section of keys (train.network.*), got 3"),
        ("train:\n  loss: {gamma: 0.9\n",
         "{f}: not valid YAML at line 3, column 1 (expected ',' or '}}', but got '<stream end>')"),
        ("a: 1\n b: 2\n", "{f}: not valid YAML at line 2, column 3 (mapping values are not "
         "allowed here)"),
    ],
)  # fmt: skip
def test_recipe_file_errors_say_where(tmp_path: Path, text: str, line: str) -> None:
    from pegrl.config import load_recipe

    path = tmp_path / "r.yaml"
    path.write_text(text)
    with pytest.raises(PegrlError) as caught:
        load_recipe(path)
    assert str(caught.value) == line.format(f=path)


def test_a_list_given_a_word_says_a_list() -> None:
    from pegrl.config import load_recipe

    with pytest.raises(PegrlError) as caught:
        load_recipe(None, ["train.network.actor_hidden=abc"])
    assert str(caught.value) == (
        "command line: bad value for 'train.network.actor_hidden': expected a list such as "
        "[64, 64], got 'abc'"
    )


def _run_folder(tmp_path: Path, tiny_recipe, frames: int, evaluated_at: int | None) -> Path:
    """A run folder of the smoke recipe with an untrained actor's checkpoint at `frames`
    and, unless `evaluated_at` is None, a final evaluation at that many frames."""
    from pegrl.policies.sources import build_actor
    from pegrl.runs.folder import save_checkpoint
    from pegrl.runs.info import save_run_config

    cfg = tiny_recipe()
    run = tmp_path / "smoke"
    run.mkdir()
    save_run_config(cfg, run)
    actor = build_actor(cfg, "insert")
    state = {"actor": actor.state_dict(), "counters": {"frames": frames, "updates": 30}}
    save_checkpoint(run / "checkpoint.pt", state)
    if evaluated_at is not None:
        (run / "final_eval.json").write_text(json.dumps({"frames": evaluated_at}))
    return run


def test_unfinished_run_is_said_unfinished(tmp_path: Path, tiny_recipe) -> None:
    from pegrl.policies.sources import load_run_dir

    run = _run_folder(tmp_path, tiny_recipe, 600, None)
    with pytest.warns(PegrlWarning) as caught:
        policy = load_run_dir(run)
    assert policy.meta["finished"] is False
    assert [str(w.message) for w in caught] == [
        f"{run} is an unfinished run (600 of 1200 frames, no final evaluation at them): this "
        "is its last checkpoint's actor"
    ]


def test_finished_run_loads_without_a_warning(tmp_path: Path, tiny_recipe) -> None:
    from pegrl.policies.sources import load_run_dir

    run = _run_folder(tmp_path, tiny_recipe, 1200, 1200)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PegrlWarning)
        assert load_run_dir(run).meta["finished"] is True


def test_wrong_phase_has_its_article(tmp_path: Path, tiny_recipe) -> None:
    from pegrl.policies.sources import load_run_dir

    run = _run_folder(tmp_path, tiny_recipe, 1200, 1200)
    with pytest.raises(PegrlError) as caught:
        load_run_dir(run, "search")
    assert str(caught.value) == f"{run}: an insert run, not a search policy"


def test_finished_run_folder_is_refused_with_how_to_extend_it(tmp_path: Path, capsys) -> None:
    run = tmp_path / "runs" / "smoke"
    run.mkdir(parents=True)
    (run / "config.yaml").write_text("name: smoke\n")
    (run / "final_eval.json").write_text("{}")
    assert main(["train", SMOKE, "--runs-dir", str(tmp_path / "runs")]) == 2
    assert capsys.readouterr().err == (
        f"pegrl: error: {run} holds a finished run: train it on with `pegrl train --resume "
        f"{run} train.collector.total_frames=N`, pick another name=..., or pass --overwrite\n"
    )


@pytest.mark.parametrize(
    ("argv", "options"),
    [
        (["train", "r.yaml"], []),
        (["eval", "guide"], []),
        (["grid", "run", "guide", "g.yaml"], []),
        (["assemble"], ["--search", "guide", "--insert", "guide"]),
        (["render", "guide"], ["--out", "v.mp4"]),
        (["export", "pretrained"], ["--out", "d"]),
        (["bench", "env"], []),
        (["seeds", "r.yaml"], ["--seeds", "0"]),
        (["ablations"], []),
    ],
)
def test_set_is_accepted_by_every_command_that_takes_overrides(argv, options) -> None:
    """One grammar: `--set key=value ...` wherever positional `key=value` is taken."""
    from pegrl.cli import build_parser
    from pegrl.commands._args import overrides_of

    given = [*argv, "seed=2", "--set", "seed=3", "env.deadband=0.001", *options]
    args = build_parser().parse_args(given)
    assert overrides_of(args) == ["seed=2", "seed=3", "env.deadband=0.001"]


def test_train_applies_set(tmp_path: Path, capsys) -> None:
    run = tmp_path / "runs" / "other"
    run.mkdir(parents=True)
    (run / "config.yaml").write_text("name: other\n")
    assert main(["train", SMOKE, "--runs-dir", str(tmp_path / "runs"), "--set", "name=other"]) == 2
    assert capsys.readouterr().err.startswith(f"pegrl: error: {run} already exists: resume it")


def test_per_episode_and_video_show_in_text_mode(capsys) -> None:
    from pegrl.commands.eval_ import format_summary

    assert main(["eval", "guide", "--phase", "insert", "--episodes", "2", "--per-episode"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[-3].split() == ["seed", "success", "steps", "peak_force_n",
                                 "mean_abs_force_n", "abort_name"]  # fmt: skip
    assert [line.split()[:2] for line in lines[-2:]] == [["10000", "True"], ["10001", "True"]]
    text = format_summary({"policy": "actor", "video": "runs/x/videos/eval-actor-seed0.mp4"})
    assert text.splitlines()[-1] == "                 video: runs/x/videos/eval-actor-seed0.mp4"


def test_wandb_start_has_no_opentelemetry_warning(tmp_path: Path) -> None:
    """wandb 0.31's import warns that opentelemetry._logs is deprecated (two lines at every
    run's start); make_logger keeps it out. An offline wandb run in a subprocess (~5 s)."""
    import subprocess
    import sys

    code = (
        "import sys; from pathlib import Path; from pegrl.config import load_recipe; "
        "from pegrl.train.factories import close_logger, make_logger; "
        "cfg = load_recipe(sys.argv[1], ['train.logger.backend=wandb']); "
        "close_logger(make_logger(cfg, Path(sys.argv[2]), 'wb-test'))"
    )
    done = subprocess.run(
        [sys.executable, "-W", "default::DeprecationWarning", "-c", code, SMOKE, str(tmp_path)],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
        env={**os.environ, "WANDB_MODE": "offline", "WANDB_SILENT": "true"},
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    assert "opentelemetry" not in done.stderr
    assert (tmp_path / "wandb").is_dir()  # the run did start
