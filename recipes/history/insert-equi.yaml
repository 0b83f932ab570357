# The shipped insert recipe since 2026-12-24, night (`make train-insert`, written out whole
# as recipes/insert.yaml; models/insert = the median of its five seeds on the screening hard
# grid, seed 2): recipes/history/insert-stop.yaml with an actor equivariant under the half
# turn about the hole's axis.
# - train.network.equivariant: true. The actor is averaged over itself and its image under
#   the half turn (x, y, roll, pitch of every observation and action negated), in the
#   learner, the acting window and the exported controllers, so its lateral command at the
#   insert start, where every tared observation is the same, is exactly 0. It removes the
#   one fixed sideways first move each seed of insert-stop makes, which pushed 1.5 mm
#   offsets into the LATERAL abort. The rule fixed before seeds 2-4 trained (the hard grid
#   with its deterministic rows counted once, median at least 406 of 444; every screening
#   nominal at least 199 of 200; every final evaluation at least 97 %) passed: 418 / 421 /
#   419 / 419 / 419 of 444, against insert-stop's 396 / 402 / 372 / 381 / 405; raw hard grid
#   494 / 478 / 495 / 495 / 495 of 520 (teacher 492) (docs/journal/, "The rule for five
#   seeds").
# Train: `pegrl train recipes/history/insert-equi.yaml [key=value ...]`.
base: insert-stop.yaml
name: insert-equi
train:
  network:
    equivariant: true
