"""Collection by several local workers (`train.collector.workers`, TorchRL's
`MultiSyncCollector`, real MuJoCo in spawned processes), and the learner's device.

- each worker draws its own episodes, and the same recipe gives each worker's first batch
  again, exactly (sync gathering, per-worker seeds from the recipe);
- the weights and epsilon the main process sets reach the workers through TorchRL's
  weight sync: with exploration noise 0 and epsilon 0 every worker's action is the main
  actor's action on the worker's observation; with epsilon 1 every step is the guide's;
- a 2-worker training run (sync and background) collects its frames, counts the episodes
  of both workers and learns;
- `train.device: cpu` and `auto` put the learner and the replay storage on the CPU here;
  `cuda` runs when a GPU is present (skipped otherwise);
- the Ray backend (TorchRL's `RayCollector`) on a local Ray instance of two CPUs
  (`ray.init(num_cpus=2)`; skipped without the ray package): a Ray worker's first batch
  is the local worker's with the same index (the seeds follow the recipe and the worker,
  not the backend); a 2-worker run through Ray collects its frames and learns; a Ray
  worker killed mid-run (SIGKILL of its process) ends the session with one line and a
  checkpoint, and `resume` finishes the run from it.
"""

from __future__ import annotations

import copy
import os
import signal
import sys
import threading
import time
from pathlib import Path

import pytest
import torch
from tensordict import TensorDict

from pegrl.bench.collector import bench_collector
from pegrl.config import load_recipe
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.errors import PegrlError
from pegrl.runs.folder import CHECKPOINT_FILE, load_checkpoint
from pegrl.train import resume, train
from pegrl.train.factories import (
    learner_device,
    make_agent,
    make_collector,
    make_exploration_policy,
    make_tagged_env,
)
from pegrl.train.workers import worker_lost, worker_tag, worker_weights

SMOKE = "recipes/smoke.yaml"
WORKERS = ["train.collector.workers=2", "train.collector.sync=true"]
RAY = ["train.collector.workers=2", "train.collector.backend=ray", "train.logger.backend=none"]


def _explore(cfg):
    """The main process's exploration policy (a copy of a fresh actor, as the trainer's)."""
    env = make_tagged_env(cfg, "test")
    actor, _ = make_agent(cfg, env)
    env.close()
    return make_exploration_policy(cfg, copy.deepcopy(actor), torch.Generator().manual_seed(1))


def _first_batch(cfg, explore, session=0):
    collector = make_collector(cfg, explore, 4 * cfg.train.collector.frames_per_batch, session)
    try:
        collector.update_policy_weights_(worker_weights(explore))  # as the trainer does
        return next(iter(collector)).clone()
    finally:
        collector.shutdown()


@pytest.mark.slow
def test_two_workers_draw_their_own_episodes_and_repeat_them(tiny_recipe) -> None:
    cfg = tiny_recipe(WORKERS)
    explore = _explore(cfg)
    a, b = _first_batch(cfg, explore), _first_batch(cfg, explore)
    assert a.batch_size == torch.Size([2, 30])  # 60 frames per batch, 30 from each worker
    # distinct seeds: different starts, different noise
    assert not torch.equal(a["observation"][0], a["observation"][1])
    assert not torch.equal(a["action"][0], a["action"][1])
    for key in ("observation", "action", "guided", ("next", "reward")):
        assert torch.equal(a[key], b[key]), key
    # another session (a resume) seeds its workers anew
    c = _first_batch(cfg, explore, session=1)
    assert not torch.equal(a["observation"], c["observation"])
    assert worker_tag(0, 1) != worker_tag(1, 0)


@pytest.mark.slow
def test_weights_and_epsilon_reach_the_workers(tiny_recipe) -> None:
    cfg = tiny_recipe([*WORKERS, "train.collector.exploration_std=0"])
    explore = _explore(cfg)
    with torch.no_grad():  # weights the workers cannot have by chance
        for p in explore.actor.parameters():
            p.copy_(torch.linspace(-0.3, 0.3, p.numel()).reshape(p.shape))
    collector = make_collector(cfg, explore, 3 * cfg.train.collector.frames_per_batch, 0)
    try:
        batches = iter(collector)
        explore.set_epsilon(0.0)
        collector.update_policy_weights_(worker_weights(explore))
        actor_only = next(batches).clone()
        explore.set_epsilon(1.0)
        collector.update_policy_weights_(worker_weights(explore))
        guide_only = next(batches).clone()
    finally:
        collector.shutdown()
    assert not actor_only["guided"].any() and guide_only["guided"].all()
    with torch.no_grad():
        expected = explore.actor(TensorDict({"observation": actor_only["observation"]}))
    torch.testing.assert_close(actor_only["action"], expected["action"].clamp(-1, 1))
    guide = GuidePolicy(cfg.phase, cfg)
    expected = guide(TensorDict({"observation": guide_only["observation"].reshape(60, -1)}))
    torch.testing.assert_close(guide_only["action"].reshape(60, -1), expected["action"])


@pytest.mark.slow
@pytest.mark.parametrize("sync", [True, False])
def test_two_worker_training_run(tmp_path, sync) -> None:
    cfg = load_recipe(
        SMOKE,
        [
            "name=workers",
            "train.collector.workers=2",
            f"train.collector.sync={str(sync).lower()}",
            "train.collector.total_frames=480",
            "train.logger.backend=none",
        ],
    )
    result = train(cfg, tmp_path, progress=False)
    assert result.status == "complete"
    c = result.counters
    assert c.frames == 480 and c.batches == 8
    # updates owed from the batch that reaches init_random_frames (120): 7 batches x 30
    assert c.updates == 7 * cfg.train.collector.updates_per_batch
    # 60-step episodes (at most: aborts end them early), two workers: >= 2 x 480 / 60 / 2
    assert c.episodes >= 8
    assert result.final_eval is not None


def test_ray_backend_without_ray_is_one_line_naming_the_package(monkeypatch, tiny_recipe) -> None:
    cfg = tiny_recipe(RAY)
    explore = _explore(cfg)
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` fails as when not installed
    with pytest.raises(PegrlError, match=r"needs the ray package: pip install 'pegrl\[ray\]'"):
        make_collector(cfg, explore, 120, 0)


def test_learner_device_resolves_auto_and_rejects_a_missing_gpu(tiny_recipe) -> None:
    cfg = tiny_recipe(["train.device=cpu"])
    assert learner_device(cfg) == torch.device("cpu")
    auto = learner_device(tiny_recipe(["train.device=auto"]))
    assert auto.type == ("cuda" if torch.cuda.is_available() else "cpu")
    if not torch.cuda.is_available():
        with pytest.raises(PegrlError, match="train.device=cuda"):
            learner_device(tiny_recipe(["train.device=cuda"]))
        with pytest.raises(PegrlError, match="train.cuda_graph"):
            learner_device(tiny_recipe(["train.cuda_graph=true"]))


@pytest.mark.slow
@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a GPU")
@pytest.mark.parametrize("cuda_graph", [False, True])
def test_cuda_learner_trains_and_its_checkpoint_loads_on_the_cpu(tmp_path, cuda_graph) -> None:
    cfg = load_recipe(
        SMOKE,
        [
            "name=gpu",
            "train.device=cuda",
            f"train.cuda_graph={str(cuda_graph).lower()}",
            "train.collector.total_frames=300",
            "train.logger.backend=none",
        ],
    )
    result = train(cfg, tmp_path, progress=False)
    assert result.status == "complete" and result.counters.updates > 0
    state = load_checkpoint(tmp_path / "gpu" / "checkpoint.pt")
    assert all(t.device.type == "cpu" for t in state["actor"].values())


def _collector_pids() -> list[int]:
    """The Ray actor processes of this test's collectors: `ray::Collector*` processes
    whose parent (the raylet) is a child of this process."""
    pids = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            cmd = (proc / "cmdline").read_bytes()
            ppid = int((proc / "stat").read_text().rsplit(")", 1)[1].split()[1])
            grand = int(
                (Path("/proc") / str(ppid) / "stat").read_text().rsplit(")", 1)[1].split()[1]
            )
        except (OSError, ValueError, IndexError):
            continue
        if cmd.startswith(b"ray::Collector") and grand == os.getpid():
            pids.append(int(proc.name))
    return pids


@pytest.mark.slow
def test_ray_workers_collect_what_local_workers_collect(local_ray, tiny_recipe) -> None:
    cfg = tiny_recipe([*RAY, "train.collector.sync=true"])
    local = tiny_recipe(["train.collector.workers=2", "train.collector.sync=true"])
    explore = _explore(cfg)
    remote, here = _first_batch(cfg, explore), _first_batch(local, explore)
    assert remote.batch_size == torch.Size([2, 30])
    assert not torch.equal(remote["observation"][0], remote["observation"][1])
    for key in ("observation", "action", "guided", ("next", "reward")):
        assert torch.equal(remote[key], here[key]), key


@pytest.mark.slow
def test_two_ray_workers_train(local_ray, tmp_path, tiny_recipe) -> None:
    cfg = tiny_recipe([*RAY, "name=ray", "train.collector.total_frames=480"])
    result = train(cfg, tmp_path, progress=False)
    assert result.status == "complete"
    assert result.counters.frames == 480 and result.counters.batches == 8
    assert result.counters.updates == 7 * cfg.train.collector.updates_per_batch
    state = load_checkpoint(tmp_path / "ray" / CHECKPOINT_FILE)
    assert state["replay"]["len"] == 480


def _kill_a_worker_after(path: Path, frames: int, done: threading.Event, killed: list) -> None:
    """Once metrics.csv shows `frames` steps past a checkpoint, SIGKILL one collector."""
    while not done.is_set():
        if path.is_file():
            steps = [
                int(r.split(",")[0])
                for r in path.read_text().splitlines()[1:]
                if r.count(",") >= 5 and r.split(",")[4] == "time/checkpoint_s"
            ]
            pids = _collector_pids()
            if steps and max(steps) >= frames and pids:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])
                return
        time.sleep(0.2)


@pytest.mark.slow
def test_a_killed_ray_worker_is_reported_and_the_run_resumes(
    local_ray, tmp_path, tiny_recipe
) -> None:
    cfg = tiny_recipe([*RAY, "name=kill", "train.collector.total_frames=720"])
    run = tmp_path / "kill"
    done, killed = threading.Event(), []
    killer = threading.Thread(
        target=_kill_a_worker_after, args=(run / "metrics.csv", 180, done, killed), daemon=True
    )
    killer.start()
    try:
        with pytest.raises(PegrlError) as err:
            train(cfg, tmp_path, progress=False)
    finally:
        done.set()
    assert killed
    message = str(err.value)
    assert "\n" not in message and "collector worker was lost" in message
    assert f"pegrl train --resume {run}" in message
    frames = load_checkpoint(run / CHECKPOINT_FILE)["counters"]["frames"]
    assert 180 <= frames < 720
    second = resume(run, progress=False)
    assert second.status == "complete" and second.counters.frames == 720
    assert second.counters.resumes == 1


def test_worker_lost_reads_each_way_a_worker_dies() -> None:
    # the messages as TorchRL, Ray and gloo raise them (the gloo one from a CI run where the
    # worker was killed while TorchRL's Ray scheme sent it the weights)
    gloo = RuntimeError(
        "[/__w/pytorch/pytorch/third_party/gloo/gloo/transport/tcp/pair.cc:561] Connection "
        "closed by peer [127.0.0.1]:52419. This is typically caused by a remote worker crashing."
    )
    assert worker_lost(gloo)
    reset = RuntimeError(  # another CI run: the worker died a moment later in the send
        "[/__w/pytorch/pytorch/third_party/gloo/gloo/transport/tcp/pair.cc:545] Read error "
        "[127.0.0.1]:1409: Connection reset by peer. This is typically caused by a remote "
        "worker hanging or bugs in the application."
    )
    assert worker_lost(reset)
    assert worker_lost(RuntimeError("At least one process failed. Check for more infos."))
    assert worker_lost(type("RayActorError", (Exception,), {})("The actor died"))
    assert not worker_lost(RuntimeError("Connection closed by peer"))  # not gloo's
    assert not worker_lost(RuntimeError("CUDA out of memory"))


@pytest.mark.slow
def test_collector_benchmark_times_each_worker_count(tiny_recipe) -> None:
    """A benchmark, not a timed test: it runs both counts on whole batches and reports."""
    r = bench_collector(tiny_recipe(), workers=(1, 2), frames=100)
    assert [f["workers"] for f in r["figures"]] == [1, 2]
    assert [f["frames"] for f in r["figures"]] == [120, 120]  # 100 frames: 2 batches of 60
    assert r["figures"][0]["speedup"] == 1.0
    assert all(f["cpu_ms_per_frame"] > 0 and f["frames_per_s"] > 0 for f in r["figures"])
