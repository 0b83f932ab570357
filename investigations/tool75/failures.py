"""Where an insert controller's failed episodes end (docs/journal/, "A faster tool in
the bore"): randomisation off, episodes from seeds 500000+i (the reporting seeds), one
line per failed episode with its abort code (0: truncated, 1: FORCE), the tip's final
height, its height 100 steps earlier (or at the start), the last Fz and the peak
step-mean |F|.

    python investigations/tool75/failures.py results/robust/insert-tool75-s1/policy 100 \
        sim.contact.friction=0.3
    python investigations/tool75/failures.py guide:recipes/history/insert-tool75.yaml 100 \
        sim.contact.friction=0.3
"""

import sys
from dataclasses import fields

import numpy as np

from pegrl.config import RandomizeConfig
from pegrl.evaluation.episodes import rollout_episode
from pegrl.policies.sources import load_guide, load_policy

FACTORS = tuple(f.name for f in fields(RandomizeConfig))  # every per-episode draw, off
SEED = 500000

src, episodes, extra = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
overrides = [f"sim.randomize.{f}=null" for f in FACTORS] + extra
if src.startswith("guide:"):
    policy = load_guide("insert", src.removeprefix("guide:")).with_overrides(overrides)
else:
    policy = load_policy(src, "insert").with_overrides(overrides)
env = policy.make_env(seed=SEED)
# the recipe's ObservationScale (pz, Fx, Fy, Fz, Tx, Ty): back to m, N, N m
scale = next(t for t in env.transform if hasattr(t, "scales")).scales.numpy()
inserted = 0
for i in range(episodes):
    td = rollout_episode(env, policy.module, SEED + i, 450)
    obs = td["next", "observation"].numpy() / scale
    if bool(td["next", "success"][-1].any()):
        inserted += 1
        continue
    pz = obs[:, 0] * 1000
    print(
        f"episode {i}: {len(obs)} steps, abort {int(td['next', 'abort_reason'][-1])}, "
        f"pz {pz[max(-100, -len(pz))]:.2f} -> {pz[-1]:.2f} mm, last Fz {obs[-1, 3]:.1f} N, "
        f"peak |F| {np.linalg.norm(obs[:, 1:4], axis=-1).max():.1f} N",
        flush=True,
    )
print(f"{src}: {inserted}/{episodes} inserted")
