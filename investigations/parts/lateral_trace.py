import math, sys
import numpy as np
from pegrl.config import load_recipe
from pegrl.config.parts import get_part
from pegrl.config.sim import nominal_overrides
from pegrl.evaluation.episodes import rollout_episode
from pegrl.policies.sources import load_policy
part = sys.argv[1]; first, count = int(sys.argv[2]), int(sys.argv[3])
src = sys.argv[4] if len(sys.argv) > 4 else "guide"
ov = [*nominal_overrides(), *get_part(part).overrides(), "insert.start_yaw_deg=10", "insert.yaw_control=true",
      "sim.contact.friction=0.3", "sim.randomize.start_tilt_deg=[2.0]"]
if src == "guide":
    lp = load_policy("guide", "insert", recipe=load_recipe("recipes/experiments/generalist-turn-ft.yaml"))
else:
    lp = load_policy(src, "insert")
lp = lp.with_overrides(ov)
env, pol = lp.build_env(seed=0), lp.module
for seed in range(first, first + count):
    td = rollout_episode(env, pol, seed, lp.cfg.insert.max_steps)
    nxt = td["next"]
    ab = int(nxt["abort_reason"][-1]); won = bool(nxt["success"][-1])
    pos = nxt["position"].numpy() * 1e3; yaw = np.degrees(nxt["orientation"][:, 2].numpy())
    y0 = math.degrees(float(td["orientation"][0, 2]))
    x0 = td["position"][0].numpy() * 1e3
    tag = "ok" if won else ("abort%d" % ab if ab else "trunc")
    print(f"{seed} {tag:7s} steps {td.shape[0]:3d} start xy ({x0[0]:+.2f},{x0[1]:+.2f}) yaw0 {y0:+.1f} end xy ({pos[-1,0]:+.2f},{pos[-1,1]:+.2f}) pz {pos[-1,2]:.2f} yaw {yaw[-1]:+.2f} max|xy| {np.abs(pos[:, :2]).max():.2f}")
    if ab == 2:
        for i in range(max(0, td.shape[0] - 40), td.shape[0], 4):
            a = td["action"][i].numpy()
            print(f"    step {i}: xy ({pos[i,0]:+.2f},{pos[i,1]:+.2f}) pz {pos[i,2]:.2f} yaw {yaw[i]:+.2f} F {np.round(nxt['force'][i].numpy(),1)} T {np.round(nxt['torque'][i].numpy(),3)} a {np.round(a,2)}")
env.close()
