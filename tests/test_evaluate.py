"""pegrl.evaluate: the Wilson bound, the summary figures, seeded episodes, CLI errors."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from pegrl.config import load_recipe
from pegrl.evaluate import (
    EpisodeStats,
    evaluate_policy,
    make_guide,
    summarize,
    wilson_lower_bound,
)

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
    from pegrl.errors import PegrlError

    with pytest.raises(PegrlError):
        wilson_lower_bound(11, 10)


def _ep(seed, success, steps, reward, peak, mean_force, abort=0):
    return EpisodeStats(seed, success, steps, reward, peak, mean_force, abort)


def test_summarize_figures():
    stats = [
        _ep(0, True, 100, -10.0, 20.0, 5.0),
        _ep(1, True, 200, -30.0, 40.0, 10.0),
        _ep(2, False, 50, -50.0, 60.0, 2.0, abort=1),
        _ep(3, True, 300, -10.0, 10.0, 1.0),
    ]
    s = summarize(stats)
    assert s["episodes"] == 4
    assert s["success_rate"] == 0.75
    assert s["wilson_low"] == pytest.approx(wilson_lower_bound(3, 4))
    assert s["mean_steps"] == 200.0  # successes only: (100 + 200 + 300) / 3
    assert s["p95_steps"] == pytest.approx(290.0)  # numpy linear percentile of 100, 200, 300
    assert s["peak_force_n"] == 60.0
    # step-weighted mean |F|: (500 + 2000 + 100 + 300) / 650
    assert s["mean_abs_force_n"] == pytest.approx(2900 / 650)
    assert s["mean_reward_per_step"] == pytest.approx(-100 / 650)
    assert s["abort_reasons"] == {"1": 1}


def test_summarize_without_successes_has_no_steps():
    s = summarize([_ep(0, False, 60, -6.0, 1.0, 0.5)])
    assert s["success_rate"] == 0.0 and s["wilson_low"] == 0.0
    assert s["mean_steps"] is None and s["p95_steps"] is None


def test_guide_evaluation_is_reproducible_per_seed():
    """Episode i of an evaluation with seed S starts from set_seed(S + i): the same seeds
    give the same episodes (so actor and guide can be compared on the same starts)."""
    cfg = load_recipe(SMOKE, ["insert.max_steps=20"])
    guide = make_guide(cfg)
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
