# generalist-turn-tz.yaml with a three times stronger TD3+BC anchor (guide_bc_alpha 0.05
# instead of 0.15; docs/turning.md, "The rectangles' slow turn"): the students turn a
# rectangle as their teacher does at half its yaw gain, and time out. A smaller alpha
# weighs the copy of the teacher's steep yaw compliance more against the critic's pull.
# Train: `pegrl train recipes/experiments/generalist-turn-tz-anchor.yaml seed=S name=generalist-turn-tz-anchor-sS`.
base: generalist-turn-tz.yaml
name: generalist-turn-tz-anchor
train:
  loss:
    guide_bc_alpha: 0.05
