"""`pegrl eval`: deterministic episodes of a trained actor (or of the guide) and the figures
the paper reports (SPEC §7): completion rate, steps to complete, contact force, reward.

The same functions serve the in-training tests of the annealing schedule (SPEC §6,
Algorithm 3) and the final evaluation, so every number is computed one way. Episode `i`
of an evaluation with seed `S` starts from `env.set_seed(S + i)`, so the learned policy
and the guide can be compared on exactly the same start states.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pegrl.errors import PegrlError

if TYPE_CHECKING:
    import argparse

    from torchrl.envs import EnvBase

    from pegrl.config import RecipeConfig

WILSON_Z95 = 1.959963984540054
"""Two-sided 95% normal quantile."""


def wilson_lower_bound(successes: int, n: int, z: float = WILSON_Z95) -> float:
    """Lower bound of the Wilson score interval for a binomial proportion.

    `(p + z²/2n - z sqrt(p(1-p)/n + z²/4n²)) / (1 + z²/n)` with `p = successes / n`;
    0 for `n = 0`.
    """
    if n <= 0:
        return 0.0
    if not 0 <= successes <= n:
        raise PegrlError(f"successes ({successes}) must be within [0, {n}]")
    if successes == 0:
        return 0.0
    p = successes / n
    z2 = z * z
    centre = p + z2 / (2 * n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return max(0.0, (centre - half) / (1 + z2 / n))


@dataclass
class EpisodeStats:
    """Figures of one episode."""

    seed: int
    success: bool
    steps: int
    reward_sum: float
    peak_force_n: float
    """Largest |F| (Euclidean norm of the wrist force) over the episode, N."""
    mean_abs_force_n: float
    """Mean |F| over the episode's steps, N."""
    abort_reason: int


def rollout_episode(env: EnvBase, policy: Any, seed: int, max_steps: int) -> Any:
    """The rollout tensordict (shape [steps]) of one episode of `policy` on `env` from
    `env.set_seed(seed)`, with TorchRL's deterministic exploration type (the actor's mean
    action, no exploration noise)."""
    import torch
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    env.set_seed(seed)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        return env.rollout(max_steps, policy, break_when_any_done=True, auto_reset=True)


def run_episode(env: EnvBase, policy: Any, seed: int, max_steps: int) -> EpisodeStats:
    """One episode of `policy` on `env` from `env.set_seed(seed)` (see `rollout_episode`)."""
    return episode_stats(rollout_episode(env, policy, seed, max_steps), seed)


def episode_stats(td: Any, seed: int) -> EpisodeStats:
    """The `EpisodeStats` of a rollout tensordict from `rollout_episode`."""
    nxt = td["next"]
    force = nxt["force"].reshape(-1, 3).double().norm(dim=-1)
    success = bool(nxt["success"][-1].any())
    return EpisodeStats(
        seed=seed,
        success=success,
        steps=int(td.shape[-1]),
        reward_sum=float(nxt["reward"].double().sum()),
        peak_force_n=float(force.max()),
        mean_abs_force_n=float(force.mean()),
        abort_reason=int(nxt["abort_reason"][-1].reshape(-1)[0]),
    )


def run_episodes(
    env: EnvBase, policy: Any, episodes: int, seed: int, max_steps: int
) -> list[EpisodeStats]:
    """Episodes `seed, seed + 1, ..., seed + episodes - 1` of `policy` on `env`."""
    return [run_episode(env, policy, seed + i, max_steps) for i in range(episodes)]


def _percentile(values: list[float], q: float) -> float:
    """Linear-interpolation percentile (numpy's default), q in [0, 100]."""
    import numpy as np

    return float(np.percentile(np.asarray(values, dtype=float), q))


def summarize(stats: list[EpisodeStats]) -> dict[str, Any]:
    """The evaluation figures of a list of episodes.

    - success_rate, wilson_low (95% Wilson lower bound of the success rate);
    - mean_steps, p95_steps: steps to complete, over the successful episodes only
      (None when none succeeded) — the paper's "steps to complete";
    - peak_force_n: the largest |F| over all episodes; mean_abs_force_n: mean |F| over all
      steps of all episodes;
    - mean_reward_per_step: total reward / total steps (the paper's "mean reward per step");
    - episodes, mean_episode_steps, abort_reasons (count per code; pegrl.sim AbortReason).
    """
    n = len(stats)
    if n == 0:
        raise PegrlError("no episodes to summarise")
    wins = [s for s in stats if s.success]
    total_steps = sum(s.steps for s in stats)
    aborts: dict[str, int] = {}
    for s in stats:
        if s.abort_reason:
            aborts[str(s.abort_reason)] = aborts.get(str(s.abort_reason), 0) + 1
    return {
        "episodes": n,
        "success_rate": len(wins) / n,
        "wilson_low": wilson_lower_bound(len(wins), n),
        "mean_steps": (sum(s.steps for s in wins) / len(wins)) if wins else None,
        "p95_steps": _percentile([s.steps for s in wins], 95) if wins else None,
        "peak_force_n": max(s.peak_force_n for s in stats),
        "mean_abs_force_n": sum(s.mean_abs_force_n * s.steps for s in stats) / total_steps,
        "mean_reward_per_step": sum(s.reward_sum for s in stats) / total_steps,
        "mean_episode_steps": total_steps / n,
        "abort_reasons": aborts,
    }


def evaluate_policy(
    cfg: RecipeConfig,
    policy: Any,
    episodes: int,
    seed: int,
    env: EnvBase | None = None,
    with_episodes: bool = False,
) -> dict[str, Any]:
    """Summary figures of `episodes` deterministic episodes of `policy` (an actor or the
    guide) in `cfg.phase`, on the seeds `seed .. seed + episodes - 1`."""
    if episodes < 1:
        raise PegrlError(f"episodes must be >= 1, got {episodes}")
    own_env = env is None
    if env is None:
        from pegrl import make_env

        env = make_env(cfg.phase, recipe=cfg, seed=seed)
    try:
        max_steps = cfg.phase_config().max_steps
        stats = run_episodes(env, policy, episodes, seed, max_steps)
    finally:
        if own_env:
            env.close()
    out = summarize(stats)
    out["seed"] = seed
    out["phase"] = cfg.phase
    if with_episodes:
        out["per_episode"] = [asdict(s) for s in stats]
    return out


def load_run_actor(run_dir: str | Path) -> tuple[RecipeConfig, Any]:
    """The resolved recipe and the trained actor (latest checkpoint) of a run folder."""
    from pegrl import make_env
    from pegrl.agents.td3 import make_actor
    from pegrl.config import load_recipe
    from pegrl.runs import CHECKPOINT_FILE, CONFIG_FILE, load_checkpoint, require_run_dir

    path = require_run_dir(run_dir)
    cfg = load_recipe(path / CONFIG_FILE)
    state = load_checkpoint(path / CHECKPOINT_FILE)
    env = make_env(cfg.phase, recipe=cfg, seed=0)
    try:
        obs_dim = env.observation_spec["observation"].shape[-1]
        actor = make_actor(cfg, obs_dim, env.action_spec)
    finally:
        env.close()
    actor.load_state_dict(state["actor"])
    actor.eval()
    return cfg, actor


def make_guide(cfg: RecipeConfig) -> Any:
    """The phase's guide controller as a TensorDictModule (SPEC §5)."""
    from pegrl.envs.guide_policy import GuidePolicy

    return GuidePolicy(cfg.phase, cfg)


def format_value(v: Any) -> str:
    """One figure for a human-readable table: `-` for None, 4 significant digits."""
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def format_summary(summary: dict[str, Any]) -> str:
    """Human-readable lines of `summarize` output."""
    fmt = format_value

    keys = [
        "policy", "phase", "episodes", "seed", "success_rate", "wilson_low", "mean_steps",
        "p95_steps", "peak_force_n", "mean_abs_force_n", "mean_reward_per_step",
        "abort_reasons",
    ]  # fmt: skip
    return "\n".join(f"{k:>22}: {fmt(summary.get(k))}" for k in keys if k in summary)


def run_eval_command(args: argparse.Namespace) -> int:
    """`pegrl eval RUN_DIR --episodes N --seed S [--json] [--guide]`; with noise settings,
    overrides, --out or a recipe file, the robustness evaluation (pegrl.robustness)."""
    from pegrl.runs import require_run_dir

    robust = ("noise", "noise_sweep", "set", "out")
    if any(getattr(args, k, None) for k in robust) or Path(args.run_dir).is_file():
        from pegrl.robustness import run_robustness_command

        return run_robustness_command(args)

    require_run_dir(args.run_dir)  # fail fast, before the heavy imports
    import torch

    cfg, actor = load_run_actor(args.run_dir)
    torch.set_num_threads(cfg.train.threads)
    seed = cfg.train.eval.seed if args.seed is None else args.seed
    episodes = cfg.train.eval.episodes if args.episodes is None else args.episodes
    policy = make_guide(cfg) if args.guide else actor
    summary = evaluate_policy(cfg, policy, episodes, seed, with_episodes=args.per_episode)
    summary["policy"] = "guide" if args.guide else "actor"
    summary["run"] = str(args.run_dir)
    if getattr(args, "video", False):  # pegrl.render: mp4 of episode `seed`, wandb if used
        from pegrl.render import eval_video

        summary["video"] = eval_video(args.run_dir, seed, guide=args.guide)["video"]
    if args.json:
        sys.stdout.write(json.dumps(summary, sort_keys=True) + "\n")
    else:
        print(format_summary(summary))
    return 0
