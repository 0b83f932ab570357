"""Deterministic episodes and the figures the paper reports (method §7): completion rate, steps
to complete, contact force, reward.

One record (`EpisodeRecord`), one rollout (`rollout_episode`) and one summary
(`summarize`) serve every caller: `pegrl eval`, the in-training tests of the annealing
schedule (Algorithm 3) and the final evaluation, the robustness settings, both phases of an
assembly episode and `pegrl render`. So every number is computed one way; the guide is one
more policy here (`pegrl eval guide`), with the contact penetration tracked on request
(`track_penetration`: the accuracy bar of method §1).

Seeds: episode `i` of an evaluation with seed `S` starts from `env.set_seed(S + i)`, so the
learned policy and the guide can be compared on exactly the same start states.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import IO, Any

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.envs import EnvBase, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type, step_mdp

from pegrl.config import RecipeConfig
from pegrl.core.progress import Progress
from pegrl.core.seeding import seed_range
from pegrl.core.threads import torch_threads
from pegrl.envs.composer_env import ComposerEnv
from pegrl.envs.factory import make_env
from pegrl.errors import PegrlError
from pegrl.sim.family import tasks_of
from pegrl.sim.phases import AbortReason
from pegrl.sim.randomize import scene_of

WILSON_Z95 = 1.959963984540054
"""Two-sided 95% normal quantile."""

StepCallback = Callable[[EnvBase, TensorDictBase], None]
"""`callback(env, td)` of `rollout_episode`: after the reset (root entries only) and after
every step (with `next`), the last one included."""


def wilson_interval(successes: int, n: int, z: float = WILSON_Z95) -> tuple[float, float]:
    """The Wilson score interval (low, high) for a binomial proportion.

    `(p + z²/2n ± z sqrt(p(1-p)/n + z²/4n²)) / (1 + z²/n)` with `p = successes / n`;
    (0, 1) for `n = 0`. Unlike `p ± z sqrt(p(1-p)/n)` it stays inside [0, 1] and does not
    collapse to a point at 0 or n successes.
    """
    if n <= 0:
        return 0.0, 1.0
    if not 0 <= successes <= n:
        raise PegrlError(f"successes ({successes}) must be within [0, {n}]")
    p = successes / n
    z2 = z * z
    centre = p + z2 / (2 * n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    low = 0.0 if successes == 0 else max(0.0, (centre - half) / (1 + z2 / n))
    high = 1.0 if successes == n else min(1.0, (centre + half) / (1 + z2 / n))
    return low, high


def wilson_lower_bound(successes: int, n: int, z: float = WILSON_Z95) -> float:
    """Lower bound of the Wilson score interval (`wilson_interval`); 0 for `n = 0`. A
    completion rate from 100 episodes is reported with it, so a claim "at least x" is
    checked against the bound and not against the point estimate.
    """
    return 0.0 if n <= 0 else wilson_interval(successes, n, z)[0]


@dataclass
class EpisodeRecord:
    """The figures of one episode (of one phase, for an assembly).

    Forces are the true contact force on the peg, |F| the Euclidean norm of (Fx, Fy, Fz).
    Fields that need the composer task (`peak_substep_force_n`, `duration_s`,
    `max_penetration_m`) are None where the episode ran on an env without one.
    """

    seed: int | None
    """The `set_seed` the episode started from (episode i of a run with seed S: S + i);
    None for the insert phase of an assembly, which starts from the hand-over."""
    success: bool
    steps: int
    reward_sum: float
    peak_force_n: float
    """Largest |F| of the step-mean wrench the agent sees, N."""
    mean_abs_force_n: float
    """Mean |F| over the episode's steps, N."""
    abort_reason: int
    """An `AbortReason` code (0: not aborted)."""
    abort_name: str
    """Its `AbortReason` name (`NONE`, `FORCE`, ...)."""
    truncated: bool
    """Ended by the step limit (neither success nor abort)."""
    duration_s: float | None = None
    """Simulated time of the episode, s."""
    peak_substep_force_n: float | None = None
    """Largest instantaneous |F| over every physics substep, N."""
    max_penetration_m: float | None = None
    """Deepest contact penetration, m (only where the task tracks it)."""
    peak_abs_fz_n: float | None = None
    """Largest |Fz| of the step-mean wrench, N (the axial push)."""
    part: str | None = None
    """The part the episode played, on a recipe with a family (`sim.parts`); else None."""

    @property
    def failure(self) -> str | None:
        """None on success, else the abort name or `truncated`."""
        if self.success:
            return None
        return self.abort_name if self.abort_reason else "truncated"

    def as_dict(self) -> dict[str, Any]:
        """The fields plus `failure`, for JSON."""
        return {**asdict(self), "failure": self.failure}


def rollout_episode(
    env: EnvBase,
    policy: Any,
    seed: int | None,
    max_steps: int,
    callback: StepCallback | None = None,
) -> TensorDictBase:
    """One deterministic episode of `policy` on `env`, stacked like `env.rollout` output
    (shape [steps]; root: the step's input, `next`: its outcome).

    `seed`: `env.set_seed(seed)` first; None where the caller seeded the env (an assembly's
    phases, whose insert reset is the hand-over). TorchRL's deterministic exploration type
    (the actor's mean action, no exploration noise) and no autograd. `callback(env, td)`
    runs after the reset (root entries only) and after every step (with `next`), the last
    one included, for the video renderer.
    """
    if seed is not None:
        env.set_seed(seed)
    steps = []
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        td = env.reset()
        if callback is not None:
            callback(env, td)
        for _ in range(max_steps):
            td = env.step(policy(td))
            steps.append(td)
            if callback is not None:
                callback(env, td)
            if bool(td["next", "done"].any()):
                break
            td = step_mdp(td)
    return torch.stack(steps)


def composer_env_of(env: EnvBase) -> Any | None:
    """The composer environment under a pegrl TorchRL env (`make_env`, an assembly phase),
    or None for any other env."""
    base = env.base_env if isinstance(env, TransformedEnv) else env
    return base.composer_env if isinstance(base, ComposerEnv) else None


def episode_record(
    td: TensorDictBase,
    seed: int | None,
    task: Any | None = None,
    duration_s: float | None = None,
) -> EpisodeRecord:
    """The `EpisodeRecord` of a rollout from `rollout_episode`; `task` (the composer task
    right after the episode) adds the substep peak force and, where tracked, the
    penetration."""
    nxt = td["next"]
    force = nxt["force"].reshape(-1, 3).double().norm(dim=-1)
    abort = int(nxt["abort_reason"][-1].reshape(-1)[0])
    return EpisodeRecord(
        seed=seed,
        success=bool(nxt["success"][-1].any()),
        steps=int(td.shape[-1]),
        reward_sum=float(nxt["reward"].double().sum()),
        peak_force_n=float(force.max()),
        mean_abs_force_n=float(force.mean()),
        abort_reason=abort,
        abort_name=AbortReason(abort).name,
        truncated=bool(nxt["truncated"][-1].any()),
        duration_s=duration_s,
        peak_substep_force_n=None if task is None else float(task.peak_force),
        max_penetration_m=(
            float(task.max_penetration) if task is not None and task.track_penetration else None
        ),
        peak_abs_fz_n=float(nxt["force"].reshape(-1, 3)[:, 2].double().abs().max()),
        part=getattr(task, "part_name", None),
    )


def run_episode(env: EnvBase, policy: Any, seed: int, max_steps: int) -> EpisodeRecord:
    """One episode of `policy` on `env` from `env.set_seed(seed)` (see `rollout_episode`)."""
    td = rollout_episode(env, policy, seed, max_steps)
    composer = composer_env_of(env)
    if composer is None:
        return episode_record(td, seed)
    # physics time restarts at 0 on reset: it is the episode's duration
    return episode_record(td, seed, composer.task, float(composer.physics.data.time))


def run_episodes(
    env: EnvBase, policy: Any, episodes: int, seed: int, max_steps: int
) -> list[EpisodeRecord]:
    """Episodes `seed, seed + 1, ..., seed + episodes - 1` of `policy` on `env`."""
    return [run_episode(env, policy, seed + i, max_steps) for i in range(episodes)]


def _percentile(values: Sequence[float], q: float) -> float:
    """Linear-interpolation percentile (numpy's default), q in [0, 100]."""
    return float(np.percentile(np.asarray(values, dtype=float), q))


def abort_counts(records: Sequence[EpisodeRecord]) -> dict[str, int]:
    """Aborted episodes per `AbortReason` name, e.g. `{"FORCE": 2}` (names sorted)."""
    counts: dict[str, int] = {}
    for r in records:
        if r.abort_reason:
            counts[r.abort_name] = counts.get(r.abort_name, 0) + 1
    return dict(sorted(counts.items()))


def summarize(records: Sequence[EpisodeRecord]) -> dict[str, Any]:
    """The evaluation figures of a list of episodes.

    - success_rate, wilson_low (95% Wilson lower bound of the success rate);
    - mean_steps, p95_steps: steps to complete, over the successful episodes only
      (None when none succeeded): the paper's "steps to complete";
    - peak_force_n: the largest |F| over all episodes; mean_abs_force_n: mean |F| over all
      steps of all episodes; peak_substep_force_n (where every record has it): the largest
      instantaneous |F|;
    - mean_reward_per_step: total reward / total steps (the paper's "mean reward per step");
    - episodes, mean_episode_steps; aborts (count per `AbortReason` name), truncated (the
      episodes the step limit ended);
    - where every record has it: peak_abs_fz_success_n (the largest |Fz| of the successful
      episodes, None without one) and max_penetration_mm (the deepest contact penetration,
      where the task tracked it);
    - where the episodes played a family of parts (`sim.parts`): parts, per part its
      episodes, successes and success rate.
    """
    n = len(records)
    if n == 0:
        raise PegrlError("no episodes to summarize")
    wins = [r for r in records if r.success]
    total_steps = sum(r.steps for r in records)
    out: dict[str, Any] = {
        "episodes": n,
        "success_rate": len(wins) / n,
        "wilson_low": wilson_lower_bound(len(wins), n),
        "mean_steps": (sum(r.steps for r in wins) / len(wins)) if wins else None,
        "p95_steps": _percentile([r.steps for r in wins], 95) if wins else None,
        "peak_force_n": max(r.peak_force_n for r in records),
        "mean_abs_force_n": sum(r.mean_abs_force_n * r.steps for r in records) / total_steps,
        "mean_reward_per_step": sum(r.reward_sum for r in records) / total_steps,
        "mean_episode_steps": total_steps / n,
        "aborts": abort_counts(records),
        "truncated": sum(1 for r in records if r.truncated),
    }
    substep = [r.peak_substep_force_n for r in records]
    if all(v is not None for v in substep):
        out["peak_substep_force_n"] = max(substep)  # type: ignore[type-var]
    if all(r.peak_abs_fz_n is not None for r in records):
        out["peak_abs_fz_success_n"] = max((r.peak_abs_fz_n for r in wins), default=None)
    if all(r.max_penetration_m is not None for r in records):
        out["max_penetration_mm"] = 1e3 * max(r.max_penetration_m for r in records)
    if any(r.part is not None for r in records):
        out["parts"] = per_part(records)
    return out


def per_part(records: Sequence[EpisodeRecord]) -> dict[str, dict[str, Any]]:
    """Episodes, successes and success rate of each part the records played, by name."""
    out: dict[str, dict[str, Any]] = {}
    for name in sorted({str(r.part) for r in records}):
        mine = [r for r in records if str(r.part) == name]
        wins = sum(r.success for r in mine)
        out[name] = {"episodes": len(mine), "successes": wins, "success_rate": wins / len(mine)}
    return out


def evaluate_policy(
    cfg: RecipeConfig,
    policy: Any,
    episodes: int,
    seed: int,
    env: EnvBase | None = None,
    with_episodes: bool = False,
    progress: bool | None = None,
    progress_stream: IO[str] | None = None,
    track_penetration: bool = False,
) -> dict[str, Any]:
    """Summary figures of `episodes` deterministic episodes of `policy` (an actor or the
    guide) in `cfg.phase`, on the seeds `seed .. seed + episodes - 1` (`env`: default, a
    fresh `make_env` of the recipe, closed afterwards); `with_episodes` adds
    `per_episode`, one record each. `progress` (`pegrl.core.progress.Progress`: None = a bar
    on a terminal, a log line every 30 s otherwise; False = none; on `progress_stream`,
    default stderr) shows the episodes done and the success rate so far. Runs under the
    recipe's `train.eval.threads` torch threads wherever it is called (the training's final
    evaluation, `pegrl eval`, an export's replay), so that the figures do not depend on the
    caller. `track_penetration` records the deepest contact at every physics substep
    (slower; `max_penetration_mm`)."""
    if episodes < 1:
        raise PegrlError(f"episodes must be >= 1, got {episodes}")
    own_env = env is None
    if env is None:
        env = make_env(cfg.phase, recipe=cfg, seed=seed)
    composer = composer_env_of(env)
    tasks = () if composer is None else tasks_of(composer)  # every part of a family
    tracked = [task.track_penetration for task in tasks]
    if track_penetration:
        if composer is None:
            raise PegrlError("penetration tracking needs a pegrl env (make_env)")
        for task in tasks:
            task.track_penetration = True
    max_steps = cfg.phase_config().max_steps
    records: list[EpisodeRecord] = []
    try:
        bar = Progress(episodes, "eval", "episode", enabled=progress, stream=progress_stream)
        with bar, torch_threads(cfg.train.eval.threads):
            for i in range(episodes):
                records.append(run_episode(env, policy, seed + i, max_steps))
                wins = sum(r.success for r in records)
                bar.update(1, success_rate=round(wins / len(records), 3))
    finally:
        for task, was in zip(tasks, tracked, strict=True):
            task.track_penetration = was  # a caller's env as it was
        if own_env:
            env.close()
    out = summarize(records)
    out["seed"] = seed
    out["phase"] = cfg.phase
    out["seed_range"] = seed_range(seed, episodes)  # docs/method.md, "Seed ranges"
    out["scene"] = scene_of(cfg)  # what the episodes played: drawn ranges or fixed values
    if with_episodes:
        out["per_episode"] = [r.as_dict() for r in records]
    return out
