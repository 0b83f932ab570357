"""Where the insert controllers go at a 1.5 mm start offset (docs/journal/, "The lateral
drift"): randomisation off, friction 0.05, clearance 25 um, no tilt, the offset at exactly
1.5 mm in a uniform direction, episodes from the screening seeds 700000 + i. One line per
episode: the start offset's direction (deg from +x), the start (px, py), the largest
|px| and |py| reached (the LATERAL abort is at 2 mm on either axis), the step of that
largest excursion, the episode's end and the mean action (vx, vy) over the first 20 steps;
last, the first action (the same observation starts every episode) and its spread.

    python investigations/lateral-drift/drift.py models/insert 60
    python investigations/lateral-drift/drift.py guide:recipes/insert.yaml 60
"""

import math
import sys
from dataclasses import fields

import numpy as np

from pegrl.config import RandomizeConfig
from pegrl.evaluation.episodes import rollout_episode
from pegrl.policies.sources import load_guide, load_policy

FACTORS = tuple(f.name for f in fields(RandomizeConfig))  # every per-episode draw, off
SEED = 700000

src, episodes, extra = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
overrides = [f"sim.randomize.{f}=null" for f in FACTORS]
overrides += ["sim.randomize.start_tilt_deg=[0.0]", "sim.randomize.start_lateral=[0.0015]"]
overrides += extra
if src.startswith("guide:"):
    policy = load_guide("insert", src.removeprefix("guide:")).with_overrides(overrides)
else:
    policy = load_policy(src, "insert").with_overrides(overrides)
env = policy.build_env(seed=SEED)
inserted, firsts = 0, []
for i in range(episodes):
    td = rollout_episode(env, policy.module, SEED + i, 450)
    p = td["next", "position"].numpy() * 1000
    p0 = td["position"][0].numpy() * 1000
    a = td["action"].numpy()
    firsts.append(a[0])
    ok = bool(td["next", "success"][-1].any())
    inserted += ok
    k = int(np.abs(p[:, :2]).max(axis=1).argmax())
    print(
        f"ep {i:3d} dir {math.degrees(math.atan2(p0[1], p0[0])):7.1f}  start "
        f"({p0[0]:+.2f}, {p0[1]:+.2f})  max |px| {np.abs(p[:, 0]).max():.2f} |py| "
        f"{np.abs(p[:, 1]).max():.2f} at step {k} (pz {p[k, 2]:.1f})  "
        f"{'ok' if ok else 'abort ' + str(int(td['next', 'abort_reason'][-1]))} "
        f"{len(p)} steps  a0-20 ({a[:20, 0].mean():+.3f}, {a[:20, 1].mean():+.3f})",
        flush=True,
    )
first = np.array(firsts)
print(
    f"{src}: {inserted}/{episodes} inserted; first action (vx, vy, vz, wx, wy) "
    f"{np.array2string(first.mean(0), precision=3)}, "
    f"spread over episodes {np.ptp(first, 0).max():.1e}"
)
