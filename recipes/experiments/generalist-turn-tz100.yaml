# generalist-turn-tz.yaml with the torque about z observed at 100 per N m instead of 20
# (docs/turning.md, "The rectangles' slow turn"). The turning teacher's yaw rate saturates
# from |Tz| = 0.005 N m; its students turn a rectangle as that teacher does at half its
# yaw gain (20: 310-420 steps from 5-7 deg on rectangle-24x12, against 230-310 at 40), and
# time out. At 100 per N m the teacher's -1 to +1 swing spans an input of -0.5 to +0.5
# (at 20: -0.1 to +0.1), a slope a 256-unit MLP can follow. The other channels keep the
# shipped scales.
# Train: `pegrl train recipes/experiments/generalist-turn-tz100.yaml seed=S name=generalist-turn-tz100-sS`.
base: generalist-turn-tz.yaml
name: generalist-turn-tz100
insert:
  observation_scale: [35.08771929824561, 0.02, 0.02, 0.02, 0.5, 0.5, 100.0]
