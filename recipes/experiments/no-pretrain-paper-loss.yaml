# Targeted experiment for the claim "without pretraining: no completion within 16,000
# training steps" (paper Fig. 7), which does not hold for pegrl's no-pretrain ablation
# (abl-no-pretrain-s0: 38 completed test episodes). The stated reason: guided collection
# plus pegrl's TD3+BC guide anchor teach the guide's behaviour online. The paper's method
# has no anchor, so this run removes it as well: no pretraining and the paper's pure TD3
# actor loss, everything else the paper recipe's (docs/report-notes.md).
base: ../ablations/no-pretrain.yaml
name: exp-no-pretrain-paper-loss
train:
  loss:
    guide_bc: false
