"""The guide controller alone (method §5, eqs. 5 and 10): the baseline a learned policy must
beat on steps and contact force (`pegrl guide`).

The episodes run on the raw composer environment with the float64 observations the task
computes, not through the TorchRL layer (whose float32 observations round the guide law's
input), so the baseline does not depend on that layer. Episode i starts from the
generator re-seeded with `seed + i`, as `ComposerEnv.set_seed` does for `pegrl eval`, so
`pegrl guide --seed S` and `pegrl eval guide --seed S` play the same starts. They produce the one
`EpisodeRecord` and go through the one `summarize`; `summarize_guide` adds what only this
run measures: penetration (the accuracy bar of method §1), |Fz| over every step, the peak
|Fz| of the successful episodes and the env's step rate.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pegrl.config import RecipeConfig
from pegrl.config.validation import NOISE_GROUPS
from pegrl.core.progress import Progress
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import EpisodeRecord, summarize
from pegrl.sim.phases import AbortReason, get_phase
from pegrl.sim.tasks import make_composer_env


@dataclass
class GuideRun:
    """The records of `run_guide_episodes` and what its summary needs beyond them."""

    records: list[EpisodeRecord]
    abs_fz_n: list[np.ndarray] = field(default_factory=list)
    """Per episode, |Fz| of the step-mean wrench at every step, N."""
    steps_per_s: float = 0.0
    """Env steps per second of wall time (guide law included)."""


def check_raw_env_recipe(cfg: RecipeConfig, phase: str) -> None:
    """A one-line `PegrlError` when `cfg` sets sensor or control noise or the sensor tare:
    these episodes run on the raw composer env, without the TorchRL observation chain that
    applies them, so they would be silently ignored (`pegrl eval guide` plays the guide
    with the chain)."""
    if cfg.env.tare:
        raise PegrlError(
            "env.tare=true would change nothing here: the guide runs on the raw composer "
            "env, without the observation chain that tares the F/T sensor; evaluate it with "
            f"the chain: pegrl eval guide --phase {phase} ..."
        )
    for group in NOISE_GROUPS:
        noise = getattr(cfg.env, group)
        for name, value in vars(noise).items():
            if value:
                raise PegrlError(
                    f"env.{group}.{name}={value:g} would change nothing here: the guide runs "
                    "on the raw composer env, without the observation chain; evaluate it "
                    f"with the chain: pegrl eval guide --phase {phase} ..."
                )


def run_guide_episodes(
    cfg: RecipeConfig, phase: str, episodes: int, seed: int, progress: bool = False
) -> GuideRun:
    """Guide episodes `seed .. seed + episodes - 1` of `phase` (episode i from the start
    generator seeded with `seed + i`), with penetration tracking on; `progress` shows
    `pegrl.core.progress.Progress` on stderr (a bar on a terminal, else a line every 30 s).
    A recipe with sensor or control noise is refused (`check_raw_env_recipe`)."""
    check_raw_env_recipe(cfg, phase)
    env = make_composer_env(cfg, phase, seed=seed)
    task = env.task
    spec = get_phase(phase)
    task.track_penetration = True
    run = GuideRun(records=[])
    steps_total, t0 = 0, time.perf_counter()
    bar = Progress(episodes, f"guide {phase}", "episode", enabled=progress)
    for i in range(episodes):
        env.random_state.seed((seed + i) % 2**32)  # as ComposerEnv.set_seed(seed + i)
        ts = env.reset()
        peak, norms, abs_fz, reward_sum = 0.0, [], [], 0.0
        while not ts.last():
            obs = ts.observation
            ts = env.step(spec.guide_action(cfg, obs["observation"], obs["friction"]))
            force = ts.observation["force"]
            norm = float(np.linalg.norm(force))
            peak = max(peak, norm)
            norms.append(norm)
            abs_fz.append(abs(float(force[2])))
            reward_sum += float(ts.reward)
        steps_total += task.steps
        run.abs_fz_n.append(np.asarray(abs_fz))
        run.records.append(_record(task, peak, norms, abs_fz, reward_sum, env, seed + i))
        bar.update(1, successes=sum(r.success for r in run.records))
    bar.close()
    elapsed = time.perf_counter() - t0
    run.steps_per_s = steps_total / max(elapsed, 1e-9)
    return run


def _record(
    task: Any,
    peak: float,
    norms: list[float],
    abs_fz: list[float],
    reward_sum: float,
    env: Any,
    seed: int,
) -> EpisodeRecord:
    abort = AbortReason(task.abort_reason)
    return EpisodeRecord(
        seed=seed,
        success=bool(task.success),
        steps=int(task.steps),
        reward_sum=reward_sum,
        peak_force_n=peak,
        mean_abs_force_n=float(np.mean(norms)) if norms else 0.0,
        abort_reason=int(abort),
        abort_name=abort.name,
        truncated=not task.terminated,  # the step limit ended it (PegTask.terminated)
        duration_s=float(env.physics.data.time),
        peak_substep_force_n=float(task.peak_force),
        max_penetration_m=float(task.max_penetration),
        peak_abs_fz_n=max(abs_fz, default=0.0),
    )


def summarize_guide(run: GuideRun) -> dict[str, Any]:
    """`summarize` of the records plus: peak_abs_fz_success_n (largest |Fz| over the
    successful episodes, None without one), mean_abs_fz_n (mean |Fz| over every step of
    every episode), max_penetration_mm, env_steps_per_s."""
    records = run.records
    all_fz = np.concatenate([fz for fz in run.abs_fz_n if fz.size] or [np.zeros(1)])
    wins = [r.peak_abs_fz_n for r in records if r.success]
    return {
        **summarize(records),
        "peak_abs_fz_success_n": max(wins, default=None),
        "mean_abs_fz_n": float(all_fz.mean()),
        "max_penetration_mm": 1e3 * max(r.max_penetration_m or 0.0 for r in records),
        "env_steps_per_s": run.steps_per_s,
    }
