# The two figures every training seed of the shipped recipe must meet (docs/results.md,
# "The shipped recipe on five seeds"): its own randomised scenes (the recipe's every
# sim.randomize draw, as in training) and the nominal scene (every draw off), 200 episodes
# each. A run's final evaluation plays the first on the final-eval range (10000 + i);
# this file plays both where no choice looks, for one seed at a time:
#   pegrl grid run RUN recipes/grids/seed-check.yaml --controllers policy,guide \
#       --seed 802000 --report --out DIR
# then `pegrl grid merge` of the seeds' folders for one table. Screening: --seed 702000.
episodes: 200
seed: 702000
conditions:
  - name: own-scenes
    overrides: []
  - name: nominal
    overrides:
      - sim.randomize.friction=null
      - sim.randomize.clearance=null
      - sim.randomize.holder_stiffness_scale=null
      - sim.randomize.peg_mass=null
      - sim.randomize.start_tilt_deg=null
      - sim.randomize.start_lateral=null
      - sim.randomize.force_bias=null
      - sim.randomize.torque_bias=null
