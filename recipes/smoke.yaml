# Tiny end-to-end recipe: trains in well under 2 minutes on a 2-core CPU (tests, CI,
# `make train-smoke`). Not a meaningful experiment: short episodes, small nets, few frames.
base: paper/insert.yaml        # the paper's scene and method, shrunk
name: smoke
insert:
  max_steps: 60
train:
  loss:
    actor_warmup_updates: 100   # the run has 570 updates in all (30 a batch from 120 frames)
  network:
    actor_hidden: [64, 64]
    critic_hidden: [64, 64]
  replay:
    capacity: 20000
    batch_size: 64
  collector:
    total_frames: 1200
    frames_per_batch: 60
    init_random_frames: 120
    updates_per_batch: 30
    sync: false               # the default: a background collector thread
  guidance:
    test_every_episodes: 4
    test_episodes: 2
  pretrain:
    samples: 2000
    steps: 50
    batch_size: 128
  logger:
    backend: csv
  eval:
    episodes: 4
  checkpoint_every: 3
  threads: 1                # the defaults' 1 thread per stage (docs/results.md, `pegrl bench threads`)
