# Ablation (method §7, paper Fig. 7): no pretraining of the actor (guide regression) nor of
# the critics (immediate-reward regression).
base: ../paper/insert.yaml
name: abl-no-pretrain
train:
  pretrain:
    actor: false
    critic: false
