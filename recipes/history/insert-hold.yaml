# The shipped insert recipe since 2026-12-24 (`make train-insert`, written out whole as
# recipes/insert.yaml; models/insert = its seed 3, the median of five seeds on the
# screening hard grid): recipes/history/insert-tool75.yaml with two changes.
# - A tilt hold on the arm's own tilt (insert.tilt_hold_gain: [wx, wy] += -10 x the tool
#   frame's roll and pitch, on top of every insert controller): the search phase's inner
#   orientation loop carried into the insert phase, so a peg that starts tilted is
#   levelled before the bore wedges it. Chosen on the teacher (the rim law) over the
#   screening hard grid, gains -5 / -10 / -20 / -40: 467 / 492 / 479 / 477 of 520, against
#   331 without the hold (docs/journal/, "A tilt hold").
# - A third of the updates (150 TD3 updates per 450-frame batch): the same figures on two
#   seeds without the hold, and a 3x cheaper learner (docs/journal/, "A third of the
#   updates").
# Train: `pegrl train recipes/history/insert-hold.yaml [key=value ...]`.
base: insert-tool75.yaml
name: insert-hold
insert:
  tilt_hold_gain: -10.0
train:
  collector:
    updates_per_batch: 150
