# generalist-turn-ft.yaml (the reported generalist's recipe) with a part curriculum: each
# training episode's part drawn by the parts' smoothed failure rates over the finished
# training episodes, half the draws uniform (docs/turning.md, "A part curriculum"). The
# reported generalist's own training scenes fail on the rectangles and square-35 only
# (final evaluation: rectangle-24x12 10 of 12, rectangle-36x18 12 of 15, square-35 10 of
# 11, every other part all), while a uniform draw gives each rectangle 1/8 of the
# episodes. Nothing else changes: the budget, the teacher, the scales and the scenes.
# Train: `pegrl train recipes/experiments/generalist-turn-ft-pc.yaml seed=S name=generalist-turn-ft-pc-sS`.
base: generalist-turn-ft.yaml
name: generalist-turn-ft-pc
train:
  curriculum:
    parts: true
    mix: 0.5
