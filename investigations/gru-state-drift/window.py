"""Act with the GRU re-run from a zero state over the episode's last K observations (the
horizon its 16-step training slices cover), computed here from the learner's unroll
(`pegrl.agents.memory.unroll`), not through the acting module: N episodes from seed 500000
per condition (comma-separated overrides, or `nominal`), randomisation off; prints the
insertions, the mean steps and the fraction of steps with |vx| or |vy| > 0.9
(docs/journal/, "Acting on the trained horizon").

    python investigations/gru-state-drift/window.py \\
        results/robust/insert-memory-bc1-s0/policy 16 20 sim.contact.friction=0.3 nominal
"""

import sys
from dataclasses import fields

import numpy as np
import torch
from torchrl.envs.utils import step_mdp

from pegrl.agents.memory import unroll
from pegrl.config import RandomizeConfig
from pegrl.policies.sources import load_policy

FACTORS = tuple(f.name for f in fields(RandomizeConfig))
NULLS = [f"sim.randomize.{f}=null" for f in FACTORS]
src, K, n = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
for arg in sys.argv[4:]:
    extra = [] if arg == "nominal" else arg.split(",")
    policy = load_policy(src, "insert").with_overrides(NULLS + extra)
    seq = policy.module.sequence
    env = policy.make_env(seed=500000)
    ok, sat, steps = 0, [], []
    for i in range(n):
        env.set_seed(500000 + i)
        td = env.reset()
        obs, lateral = [], []
        with torch.no_grad():
            for _ in range(450):
                obs.append(td["observation"].reshape(-1))
                memory = unroll(seq.gru, torch.stack(obs[-K:])[None])[0, -1]
                action = seq.head(torch.cat([obs[-1], memory], -1))
                td["action"] = action
                lateral.append(float(action[:2].abs().max()))
                td = env.step(td)
                if bool(td["next", "done"].any()):
                    ok += bool(td["next", "success"].any())
                    break
                td = step_mdp(td)
        steps.append(len(obs))
        sat.append(np.mean(np.array(lateral) > 0.9))
    print(
        f"{src} K={K} {arg}: {ok}/{n} inserted, mean steps {np.mean(steps):.1f}, "
        f"|vx| or |vy| > 0.9 on {np.mean(sat):.3f} of steps",
        flush=True,
    )
