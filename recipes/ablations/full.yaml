# Ablation study (method §7, paper Fig. 4): the full method, i.e. recipes/paper/insert.yaml as
# is (normalised return, guided exploration with annealing, pretraining, prioritised replay,
# pegrl's TD3+BC guide anchor). `make ablations` runs it as abl-full-s<seed> for seeds 0 1 2.
base: ../paper/insert.yaml
name: abl-full
