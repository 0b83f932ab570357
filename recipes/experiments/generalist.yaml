# One insert policy for the part family (docs/parts.md, "The generalist"): the shipped
# recipe with every episode's part drawn from the 8 training parts (`pegrl parts`), each
# started at up to 10 deg of yaw with the yaw rate in the action and Tz in the observation,
# as the specialists were (results/parts/spec-*). The observation names no part: the policy
# acts on pz and the wrist's force and torque alone, so it can take a part it was not told
# about (the held-out parts). The budget is one specialist's (36000 frames); the clearance
# draw is off, each part playing its own clearance.
# Train: `pegrl train recipes/experiments/generalist.yaml seed=S name=generalist-sS`.
base: ../insert.yaml
name: generalist
sim:
  parts: [round-25, round-15, square-20, square-35, rectangle-24x12, rectangle-36x18,
          hexagon-14, hexagon-27]
insert:
  start_yaw_deg: 10.0
  yaw_control: true
