"""The training loop: TD3 with guided exploration and adaptive epsilon annealing (method §6).

One session of a run (fresh or resumed) reads top to bottom in `Trainer.run`: pretrain the
actor and critics (fresh runs), then for each collector batch

1. store it in the replay buffer (prioritised by TD error) and log its figures; the
   collector's policy is `GuidedExplorationPolicy`: the guide's action with probability
   epsilon, else the actor's plus Gaussian noise;
2. every `guidance.test_every_episodes` finished training episodes, test the deterministic
   actor (`guidance.test_episodes` episodes); the completion count feeds the
   `EpsilonAnnealer` (Algorithm 3), which may halve epsilon and raise N, and may end the
   run before total_frames (`guidance.converged_tests`: `annealing.convergence`);
3. learn what is owed: `updates_per_batch` TD3 updates per batch once
   `init_random_frames` steps are stored (`TD3Updater`: twin critics, delayed actor, soft
   targets), then publish the actor's weights to the collector;
4. checkpoint every `checkpoint_every` batches;

and finally evaluate the actor (the last one, or with `train.selection` the best tested one,
`pegrl.train.selection`). With `train.collector.sync: false` (default) a background
thread collects batch k + 1 while the loop works on batch k (`pegrl.train.collector`);
with `sync: true` everything runs in one thread in a fixed order, and the same seed gives
the identical run (every random draw derives from `cfg.seed`).

Resume (`pegrl train --resume runs/<name>`) restores the `TrainState`. The episode in
flight at the checkpoint is not restored: collection restarts with a fresh episode, from an
environment seeded anew for that session, so a resumed run is a valid continuation but not
bit-identical to an uninterrupted one. The checkpoint records how long metrics.csv was
when it was written, and the resumed session cuts the file back to that length, so the
rows of the work it does again are not logged twice. `stop` (set by Ctrl-C,
`pegrl.train.run_folder`) ends the session after the current batch with a checkpoint, or
during pretraining after the current pretraining step without one: a half-pretrained
network is not kept, the next session pretrains again.

Threads: a torch thread count per stage, fitted to the free cores (`pegrl.train.threads`).
Progress (`pegrl.core.progress.Progress`, on stdout, beside only the session's last line): a
bar on a terminal, else a log line every 30 s, for pretraining, training (frames, updates/s,
epsilon, last test) and the final evaluation; `pegrl train ... | tee log` keeps them.
"""

from __future__ import annotations

import contextlib
import copy
import sys
import threading
import time
from collections import defaultdict
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule

from pegrl.agents.pretrain import pretrain
from pegrl.agents.updater import guide_anchor_scale
from pegrl.collection.annealing import convergence, fine_tuning, run_annealing_test, stays_stopped
from pegrl.collection.replay import TRAJ_KEY, next_segment, replay_keys, trajectory_segments
from pegrl.config import RecipeConfig
from pegrl.core.progress import Progress
from pegrl.core.seeding import derive_seed, seed_everything
from pegrl.core.stopwatch import Stopwatch
from pegrl.core.threads import torch_threads
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import run_episodes, summarize
from pegrl.io import atomic_write_json
from pegrl.runs.folder import (
    CHECKPOINT_FILE,
    FINAL_EVAL_FILE,
    METRICS_FILE,
    MetricsSink,
    save_checkpoint,
)
from pegrl.runs.info import record_session
from pegrl.sim.phases import get_phase
from pegrl.train.batch_metrics import EpisodeTracker, reward_term_means
from pegrl.train.collector import BackgroundCollector, SyncCollector, WeightHandoff
from pegrl.train.factories import (
    close_logger,
    make_collector,
    make_exploration_policy,
    make_logger,
    make_tagged_env,
)
from pegrl.train.final_eval import final_eval_metrics, final_evaluation
from pegrl.train.state import Counters, TrainState
from pegrl.train.workers import describe, worker_lost

__all__ = ["TrainResult", "Trainer"]


@dataclass
class TrainResult:
    """What `train` returns."""

    run_dir: Path
    status: str
    """complete | interrupted | finished (a finished run resumed with nothing to add: no
    work done)."""
    counters: Counters
    final_eval: dict[str, Any] | None = None
    timings: dict[str, float] = field(default_factory=dict)


class _PretrainStoppedError(Exception):
    """Raised between pretraining steps once the stop flag is set."""


class Trainer:
    """One training session of a run (fresh or resumed: `load_state_dict` first)."""

    def __init__(self, cfg: RecipeConfig, run_dir: Path, progress: bool | None = None):
        seed_everything(cfg.seed)
        self.cfg = cfg
        self.run_dir = run_dir
        self.progress = progress
        cc = cfg.train.collector
        self.updates_per_batch = cc.updates_per_batch or cc.frames_per_batch
        self.reward_terms = get_phase(cfg.phase, cfg).reward_term_names
        self.replay_keys = replay_keys(cfg)
        self.test_env = make_tagged_env(cfg, "test")
        self.state = TrainState(cfg, self.test_env)
        # The collector acts with its own copy of the actor (pegrl.train.collector).
        self.collector_actor = copy.deepcopy(self.state.actor)
        self.explore = make_exploration_policy(
            cfg, self.collector_actor, self.state.explore_generator
        )
        self.weights = WeightHandoff(self.state.actor, self.collector_actor)
        self._cpu_actor: TensorDictModule | None = None
        """The CPU copy of a GPU learner's actor for the tests and the final evaluation."""
        self.stop = threading.Event()
        """Set to end the session after the current batch (with a checkpoint)."""
        self._episodes = EpisodeTracker(self.state.curriculum)
        self._loss_acc: dict[str, list[torch.Tensor]] = defaultdict(list)
        """Each update's figures (0-d tensors), read once per `updates_per_batch`."""
        self._learn_chunks = 0
        self.clock = Stopwatch()
        """The session's seconds and counts per stage (collect: frames, learn: updates,
        pretrain, test, select, checkpoint)."""
        self._last_ckpt_batches = 0
        self._metrics_truncate: int | None = None
        self.sink: MetricsSink | None = None
        self.logger: Any = None
        self.pbar: Progress | None = None

    @property
    def counters(self) -> Counters:
        return self.state.counters

    def load_state_dict(self, state: dict[str, Any], keep_metrics: bool = False) -> None:
        """Continue from a checkpoint (`TrainState.state_dict`); metrics.csv is cut back to
        its length at the checkpoint unless `keep_metrics` (a finished run extended: the
        rows after its last checkpoint are its timings and final evaluation, not work the
        new session does again)."""
        self.state.load_state_dict(state)
        self._apply_epsilon()
        self._hand_off_from_learner()
        self._last_ckpt_batches = self.counters.batches
        self._metrics_truncate = None if keep_metrics else self.counters.metrics_bytes

    def _apply_epsilon(self) -> None:
        """The annealer's epsilon to the guided exploration and, once the updater exists,
        the TD3+BC anchor's weight under `train.loss.guide_bc_schedule` (so the anchor is
        checkpointed through the annealer's epsilon)."""
        epsilon = self.state.annealer.epsilon
        scale = guide_anchor_scale(self.cfg, epsilon)
        if fine_tuning(self.cfg, self.counters.frames):  # the reward alone drives the actor
            epsilon = scale = 0.0
        self.explore.set_epsilon(epsilon)
        if self.state.updater is not None:
            self.state.updater.set_anchor_scale(scale)

    def _hand_off_from_learner(self) -> None:
        """Once the updater is built (the networks on the learner's device): the weight
        hand-off reads them where they are now, and the collector's actor takes them."""
        self.weights = WeightHandoff(self.state.actor, self.collector_actor)
        self.weights.publish()
        self.weights.take()

    def eval_actor(self) -> TensorDictModule:
        """The learner's actor for episodes on the CPU (the annealing tests, the final
        evaluation): the actor itself on a CPU learner, else a CPU copy given its current
        weights."""
        actor = self.state.actor
        if self.state.device.type == "cpu":
            return actor
        if self._cpu_actor is None:
            self._cpu_actor = copy.deepcopy(actor).cpu()
        TensorDict.from_module(self._cpu_actor).data.copy_(TensorDict.from_module(actor).data)
        return self._cpu_actor

    def restart_metrics(self) -> None:
        """Start metrics.csv anew (a run folder without a checkpoint trained afresh)."""
        self._metrics_truncate = 0

    # ---------------------------------------------------------------- session

    def run(self) -> TrainResult:
        """Pretrain (fresh runs), then collect/learn until total_frames, then evaluate."""
        cfg, c = self.cfg, self.counters
        # Temp files of a write cut short by SIGKILL (the checkpoint itself is intact).
        for stale in self.run_dir.glob(f".{CHECKPOINT_FILE}.*.tmp"):
            stale.unlink(missing_ok=True)
        if not c.run_id:
            c.run_id = f"{cfg.name}-{derive_seed(cfg.seed, str(time.time_ns())):08x}"
        # What this session runs on (commit, packages, CPU, threads), so that two runs
        # of one seed that part can be told apart: `pegrl runs diff A B`.
        record_session(self.run_dir, cfg, c.frames)
        self.logger = make_logger(cfg, self.run_dir, c.run_id)
        self.sink = MetricsSink(self.run_dir / METRICS_FILE, self.logger, self._metrics_truncate)
        self.sink.wall_offset = c.wall_time
        try:
            if c.resumes:
                self._log({"time/resumed_at_frames": c.frames})
            if not c.pretrained and not self._pretrain():
                # stopped while pretraining: no checkpoint of a half-pretrained network
                return TrainResult(self.run_dir, "interrupted", c, None, self._timings())
            if not stays_stopped(cfg, c.stopped):
                c.stopped = ""  # a resume with the stop off trains on to total_frames
            remaining = 0 if c.stopped else cfg.train.collector.total_frames - c.frames
            if remaining > 0 and not self.stop.is_set():
                self._collect_and_learn(remaining)
            status = "interrupted" if self.stop.is_set() else "complete"
            if status == "complete":
                # the last actor is a candidate too
                self._log(self._maybe_select(final=True))
            # The session's timings go before its last checkpoint, which thus keeps them
            # on a resume (only the checkpoint's own timing row comes after it).
            timings = self._timings()
            self._log({f"time/{k}": v for k, v in timings.items()})
            self.checkpoint()
            final = self._final_eval() if status == "complete" else None
            return TrainResult(self.run_dir, status, c, final, timings)
        finally:
            with contextlib.suppress(Exception):  # a logger's own shutdown must not hide
                close_logger(self.logger)  # the run's outcome (or its error)
            self.sink.close()
            self.test_env.close()

    def _pretrain(self) -> bool:
        """method §6 pretraining of the actor (guide regression) and critics (gamma = 0), then
        a checkpoint; False (and no checkpoint) when `stop` ended it early."""
        p = self.cfg.train.pretrain
        with self.clock("pretrain") as lap:
            if p.actor or p.critic:
                gen = torch.Generator().manual_seed(derive_seed(self.cfg.seed, "pretrain"))
                try:
                    with torch_threads(p.threads), self._pretrain_progress() as on_step:
                        losses = pretrain(
                            self.cfg,
                            self.cfg.phase,
                            self.state.actor,
                            list(self.state.critic),
                            gen,
                            on_step,
                        )
                except _PretrainStoppedError:
                    return False
                metrics = {}
                for part, values in losses.items():
                    if values:
                        metrics[f"train/pretrain_{part}_loss_first"] = float(values[0])
                        metrics[f"train/pretrain_{part}_loss_last"] = float(values[-1])
                self._log(metrics)
            self.state.build_updater()
            self._apply_epsilon()
            self._hand_off_from_learner()
        self.counters.pretrained = True
        self._log({"time/pretrain_s": lap.seconds})
        self.checkpoint()
        return True

    @contextlib.contextmanager
    def _pretrain_progress(self) -> Iterator[Callable[[], None]]:
        """The hook `pretrain` calls before every step: a set `stop` raises
        `_PretrainStoppedError` (Ctrl-C ends pretraining within a step), else the progress
        display advances."""
        p = self.cfg.train.pretrain
        total = p.steps * (int(p.actor) + int(p.critic))
        with Progress(total, "pretrain", "step", enabled=self.progress, stream=sys.stdout) as bar:

            def on_step() -> None:
                if self.stop.is_set():
                    raise _PretrainStoppedError
                bar.update(1)

            yield on_step

    def _collect_and_learn(self, remaining: int) -> None:
        """The loop over collector batches, the same in both collector modes."""
        cfg, c = self.cfg, self.counters
        cc = cfg.train.collector
        # The collector runs whole batches: round the remainder up.
        fpb = cc.frames_per_batch
        frames = -(-remaining // fpb) * fpb
        collector = make_collector(cfg, self.explore, frames, c.resumes, self.state.curriculum)
        self.pbar = Progress(
            cc.total_frames, "train", "frame",
            initial=c.frames, enabled=self.progress, stream=sys.stdout,
        )  # fmt: skip
        source = SyncCollector if cc.sync else BackgroundCollector
        # collector workers hold their own policies: the explore policy's weights go to them
        remote = self.explore if cc.workers > 1 or cc.backend != "local" else None
        try:
            with (
                torch_threads(cfg.train.threads),
                self.pbar,
                source(collector, self.weights, self.stop, remote) as batches,
            ):
                for batch in batches:
                    figures = self._store(batch, batches.last_seconds)
                    # one row per key and step: the test's schedule state (train/epsilon
                    # after the test) replaces the batch's
                    figures.update(self._maybe_test())
                    if figures:
                        self._log(figures)
                    self._learn(c.updates_target - c.updates)
                    # after learning: the actor tested is the one the collector acts
                    # with next, and at the end of the run the last actor itself
                    selected = self._maybe_select()
                    if selected:
                        self._log(selected)
                    c.stopped = convergence(cfg, self.state.annealer, c.frames)
                    self._maybe_checkpoint()
                    self._progress(batch.numel())
                    if c.stopped:  # the tests say the job is done: the budget ends here
                        self._log({"train/stopped_at_frames": c.frames})
                        break
        except Exception as exc:
            if not worker_lost(exc):
                raise
            # Every stored batch was learned from: the state is whole, keep it for a resume.
            self.checkpoint()
            raise PegrlError(
                f"a collector worker was lost ({describe(exc)}); checkpointed at {c.frames} "
                f"frames: continue with pegrl train --resume {self.run_dir}"
            ) from exc

    # ---------------------------------------------------------------- per batch

    def _store(self, batch: TensorDictBase, seconds: float) -> dict[str, float]:
        """Put one collector batch in the replay buffer and count it; returns its figures
        to log (none between `log_every` batches)."""
        c = self.counters
        stats = self._episodes.add(batch)
        n = batch.numel()
        if self.cfg.train.network.recurrent:
            # trajectory ids the slice sampler can trust (pegrl.collection.replay)
            first = next_segment(self.state.replay)
            batch.set(TRAJ_KEY, trajectory_segments(batch["next", "done"], first))
        self.state.replay.extend(batch.select(*self.replay_keys, strict=False).reshape(-1))
        c.frames += n
        c.episodes += int(stats.pop("n"))
        c.batches += 1
        if fine_tuning(self.cfg, c.frames):
            self._apply_epsilon()  # from the first batch of the stage on
        if c.frames >= self.cfg.train.collector.init_random_frames:
            c.updates_target += self.updates_per_batch
        self.clock.add("collect", seconds, n)
        if "guided" in batch:
            stats["train/guided_fraction"] = float(batch["guided"].float().mean())
        stats["train/epsilon"] = float(self.explore.epsilon)
        g = self.cfg.train
        if g.loss.guide_bc_schedule != "constant" or g.guidance.finetune_frames:
            stats["train/anchor_scale"] = float(self.state.updater.anchor_scale)
        stats.update(reward_term_means(batch, self.reward_terms))
        stats["time/fps"] = n / max(seconds, 1e-9)
        return stats if c.batches % self.cfg.train.logger.log_every == 0 else {}

    def _maybe_test(self) -> dict[str, float]:
        """Algorithm 3: when due, test the deterministic actor and feed the completion count
        to the annealer (method §6; pegrl.collection.annealing); returns the test's figures
        to log (none when no test was due)."""
        annealer, c = self.state.annealer, self.counters
        if not annealer.due(c.episodes) or self.stop.is_set():
            return {}
        max_steps = self.cfg.phase_config().max_steps

        def episodes(seed: int, n: int) -> list[Any]:
            return run_episodes(self.test_env, actor, n, seed, max_steps)

        with self.clock("test") as lap:
            actor = self.eval_actor()
            with torch_threads(self.cfg.train.eval.threads):
                metrics = run_annealing_test(annealer, self.cfg.seed, episodes, summarize)
            c.tests = annealer.tests_done
            c.last_completion = metrics["eval/completion_rate"]
            self._apply_epsilon()
            metrics["train/epsilon"] = float(self.explore.epsilon)  # 0 when fine-tuning
        return {**metrics, "time/test_s": lap.seconds}

    def _maybe_select(self, final: bool = False) -> dict[str, float]:
        """When due (every `train.selection.every_frames` frames, and at the end of the run
        when the last actor, the last update's, was not tested yet), test the actor on the
        selection seeds and keep it if it is at least as good as the best so far
        (`pegrl.train.selection`); returns the test's figures to log (none when not due)."""
        selection, c = self.state.selection, self.counters
        if not selection.enabled or self.stop.is_set():
            return {}
        if not (c.updates > selection.last_updates if final else selection.due(c.frames)):
            return {}
        s = self.cfg.train.selection
        with self.clock("select") as lap:
            actor = self.eval_actor()
            with torch_threads(self.cfg.train.eval.threads):
                records = run_episodes(
                    self.test_env, actor, s.episodes, s.seed, self.cfg.phase_config().max_steps
                )
            metrics = selection.consider(actor, c.frames, c.updates, records)
        return {**metrics, "time/select_s": lap.seconds}

    def _learn(self, n: int) -> None:
        """`n` TD3 updates (none when nothing is owed), then publish the actor's weights;
        losses are averaged and logged per `updates_per_batch`. The updates' figures stay
        tensors until then: no device sync per update."""
        if n <= 0:
            return
        rb, updater, c = self.state.replay, self.state.updater, self.counters
        t0 = time.perf_counter()
        for _ in range(n):
            out = updater.update_from(rb)
            c.updates += 1
            for k, v in out.items():
                self._loss_acc[k if "/" in k else f"train/{k}"].append(v)
            if c.updates % self.updates_per_batch == 0:
                self._flush_losses(time.perf_counter() - t0)
                t0 = time.perf_counter()
        self.weights.publish()

    def _flush_losses(self, elapsed: float) -> None:
        count = len(next(iter(self._loss_acc.values()), []))
        self.clock.add("learn", elapsed, count)
        self._learn_chunks += 1
        if count and self._learn_chunks % self.cfg.train.logger.log_every == 0:
            # one read per figure; summed as Python floats, as each figure was read before
            metrics = {}
            for k, v in self._loss_acc.items():
                values = torch.stack(v).tolist()
                metrics[k] = sum(values) / len(values)
            metrics["time/updates_per_s"] = count / max(elapsed, 1e-9)
            self._log(metrics)
        self._loss_acc.clear()

    def _maybe_checkpoint(self) -> None:
        """Every `checkpoint_every` batches, except on the session's last batch (the run
        has its frames or `stop` is set): `run` writes that one after the session's
        timings."""
        c = self.counters
        if self.stop.is_set() or c.stopped or c.frames >= self.cfg.train.collector.total_frames:
            return
        if c.batches - self._last_ckpt_batches >= self.cfg.train.checkpoint_every:
            self.checkpoint()

    def checkpoint(self) -> None:
        """Write `checkpoint.pt` atomically (pegrl.io): SIGKILL-safe. It records the length
        of metrics.csv at this moment (`Counters.metrics_bytes`), for a resume to cut back
        to."""
        with self.clock("checkpoint") as lap:
            self.counters.wall_time = self.sink.wall_time
            self.counters.metrics_bytes = self.sink.tell()
            size = save_checkpoint(self.run_dir / CHECKPOINT_FILE, self.state.state_dict())
        self._last_ckpt_batches = self.counters.batches
        self._log({"time/checkpoint_s": lap.seconds, "time/checkpoint_mb": size / 2**20})

    # ---------------------------------------------------------------- end of session

    def _final_eval(self) -> dict[str, Any]:
        """The final evaluation (`train.eval`), written to final_eval.json and logged."""
        t0 = time.perf_counter()  # its own time goes to metrics.csv only (runs profile)
        final = final_evaluation(
            self.cfg, self.counters, self.state.selection, self.eval_actor(), self.progress
        )
        atomic_write_json(self.run_dir / FINAL_EVAL_FILE, final)
        self._log(final_eval_metrics(final, time.perf_counter() - t0))
        return final

    def _timings(self) -> dict[str, float]:
        return self.clock.session_timings(self.sink.wall_time if self.sink else 0.0)

    # ---------------------------------------------------------------- logging

    def _log(self, metrics: dict[str, float]) -> None:
        c = self.counters
        if self.sink is not None:
            self.sink.log(metrics, step=c.frames, updates=c.updates, episodes=c.episodes)

    def _progress(self, frames: int) -> None:
        """Advance the progress display by `frames` and show the schedule's state."""
        c, annealer = self.counters, self.state.annealer
        self.pbar.update(
            frames,
            fps=round(self.clock.rate("collect")),
            updates_per_s=round(self.clock.rate("learn"), 1),
            epsilon=annealer.epsilon,
            N=annealer.threshold,
            last_test=c.last_completion,
            updates=c.updates,
        )
