# generalist-turn-tz.yaml told its part (docs/turning.md, "A generalist told its part"):
# insert.observe_part appends seven channels after Tz, constant over an episode, from the
# part being played (each of sim.parts in training; the part a `--part` names in an
# evaluation, the held-out ones included): the shape's one-hot (round, square, rectangle,
# hexagon), the hole's size and its short side / 40 mm and the radial clearance / 0.05 mm.
# They arrive scaled, so their observation_scale entries are 1.0; the seven sensor scales
# are generalist-turn-tz.yaml's. Everything else (scene, teacher, budget) is that recipe's,
# so that the two measure the generalist with and without the part's parameters.
# Train: `pegrl train recipes/experiments/generalist-turn-tz-told.yaml seed=S name=generalist-turn-tz-told-sS`.
base: generalist-turn-tz.yaml
name: generalist-turn-tz-told
insert:
  observe_part: true
  observation_scale: [35.08771929824561, 0.02, 0.02, 0.02, 0.5, 0.5, 20.0,
                      1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
