# generalist-turn-tz.yaml with every force and torque observed 5 and 40 times larger: F at
# 0.1 per N, Tx, Ty and Tz at 20 per N m (docs/turning.md, "The rectangles' slow turn").
# The turning teacher pushes at about 3 N on the chamfer and moves the peg sideways at its
# capped speed in the direction of the contact offset, a ratio of the torque to the force;
# at the shipped scales (0.02 per N, 0.5 per N m) a 3 N push and its 0.01-0.03 N m torques
# reach the actor as 0.06 and 0.005-0.015, and the students' sideways moves on a turned
# rectangle are a third of their teacher's on the same observations. pz keeps its scale.
# Train: `pegrl train recipes/experiments/generalist-turn-ft.yaml seed=S name=generalist-turn-ft-sS`.
base: generalist-turn-tz.yaml
name: generalist-turn-ft
insert:
  observation_scale: [35.08771929824561, 0.1, 0.1, 0.1, 20.0, 20.0, 20.0]
