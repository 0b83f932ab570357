"""Why the insert controllers fail on a stiff or rigid holder (docs/journal/, "A stiff
holder"): randomisation off (the nominal scene), the holder's stiffness scaled by a fixed
factor or the holder rigid (`sim.holder.compliant=false`), episodes from the screening
seeds 700500 + i. Per episode: its end and length; then its last steps, one line each:
the action (vx, vy, vz, wx, wy; +-1 is the insert tool's full speed) and the step-mean
force (N) in the tool frame.

    python investigations/stiff-holder/trace.py guide:recipes/insert.yaml 2 rigid
    python investigations/stiff-holder/trace.py models/insert 2 20
"""

import sys
from dataclasses import fields

import numpy as np

from pegrl.config import RandomizeConfig
from pegrl.evaluation.episodes import rollout_episode
from pegrl.policies.sources import load_guide, load_policy

FACTORS = tuple(f.name for f in fields(RandomizeConfig))  # every per-episode draw, off
SEED = 700500
LAST = 8

src, episodes, holder = sys.argv[1], int(sys.argv[2]), sys.argv[3]
overrides = [f"sim.randomize.{f}=null" for f in FACTORS]
if holder == "rigid":
    overrides.append("sim.holder.compliant=false")
else:
    overrides.append(f"sim.randomize.holder_stiffness_scale=[{float(holder)}]")
if src.startswith("guide:"):
    policy = load_guide("insert", src.removeprefix("guide:")).with_overrides(overrides)
else:
    policy = load_policy(src, "insert").with_overrides(overrides)
env = policy.build_env(seed=SEED)
for i in range(episodes):
    td = rollout_episode(env, policy.module, SEED + i, 450)
    a, f = td["action"].numpy(), td["next", "force"].numpy()
    ok = bool(td["next", "success"][-1].any())
    end = "inserted" if ok else f"abort {int(td['next', 'abort_reason'][-1])}"
    print(f"{src} holder {holder} episode {SEED + i}: {end} after {len(a)} steps", flush=True)
    for t in range(max(0, len(a) - LAST), len(a)):
        print(
            f"  step {t:3d}  action {np.array2string(a[t], precision=2, sign='+')}"
            f"  force {np.array2string(f[t], precision=1, sign='+')} N"
        )
