"""Where the fast rim law's friction-0.3 force aborts happen (docs/journal/, "A slow
upper bore"): the guide alone on recipes/history/insert-fast.yaml, randomisation off, friction 0.3,
30 screen episodes (seeds 600000+i); for each failure, the tip height and the last six
(pz mm, Fz N, commanded vz / full speed) before it.

    python investigations/bore-lurch/trace.py insert.guide.rim.bore_fast_z=null
    python investigations/bore-lurch/trace.py          # bore_fast_z as the recipe sets it
"""

import sys
from dataclasses import fields

import numpy as np

from pegrl.config import RandomizeConfig
from pegrl.config.recipes import load_recipe
from pegrl.sim.phases import AbortReason, get_phase
from pegrl.sim.tasks import make_composer_env

FACTORS = tuple(f.name for f in fields(RandomizeConfig))  # every per-episode draw, off
SEED, EPISODES = 600000, 30

overrides = [f"sim.randomize.{f}=null" for f in FACTORS] + ["sim.contact.friction=0.3"]
cfg = load_recipe("recipes/history/insert-fast.yaml", overrides + sys.argv[1:])
env = make_composer_env(cfg, "insert", seed=SEED)
phase = get_phase("insert")
steps = []
for i in range(EPISODES):
    env.random_state.seed(SEED + i)  # as ComposerEnv.set_seed(SEED + i)
    ts, history = env.reset(), []
    while not ts.last():
        obs = ts.observation["observation"]
        action = phase.guide_action(cfg, obs)
        history.append((obs[0] * 1000, obs[3], action[2]))
        ts = env.step(action)
    task = env.task
    if task.success:
        steps.append(task.steps)
        continue
    last = " ".join(f"({p:.2f}, {f:.0f}, {v:+.2f})" for p, f, v in history[-6:])
    print(f"seed {SEED + i}: {AbortReason(task.abort_reason).name} at step {task.steps}, "
          f"pz {history[-1][0]:.2f} mm; last six: {last}")  # fmt: skip
print(f"success {len(steps)}/{EPISODES}, mean steps {np.mean(steps):.1f}")
