"""The command line: bad input to `pegrl eval guide` (one line, exit 2), the guide's figures, and
the one grammar of every command (help, unknown flags, overrides, seeds)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest


def _pegrl(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pegrl.cli", *args], capture_output=True, text=True, timeout=300
    )


@pytest.mark.parametrize(
    ("args", "named"),
    [
        (["eval", "guide", "--phase", "drill", "--episodes", "1"], "drill"),
        (["eval", "guide", "--phase", "insert", "--episodes", "0"], "--episodes"),
        (["eval", "guide", "--phase", "insert", "sim.geometry.peg_diameter=0.025"], "peg_diameter"),
        (
            ["eval", "guide", "--phase", "insert", "sim.geometry.hole_diameter=0.0249"],
            "hole_diameter",
        ),
        (["eval", "guide", "--phase", "insert", "sim.geometry.hole_depth=-0.036"], "hole_depth"),
        (["eval", "guide", "--phase", "insert", "sim.geometry.chamfer_depth=0"], "chamfer_depth"),
        (
            ["eval", "guide", "--phase", "insert", "sim.geometry.hole_size=1"],
            "sim.geometry.hole_size",
        ),
        # the hand-over box must lie inside the chamfer ((40 - 24.95) / 2 = 7.525 mm)
        (
            ["eval", "guide", "--phase", "search", "search.handover_lateral=0.008"],
            "handover_lateral",
        ),
        (
            ["eval", "guide", "--phase", "insert", "train.loss.guide_bc_descent_weight=-1"],
            "descent",
        ),
        (["eval", "guide", "--phase", "insert", "--recipe", "no/such.yaml"], "no/such.yaml"),
    ],
)
def test_bad_input_is_one_line(args, named):
    proc = _pegrl(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert named in lines[0]
    assert "Traceback" not in proc.stderr


def test_guide_json_reports_consistent_figures():
    """`pegrl eval guide --penetration --json`: the one summary's figures with the axial
    force and the penetration, each within its range and consistent with the episode count."""
    from pegrl.sim.phases import AbortReason

    proc = _pegrl(
        "eval", "guide", "--phase", "search", "--episodes", "2", "--seed", "3", "--json",
        "--penetration",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["phase"] == "search" and out["seed"] == 3 and out["episodes"] == 2
    assert 0.0 <= out["wilson_low"] <= out["success_rate"] <= 1.0
    assert (out["success_rate"] * 2).is_integer()  # a count of 2 episodes
    wins = round(out["success_rate"] * 2)
    # every episode succeeds, aborts (counted by AbortReason name) or hits the step limit
    assert set(out["aborts"]) <= {r.name for r in AbortReason if r is not AbortReason.NONE}
    assert wins + sum(out["aborts"].values()) + out["truncated"] == 2
    if wins:
        assert 1 <= out["mean_steps"] <= out["p95_steps"] <= out["mean_episode_steps"] * 2
        assert 0.0 <= out["peak_abs_fz_success_n"] <= out["peak_force_n"]
    else:
        assert out["mean_steps"] is None and out["peak_abs_fz_success_n"] is None
    assert out["peak_substep_force_n"] >= out["peak_force_n"] >= out["mean_abs_force_n"] >= 0
    assert out["max_penetration_mm"] >= 0


# --------------------------------------------------------------------------------------
# One grammar: help, unknown flags, overrides on every policy, the same seeds everywhere
# --------------------------------------------------------------------------------------


def _subparsers():
    import argparse

    from pegrl.cli import build_parser

    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return parser, action


def test_help_lists_every_command_on_one_line_and_every_option_with_help(monkeypatch):
    import argparse

    monkeypatch.setenv("COLUMNS", "80")  # the top level fits 80 columns ...
    from pegrl.commands import COMMANDS

    parser, action = _subparsers()
    top = parser.format_help().splitlines()
    for command in COMMANDS:
        line = next(x for x in top if x.split()[:1] == [command])
        assert len(line.split()) > 1, f"{command}: its help is not on its line"
    assert set(action.choices) == set(COMMANDS)
    monkeypatch.setenv("COLUMNS", "2000")  # ... and a default is read on one line
    for name, sub in action.choices.items():
        text = " ".join(sub.format_help().split())
        for a in sub._actions:
            assert a.help, f"pegrl {name} {a.option_strings or a.dest}: no help text"
            d = a.default
            if d is None or d is False or d == [] or d == argparse.SUPPRESS:
                continue
            shown = " ".join(map(str, d)) if isinstance(d, list) else str(d)
            assert "default" in a.help or f"(default: {d})" in text or shown in text, (
                f"pegrl {name} {a.option_strings}: default {d!r} not in its help"
            )


def test_version_and_python_m_pegrl():
    proc = subprocess.run(
        [sys.executable, "-m", "pegrl", "--version"], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 0 and proc.stdout.startswith("pegrl "), proc.stderr


@pytest.mark.parametrize(
    "code",
    [
        "import sys; from pegrl.cli import main; sys.argv[0] = 'pegrl'; main(['eval', '--help'])",
        "from pegrl.cli import main; main(['guide', '--phase', 'search', '--episodes', '1', "
        "'--json'])",
        "import pegrl.sim.tasks, pegrl.train",  # dm_control's composer, then TorchRL's collectors
    ],
)
def test_no_deprecation_warnings_at_start_up(code):
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
        env={**os.environ, "PEGRL_PROGRESS": "off"},
    )  # fmt: skip
    assert "DeprecationWarning" not in proc.stderr, proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]


def test_extra_arguments_are_recipe_overrides_or_errors():
    from pegrl.commands._args import split_extra_args

    extra = ["insert.max_steps=5", "--train.loss.gamma=0.9", "--seed=3", "--train=1"]
    assert split_extra_args(extra, True) == (extra, [])
    bad = ["--episode", "3", "--ouput=x", "--insert.max_step=5", "-x=1", "=1"]
    assert split_extra_args(bad, True) == ([], bad)
    assert split_extra_args(["a=1"], False) == ([], ["a=1"])  # the command takes none


def test_eval_guide_episode_i_starts_from_seed_s_plus_i(monkeypatch, capsys):
    """Episode i of `pegrl eval guide --seed S` starts from the state the composer env draws
    from seed S + i (the same joint positions after the start draw), so episode 1 of seed 7
    is episode 0 of seed 8."""
    import numpy as np

    from pegrl.cli import main
    from pegrl.config import load_recipe
    from pegrl.sim import tasks

    starts: list[np.ndarray] = []
    original = tasks.PegTask.initialize_episode

    def spy(self, physics, random_state):
        original(self, physics, random_state)
        starts.append(np.array(physics.data.qpos, copy=True))

    monkeypatch.setattr(tasks.PegTask, "initialize_episode", spy)
    argv = ["--phase", "search", "--episodes", "3", "--seed", "7", "--json"]
    assert main(["eval", "guide", *argv]) == 0
    evaluated, starts[:] = list(starts), []
    raw = tasks.make_composer_env(load_recipe(None, ["phase=search"]), "search", seed=0)
    for i in range(3):
        raw.random_state.seed(7 + i)  # what ComposerEnv.set_seed(7 + i) does
        raw.reset()
    drawn, starts[:] = list(starts), []
    capsys.readouterr()
    assert len(drawn) == len(evaluated) == 3
    for i in range(3):
        np.testing.assert_array_equal(drawn[i], evaluated[i])
    assert not np.array_equal(evaluated[0], evaluated[1])  # different seeds, different starts
    argv = ["eval", "guide", "--phase", "search", "--episodes", "1", "--seed", "8", "--json"]
    assert main(argv) == 0
    np.testing.assert_array_equal(starts[0], evaluated[1])  # episode 1 of seed 7 = seed 8


def test_the_guide_command_moved_to_eval_guide(capsys):
    from pegrl.cli import main

    assert main(["guide", "--phase", "insert", "--episodes", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert err.startswith("pegrl: error: `pegrl guide` is now `pegrl eval guide --phase P")


def test_eval_takes_shipped_policies_and_applies_overrides(capsys):
    """`pegrl eval models/insert` and `pegrl eval pretrained --phase insert` evaluate the
    shipped actor; key=value (positional, --key=value, --set) reach its recipe."""
    from pegrl.cli import main

    assert main(["eval", "models/insert", "--episodes", "2", "--seed", "3", "--json"]) == 0
    folder = json.loads(capsys.readouterr().out)
    assert main(["eval", "pretrained", "--phase", "insert", "--episodes", "2", "--seed", "3",
                 "--json"]) == 0  # fmt: skip
    named = json.loads(capsys.readouterr().out)
    assert folder["policy"] == named["policy"] == "actor" and folder["episodes"] == 2
    figures = ("success_rate", "mean_steps", "peak_force_n", "mean_reward_per_step")
    assert {k: folder[k] for k in figures} == {k: named[k] for k in figures}
    for extra in (
        ["insert.max_steps=6"],
        ["--insert.max_steps=6"],
        ["--set", "insert.max_steps=6"],
    ):
        argv = ["eval", "pretrained", "--phase", "insert", "--episodes", "2", "--json", *extra]
        assert main(argv) == 0
        short = json.loads(capsys.readouterr().out)
        assert short["truncated"] == 2 and short["mean_episode_steps"] == 6, extra


def test_assemble_overrides_reach_both_policies(capsys):
    from pegrl.cli import main

    base = ["assemble", "--search", "guide", "--insert", "pretrained", "--episodes", "1", "--json"]
    assert main([*base, "search.max_steps=2"]) == 0
    episode = json.loads(capsys.readouterr().out)["per_episode"][0]
    assert episode["search"]["steps"] == 2 and episode["failure"] == "search:truncated"
    assert main([*base, "insert.max_steps=3"]) == 0
    episode = json.loads(capsys.readouterr().out)["per_episode"][0]
    assert episode["search"]["success"] and episode["insert"]["steps"] == 3
