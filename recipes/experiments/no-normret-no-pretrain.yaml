# Targeted experiment for the claim "without the normalised return the first completion
# comes only at ~2,000 training steps, then 100 %" (paper Fig. 5), whose first part does not
# hold for pegrl's no-normret ablation: it completes at its first test, as the full method
# does. The stated reason: the pretrained actor already clones the guide, so every variant
# that keeps pretraining completes before any RL update. This run drops the pretraining
# (actor and critics) as well, everything else the no-normret ablation's; compare it with
# the no-pretrain ablation (normalised return kept, no pretraining).
base: ../ablations/no-normret.yaml
name: exp-no-normret-no-pretrain
train:
  pretrain:
    actor: false
    critic: false
