"""Run-folder safety without training (fast):

- atomic writes give files the mode of an ordinary `open` (0666 & ~umask), not mkstemp's
  0600;
- one trainer per run folder: while another process holds `RUN/.lock`, `pegrl train
  --resume RUN` and `pegrl train RECIPE --overwrite` exit 2 with one line naming the
  holder's PID and change nothing; a lock left by a killed process does not block;
- a metrics sink cut back to a checkpoint's length drops the rows logged after it;
- which recipe keys a resume may change, and the line a session ends with;
- the ablation driver's progress counts the runs done out of those planned.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from pegrl.config import save_recipe
from pegrl.errors import PegrlError
from pegrl.experiments.ablations import PlannedRun, execute
from pegrl.io import atomic_write_bytes, atomic_write_json, atomic_write_text
from pegrl.runs.folder import (
    CONFIG_FILE,
    LOCK_FILE,
    METRICS_HEADER,
    MetricsSink,
    RunLock,
    check_unlocked,
    read_metrics,
    resume_config,
)

SMOKE = "recipes/smoke.yaml"


@pytest.fixture
def umask():
    """Set the process umask for one test, restoring it afterwards."""
    saved = os.umask(0o022)
    os.umask(saved)

    def set_mask(mask: int) -> None:
        os.umask(mask)

    yield set_mask
    os.umask(saved)


@pytest.mark.parametrize(("mask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_atomic_writes_follow_the_umask(tmp_path, umask, mask, mode):
    umask(mask)
    atomic_write_bytes(tmp_path / "a.pt", b"x")
    atomic_write_text(tmp_path / "b.yaml", "x: 1\n")
    atomic_write_json(tmp_path / "c.json", {"x": 1})
    for name in ("a.pt", "b.yaml", "c.json"):
        assert (tmp_path / name).stat().st_mode & 0o777 == mode, name
    # replacing an existing file gives the new one the same mode
    atomic_write_bytes(tmp_path / "a.pt", b"y")
    assert (tmp_path / "a.pt").stat().st_mode & 0o777 == mode
    assert not list(tmp_path.glob(".*.tmp"))


HOLD = (
    "import sys, time; from pegrl.runs.folder import RunLock; RunLock(sys.argv[1]).acquire(); "
    "print('locked', flush=True); time.sleep(120)"
)


def _snapshot(folder: Path) -> dict[str, tuple[bytes, int]]:
    return {
        str(p.relative_to(folder)): (p.read_bytes(), p.stat().st_mtime_ns)
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pegrl.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_a_second_trainer_is_refused_while_the_lock_is_held(tmp_path, tiny_recipe):
    run = tmp_path / "held"
    run.mkdir()
    save_recipe(tiny_recipe(["name=held"]), run / CONFIG_FILE)
    (run / "metrics.csv").write_text(",".join(METRICS_HEADER) + "\n")
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(run)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        assert (run / LOCK_FILE).read_text().strip() == str(holder.pid)
        before = _snapshot(tmp_path)
        for args in (
            ["train", "--resume", str(run)],
            ["train", "--resume", str(run), "train.collector.total_frames=2400"],
            ["train", SMOKE, "name=held", "--runs-dir", str(tmp_path), "--overwrite"],
        ):
            proc = _cli(*args)
            assert proc.returncode == 2, (args, proc.stderr)
            lines = proc.stderr.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("pegrl: error:"), proc.stderr
            assert f"PID {holder.pid}" in lines[0], lines[0]
        # the library refuses too (not only the CLI's early check), and nothing changed
        with pytest.raises(PegrlError, match=f"PID {holder.pid}"):
            RunLock(run).acquire()
        from pegrl.train import resume, train

        with pytest.raises(PegrlError, match=f"PID {holder.pid}"):
            resume(run)
        with pytest.raises(PegrlError, match=f"PID {holder.pid}"):
            train(tiny_recipe(["name=held"]), tmp_path, overwrite=True)
        assert _snapshot(tmp_path) == before
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    # the killed holder's lock file is left behind, and does not block
    assert (run / LOCK_FILE).read_text().strip() == str(holder.pid)
    check_unlocked(run)
    with RunLock(run) as lock:
        assert lock.held
        assert (run / LOCK_FILE).read_text().strip() == str(os.getpid())
        with pytest.raises(PegrlError, match=f"PID {os.getpid()}"):
            RunLock(run).acquire()  # a second holder in the same process is refused too
    assert not lock.held
    check_unlocked(tmp_path / "no-such-run")  # nothing to check, nothing created
    assert not (tmp_path / "no-such-run").exists()


def test_metrics_sink_cuts_back_to_a_checkpoint(tmp_path):
    path = tmp_path / "metrics.csv"
    sink = MetricsSink(path)
    sink.log({"train/a": 1.0}, step=60, updates=0, episodes=1)
    mark = sink.tell()
    assert mark == path.stat().st_size
    sink.log({"train/a": 2.0, "train/b": 3.0}, step=120, updates=30, episodes=2)
    sink.close()
    assert len(read_metrics(path)) == 3

    sink = MetricsSink(path, truncate_to=mark)  # resumed from the checkpoint at `mark`
    sink.log({"train/a": 2.5}, step=120, updates=30, episodes=2)
    sink.close()
    rows = read_metrics(path)
    assert [(r["step"], r["key"], r["value"]) for r in rows] == [
        (60, "train/a", 1.0),
        (120, "train/a", 2.5),
    ]
    sink = MetricsSink(path, truncate_to=0)  # started afresh
    sink.close()
    assert path.read_bytes() == (",".join(METRICS_HEADER) + "\r\n").encode()
    MetricsSink(path, truncate_to=10**6).close()  # beyond the end: kept as it is
    assert path.read_bytes() == (",".join(METRICS_HEADER) + "\r\n").encode()


def test_resume_may_change_only_what_learning_does_not_depend_on(tiny_recipe):
    cfg = tiny_recipe()
    new = resume_config(
        cfg,
        [
            "train.collector.total_frames=1500",
            "train.eval.episodes=7",
            "train.eval.seed=5",
            "train.logger.log_every=2",
            "train.checkpoint_every=9",
            "train.threads=2",
        ],
        frames=1200,
    )
    assert new.train.collector.total_frames == 1500 and new.train.eval.episodes == 7
    assert new.train.replay == cfg.train.replay and new.train.network == cfg.train.network
    assert resume_config(cfg, None, frames=1200) == cfg
    assert resume_config(cfg, ["train.replay.batch_size=64"], frames=0) == cfg  # unchanged
    for bad in ("train.replay.batch_size=32", "seed=3", "sim.contact.friction=0.2"):
        with pytest.raises(PegrlError) as err:
            resume_config(cfg, [bad], frames=1200)
        msg = str(err.value)
        assert bad.split("=")[0] in msg and "train.collector.total_frames" in msg, msg
        assert "\n" not in msg
    with pytest.raises(PegrlError, match="below the 1200 frames"):
        resume_config(cfg, ["train.collector.total_frames=600"], frames=1200)


def test_exit_lines_say_what_to_run_next(tmp_path):
    from pegrl.commands.train import exit_line
    from pegrl.train import TrainResult
    from pegrl.train.state import Counters

    run = tmp_path / "r"
    c = Counters(frames=1200, updates=570, pretrained=True)
    line = exit_line(TrainResult(run, "complete", c, {"success_rate": 0.25}))
    assert line == f"pegrl: run {run} complete: 1200 frames, 570 updates, final success rate 0.250"
    line = exit_line(TrainResult(run, "interrupted", c))
    assert "(checkpointed)" in line and f"pegrl train --resume {run}" in line
    line = exit_line(TrainResult(run, "interrupted", Counters()))
    assert "during pretraining" in line and "starts pretraining again" in line
    line = exit_line(TrainResult(run, "finished", c))
    assert "is finished" in line and "train.collector.total_frames=2400" in line


def test_ablation_driver_progress_counts_runs(tmp_path, monkeypatch, capfd):
    monkeypatch.setenv("PEGRL_PROGRESS", "log")
    finished = tmp_path / "abl-full-s1"
    finished.mkdir()
    (finished / "final_eval.json").write_text("{}")
    runs = [
        PlannedRun("full", 0, "abl-full-s0", tmp_path / "abl-full-s0", "skip"),
        # a child that exits 0 at once stands in for the training run of a finished folder
        PlannedRun("full", 1, "abl-full-s1", finished, "train", ["--version"]),
    ]
    assert execute(runs, tmp_path, results_dir=tmp_path / "results") == 0
    err = capfd.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("ablations:")]
    assert len(lines) == 1 and lines[0].startswith("ablations: 2/2 run"), err
    assert "last abl-full-s1" in lines[0] and "failed 0" in lines[0]
