# The shipped insert recipe (recipes/insert-memory.yaml) in a cell whose tool may move at
# 75 mm/s instead of 50 mm/s: the insert agent's action scale (insert.max_linear_speed;
# the search agent keeps sim.control's 50 mm/s) and the teacher's descent in the bore below
# its first millimetre, both at the new cap. Everything the rim law does in contact above
# that (the chamfer, the entry, the slow millimetre) is in m/s and unchanged, so the faster
# tool only shortens the stroke where the bore guides the peg: at 50 mm/s the 28.5 mm
# stroke cannot take fewer than 114 steps (0.54x the paper guide's 212) and the teacher
# needs 148, at 75 mm/s 117 (screening, 30 nominal episodes). The bore's force-limiting
# gain grows with the speed (0.075 / 0.0045: a jam there still settles at 17 N, as
# 0.05 / 0.003 does; with 0.003 the teacher's peak at friction 0.3 was 47 N against 40 N).
# The paper guide (eq. 10, 30 mm/s) is the same controller at either cap; its figures are
# its own recipe's (recipes/paper/insert.yaml, 50 mm/s). docs/robustness.md, "A faster
# tool in the bore".
# Train: `pegrl train recipes/insert-tool75.yaml [key=value ...]`.
base: insert-memory.yaml
name: insert-tool75
insert:
  max_linear_speed: 0.075             # m/s for |action| = 1 on vx, vy, vz (search: 0.05)
  guide:
    rim:
      bore_descent: -0.075            # m/s: the new cap, below the bore's first millimetre
      bore_force_gain: 0.0045         # m/s/N: a jam in the bore settles at 17 N
