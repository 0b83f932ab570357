# The shipped hole-search agent (models/search; method §2 left column): 20 steps of 50 ms per
# episode, on the paper's scene and method (recipes/paper/insert.yaml) with the search
# phase's own budget and anchor, a background collector and wandb logging.
# Train: `pegrl train recipes/search.yaml [key=value ...]`.
base: paper/insert.yaml
name: search
phase: search
train:
  loss:
    guide_bc_descent_weight: 1.0   # runs/search and models/search were trained with 1.0
  collector:
    total_frames: 8000        # ~1000 episodes of 6-9 steps; measured: 1.00 success in 5 min
    frames_per_batch: 200     # ten full-length episodes
    init_random_frames: 1000
    sync: false               # collection thread concurrent with learning
  guidance:
    test_every_episodes: 100
    test_episodes: 10
  logger:
    backend: wandb            # offline unless WANDB_MODE=online; files in runs/<name>/wandb
  checkpoint_every: 20
