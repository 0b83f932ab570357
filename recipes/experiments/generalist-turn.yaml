# The generalist (generalist.yaml) taught by the turning rim law (docs/turning.md, "A turning
# push"): on the chamfer the teacher pushes at 3 mm/s (about 3 N, against b2's 30 N) while
# the wrist reads any torque about z, complies with that torque at 40 rad/s per N m (not 5),
# and caps its contact-offset correction at 50 mm/s. Chosen on the screening seeds
# (700000-700029, the hard condition: friction 0.3, tilt 2 deg, 10 deg start yaw) by the
# most successes over the 8 training parts: 237 of 240, against the rim law's 159.
# Train: `pegrl train recipes/experiments/generalist-turn.yaml seed=S name=generalist-turn-sS`.
base: generalist.yaml
name: generalist-turn
insert:
  guide:
    yaw_gain: 40.0
    rim:
      turn_torque: 0.0
      turn_descent: -0.003
      lateral_speed: 0.05
