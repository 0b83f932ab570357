# The memoryless insert recipe (models/insert until 2026-12-18; recipes/insert-memory.yaml
# adds a GRU memory over it): recipes/insert-robust.yaml
# with a faster teacher and wider friction and tilt draws (docs/journal/, "A slow upper
# bore"). The rim law descends at the 50 mm/s tool-speed cap inside the bore, where the
# contact force is small (a jam there settles at 0.05 / 0.003 = 17 N), except in the first
# millimetre below the entry, where at high friction the peg sticks and slips and a fast
# descent lurches into the next stick past the 50 N abort: there it keeps eq. 10's b2. The
# anchor on a faster-than-guide descent weighs 0.2 instead of the robust recipe's 0.02, so
# that the student keeps the slow millimetre too (at 0.02 it did not: 70 % at friction 0.3).
# Seed 1: 200 of 200 nominal insertions in 141 steps (0.67x the paper guide's 212;
# recipes/insert-robust.yaml's: 151), 95 % at friction 0.3 (93 %); seed 0: 141 steps, 77 % at
# friction 0.3 (docs/journal/, "A second seed of the recipe").
# Train: `pegrl train recipes/insert-fast.yaml [key=value ...]`.
base: insert-robust.yaml
name: insert-fast
sim:
  randomize:
    friction: [0.02, 0.45]            # past the grid's 0.3, so that 0.3 is not the draw's edge
    start_tilt_deg: [0.0, 3.5]        # below the 4 deg tilt abort
insert:
  guide:
    rim:
      bore_descent: -0.05             # m/s: the tool-speed cap, below the bore entry ...
      bore_fast_z: 0.0235             # ... from 1 mm below it (24.5 -> 23.5 mm: eq. 10's b2)
      bore_force_gain: 0.003          # m/s/N: a jam in the bore settles at 17 N
train:
  loss:
    guide_bc_descent_weight: 0.2      # vz anchor where the actor descends faster than the guide
