# The nominal scene alone, at the 200 episodes the issue's nominal bar needs (success
# >= 99 % with a Wilson lower bound >= 97 %): pegrl grid run SRC recipes/grids/nominal.yaml
# --out DIR. The same seeds as recipes/grids/robustness.yaml (its first 100 are that
# grid's nominal row).
episodes: 200
seed: 500000
conditions:
  - name: nominal
    overrides: []
