# Hole-search agent (SPEC §2 left column): 20 steps of 50 ms per episode.
# Train: `pegrl train recipes/search.yaml [key=value ...]`.
base: insert.yaml
name: search
phase: search
train:
  collector:
    total_frames: 40000       # 2000 episodes of 20 steps at most
    frames_per_batch: 200     # ten full-length episodes
    init_random_frames: 1000
  guidance:
    test_every_episodes: 100
    test_episodes: 10
  checkpoint_every: 20
