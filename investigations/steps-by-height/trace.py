"""Where an insert controller spends its steps, by tip height (docs/journal/, "Where
the steps go"): the nominal scene with randomisation off, episodes from seeds 500000+i,
the mean number of agent steps (5 ms each) the tip spends in each height band. At the
50 mm/s tool-speed cap a step moves the tip 0.25 mm, so a band of h mm takes at least
4 h steps (the 28.5 mm stroke: 114); the floor printed is the recipe's own cap's
(`insert.max_linear_speed`, recipes/history/insert-tool75.yaml: 75 mm/s, 0.375 mm per step).

    python investigations/steps-by-height/trace.py models/insert 20
    python investigations/steps-by-height/trace.py guide:recipes/paper/insert.yaml 20
    python investigations/steps-by-height/trace.py guide:recipes/history/insert-fast.yaml 20 \
        [key=value ...]
"""

import sys
from dataclasses import fields

import numpy as np

from pegrl.config import RandomizeConfig
from pegrl.evaluation.episodes import composer_env_of, rollout_episode
from pegrl.policies.sources import load_guide, load_policy

FACTORS = tuple(f.name for f in fields(RandomizeConfig))  # every per-episode draw, off
SEED = 500000
# tip height bands, m: free space and the chamfer's contact, the chamfer foot and the rim
# law's slow entry (26.5 -> 24.5 mm), the first bore millimetre (insert-fast's eq. 10 b2),
# the rest of the bore
EDGES = (np.inf, 0.0265, 0.0245, 0.0235, 0.0)

src, episodes, extra = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
overrides = [f"sim.randomize.{f}=null" for f in FACTORS] + extra
if src.startswith("guide:"):
    policy = load_guide("insert", src.removeprefix("guide:")).with_overrides(overrides)
else:
    policy = load_policy(src, "insert").with_overrides(overrides)
env = policy.make_env(seed=SEED)
in_band, total, successes = np.zeros(len(EDGES) - 1), [], 0
heights: list[float] = []


def record(env_, _td) -> None:
    composer = composer_env_of(env_)
    heights.append(float(composer.task.state(composer.physics).position[2]))


for i in range(episodes):
    heights.clear()
    td = rollout_episode(env, policy.module, SEED + i, 450, record)
    pz = np.array(heights[:-1])  # the height each step starts from
    for b in range(len(EDGES) - 1):
        in_band[b] += np.sum((pz <= EDGES[b]) & (pz > EDGES[b + 1]))
    total.append(td.shape[-1])
    successes += bool(td["next", "success"][-1].any())
step_at_cap = policy.cfg.control("insert").max_linear_speed * policy.cfg.insert.control_period
print(f"{src}: {successes}/{episodes} inserted, {np.mean(total):.1f} steps per episode")
for b in range(len(EDGES) - 1):
    top = "start" if np.isinf(EDGES[b]) else f"{EDGES[b] * 1000:.1f}"
    band = EDGES[b] - EDGES[b + 1]
    floor = "" if np.isinf(EDGES[b]) else f" (cap floor {band / step_at_cap:.0f})"
    print(f"  {top} -> {EDGES[b + 1] * 1000:.1f} mm: {in_band[b] / episodes:.1f} steps{floor}")
