"""Step by step through the bore entry (docs/journal/, "A privileged teacher"): the
tip height, the wrench and the guide's action at every other step from the first chamfer
contact (pz <= 26.6 mm), 20 steps per episode, randomisation off, screening seeds
600000+i, so that a wedged episode can be told from one that slides in.

    python investigations/privileged-teacher/wedge.py sim.contact.friction=0.3 5 \
        insert.guide.rim.entry_descent=-0.05 insert.guide.rim.entry_force_gain=0.005
"""

import sys
from dataclasses import fields

import numpy as np

from pegrl.config import RandomizeConfig
from pegrl.evaluation.episodes import rollout_episode
from pegrl.policies.sources import load_guide

FACTORS = tuple(f.name for f in fields(RandomizeConfig))
SEED = 600000
condition, episodes, extra = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
overrides = [f"sim.randomize.{f}=null" for f in FACTORS] + extra
overrides += [] if condition == "nominal" else [condition]
policy = load_guide("insert", "recipes/history/insert-memory.yaml").with_overrides(overrides)
env = policy.make_env(seed=SEED)
scale = next(t for t in env.transform if hasattr(t, "scales")).scales.numpy()
for i in range(episodes):
    td = rollout_episode(env, policy.module, SEED + i, 450)
    obs, act = td["observation"].numpy() / scale, td["action"].numpy()
    success = bool(td["next", "success"][-1].any())
    print(f"episode {i}: success {success}, {len(obs)} steps")
    for j in np.where(obs[:, 0] <= 0.0266)[0][:40:2]:
        f, t = obs[j, 1:4], obs[j, 4:6]
        print(
            f"  step {j:3d} pz {obs[j, 0] * 1e3:6.2f} mm"
            f"  F ({f[0]:6.2f}, {f[1]:6.2f}, {f[2]:6.2f}) N"
            f"  T ({t[0]:7.4f}, {t[1]:7.4f}) N m  action {np.round(act[j], 2)}"
        )
env.close()
