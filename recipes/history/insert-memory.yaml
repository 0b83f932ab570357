# The insert recipe for a 50 mm/s tool (models/insert until 2026-12-23; the shipped one is
# recipes/insert-tool75.yaml, this recipe at 75 mm/s): recipes/insert-fast.yaml with a
# recurrent memory: the actor and each critic read the observation history through a GRU
# of 32 units, trained on slices of 16 consecutive steps of one trajectory, the
# first 8 of which only warm the GRUs up (pegrl.agents.memory). Why: a peg that wedges
# tilted in the bore's first millimetre gives a wrench that no longer says which way it
# leans; the torques before the wedge locked do (docs/journal/, "Memory").
# A batch is 128 slices (2048 rows), so that the losses see 1024 steps per update, as the
# memoryless recipe's batch of 1024.
# The TD3+BC anchor on vz where the actor descends faster than its teacher weighs 1.0
# (insert-fast.yaml: 0.2): with 0.2 the GRU policy pushed harder where the bore drags
# (3 force aborts in 100 episodes at friction 0.3); with 1.0 none (docs/journal/,
# "The GRU policy with a firmer vz anchor").
# The GRU acts on the last 16 observations (train.network.memory_window: 16), the horizon
# of the slices it is trained on, re-read from a zero state at every step: in the collector,
# the in-training tests, the final evaluation and the exported policy alike. With the state
# carried over the whole episode (memory_window 0) seed 0 of this recipe collapsed (92.5 %
# nominal, 9 % at friction 0.3); acting on the window with those weights 100 % / 87 %;
# trained on the window 100 % / 97 % (seed 1: 100 % / 96 %) (docs/journal/, "Acting on
# the trained horizon", "Training on the window").
# models/insert until 2026-12-23 was seed 1 trained with the carried state before this setting
# existed (`seed=1 train.network.memory_window=0` reproduces it) and exported acting on the
# window (`pegrl export runs/RUN --out models/insert train.network.memory_window=16`).
# `make train-insert INSERT_RECIPE=recipes/insert-memory.yaml` trains it.
# Train: `pegrl train recipes/insert-memory.yaml [key=value ...]`.
base: insert-fast.yaml
name: insert-memory
train:
  loss:
    guide_bc_descent_weight: 1.0
  network:
    memory: gru
    memory_hidden: 32
    memory_window: 16
  replay:
    slice_len: 16
    burn_in: 8
    batch_size: 2048
