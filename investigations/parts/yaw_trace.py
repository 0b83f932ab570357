"""Why the teacher stalls a turned part at friction 0.3 (docs/parts.md, "Why the teacher
fails a turned part at friction 0.3"): the teacher on one part on the hard condition
(friction 0.3, tilt 2 deg, start yaw up to 10 deg, yaw control; the rest nominal).

    python investigations/parts/yaw_trace.py hexagon-27 --seeds 700000 10     # outcomes
    python investigations/parts/yaw_trace.py hexagon-27 --trace 700001 80 90  # steps
    python investigations/parts/yaw_trace.py rectangle-24x12 --seeds 700000 10 \
        --policy results/parts/generalist-s1/policy                          # a policy

The first form prints each episode's start yaw, end yaw, outcome and steps; the second,
one episode's steps: height, yaw, Fz, Tz and the commanded descent and yaw rate (for a
policy, beside the teacher's on the same observation). `--policy SRC` plays
a learned insert policy (a policy folder or run) instead of the teacher; `KEY=VALUE`
arguments override the recipe further (`insert.guide.b2=-0.01`).
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from hard import load_hard

from pegrl.evaluation.episodes import rollout_episode
from pegrl.sim.phases import get_phase


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("part")
    p.add_argument("--seeds", nargs=2, type=int, metavar=("FIRST", "COUNT"))
    p.add_argument("--trace", nargs=3, type=int, metavar=("SEED", "FROM", "TO"))
    p.add_argument("--policy", default="guide", metavar="SRC")
    p.add_argument("overrides", nargs="*", metavar="KEY=VALUE", help="more recipe overrides")
    args = p.parse_intermixed_args()
    loaded = load_hard(args.part, args.policy, "recipes/insert.yaml", args.overrides)
    env, policy = loaded.build_env(seed=0), loaded.module
    steps = loaded.cfg.insert.max_steps
    if args.seeds:
        first, count = args.seeds
        for seed in range(first, first + count):
            td = rollout_episode(env, policy, seed, steps)
            nxt = td["next"]
            start = math.degrees(float(td["orientation"][0, 2]))
            end = math.degrees(float(nxt["orientation"][-1, 2]))
            won = bool(nxt["success"][-1])
            print(f"{args.part} seed {seed}: yaw {start:+.1f} -> {end:+.2f} deg, "
                  f"{'success' if won else 'fail'}, {td.shape[0]} steps")  # fmt: skip
    if args.trace:
        seed, lo, hi = args.trace
        td = rollout_episode(env, policy, seed, steps)
        nxt, action = td["next"], td["action"].numpy()
        teacher = None  # for a policy: the teacher's action on each observation it acted on
        if args.policy != "guide":
            seen = np.concatenate(
                [td["position"][:, 2:3].numpy(), td["force"].numpy(), td["torque"].numpy()], 1
            )
            teacher = get_phase("insert", loaded.cfg).guide_action(loaded.cfg, seen)
        for i in range(lo, min(hi, td.shape[0])):
            beside = (
                ""
                if teacher is None
                else f" (teacher on the same: vz {teacher[i, 2]:+.2f}, wz {teacher[i, 5]:+.2f})"
            )
            print(f"step {i}: pz {1e3 * float(nxt['position'][i, 2]):.2f} mm, yaw "
                  f"{math.degrees(float(nxt['orientation'][i, 2])):.2f} deg, Fz "
                  f"{float(nxt['force'][i, 2]):.1f} N, Tz {float(nxt['torque'][i, 2]):+.3f} N m, "
                  f"vz {action[i, 2]:+.2f}, wz {action[i, 5]:+.2f}{beside}")  # fmt: skip
    env.close()


if __name__ == "__main__":
    main()
