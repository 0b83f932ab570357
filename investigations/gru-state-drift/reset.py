"""Does the seed-0 GRU policy's lateral push come from a hidden state that drifts over a
long episode? Act with the GRU state zeroed every K steps (K = 16: the training slices'
length) against the carried state, friction 0.3 and nominal, 20 episodes from 500000
(docs/journal/, "Seed 0 of the same recipe collapses").

    python investigations/gru-state-drift/reset.py results/robust/insert-memory-bc1-s0/policy 16
    python investigations/gru-state-drift/reset.py \\
        results/robust/insert-memory-bc1-s0/policy 0  # carried
"""

import sys
from dataclasses import fields

import numpy as np
import torch
from torchrl.envs.utils import step_mdp

from pegrl.config import RandomizeConfig
from pegrl.envs.chain import MEMORY_STATE_KEY
from pegrl.policies.sources import load_policy

FACTORS = tuple(f.name for f in fields(RandomizeConfig))
src, K = sys.argv[1], int(sys.argv[2])
for extra in ([], ["sim.contact.friction=0.3"]):
    policy = load_policy(src, "insert").with_overrides(
        [f"sim.randomize.{f}=null" for f in FACTORS] + extra
    )
    env = policy.make_env(seed=500000)
    ok, sat = 0, []
    for i in range(20):
        env.set_seed(500000 + i)
        td = env.reset()
        lat = []
        with torch.no_grad():
            for t in range(450):
                if K and t % K == 0:
                    td[MEMORY_STATE_KEY] = torch.zeros_like(td[MEMORY_STATE_KEY])
                td = policy.module(td)
                lat.append(float(td["action"][:2].abs().max()))
                td = env.step(td)
                if bool(td["next", "done"].any()):
                    ok += bool(td["next", "success"].any())
                    break
                td = step_mdp(td)
        sat.append(np.mean(np.array(lat) > 0.9))
    print(
        f"{extra or 'nominal'} reset every {K or 'never'}: {ok}/20 inserted, "
        f"mean fraction of steps with |vx| or |vy| > 0.9: {np.mean(sat):.3f}"
    )
