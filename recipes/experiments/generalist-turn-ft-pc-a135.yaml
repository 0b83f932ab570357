# generalist-turn-ft-pc.yaml (the reported generalist's recipe) with the TD3+BC anchor
# nine times weaker (the Q term weighs nine times as much): more room for the
# reward to move the actor off the teacher, whose failures on rectangle-36x18 are its
# own LATERAL slides
# (docs/rectangles.md, "The anchor's weight"). Nothing else changes.
# Train: `pegrl train recipes/experiments/generalist-turn-ft-pc-a135.yaml seed=S name=generalist-turn-ft-pc-a135-sS`.
base: generalist-turn-ft-pc.yaml
name: generalist-turn-ft-pc-a135
train:
  loss:
    guide_bc_alpha: 1.35
