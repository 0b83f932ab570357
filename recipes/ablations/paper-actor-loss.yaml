# pegrl's own ablation: the paper's pure TD3 actor loss, without the TD3+BC anchor on the
# guide that pegrl adds (train.loss.guide_bc; docs/method.md says why it was added).
base: ../paper/insert.yaml
name: abl-paper-actor-loss
train:
  loss:
    guide_bc: false
