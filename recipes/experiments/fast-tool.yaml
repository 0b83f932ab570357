# Targeted experiment for the claim "steps to complete fall to a quarter of the guide
# alone's" (paper Fig. 4c), which does not hold for pegrl's full method (0.79 +- 0.16 of the
# guide at 3 seeds). The stated reason is a physical floor: at the paper recipe's tool-speed
# cap of 50 mm/s (a value the paper does not give) the 28.5 mm stroke takes at least 114
# steps of 5 ms, 0.54 of the guide's 212, so a quarter (53 steps) needs >= 108 mm/s. This run
# is the full method with a 4x cap (200 mm/s: a floor of 29 steps, 0.13 of the guide). The
# guide is unchanged by the cap: it computes m/s and divides by the cap (pegrl.sim.guide),
# and its descent is below 50 mm/s, so "the guide alone's steps" stays the same.
base: ../ablations/full.yaml
name: exp-fast-tool
sim:
  control:
    max_linear_speed: 0.2
