# Ablation (pegrl's own, no paper figure): uniform instead of prioritised replay (method §6).
base: ../paper/insert.yaml
name: abl-uniform-replay
train:
  replay:
    prioritized: false
