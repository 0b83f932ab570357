# Hole-insert agent trained over randomised scenes (docs/method.md, "Beyond the paper"):
# every episode draws its friction, clearance, holder stiffness, peg mass, start pose and
# F/T sensor bias from the ranges below (each `[low, high]`, uniform), and the sensor is
# tared at every episode start, as a cell zeroes its wrist sensor before an insertion.
# The ranges cover the robustness conditions pegrl evaluates on (friction up to 0.3,
# clearance 0.0125 to 0.1 mm, holder stiffness x0.5 to x2, 3 deg tilt, 1.5 mm offset,
# 1 N / 0.05 N m bias). The teacher is the rim law (insert.guide.law: rim, method §5):
# the paper's eq. 10 hangs on the chamfer edge at high friction (69 % over these scenes),
# the rim law completes 97 %, and its student 96 % in 0.71x its steps (docs/journal/,
# "Learning over randomised scenes"). Everything else is recipes/insert.yaml.
# Train: `pegrl train recipes/insert-robust.yaml [key=value ...]`.
base: insert-paper-scene.yaml
name: insert-robust
sim:
  randomize:
    friction: [0.02, 0.35]            # sliding friction of the peg-hole contact (nominal 0.05)
    clearance: [1.0e-5, 1.0e-4]       # radial clearance, m (nominal 2.5e-5)
    holder_stiffness_scale: [0.5, 2.0]  # x the holder's 10 N/mm and 20 N m/rad
    peg_mass: [0.16, 0.24]            # kg, nominal 0.2 +- 20 %
    start_tilt_deg: [0.0, 3.0]        # insert start tilt magnitude, direction uniform
    start_lateral: [0.0, 0.0015]      # insert start offset magnitude, m, direction uniform
    force_bias: [0.0, 1.0]            # F/T force bias magnitude, N, direction uniform
    torque_bias: [0.0, 0.05]          # F/T torque bias magnitude, N m, direction uniform
insert:
  guide:
    law: rim                          # pretraining labels, guided exploration and the anchor
env:
  tare: true                          # zero the F/T reading at every episode start
train:
  loss:
    # the TD3+BC anchor on vz stays loose (0.02) for a faster descent than the guide's, and
    # weighs 1 where the actor descends slower than the guide: both ways loose, the actor's
    # vz followed noise-level Q slopes up to a saturated withdrawal (HEIGHT aborts from
    # ~8,000 frames on, seed 0; docs/journal/, "Why the robust recipe collapsed")
    guide_bc_slower_weight: 1.0
