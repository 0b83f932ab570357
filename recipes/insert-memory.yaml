# The shipped insert recipe: recipes/insert-fast.yaml with a recurrent memory: the actor
# and each critic read the observation history through a GRU of 32 units (TorchRL's
# GRUModule when acting), trained on slices of 16 consecutive steps of one trajectory, the
# first 8 of which only warm the GRUs up (pegrl.agents.memory). Why: a peg that wedges
# tilted in the bore's first millimetre gives a wrench that no longer says which way it
# leans; the torques before the wedge locked do (docs/robustness.md, "Memory").
# A batch is 128 slices (2048 rows), so that the losses see 1024 steps per update, as the
# memoryless recipe's batch of 1024.
# The TD3+BC anchor on vz where the actor descends faster than its teacher weighs 1.0
# (insert-fast.yaml: 0.2): with 0.2 the GRU policy pushed harder where the bore drags
# (3 force aborts in 100 episodes at friction 0.3); with 1.0 none (docs/robustness.md,
# "The GRU policy with a firmer vz anchor").
# Training acts with the GRU state carried over the episode (train.network.memory_window
# 0); the shipped policy acts on the last 16 observations, the horizon of the slices it is
# trained on: `pegrl export runs/insert-memory --out models/insert
# train.network.memory_window=16` (docs/robustness.md, "Acting on the trained horizon":
# with the carried state seed 0 of this recipe collapses, on the window it does not).
# This is the shipped insert recipe (`make train-insert`, models/insert = seed 1).
# Train: `pegrl train recipes/insert-memory.yaml [key=value ...]`.
base: insert-fast.yaml
name: insert-memory
train:
  loss:
    guide_bc_descent_weight: 1.0
  network:
    memory: gru
    memory_hidden: 32
  replay:
    slice_len: 16
    burn_in: 8
    batch_size: 2048
