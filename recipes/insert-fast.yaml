# The robust recipe with a faster teacher, for cells whose friction stays at or below ~0.2
# (docs/robustness.md, "A faster teacher: speed against high friction"). The rim law
# descends at the 50 mm/s tool-speed cap inside the bore, where the contact force is
# small (a jam there settles at 0.05 / 0.003 = 17 N): 146 steps instead of 211 nominal.
# Its student (seed 1) completes 200 of 200 nominal insertions in 129 steps (0.61x the
# paper guide's 212; recipes/insert-robust.yaml's: 151) and 98-100 % up to friction 0.2,
# but 68 % at friction 0.3 (the robust recipe's: 93 %). With the robust recipe's friction
# and tilt draws the same teacher gave a 120-125-step student that aborted on force at
# friction 0.3 (43-53 % on 30 episodes), hence the wider draws here.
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
      bore_descent: -0.05             # m/s: the tool-speed cap, below the bore entry
      bore_force_gain: 0.003          # m/s/N: a jam in the bore settles at 17 N
