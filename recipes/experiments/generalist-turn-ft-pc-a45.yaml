# generalist-turn-ft-pc.yaml (the reported generalist's recipe) with the TD3+BC anchor
# three times weaker (the Q term weighs three times as much): more room for the
# reward to move the actor off the teacher, whose failures on rectangle-36x18 are its
# own LATERAL slides
# (docs/rectangles.md, "The anchor's weight"). Nothing else changes.
# Train: `pegrl train recipes/experiments/generalist-turn-ft-pc-a45.yaml seed=S name=generalist-turn-ft-pc-a45-sS`.
base: generalist-turn-ft-pc.yaml
name: generalist-turn-ft-pc-a45
train:
  loss:
    guide_bc_alpha: 0.45
