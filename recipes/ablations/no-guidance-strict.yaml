# Ablation (method §7, paper Fig. 6), strict: no online use of the guide at all. epsilon = 0
# (the actor plus exploration noise acts at every step) and the paper's pure TD3 actor loss
# (no TD3+BC anchor on the guide). Pretraining on guide data, before any RL step, stays, as
# in the paper's experiment.
base: ../paper/insert.yaml
name: abl-no-guidance-strict
train:
  guidance:
    epsilon: 0.0
  loss:
    guide_bc: false
