# Ablation (method §7, paper Fig. 6), as pegrl first ran it: no guided exploration (epsilon = 0:
# the actor plus Gaussian exploration noise acts at every step; the annealing tests still
# run). The TD3+BC anchor stays on, so the guide still pulls the actor on every update:
# no-guidance-strict removes that too.
base: ../paper/insert.yaml
name: abl-no-guidance
train:
  guidance:
    epsilon: 0.0
