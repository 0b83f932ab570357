# generalist-turn-ft-pc.yaml (the reported generalist's recipe) with the TD3+BC anchor
# three times stronger (the actor's Q term weighs a third as much): a closer copy of
# the teacher, whose own failures on rectangle-36x18 are 20 of 230 screening
# episodes, where the reported generalist's extra ones are slow turns
# (docs/rectangles.md, "The anchor's weight"). Nothing else changes.
# Train: `pegrl train recipes/experiments/generalist-turn-ft-pc-a05.yaml seed=S name=generalist-turn-ft-pc-a05-sS`.
base: generalist-turn-ft-pc.yaml
name: generalist-turn-ft-pc-a05
train:
  loss:
    guide_bc_alpha: 0.05
