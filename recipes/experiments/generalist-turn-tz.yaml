# generalist-turn.yaml with the torque about z observed 40 times larger (docs/turning.md, "A
# turning push"): the turning teacher's yaw rate saturates from |Tz| = 0.005 N m on
# (40 rad/s per N m against the 0.2 rad/s cap), which the shipped scale (0.5 per N m)
# turns into an input of 0.0025; the students of generalist-turn.yaml copied that step
# flattened (wz 0.29 where the teacher asks 0.56) and turned no better than the rim law.
# At 20 per N m the step is at 0.1. The other channels keep the shipped scales (pz: 1 /
# the 28.5 mm stroke, every part's).
# Train: `pegrl train recipes/experiments/generalist-turn-tz.yaml seed=S name=generalist-turn-tz-sS`.
base: generalist-turn.yaml
name: generalist-turn-tz
insert:
  observation_scale: [35.08771929824561, 0.02, 0.02, 0.02, 0.5, 0.5, 20.0]
