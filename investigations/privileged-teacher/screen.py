"""A guide on a few conditions of the screening seeds (600000+i), randomisation off
(docs/journal/, "A privileged teacher"): per condition the success rate, the mean
steps of the successes, the peak step-mean |F| (mean, max over episodes) and the failures
by abort code (0: truncated at the step limit, 1: FORCE, as `pegrl.sim.phases.AbortReason`).

    RECIPE=recipes/history/insert-privileged.yaml \
        python investigations/privileged-teacher/screen.py 30 nominal,fr0.2,fr0.3,tilt3 \
        [key=value ...]

A condition `fr<x>` sets the friction to x; RECIPE defaults to recipes/history/insert-memory.yaml.
Each 30-episode condition takes 15-30 s on one core.
"""

import collections
import os
import sys
from dataclasses import fields

import numpy as np

from pegrl.config import RandomizeConfig
from pegrl.evaluation.episodes import rollout_episode
from pegrl.policies.sources import load_guide

FACTORS = tuple(f.name for f in fields(RandomizeConfig))  # every per-episode draw, off
SEED = 600000
RECIPE = os.environ.get("RECIPE", "recipes/history/insert-memory.yaml")
NAMED = {
    "nominal": [],
    "tilt3": ["insert.start_tilt_deg=3.0"],
    "cl0125": ["sim.geometry.hole_diameter=0.024975"],
}

episodes, conditions, extra = int(sys.argv[1]), sys.argv[2].split(","), sys.argv[3:]
for name in conditions:
    condition = [f"sim.contact.friction={name[2:]}"] if name.startswith("fr") else NAMED[name]
    overrides = [f"sim.randomize.{f}=null" for f in FACTORS] + extra + condition
    policy = load_guide("insert", RECIPE).with_overrides(overrides)
    env = policy.make_env(seed=SEED)
    # the recipe's ObservationScale (pz, Fx, Fy, Fz, Tx, Ty): back to m, N, N m
    scale = next(t for t in env.transform if hasattr(t, "scales")).scales.numpy()
    done, steps, peaks, failures = [], [], [], collections.Counter()
    for i in range(episodes):
        td = rollout_episode(env, policy.module, SEED + i, 450)
        obs = td["next", "observation"].numpy() / scale
        success = bool(td["next", "success"][-1].any())
        done.append(success)
        if success:
            steps.append(len(obs))
        else:
            failures[int(td["next", "abort_reason"][-1])] += 1
        peaks.append(np.linalg.norm(obs[:, 1:4], axis=-1).max())
    mean_steps = np.mean(steps) if steps else float("nan")
    print(
        f"{name}: {100 * np.mean(done):.1f} %, {mean_steps:.1f} steps, peak |F| mean "
        f"{np.mean(peaks):.1f} max {np.max(peaks):.1f} N, failures {dict(failures)}",
        flush=True,
    )
    env.close()
