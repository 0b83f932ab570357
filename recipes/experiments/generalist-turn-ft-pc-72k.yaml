# generalist-turn-ft-pc.yaml with twice its budget (72,000 frames) and no convergence stop
# (docs/rectangles.md, "A longer budget"): the budget the reported generalist,
# generalist-turn-ft-pc-s0-72k, trained with. That run was generalist-turn-ft-pc-s0
# continued from its last checkpoint (`pegrl train --resume RUN
# train.collector.total_frames=72000`, then again with train.guidance.converged_tests=0,
# after the first continuation had stopped on convergence at 39,150 frames); this recipe
# trains the same budget in one go.
# Train: `pegrl train recipes/experiments/generalist-turn-ft-pc-72k.yaml seed=S name=generalist-turn-ft-pc-72k-sS`.
base: generalist-turn-ft-pc.yaml
name: generalist-turn-ft-pc-72k
train:
  collector:
    total_frames: 72000
  guidance:
    converged_tests: 0
