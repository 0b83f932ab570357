"""A student's descent against its privileged teacher's on the student's own states
(docs/journal/, "Training the episode's first steps"): the nominal scene with
randomisation off, episodes from seeds 500000+i; at every step the teacher (the recipe's
privileged guide, told the episode's friction) is asked what it would do in the
observation the student acted in. Prints the mean vz action (-1: the recipe's cap,
50 mm/s unless `insert.max_linear_speed` sets it) of both by episode step for the first
steps, and by tip-height band after them.

    python investigations/privileged-teacher/actions.py \
        results/robust/insert-privileged-s1/policy recipes/history/insert-privileged.yaml 20 \\
        [key=value ...]
"""

import sys
from dataclasses import fields

import numpy as np
import torch
from tensordict import TensorDict

from pegrl.config import RandomizeConfig
from pegrl.envs.composer_env import FRICTION_KEY
from pegrl.evaluation.episodes import rollout_episode
from pegrl.policies.sources import load_guide, load_policy
from pegrl.sim.phases import get_phase

FACTORS = tuple(f.name for f in fields(RandomizeConfig))  # every per-episode draw, off
SEED = 500000
FIRST = 12  # episode steps shown one by one
EDGES = (np.inf, 0.0265, 0.0245, 0.0235, 0.0)  # as steps-by-height/trace.py
VZ = get_phase("insert").descent_axis  # vz of the insert action [vx, vy, vz, wx, wy]

src, recipe, episodes, extra = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
overrides = [f"sim.randomize.{f}=null" for f in FACTORS] + extra
student = load_policy(src, "insert").with_overrides(overrides)
teacher = load_guide("insert", recipe).with_overrides(overrides)
env = student.make_env(seed=SEED)
by_step = np.zeros((2, FIRST))
n_step = np.zeros(FIRST)
by_band, n_band = np.zeros((2, len(EDGES) - 1)), np.zeros(len(EDGES) - 1)

for i in range(episodes):
    td = rollout_episode(env, student.module, SEED + i, 450)
    asked = TensorDict(
        {"observation": td["observation"], FRICTION_KEY: td[FRICTION_KEY]},
        batch_size=td.shape,
    )
    with torch.no_grad():
        guide_vz = teacher.module(asked)["action"][:, VZ].numpy()
    pupil_vz = td["action"][:, VZ].numpy()
    k = min(FIRST, len(pupil_vz))
    by_step[0, :k] += pupil_vz[:k]
    by_step[1, :k] += guide_vz[:k]
    n_step[:k] += 1
    pz = td["position"][:, 2].numpy()  # the tip height each step starts from, m
    for b in range(len(EDGES) - 1):
        rows = (pz <= EDGES[b]) & (pz > EDGES[b + 1])
        rows[:FIRST] = False
        by_band[0, b] += pupil_vz[rows].sum()
        by_band[1, b] += guide_vz[rows].sum()
        n_band[b] += rows.sum()
print(f"{src} against the teacher of {recipe}, {episodes} episodes: mean vz (student / teacher)")
for t in range(FIRST):
    print(f"  step {t:2d}: {by_step[0, t] / n_step[t]:+.2f} / {by_step[1, t] / n_step[t]:+.2f}")
for b in range(len(EDGES) - 1):
    top = "start" if np.isinf(EDGES[b]) else f"{EDGES[b] * 1000:.1f}"
    m = max(n_band[b], 1)
    print(
        f"  {top} -> {EDGES[b + 1] * 1000:.1f} mm (steps >= {FIRST}): "
        f"{by_band[0, b] / m:+.2f} / {by_band[1, b] / m:+.2f}"
    )
