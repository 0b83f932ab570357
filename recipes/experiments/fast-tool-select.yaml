# Second targeted experiment for the steps claims (paper Fig. 4c: a quarter of the guide
# alone's steps; Fig. 4: half of early training). exp-fast-tool-s0 (fast-tool.yaml, a 200 mm/s
# tool-speed cap) reached both during training (a test of 10 of 10 in 56.9 steps at 10,350
# steps) and then collapsed into FORCE aborts (final 0 %). This run is the same recipe with
# pegrl's best-tested-actor selection (train.selection, off in the paper recipe): every 1,800
# frames the deterministic actor is tested on the same 20 start states and the best is kept,
# so the final evaluation (100 other seeds) tells whether the fast actor that training
# passes through is a policy worth keeping.
base: fast-tool.yaml
name: exp-fast-tool-select
train:
  selection:
    every_frames: 1800
