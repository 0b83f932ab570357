# The sensor-bias rows of recipes/grids/robustness.yaml with the nominal row: a constant
# offset on the force reading (N) alone, then on the torque reading (N m) alone, for
# measuring what the tare buys (pegrl grid run SRC recipes/grids/sensor-bias.yaml
# --out DIR env.tare=false against the same without the override; docs/robustness.md).
episodes: 100
seed: 500000  # held out: no training, evaluation or test uses 500000-500999
conditions:
  - name: nominal
    overrides: []
  - name: force-bias+1N
    overrides: [env.force_noise.bias=1.0]
  - name: force-bias-1N
    overrides: [env.force_noise.bias=-1.0]
  - name: torque-bias+0.05Nm
    overrides: [env.torque_noise.bias=0.05]
  - name: torque-bias-0.05Nm
    overrides: [env.torque_noise.bias=-0.05]
