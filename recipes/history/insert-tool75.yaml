# The shipped insert recipe of 2026-12-23 to 12-24 (models/insert was its seed 1; now the base of insert-hold.yaml):
# recipes/insert-memory.yaml in a cell whose tool may move at 75 mm/s instead of 50 mm/s:
# the insert agent's action scale (insert.max_linear_speed;
# the search agent keeps sim.control's 50 mm/s) and the teacher's descent in the bore below
# its first millimetre, both at the new cap. Everything the rim law does in contact above
# that (the chamfer, the entry, the slow millimetre) is in m/s and unchanged, so the faster
# tool only shortens the stroke where the bore guides the peg: at 50 mm/s the 28.5 mm
# stroke cannot take fewer than 114 steps (0.54x the paper guide's 212) and the teacher
# needs 148, at 75 mm/s 117 (screening, 30 nominal episodes). The bore's force-limiting
# gain grows with the speed (0.075 / 0.0045: a jam there still settles at 17 N, as
# 0.05 / 0.003 does; with 0.003 the teacher's peak at friction 0.3 was 47 N against 40 N).
# The paper guide (eq. 10, 30 mm/s) is the same controller at either cap; its figures are
# its own recipe's (recipes/paper/insert.yaml, 50 mm/s).
# Learning in m/s as at 50 mm/s: a unit of action is 1.5x the speed, so the exploration
# and TD3 smoothing noise are 1/1.5 of insert-memory's (0.1, 0.2, clip 0.5), and the TD3+BC
# anchor, a square in action units against a Q slope per unit action, would hold the
# actor 2.25x as loosely in m/s at the same alpha: alpha 1 / 2.25 keeps it, and 0.15 is
# 3x firmer than that. Without these four settings (seed 1) 200 of 200 nominal in 121
# steps but 88 % at friction 0.3 (a wedge the student lifts out of where its teacher
# pushes); with alpha 0.4444 92-93 %; with 0.15, seeds 1 / 0: 200 of 200 nominal in 122 /
# 119 steps (0.58x / 0.56x the paper guide's 212), friction 0.3 97 / 95 %, tilt 3 deg 98 /
# 96 %; seed 1 >= 97 % in every other row of the grid and 200 of 200 assemblies with
# models/search, nominal and at friction 0.3 (docs/robustness.md, "The shipped policy",
# "A faster tool in the bore").
# Train: `pegrl train recipes/insert-tool75.yaml [key=value ...]`.
base: insert-memory.yaml
name: insert-tool75
insert:
  max_linear_speed: 0.075             # m/s for |action| = 1 on vx, vy, vz (search: 0.05)
  guide:
    rim:
      bore_descent: -0.075            # m/s: the new cap, below the bore's first millimetre
      bore_force_gain: 0.0045         # m/s/N: a jam in the bore settles at 17 N
train:
  collector:
    exploration_std: 0.0667           # 0.1 / 1.5: the same m/s as insert-memory's
  loss:
    policy_noise: 0.1333              # 0.2 / 1.5
    noise_clip: 0.3333                # 0.5 / 1.5
    guide_bc_alpha: 0.15              # 1 / 2.25 = 0.44 is insert-memory's anchor in m/s; 3x firmer
