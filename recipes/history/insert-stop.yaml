# The shipped insert recipe since 2026-12-24, evening (`make train-insert`, written out whole
# as recipes/insert.yaml; models/insert = the median of its five seeds on the screening hard
# grid): recipes/history/insert-hold.yaml with a budget that stops when the job is done.
# - train.guidance.converged_tests: 2. Training ends once two annealing tests in a row
#   complete every episode (10 of 10 each). The rule was fixed before any run used it. On
#   two screening seeds it stopped at 21,600 / 22,500 of 36,000 frames: 0.68x the wall time,
#   final evaluations 100 / 100 %, screening hard grid 472 / 478 of 520 (451 / 485 without the
#   stop; teacher 492), nominal 200 of 200 in 106 steps (docs/results.md, "A budget that
#   stops when the job is done").
# Train: `pegrl train recipes/history/insert-stop.yaml [key=value ...]`.
base: insert-hold.yaml
name: insert-stop
train:
  guidance:
    converged_tests: 2
