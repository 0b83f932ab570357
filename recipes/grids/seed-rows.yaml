# The two rows of recipes/grids/robustness-scene.yaml whose figure moves most with the
# training seed (friction 0.3: 95 % at seed 1 and 77 % at seed 0 of recipes/insert-fast.yaml;
# tilt 3 deg: 94 and 97 %), on the same seeds and episodes, for a change that is meant to
# close that gap (docs/journal/, "A second seed of the recipe").
episodes: 100
seed: 500000  # held out: no training, evaluation or test uses 500000-500999
conditions:
  - name: friction-0.3
    overrides: [sim.contact.friction=0.3]
  - name: tilt-3deg
    overrides: [insert.start_tilt_deg=3.0]
