"""Where a turned part's LATERAL aborts come from (docs/rectangles.md, "Sliding while
turning"): a controller on one part under the hard condition (friction 0.3, tilt 2 deg,
start yaw up to 10 deg, yaw control; the rest nominal), one line an episode (outcome,
steps, start and end offset and yaw, the largest |px|, |py|), and for each LATERAL abort
its last 40 steps, every 4th: offset, height, yaw, force, torque and action.

    python investigations/parts/lateral_trace.py rectangle-36x18 700000 30
    python investigations/parts/lateral_trace.py rectangle-36x18 700000 30 \
        --policy results/parts/generalist-turn-ft-pc-s0/policy

Without `--policy` the turning teacher (the guide of
recipes/experiments/generalist-turn-ft.yaml) plays; `KEY=VALUE` arguments override the
recipe further (`insert.guide.rim.lateral_hold_tz=0.005`).
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from hard import load_hard

from pegrl.evaluation.episodes import rollout_episode
from pegrl.sim.phases import AbortReason

TEACHER = "recipes/experiments/generalist-turn-ft.yaml"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("part")
    p.add_argument("first", type=int, help="first episode seed")
    p.add_argument("count", type=int, help="episodes")
    p.add_argument("--policy", default="guide", metavar="SRC")
    p.add_argument("overrides", nargs="*", metavar="KEY=VALUE", help="more recipe overrides")
    args = p.parse_intermixed_args()
    loaded = load_hard(args.part, args.policy, TEACHER, args.overrides)
    env, policy = loaded.build_env(seed=0), loaded.module
    for seed in range(args.first, args.first + args.count):
        td = rollout_episode(env, policy, seed, loaded.cfg.insert.max_steps)
        nxt = td["next"]
        abort = int(nxt["abort_reason"][-1])
        outcome = "success" if bool(nxt["success"][-1]) else AbortReason(abort).name if abort \
            else "truncated"  # fmt: skip
        mm = nxt["position"].numpy() * 1e3
        yaw = np.degrees(nxt["orientation"][:, 2].numpy())
        start = td["position"][0].numpy() * 1e3
        yaw0, widest = math.degrees(float(td["orientation"][0, 2])), np.abs(mm[:, :2]).max()
        print(f"{seed} {outcome:9s} {td.shape[0]:3d} steps: start ({start[0]:+.2f}, "
              f"{start[1]:+.2f}) mm, yaw {yaw0:+.1f} deg; end ({mm[-1, 0]:+.2f}, "
              f"{mm[-1, 1]:+.2f}) mm, pz {mm[-1, 2]:.2f} mm, yaw {yaw[-1]:+.2f} deg; "
              f"max |px|, |py| {widest:.2f} mm")  # fmt: skip
        if abort != AbortReason.LATERAL:
            continue
        for i in range(max(0, td.shape[0] - 40), td.shape[0], 4):
            force, torque = nxt["force"][i].numpy(), nxt["torque"][i].numpy()
            action = np.round(td["action"][i].numpy(), 2)
            print(f"    step {i}: ({mm[i, 0]:+.2f}, {mm[i, 1]:+.2f}) mm, pz {mm[i, 2]:.2f} "
                  f"mm, yaw {yaw[i]:+.2f} deg, F {np.round(force, 1)} N, T "
                  f"{np.round(torque, 3)} N m, action {action}")  # fmt: skip
    env.close()


if __name__ == "__main__":
    main()
