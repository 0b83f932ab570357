"""pegrl.evaluation.episodes: the Wilson bound, the summary figures, seeded episodes, the
one rollout, CLI errors."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
import torch

from pegrl.envs.factory import make_env
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import (
    EpisodeRecord,
    episode_record,
    evaluate_policy,
    rollout_episode,
    summarize,
    wilson_lower_bound,
)
from pegrl.policies.sources import load_policy
from pegrl.sim.phases import AbortReason

SMOKE = "recipes/smoke.yaml"


def test_wilson_lower_bound_hand_computed():
    # 8 of 10, z = 1.96: p = 0.8, z^2 = 3.8415;
    # (0.8 + 0.19207 - 1.96 * sqrt(0.016 + 0.0096037)) / 1.38415 = 0.67845 / 1.38415 = 0.49016
    assert wilson_lower_bound(8, 10) == pytest.approx(0.49016, abs=1e-4)
    # 10 of 10: the bound is n / (n + z^2) = 10 / 13.8415 = 0.72247
    assert wilson_lower_bound(10, 10) == pytest.approx(0.72247, abs=1e-4)
    assert wilson_lower_bound(0, 10) == 0.0
    assert wilson_lower_bound(0, 0) == 0.0
    # more trials at the same rate tighten the bound
    assert wilson_lower_bound(80, 100) > wilson_lower_bound(8, 10)


def test_wilson_rejects_impossible_counts():
    with pytest.raises(PegrlError):
        wilson_lower_bound(11, 10)


def _ep(seed, success, steps, reward, peak, mean_force, abort=0):
    truncated = not success and abort == 0
    name = AbortReason(abort).name
    return EpisodeRecord(seed, success, steps, reward, peak, mean_force, abort, name, truncated)


def test_summarize_figures():
    stats = [
        _ep(0, True, 100, -10.0, 20.0, 5.0),
        _ep(1, True, 200, -30.0, 40.0, 10.0),
        _ep(2, False, 50, -50.0, 60.0, 2.0, abort=1),
        _ep(3, True, 300, -10.0, 10.0, 1.0),
        _ep(4, False, 400, -20.0, 5.0, 1.0),  # ran out of steps
    ]
    s = summarize(stats)
    assert s["episodes"] == 5
    assert s["success_rate"] == 0.6
    assert s["wilson_low"] == pytest.approx(wilson_lower_bound(3, 5))
    assert s["mean_steps"] == 200.0  # successes only: (100 + 200 + 300) / 3
    assert s["p95_steps"] == pytest.approx(290.0)  # numpy linear percentile of 100, 200, 300
    assert s["peak_force_n"] == 60.0
    # step-weighted mean |F|: (500 + 2000 + 100 + 300 + 400) / 1050
    assert s["mean_abs_force_n"] == pytest.approx(3300 / 1050)
    assert s["mean_reward_per_step"] == pytest.approx(-120 / 1050)
    assert s["mean_episode_steps"] == 210.0
    # abort counts by AbortReason name; the step limit's episodes counted apart
    assert s["aborts"] == {"FORCE": 1}
    assert s["truncated"] == 1
    assert "peak_substep_force_n" not in s  # no record has it


def test_summarize_without_successes_has_no_steps():
    s = summarize([_ep(0, False, 60, -6.0, 1.0, 0.5)])
    assert s["success_rate"] == 0.0 and s["wilson_low"] == 0.0
    assert s["mean_steps"] is None and s["p95_steps"] is None


def test_guide_evaluation_is_reproducible_per_seed(tiny_recipe):
    """Episode i of an evaluation with seed S starts from set_seed(S + i): the same seeds
    give the same episodes (so actor and guide can be compared on the same starts)."""
    cfg = tiny_recipe(["insert.max_steps=20"])
    guide = load_policy("guide", cfg.phase, recipe=cfg).module
    a = evaluate_policy(cfg, guide, 2, seed=5, with_episodes=True)
    b = evaluate_policy(cfg, guide, 2, seed=5, with_episodes=True)
    c = evaluate_policy(cfg, guide, 2, seed=6, with_episodes=True)
    assert a["per_episode"] == b["per_episode"]
    # seed 6's first episode is seed 5's second one
    assert c["per_episode"][0] == a["per_episode"][1]
    for key in ("success_rate", "wilson_low", "mean_steps", "p95_steps", "peak_force_n",
                "mean_abs_force_n", "mean_reward_per_step", "episodes"):  # fmt: skip
        assert key in a
    assert a["episodes"] == 2 and math.isfinite(a["mean_reward_per_step"])
    assert a["peak_force_n"] >= a["mean_abs_force_n"] >= 0
    # the instantaneous substep peak bounds the step-mean peak the agent sees
    assert a["peak_substep_force_n"] >= a["peak_force_n"]
    for ep in a["per_episode"]:
        assert ep["steps"] <= 20 and ep["duration_s"] == pytest.approx(
            ep["steps"] * cfg.insert.control_period
        )
        assert ep["truncated"] == (not ep["success"] and ep["abort_reason"] == 0)


def test_rollout_callback_sees_the_reset_and_every_step(tiny_recipe):
    """The callback of the one rollout (the video renderer's hook) runs after the reset and
    after every step, the last included; it does not change the episode."""
    cfg = tiny_recipe(["insert.max_steps=12"])
    guide = load_policy("guide", cfg.phase, recipe=cfg).module
    env = make_env(cfg.phase, recipe=cfg, seed=0)
    try:
        seen = []
        td = rollout_episode(env, guide, 3, 12, callback=lambda e, t: seen.append(t.copy()))
        plain = rollout_episode(env, guide, 3, 12)
    finally:
        env.close()
    assert len(seen) == td.shape[0] + 1
    assert "next" not in seen[0].keys()  # noqa: SIM118 (a TensorDict has no `in`)
    assert all("next" in t.keys() for t in seen[1:])  # noqa: SIM118
    torch.testing.assert_close(seen[-1]["next", "force"], td["next", "force"][-1])
    assert episode_record(td, 3) == episode_record(plain, 3)


@pytest.mark.parametrize(
    "args",
    [
        ["eval", "/nonexistent/run"],
        ["eval", "recipes", "--episodes", "2"],
    ],
)
def test_eval_bad_run_dir_is_one_line_error(args):
    proc = subprocess.run(
        [sys.executable, "-m", "pegrl.cli", *args], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pegrl: error:"), proc.stderr
    assert "Traceback" not in proc.stderr


def test_evaluate_policy_acts_under_the_recipe_eval_threads_and_restores_the_caller_s(
    thread_probe,
    tiny_recipe,
):
    """Every evaluation (a training's final one, `pegrl eval`, an export's replay) acts
    under `train.eval.threads`, whatever the caller set, and leaves the caller's setting."""
    cfg = tiny_recipe(["insert.max_steps=3", "train.eval.threads=1"])
    guide = load_policy("guide", cfg.phase, recipe=cfg).module
    evaluate_policy(cfg, thread_probe.wrap(guide), 1, seed=5)
    thread_probe.assert_acted_under(1)
