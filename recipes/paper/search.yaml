# The paper's hole-search agent (method §2 left column: 20 steps of 50 ms per episode) on the
# paper's scene and method of paper/insert.yaml (its sibling here, not recipes/insert.yaml),
# with the search phase's own budget and anchor. Marks as in paper/insert.yaml.
base: insert.yaml
name: paper-search
phase: search
train:
  loss:
    # DEVIATION in the anchor: the search agent keeps the guide's descent anchored
    # (weight 1, as runs/search and models/search were trained); the 20-step episode has
    # no slow stroke for the critic to speed up
    guide_bc_descent_weight: 1.0
  collector:
    total_frames: 8000          # ~1000 episodes of 6-9 steps; measured: 1.00 success in 5 min
    frames_per_batch: 200       # ten full-length episodes
    init_random_frames: 1000
  guidance:
    test_every_episodes: 100    # the paper's cadence: ~1000 episodes give ~10 tests
