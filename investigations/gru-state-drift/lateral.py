"""Where a GRU insert policy pushes (docs/journal/, "Seed 0 of the same recipe collapses"):
the command line's overrides, 10 episodes (seeds 500000+i), the last 10 steps' mean action of each.

    python investigations/gru-state-drift/lateral.py runs/insert-memory-bc1-s0 \\
        sim.contact.friction=0.3
"""

import sys
from dataclasses import fields

import numpy as np

from pegrl.config import RandomizeConfig
from pegrl.evaluation.episodes import composer_env_of, rollout_episode
from pegrl.policies.sources import load_guide, load_policy

FACTORS = tuple(f.name for f in fields(RandomizeConfig))
src = sys.argv[1]
over = [f"sim.randomize.{f}=null" for f in FACTORS] + sys.argv[2:]
policy = (
    load_guide("insert", src[6:]) if src.startswith("guide:") else load_policy(src, "insert")
).with_overrides(over)
env = policy.make_env(seed=500000)
H = []


def rec(env_, _td):
    c = composer_env_of(env_)
    st = c.task.state(c.physics)
    H.append(float(st.position[2]))


for i in range(10):
    H.clear()
    td = rollout_episode(env, policy.module, 500000 + i, 450, rec)
    a = td["action"].numpy()
    o = td["observation"].numpy()
    pz = np.array(H[: len(a)])
    ok = bool(td["next", "success"][-1].any())
    last = slice(max(0, len(a) - 10), len(a))
    print(
        f"ep {i}: {'OK ' if ok else 'FAIL'} {len(a)} steps, end pz {pz[-1] * 1000:.2f} mm, "
        f"last-10 mean action {np.round(a[last].mean(0), 2)}, "
        f"mean action overall {np.round(a.mean(0), 2)}"
    )
