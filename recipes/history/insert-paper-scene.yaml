# Hole-insert agent, the paper's main experiment (method §6, §7). Every value not set here is
# the default of pegrl/config/schema.py. Train: `pegrl train recipes/insert.yaml [key=value ...]`.
name: insert
phase: insert
seed: 0
train:
  network:
    actor_hidden: [256, 256]
    critic_hidden: [256, 256]
  loss:
    gamma: 0.99
    normalized_return: true   # eq. 13; false = the plain-TD3 ablation
    # TD3+BC anchor on the guide, loose on vz: the critic may speed the descent up while
    # the guide's compliance (vx, vy, wx, wy) stays anchored (docs/results.md)
    guide_bc_descent_weight: 0.02
  replay:
    capacity: 1000000         # method §6 FIFO
    batch_size: 1024
    prioritized: true
  collector:
    total_frames: 36000       # ~200 episodes of the guide's ~180 steps; ~12 min on 2 cores
    frames_per_batch: 450     # one full-length episode
    init_random_frames: 2000
    updates_per_batch: 0      # 0 = UTD 1
    exploration_std: 0.1
    sync: false               # collection thread concurrent with learning
  guidance:                   # Algorithm 3
    epsilon: 0.5
    threshold: 5
    test_every_episodes: 100
    test_episodes: 10
    passes_to_halve: 3
  pretrain:
    actor: true
    critic: true
    threads: 1                # per stage; 1 wins or ties at each (docs/results.md)
  logger:
    backend: wandb            # offline unless WANDB_MODE=online; files in runs/<name>/wandb
  # train.selection (keep the best tested actor) stays off: at this budget the last actor
  # completed 95-98 % on each of 5 seeds (docs/journal/, "Seed reliability"); shorter
  # budgets, where runs can collapse late, should set train.selection.every_frames
  eval:
    episodes: 100
    seed: 10000
    threads: 1
  checkpoint_every: 20
  threads: 1                  # learner: with the collector thread this fills 2 cores
