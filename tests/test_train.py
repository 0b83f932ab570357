"""pegrl.train end to end on the smoke recipe (real env, TorchRL collector/loss/buffer).

- the smoke recipe trains, logs the annealing curves, checkpoints and evaluates;
- `pegrl eval` reads the run (actor and guide on the same seeds);
- SIGINT writes a checkpoint and `resume` finishes the run with the replay buffer restored;
- SIGKILL of a training subprocess at a random moment after a checkpoint leaves a loadable
  checkpoint and `--resume` continues from it with the same config, cutting metrics.csv
  back to the checkpoint (no step logged twice), with progress lines in a log;
- a finished run resumed as it is does nothing; with more frames it trains on and
  evaluates again;
- Ctrl-C during pretraining stops within a step, keeps no checkpoint, and `--resume`
  pretrains again;
- the run's files are mode 0666 & ~umask;
- `train.collector.sync: true` is reproducible: two runs log identical losses;
- the background collector runs at most one batch ahead of the loop, and its errors and a
  stop reach the loop;
- config errors exit with status 2 and one line, no traceback.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import torch
from tensordict import TensorDict

from pegrl.config import load_recipe
from pegrl.errors import PegrlError
from pegrl.runs.folder import CHECKPOINT_FILE, load_checkpoint, read_metrics
from pegrl.sim.phases import get_phase
from pegrl.train import resume, train
from pegrl.train.collector import BackgroundCollector, SyncCollector

SMOKE = "recipes/smoke.yaml"
SIGKILL_SEED = 20261215
"""Seeds the SIGKILL test's delay, so that a failure reproduces."""
EVAL_KEYS = {
    "success_rate", "wilson_low", "mean_steps", "p95_steps", "peak_force_n",
    "mean_abs_force_n", "mean_reward_per_step", "episodes",
}  # fmt: skip


def _keys(rows):
    return {r["key"] for r in rows}


def _assert_logged_once(rows):
    """The step column never goes back and no (step, key) is logged twice (a resume that
    logged the work after the checkpoint again would do both)."""
    steps = [r["step"] for r in rows]
    back = [(a, b) for a, b in zip(steps, steps[1:], strict=False) if b < a]
    assert not back, f"step goes back: {back[:3]}"
    seen: dict[tuple[int, str], int] = {}
    for r in rows:
        seen[(r["step"], r["key"])] = seen.get((r["step"], r["key"]), 0) + 1
    twice = [k for k, n in seen.items() if n > 1]
    assert not twice, f"logged twice: {twice[:5]}"


def _cli(*args, env=None, timeout=300):
    return subprocess.run(
        [sys.executable, "-m", "pegrl.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory, tiny_recipe):
    """One complete smoke run (concurrent collector thread, the recipe's default)."""
    runs = tmp_path_factory.mktemp("runs")
    cfg = tiny_recipe()
    assert cfg.train.collector.sync is False
    return train(cfg, runs, progress=False)


@pytest.mark.slow
def test_smoke_run_writes_a_complete_run_folder(smoke_run, tiny_recipe):
    cfg = tiny_recipe()
    run = smoke_run.run_dir
    assert smoke_run.status == "complete"
    c = smoke_run.counters
    tc = cfg.train.collector
    assert c.frames == tc.total_frames
    # updates_per_batch per batch once init_random_frames are stored
    batches = tc.total_frames // tc.frames_per_batch
    first = -(-tc.init_random_frames // tc.frames_per_batch)
    assert c.updates == (batches - first + 1) * tc.updates_per_batch
    assert load_recipe(run / "config.yaml") == cfg

    rows = read_metrics(run / "metrics.csv")
    keys = _keys(rows)
    for key in (
        "train/loss_qvalue", "train/loss_actor", "train/episode_reward", "train/epsilon",
        "train/threshold", "train/passes", "eval/completion_rate", "eval/mean_reward_per_step",
        "eval/steps_to_complete", "time/fps", "time/updates_per_s",
        "train/pretrain_actor_loss_last", "eval/final_success_rate",
    ):  # fmt: skip
        assert key in keys, key
    assert all(k.split("/")[0] in ("train", "reward", "eval", "time") for k in keys)
    # one annealing test per test_every_episodes training episodes (method §6)
    tests = [r for r in rows if r["key"] == "eval/completion_rate"]
    assert len(tests) == c.tests >= 1
    assert c.tests <= c.episodes // cfg.train.guidance.test_every_episodes
    assert all(0.0 <= r["value"] <= 1.0 for r in tests)
    steps = [r["step"] for r in rows]
    assert max(steps) == tc.total_frames
    _assert_logged_once(rows)
    # files as an ordinary open() makes them (not mkstemp's 0600)
    mask = os.umask(0)
    os.umask(mask)
    for name in ("config.yaml", "checkpoint.pt", "final_eval.json", "metrics.csv", ".lock"):
        assert (run / name).stat().st_mode & 0o777 == 0o666 & ~mask, name

    final = json.loads((run / "final_eval.json").read_text())
    assert set(final) >= EVAL_KEYS and final["episodes"] == cfg.train.eval.episodes
    from pegrl.runs.folder import git_commit

    assert final["commit"] == git_commit()  # the code that trained it, for `pegrl export`
    state = load_checkpoint(run / CHECKPOINT_FILE)
    assert state["counters"]["frames"] == tc.total_frames
    assert state["replay"]["len"] == tc.total_frames  # capacity 20000 > frames
    assert {"actor", "updater", "annealer", "rng", "replay"} <= set(state)
    assert (run / "csv").is_dir()  # the recipe's csv logger backend


@pytest.mark.slow
def test_every_reward_term_is_logged(smoke_run, tiny_recipe):
    """`reward/<term>`: the batch mean of each of the phase's reward terms, logged with the
    other per-batch figures; every term of a step lies in [-1, 1] (method §4), so does the
    mean."""
    cfg = tiny_recipe()
    rows = read_metrics(smoke_run.run_dir / "metrics.csv")
    names = get_phase(cfg.phase).reward_term_names
    assert names
    batches = [r for r in rows if r["key"] == "train/epsilon" and r["step"] > 0]
    for name in names:
        values = [r for r in rows if r["key"] == f"reward/{name}"]
        assert len(values) == cfg.train.collector.total_frames // (
            cfg.train.collector.frames_per_batch * cfg.train.logger.log_every
        ), name
        assert all(-1.0 <= r["value"] <= 1.0 for r in values), (name, values)
        assert {r["step"] for r in values} <= {r["step"] for r in batches}
    assert {k for k in _keys(rows) if k.startswith("reward/")} == {f"reward/{n}" for n in names}


@pytest.mark.slow
def test_eval_cli_actor_and_guide_on_same_seeds(smoke_run, capsys):
    from pegrl.cli import main

    run = str(smoke_run.run_dir)
    out = []
    for extra in ([], [], ["--guide"]):
        assert main(["eval", run, "--episodes", "2", "--seed", "3", "--json", *extra]) == 0
        out.append(json.loads(capsys.readouterr().out))
    actor, again, guide = out
    assert set(actor) >= EVAL_KEYS and actor["episodes"] == 2 and actor["seed"] == 3
    assert actor == again  # deterministic actor, seeded episodes
    assert guide["policy"] == "guide" and actor["policy"] == "actor"
    assert set(guide) >= EVAL_KEYS


@pytest.mark.slow
def test_the_checkpoint_holds_the_trained_critics(smoke_run):
    """state["critic"] is the critics TD3 trained (TorchRL's loss holds them as stacked
    copies), not the pretrained modules the loss was built from."""
    state = load_checkpoint(smoke_run.run_dir / CHECKPOINT_FILE)
    loss = state["updater"]["loss"]
    stacked = {k.removeprefix("qvalue_network_params."): v for k, v in loss.items()
               if k.startswith("qvalue_network_params.")}  # fmt: skip
    assert stacked and set(state["critic"]) == {f"{j}.{k}" for j in (0, 1) for k in stacked}
    for key, value in stacked.items():
        for j in (0, 1):
            torch.testing.assert_close(state["critic"][f"{j}.{key}"], value[j], rtol=0, atol=0)


@pytest.mark.slow
def test_a_complete_run_exports_its_actor_as_a_policy_folder(smoke_run, capsys):
    """RUN/policy/ (the `pegrl export` format, what results/ keeps) plays exactly as the
    run folder: the same actor and transform chain on the same seeds."""
    from pegrl.cli import main
    from pegrl.policies.sources import read_model_meta

    run = smoke_run.run_dir
    meta = read_model_meta(run / "policy")
    assert meta["run"] == run.name and meta["frames"] == smoke_run.counters.frames
    out = []
    for src in (run, run / "policy"):
        assert main(["eval", str(src), "--episodes", "2", "--seed", "3", "--json"]) == 0
        out.append(json.loads(capsys.readouterr().out))
    drop = ("run",)  # where the actor came from: the only field allowed to differ
    assert {k: v for k, v in out[0].items() if k not in drop} == {
        k: v for k, v in out[1].items() if k not in drop
    }


def _send_sigint_when(path: Path, min_step: int, done: threading.Event) -> None:
    deadline = time.time() + 120
    while time.time() < deadline and not done.is_set():
        if path.is_file():
            rows = path.read_text().splitlines()[1:]
            if any(int(r.split(",")[0]) >= min_step for r in rows if r.count(",") >= 5):
                os.kill(os.getpid(), signal.SIGINT)
                return
        time.sleep(0.05)


@pytest.mark.slow
def test_sigint_checkpoints_and_resume_finishes(tmp_path, tiny_recipe):
    cfg = tiny_recipe(["name=intr", "train.logger.backend=none"])
    run = tmp_path / "intr"
    done = threading.Event()
    killer = threading.Thread(
        target=_send_sigint_when, args=(run / "metrics.csv", 300, done), daemon=True
    )
    killer.start()
    try:
        first = train(cfg, tmp_path, progress=False)
    finally:
        done.set()
    assert first.status == "interrupted"
    state = load_checkpoint(run / CHECKPOINT_FILE)
    frames = state["counters"]["frames"]
    assert 300 <= frames < cfg.train.collector.total_frames
    assert state["replay"]["len"] == frames
    config_before = (run / "config.yaml").read_bytes()

    second = resume(run, progress=False)
    assert second.status == "complete"
    assert second.counters.frames == cfg.train.collector.total_frames
    assert second.counters.resumes == 1
    assert (run / "config.yaml").read_bytes() == config_before
    # the replay buffer came back: it holds the frames of both sessions
    assert load_checkpoint(run / CHECKPOINT_FILE)["replay"]["len"] == second.counters.frames
    rows = read_metrics(run / "metrics.csv")
    resumed = [r for r in rows if r["key"] == "time/resumed_at_frames"]
    assert [r["value"] for r in resumed] == [frames]
    assert (run / "final_eval.json").is_file()
    _assert_logged_once(rows)


def _checkpointed_and_logged_on(path: Path) -> bool:
    """metrics.csv shows a checkpoint after pretraining's and a row logged after it."""
    if not path.is_file():
        return False
    rows = [r.split(",") for r in path.read_text().splitlines()[1:] if r.count(",") >= 5]
    marks = [int(r[0]) for r in rows if r[4] == "time/checkpoint_s" and int(r[0]) > 0]
    return bool(marks) and any(int(r[0]) > marks[-1] for r in rows)


@pytest.mark.slow
def test_sigkill_at_random_moment_then_resume(tmp_path):
    """A SIGKILL never leaves a corrupt checkpoint (atomic writes); --resume continues from
    the last one with the same config and cuts metrics.csv back to where it stood at that
    checkpoint, so the rows logged after it are not logged twice. Also: `--key=value`
    overrides (wandb sweep style), no wandb import with the csv backend, and progress
    lines on a stderr that is not a terminal."""
    rng = random.Random(SIGKILL_SEED)
    delay = rng.uniform(0.0, 2.0)
    where = (
        f"SIGKILL {delay:.2f} s after a checkpoint and a later row (random.Random({SIGKILL_SEED}))"
    )
    run = tmp_path / "kill"
    proc = subprocess.Popen(
        [sys.executable, "-m", "pegrl.cli", "train", SMOKE, "--runs-dir", str(tmp_path),
         "--name=kill", "train.collector.total_frames=1800", "--train.logger.backend=csv"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        deadline = time.time() + 150
        while not _checkpointed_and_logged_on(run / "metrics.csv"):
            assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
            assert time.time() < deadline
            time.sleep(0.05)
        time.sleep(delay)
    finally:
        proc.kill()
        proc.wait()
    config_before = (run / "config.yaml").read_bytes()
    state = load_checkpoint(run / CHECKPOINT_FILE)  # loads: not torn
    frames = state["counters"]["frames"]
    assert 0 < frames < 1800, where
    kept = state["counters"]["metrics_bytes"]
    metrics_before = (run / "metrics.csv").read_bytes()
    assert len(metrics_before) > kept, where  # rows logged after the checkpoint

    code = (
        "import sys; from pegrl.cli import main; rc = main(sys.argv[1:]); "
        "assert 'wandb' not in sys.modules, 'wandb imported'; sys.exit(rc)"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code, "train", "--resume", str(run)],
        capture_output=True, text=True, timeout=300,
        env={**os.environ, "PEGRL_PROGRESS_EVERY": "1"},
    )  # fmt: skip
    assert proc.returncode == 0, (where, proc.stderr[-3000:])
    # progress lines on stdout (so `pegrl train ... | tee log` keeps them), the last line last
    out = proc.stdout.splitlines()
    progress = [line for line in out if line.startswith("train: ")]
    assert progress and progress[-1].startswith("train: 1800/1800 frame"), proc.stdout[-2000:]
    for figure in ("updates_per_s", "epsilon", "last_test"):
        assert figure in progress[-1], progress[-1]
    assert any(line.startswith("eval: 4/4 episode") for line in out), proc.stdout[-2000:]
    assert out[-1].startswith(f"pegrl: run {run} complete: 1800 frames"), out[-1]
    assert (run / "config.yaml").read_bytes() == config_before, where
    assert load_recipe(run / "config.yaml").train.collector.total_frames == 1800
    after = load_checkpoint(run / CHECKPOINT_FILE)
    assert after["counters"]["frames"] == 1800 and after["counters"]["resumes"] == 1, where
    assert after["counters"]["updates"] >= state["counters"]["updates"], where
    rows = read_metrics(run / "metrics.csv")  # still valid CSV after the kill
    resumed = [r["value"] for r in rows if r["key"] == "time/resumed_at_frames"]
    assert resumed == [frames], where
    assert not list(run.glob(".checkpoint.pt.*.tmp")), where
    assert (run / "final_eval.json").is_file(), where
    _assert_logged_once(rows)
    # what was logged up to the checkpoint is kept as it was
    assert (run / "metrics.csv").read_bytes()[:kept] == metrics_before[:kept], where


@pytest.mark.slow
def test_finished_run_is_left_alone_or_extended_with_more_frames(smoke_run, tmp_path):
    run = tmp_path / "smoke"
    shutil.copytree(smoke_run.run_dir, run)
    metrics = (run / "metrics.csv").read_bytes()
    checkpoint = (run / CHECKPOINT_FILE).stat().st_mtime_ns
    same = resume(run, progress=False)
    assert same.status == "finished" and same.counters.frames == 1200
    assert (run / "metrics.csv").read_bytes() == metrics  # no work, nothing written
    assert (run / CHECKPOINT_FILE).stat().st_mtime_ns == checkpoint

    more = resume(run, progress=False, overrides=["train.collector.total_frames=1500"])
    assert more.status == "complete"
    assert more.counters.frames == 1500 and more.counters.resumes == 1
    assert more.counters.updates == smoke_run.counters.updates + 5 * 30  # 5 batches more
    assert load_recipe(run / "config.yaml").train.collector.total_frames == 1500
    final = json.loads((run / "final_eval.json").read_text())
    assert final["frames"] == 1500 and final["episodes"] == 4
    assert load_checkpoint(run / CHECKPOINT_FILE)["replay"]["len"] == 1500
    rows = read_metrics(run / "metrics.csv")
    _assert_logged_once(rows)
    assert (run / "metrics.csv").read_bytes().startswith(metrics)  # the first session kept
    finals = [r["step"] for r in rows if r["key"] == "eval/final_success_rate"]
    assert finals == [1200, 1500]
    assert resume(run, progress=False).status == "finished"
    with pytest.raises(PegrlError, match="train.replay.batch_size"):
        resume(run, progress=False, overrides=["train.replay.batch_size=32"])


def _sigint_after(path: Path, wait_s: float, sent: list[float]) -> None:
    deadline = time.time() + 120
    while not path.is_file() and time.time() < deadline:
        time.sleep(0.01)
    time.sleep(wait_s)
    sent.append(time.monotonic())
    os.kill(os.getpid(), signal.SIGINT)


@pytest.mark.slow
def test_ctrl_c_during_pretraining_stops_within_a_step_and_resume_pretrains(tmp_path, tiny_recipe):
    overrides = ["name=pre", "train.pretrain.steps=1500", "train.logger.backend=none",
                 "train.collector.total_frames=240", "train.eval.episodes=1"]  # fmt: skip
    cfg = tiny_recipe(overrides)
    run = tmp_path / "pre"
    sent: list[float] = []
    # metrics.csv opens right before pretraining, which takes ~10 s at these sizes
    killer = threading.Thread(target=_sigint_after, args=(run / "metrics.csv", 0.5, sent))
    killer.start()
    first = train(cfg, tmp_path, progress=False)
    stopped_after = time.monotonic() - sent[0]
    killer.join()
    assert first.status == "interrupted" and not first.counters.pretrained
    assert stopped_after < 2.0, stopped_after
    assert not (run / CHECKPOINT_FILE).exists()  # no half-pretrained network kept

    second = resume(run, progress=False)
    assert second.status == "complete" and second.counters.pretrained
    assert second.counters.frames == 240 and second.counters.resumes == 0
    rows = read_metrics(run / "metrics.csv")
    _assert_logged_once(rows)
    assert [r["step"] for r in rows if r["key"] == "train/pretrain_actor_loss_last"] == [0]


@pytest.mark.slow
def test_sync_mode_same_seed_gives_identical_losses(tmp_path, tiny_recipe):
    overrides = ["train.collector.sync=true", "train.collector.total_frames=600",
                 "train.logger.backend=none", "train.eval.episodes=1"]  # fmt: skip
    logs = []
    for name in ("a", "b"):
        cfg = tiny_recipe([*overrides, f"name={name}"])
        assert train(cfg, tmp_path, progress=False).status == "complete"
        rows = read_metrics(tmp_path / name / "metrics.csv")
        logs.append(
            [(r["step"], r["updates"], r["key"], repr(r["value"])) for r in rows
             if not r["key"].startswith("time/")]
        )  # fmt: skip
    a, b = logs
    losses = [r for r in a if r[2] in ("train/loss_qvalue", "train/loss_actor")]
    assert len(losses) >= 10
    assert a == b


@pytest.mark.slow
def test_different_seed_changes_the_run(tmp_path, tiny_recipe):
    """The seed drives the run (guards against a test above passing by ignoring it)."""
    overrides = ["train.collector.sync=true", "train.collector.total_frames=240",
                 "train.logger.backend=none", "train.eval.episodes=1"]  # fmt: skip
    vals = []
    for seed in (0, 1):
        cfg = tiny_recipe([*overrides, f"name=s{seed}", f"seed={seed}"])
        train(cfg, tmp_path, progress=False)
        rows = read_metrics(tmp_path / f"s{seed}" / "metrics.csv")
        vals.append([r["value"] for r in rows if r["key"] == "train/loss_qvalue"])
    assert vals[0] and vals[0] != vals[1]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        ([SMOKE, "train.bogus=1"], "train.bogus"),
        ([SMOKE, "--train.bogus=1"], "train.bogus"),
        ([SMOKE, "train.replay.batch_size=abc"], "train.replay.batch_size"),
        (["recipes/does_not_exist.yaml"], "does_not_exist.yaml"),
        ([SMOKE, "train.logger.backend=mlflow"], "train.logger.backend"),
        ([SMOKE, "train.collector.total_frames=0"], "train.collector.total_frames"),
        (["--resume", "/nonexistent/run"], "/nonexistent/run"),
    ],
)
def test_config_errors_exit_with_one_line(args, needle, tmp_path):
    proc = _cli("train", *args, "--runs-dir", str(tmp_path), timeout=120)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pegrl: error:"), proc.stderr
    assert needle in lines[0]
    assert "Traceback" not in proc.stderr
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.slow
def test_wandb_backend_offline_with_uniform_replay(tmp_path):
    """The wandb backend writes an offline run inside the run folder (no network), and
    the uniform replay option checkpoints and evaluates too."""
    proc = _cli(
        "train", SMOKE, "--runs-dir", str(tmp_path), "name=wb", "train.logger.backend=wandb",
        "train.replay.prioritized=false", "train.collector.total_frames=240",
        "train.eval.episodes=1",
        env={"WANDB_MODE": "offline", "WANDB_SILENT": "true"},
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = tmp_path / "wb"
    assert list((run / "wandb").glob("offline-run-*")), list(run.iterdir())
    state = load_checkpoint(run / CHECKPOINT_FILE)
    assert state["replay"]["len"] == 240
    assert (run / "final_eval.json").is_file()


@pytest.mark.slow
def test_existing_run_folder_is_not_overwritten(smoke_run, tmp_path):
    runs = smoke_run.run_dir.parent
    proc = _cli("train", SMOKE, "--runs-dir", str(runs), timeout=120)
    assert proc.returncode == 2 and "--resume" in proc.stderr
    assert "Traceback" not in proc.stderr


class _FakeCollector:
    """Yields `n` one-row batches, recording when each one's collection starts; raises
    `fail` instead of batch `fail_at`."""

    def __init__(self, n: int, fail_at: int | None = None) -> None:
        self.n, self.fail_at = n, fail_at
        self.started: list[int] = []
        self.closed = False

    def __iter__(self):
        for i in range(self.n):
            self.started.append(i)
            if i == self.fail_at:
                raise RuntimeError("collector broke")
            yield TensorDict({"i": torch.tensor([i])}, [1])

    def shutdown(self) -> None:
        self.closed = True


class _CountTakes:
    def __init__(self) -> None:
        self.takes = 0

    def take(self) -> None:
        self.takes += 1


@pytest.mark.parametrize("source", [SyncCollector, BackgroundCollector])
def test_collector_runs_at_most_one_batch_ahead(source) -> None:
    """While the loop holds batch k, collection has started on batch k + 1 at most (the
    background thread) or not (sync); weights are taken before every batch."""
    fake, weights = _FakeCollector(5), _CountTakes()
    seen = []
    with source(fake, weights, threading.Event()) as batches:
        for batch in batches:
            k = int(batch["i"])
            seen.append(k)
            time.sleep(0.2)  # the loop's work: the thread could run ahead meanwhile
            assert max(fake.started) <= k + (source is BackgroundCollector), fake.started
    assert seen == [0, 1, 2, 3, 4] and fake.closed
    assert weights.takes == 6  # before each batch, and before the collector tells it ended


def test_background_collector_raises_thread_errors_and_stops() -> None:
    fake = _FakeCollector(5, fail_at=2)
    with (
        pytest.raises(RuntimeError, match="collector broke"),
        BackgroundCollector(fake, _CountTakes(), threading.Event()) as batches,
    ):
        for _ in batches:
            pass
    assert fake.closed
    stop = threading.Event()
    fake = _FakeCollector(100)
    with BackgroundCollector(fake, _CountTakes(), stop) as batches:
        seen = []
        for batch in batches:
            seen.append(int(batch["i"]))
            stop.set()  # Ctrl-C: the loop ends after this batch
    assert seen == [0] and fake.closed and len(fake.started) <= 2
    assert not batches._thread.is_alive()


@pytest.mark.slow
def test_each_stage_runs_at_its_thread_count(tmp_path, monkeypatch):
    """train.pretrain.threads while pretraining, train.threads while learning,
    train.eval.threads for the annealing tests and the final evaluation; the caller's
    count is back afterwards."""
    import pegrl.train.final_eval as final_eval
    import pegrl.train.loop as loop

    seen: dict[str, set[int]] = {"pretrain": set(), "learn": set(), "test": set(), "eval": set()}

    def spy(name, fn):
        def wrapped(*args, **kwargs):
            seen[name].add(torch.get_num_threads())
            return fn(*args, **kwargs)

        return wrapped

    monkeypatch.setattr(loop, "pretrain", spy("pretrain", loop.pretrain))
    monkeypatch.setattr(loop, "run_annealing_test", spy("test", loop.run_annealing_test))
    monkeypatch.setattr(final_eval, "evaluate_policy", spy("eval", final_eval.evaluate_policy))
    monkeypatch.setattr(loop.Trainer, "_learn", spy("learn", loop.Trainer._learn))
    # an idle 2-core machine: the counts asked for fit (pegrl.train.threads would lower
    # them on a loaded one; tests/test_thread_fit.py)
    monkeypatch.setattr("pegrl.train.threads.free_cores", lambda: (2, 0.0, 2))
    cfg = load_recipe(
        SMOKE,
        ["name=thr", "train.pretrain.threads=2", "train.threads=1", "train.eval.threads=2",
         "train.collector.total_frames=300", "train.guidance.test_every_episodes=1",
         "train.logger.backend=none", "train.eval.episodes=1"],
    )  # fmt: skip
    before = torch.get_num_threads()
    assert train(cfg, tmp_path, progress=False).status == "complete"
    assert seen == {"pretrain": {2}, "learn": {1}, "test": {2}, "eval": {2}}
    assert torch.get_num_threads() == before


@pytest.mark.slow
def test_thread_benchmark_times_every_stage_at_each_count(tiny_recipe):
    from pegrl.bench.threads import bench_threads

    before = torch.get_num_threads()
    r = bench_threads("insert", tiny_recipe(), repeats=2, pretrain_steps=2, updates=2, episodes=1)
    assert torch.get_num_threads() == before
    stages = {"pretrain", "learn", "learn_collecting", "eval"}
    assert set(r["figures"]) == stages == set(r["best_threads"]) == set(r["units"])
    for per in r["figures"].values():
        assert set(per) == {"1", "2"}
        for v in per.values():
            assert len(v["all_s"]) == 2 and all(x > 0 for x in v["all_s"])
            assert v["best_s"] <= v["median_s"] <= v["worst_s"]
    for stage, best in r["best_threads"].items():
        means = {t: r["figures"][stage][str(t)]["mean_s"] for t in (1, 2)}
        assert means[best] == min(means.values())
    assert len(r["load_before"]) == len(r["load_after"]) == 3 and r["cpus"] >= 1


@pytest.mark.slow
def test_fine_tuning_stage_turns_the_guide_off(tmp_path, tiny_recipe):
    """`train.guidance.finetune_frames`: over the run's last 360 of 1,200 frames (batches of
    60, a synchronous collector) epsilon and the anchor's weight are 0: from the batch that
    reaches frame 840 on the logged epsilon and anchor scale are 0 and the batches collected
    after it hold no guide action; before it, the recipe's epsilon 0.5 (the test's
    threshold of 5 completions out of 2 cannot pass, so it never halves) and weight 1."""
    cfg = tiny_recipe(["train.guidance.finetune_frames=360", "train.collector.sync=true"])
    assert (cfg.train.collector.total_frames, cfg.train.collector.frames_per_batch) == (1200, 60)
    run = train(cfg, tmp_path, progress=False)
    rows = read_metrics(run.run_dir / "metrics.csv")

    def series(key):
        return {r["step"]: r["value"] for r in rows if r["key"] == key}

    epsilon, scale = series("train/epsilon"), series("train/anchor_scale")
    guided = series("train/guided_fraction")
    assert set(epsilon) == set(range(60, 1201, 60)) and set(scale) <= set(epsilon)
    assert all(v == 0.5 for s, v in epsilon.items() if s < 840)
    assert all(v == 0.0 for s, v in epsilon.items() if s >= 840)
    assert all(v == 1.0 for s, v in scale.items() if s < 840) and scale[780] == 1.0
    assert all(v == 0.0 for s, v in scale.items() if s >= 840)
    assert all(v == 0.0 for s, v in guided.items() if s > 840)
    assert sum(v for s, v in guided.items() if s <= 840) > 0
    bc = series("train/loss_actor_bc")
    assert max(v for s, v in bc.items() if s > 840) == 0.0 < max(bc.values())


@pytest.mark.slow
def test_a_real_run_logs_what_the_runs_profile_reads(smoke_run) -> None:
    """The smoke run (above) logs each stage's busy seconds and its final
    evaluation's own time; the main thread's stages fit inside its wall time."""
    from pegrl.runs.profile import run_profile

    run = smoke_run.run_dir
    p = run_profile(run)
    final_s = p["stages"]["final evaluation"]["s"]
    assert final_s is not None and final_s > 0
    assert "wall_s" not in json.loads((run / "final_eval.json").read_text())  # no time there
    rows = (run / "metrics.csv").read_text()
    assert "time/stage_learn_s" in rows and "time/stage_collect_s" in rows
    main_thread = sum(v["s"] for k, v in p["stages"].items() if k != "final evaluation")
    assert main_thread == pytest.approx(p["wall_s"] - final_s)
