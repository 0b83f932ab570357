# generalist-turn-ft-pc.yaml with no uniform share in the part draw (mix 0): each training
# episode's part drawn in proportion to the parts' smoothed failure rates alone
# (docs/turning.md, "A part curriculum"). At mix 0.5 the weights moved little over the
# run's 180-odd episodes (rectangle-36x18 at most 0.17 against 1/8), and the turning
# teacher's specialist of rectangle-36x18, with every episode on it, completes 90 of 100
# hard where the generalist completes 85.
# Train: `pegrl train recipes/experiments/generalist-turn-ft-pc0.yaml seed=S name=generalist-turn-ft-pc0-sS`.
base: generalist-turn-ft-pc.yaml
name: generalist-turn-ft-pc0
train:
  curriculum:
    mix: 0.0
