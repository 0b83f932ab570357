# wandb sweep over TD3 learning rates, exploration and guidance for the insert agent.
# Create it and start an agent (docs/sweeps.md):
#   wandb sweep --project pegrl recipes/sweeps/insert_td3.yaml
#   wandb agent <entity>/pegrl/<sweep id>
# The agent runs `pegrl train recipes/insert.yaml --<key>=<value> ...` from the repository
# root with the active virtual environment's python; every parameter name is a recipe key.
program: pegrl/cli.py
command:
  - ${env}
  - WANDB_MODE=online          # pegrl logs offline unless told otherwise
  - ${interpreter}
  - -m
  - pegrl.cli
  - train
  - recipes/insert.yaml
  - ${args}
method: bayes
metric:
  name: eval/final_success_rate   # final evaluation, train.eval.episodes episodes
  goal: maximize
early_terminate:
  type: hyperband
  min_iter: 3
parameters:
  train.loss.actor_lr:
    distribution: log_uniform_values
    min: 0.0001
    max: 0.001
  train.loss.critic_lr:
    distribution: log_uniform_values
    min: 0.0001
    max: 0.001
  train.loss.tau:
    values: [0.002, 0.005, 0.01]
  train.collector.exploration_std:
    values: [0.05, 0.1, 0.2]
  train.guidance.epsilon:
    values: [0.3, 0.5, 0.7]
  seed:
    values: [0, 1, 2]
