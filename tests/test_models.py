"""The shipped policies in models/ load with today's recipe schema and act in their env."""

from __future__ import annotations

import pytest
import torch
from torchrl.envs.utils import ExplorationType, set_exploration_type

from pegrl.policies.sources import load_policy


@pytest.mark.parametrize("phase", ["search", "insert"])
def test_shipped_policy_loads_and_completes_an_episode(phase):
    policy = load_policy("pretrained", phase)
    assert policy.kind == "model" and policy.phase == phase
    figures = policy.meta["evaluation"]
    assert figures["episodes"] == 100 and 0.0 <= figures["success_rate"] <= 1.0
    env = policy.build_env(seed=10_000)
    with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
        rollout = env.rollout(policy.recipe.phase_config(phase).max_steps, policy.module)
    # Seed 10000 is the first episode of the recorded evaluation; both actors completed it.
    assert bool(rollout[-1]["next", "success"])
