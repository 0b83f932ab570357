# Ablation (method §7, paper Fig. 5): plain TD3 target instead of the normalised return (eq. 13).
base: ../paper/insert.yaml
name: abl-no-normret
train:
  loss:
    normalized_return: false
