"""How far a learned insert policy's actions are from its teacher's on the observations
it acted on, on one part under the hard condition (friction 0.3, tilt 2 deg, start yaw up
to 10 deg, yaw control; docs/turning.md, "The rectangles' slow turn").

    python investigations/parts/copy_gap.py rectangle-24x12 700004 \
        --policy results/parts/generalist-turn-tz-s1/policy
    python investigations/parts/copy_gap.py rectangle-24x12 700004        # the teacher

Over the steps on the chamfer (26.2 mm < pz < 27.2 mm, before the bore), it prints the
mean |pi - teacher| per action axis, both means, the mean sideways speed |vx|, |vy| of
each, and the peg's yaw rate there. The teacher is the policy's own recipe guide
evaluated on the raw pz, force and torque of each step (played by the teacher itself,
the gap is 0.000 on every axis: the tare changes nothing here); without `--policy`, the
teacher of `recipes/experiments/generalist-turn-tz.yaml` plays.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from hard import load_hard

from pegrl.evaluation.episodes import rollout_episode
from pegrl.sim.phases import get_phase

CHAMFER_Z = (0.0262, 0.0272)
"""The tip heights, m, of the chamfer's turning steps (the rim law's rim_z is 26.2 mm)."""
AXES = ("vx", "vy", "vz", "wx", "wy", "wz")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("part")
    p.add_argument("seed", type=int)
    p.add_argument("--policy", default="guide", metavar="SRC")
    args = p.parse_args()
    loaded = load_hard(args.part, args.policy, "recipes/experiments/generalist-turn-tz.yaml")
    env = loaded.build_env(seed=0)
    td = rollout_episode(env, loaded.module, args.seed, loaded.cfg.insert.max_steps)
    env.close()
    act = td["action"].numpy()
    seen = np.concatenate(
        [td["position"][:, 2:3].numpy(), td["force"].numpy(), td["torque"].numpy()], 1
    )
    teacher = get_phase("insert", loaded.cfg).guide_action(loaded.cfg, seen)
    pz = td["position"][:, 2].numpy()
    on = (pz > CHAMFER_Z[0]) & (pz < CHAMFER_Z[1])
    won = bool(td["next"]["success"][-1])
    print(f"{args.part} seed {args.seed}: {'success' if won else 'fail'} in {len(act)} steps, "
          f"{int(on.sum())} on the chamfer")  # fmt: skip
    if not on.any():
        return
    gap = " ".join(
        f"{n} {np.abs(act[on, i] - teacher[on, i]).mean():.3f}" for i, n in enumerate(AXES)
    )
    print(f"  mean |pi - teacher|: {gap}")
    for who, a in (("policy ", act), ("teacher", teacher)):
        means = " ".join(f"{n} {a[on, i].mean():+.3f}" for i, n in enumerate(AXES))
        print(f"  mean {who}: {means}; mean |vx|, |vy| {np.abs(a[on, :2]).mean():.3f}")
    yaw = td["orientation"][:, 2].numpy()
    rate = math.degrees(float(np.abs(np.diff(yaw))[on[1:]].mean()))
    print(f"  yaw rate on the chamfer {rate:.4f} deg a step")


if __name__ == "__main__":
    main()
