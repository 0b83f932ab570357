"""One episode of a student, its state and action every 15 steps beside what its teacher
(the recipe's guide) would do in the same observation (docs/journal/, "A faster
tool in the bore": the wedge's limit cycle at friction 0.3). Randomisation off, the
episode from seed 500000 + EPISODE; actions are normalised (vz -1: the recipe's cap).

    python investigations/tool75/cycle.py results/robust/insert-tool75-s1/policy \
        recipes/history/insert-tool75.yaml 40 sim.contact.friction=0.3
"""

import sys
from dataclasses import fields

import numpy as np
import torch
from tensordict import TensorDict

from pegrl.config import RandomizeConfig
from pegrl.evaluation.episodes import rollout_episode
from pegrl.policies.sources import load_guide, load_policy

FACTORS = tuple(f.name for f in fields(RandomizeConfig))  # every per-episode draw, off
SEED = 500000

src, recipe, episode, extra = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
overrides = [f"sim.randomize.{f}=null" for f in FACTORS] + extra
student = load_policy(src, "insert").with_overrides(overrides)
teacher = load_guide("insert", recipe).with_overrides(overrides)
env = student.make_env(seed=SEED)
scale = next(t for t in env.transform if hasattr(t, "scales")).scales.numpy()
td = rollout_episode(env, student.module, SEED + episode, 450)
raw = td["observation"].numpy() / scale
with torch.no_grad():
    asked = TensorDict({"observation": td["observation"]}, batch_size=td.batch_size)
    guide = teacher.module(asked)["action"].numpy()
acted = td["action"].numpy()
print("step  pz mm   Fx    Fy    Fz N   Tx     Ty N m | student vx vy vz wx wy | teacher")
for k in range(0, len(raw), 15):
    pz, fx, fy, fz, tx, ty = raw[k]
    print(
        f"{k:3d} {pz * 1000:6.2f} {fx:5.1f} {fy:5.1f} {fz:6.1f} {tx:6.3f} {ty:6.3f} | "
        f"{np.round(acted[k], 2)} | {np.round(guide[k], 2)}"
    )
