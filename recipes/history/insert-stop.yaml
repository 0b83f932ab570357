# The shipped insert recipe since 2026-12-24, evening (`make train-insert`, written out whole
# as recipes/insert.yaml; models/insert = the median of its five seeds on the screening hard
# grid): recipes/history/insert-hold.yaml with a budget that stops when the job is done.
# - train.guidance.converged_tests: 2. Training ends once two annealing tests in a row
#   complete every episode (10 of 10 each). The rule was fixed before any run used it. Its
#   five seeds stopped at 21,600-22,500 of 36,000 frames; screening hard grid 472 / 478 /
#   448 / 457 / 481 of 520 (the same recipe without the stop: 451 / 485 / 493 / 478 / 458;
#   teacher 492), nominal 200 of 200 each; `make train-insert` alone 7 min 21 s against
#   10 min 39 s (docs/results.md, "Where the training time goes"; docs/journal/, "A budget
#   that stops when the job is done").
# Train: `pegrl train recipes/history/insert-stop.yaml [key=value ...]`.
base: insert-hold.yaml
name: insert-stop
train:
  guidance:
    converged_tests: 2
