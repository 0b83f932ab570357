# The shipped insert recipe (recipes/insert-fast.yaml) with a recurrent memory: the actor
# and each critic read the observation history through a GRU of 32 units (TorchRL's
# GRUModule when acting), trained on slices of 16 consecutive steps of one trajectory, the
# first 8 of which only warm the GRUs up (pegrl.agents.memory). Why: a peg that wedges
# tilted in the bore's first millimetre gives a wrench that no longer says which way it
# leans; the torques before the wedge locked do (docs/robustness.md, "Memory").
# A batch is 128 slices (2048 rows), so that the losses see 1024 steps per update, as the
# memoryless recipe's batch of 1024.
# Train: `pegrl train recipes/insert-memory.yaml [key=value ...]`.
base: insert-fast.yaml
name: insert-memory
train:
  network:
    memory: gru
    memory_hidden: 32
  replay:
    slice_len: 16
    burn_in: 8
    batch_size: 2048
