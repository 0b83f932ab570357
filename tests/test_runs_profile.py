"""`pegrl runs profile RUN`: a run's wall time by stage from its metrics.csv, the shares
computed by hand on a hand-written two-session run."""

from __future__ import annotations

import pytest

from pegrl.cli import main
from pegrl.errors import PegrlError
from pegrl.runs.profile import run_profile

HEADER = "step,updates,episodes,wall_time,key,value\n"


def _row(step: int, updates: int, key: str, value: float) -> str:
    return f"{step},{updates},0,0.0,{key},{value}\n"


def _run(tmp_path, final_s: float | None = 10.0):
    d = tmp_path / "run"
    d.mkdir()
    rows = [
        # session 1: derived from rates (an older run): 100 updates at 2/s = 50 s of
        # learning, 200 frames at 10/s = 20 s of collecting
        _row(0, 0, "time/pretrain_s", 30.0),
        _row(0, 0, "time/checkpoint_s", 1.0),
        _row(100, 50, "train/critic_loss", 0.5),
        _row(200, 100, "time/collect_fps", 10.0),
        _row(200, 100, "time/learn_updates_per_s", 2.0),
        _row(200, 100, "time/tests_total_s", 5.0),
        _row(200, 100, "time/wall_s", 90.0),
        _row(200, 100, "time/checkpoint_s", 1.0),
        # session 2 (resumed): logged stage seconds win over the rates
        _row(400, 300, "time/collect_fps", 99.0),
        _row(400, 300, "time/learn_updates_per_s", 99.0),
        _row(400, 300, "time/stage_learn_s", 40.0),
        _row(400, 300, "time/stage_collect_s", 12.0),
        _row(400, 300, "time/tests_total_s", 3.0),
        _row(400, 300, "time/wall_s", 50.0),
        _row(400, 300, "time/checkpoint_s", 1.0),
    ]
    if final_s is not None:  # logged after the session's timings and last checkpoint
        rows.append(_row(400, 300, "time/final_eval_s", final_s))
    (d / "metrics.csv").write_text(HEADER + "".join(rows))
    return d


def test_the_shares_by_hand(tmp_path) -> None:
    p = run_profile(_run(tmp_path))
    whole = 90.0 + 50.0 + 10.0  # both sessions' wall time and the final evaluation
    assert p["wall_s"] == whole and p["sessions"] == 2
    assert (p["frames"], p["updates"]) == (400, 300)
    seconds = {k: v["s"] for k, v in p["stages"].items()}
    assert seconds == {
        "pretraining": 30.0,
        "learner (TD3 updates)": 50.0 + 40.0,
        "annealing and selection tests": 5.0 + 3.0,
        "checkpoints": 3.0,
        # the main thread's rest: 140 - (30 + 90 + 8 + 3)
        "waiting (for a batch, the logger)": 9.0,
        "final evaluation": 10.0,
    }
    assert p["stages"]["learner (TD3 updates)"]["share"] == pytest.approx(90.0 / whole)
    assert p["collector_in_parallel"]["s"] == pytest.approx(20.0 + 12.0)


def test_an_old_run_without_a_final_time_says_so(tmp_path, capsys) -> None:
    d = _run(tmp_path, final_s=None)
    assert main(["runs", "profile", str(d)]) == 0
    out = capsys.readouterr().out
    assert "| final evaluation | not recorded by this run | - |" in out
    assert "| learner (TD3 updates) | 90 | 64.3 % |" in out  # 90 of 140 s


def test_bad_input_is_one_line(tmp_path, capsys) -> None:
    with pytest.raises(PegrlError, match="no metrics.csv"):
        run_profile(tmp_path)
    (tmp_path / "metrics.csv").write_text(HEADER + _row(0, 0, "time/pretrain_s", 1.0))
    with pytest.raises(PegrlError, match="no finished training session"):
        run_profile(tmp_path)
    assert main(["runs", "diff", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == (
        "pegrl: error: runs diff needs two run folders: pegrl runs diff A B"
    )
