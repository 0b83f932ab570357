# A privileged teacher for the recurrent student of recipes/insert-memory.yaml: the guide
# reads the episode's contact friction, which no sensor gives, and enters the bore at the
# tool-speed cap where the peg slides freely (friction <= 0.15), slowly where it drags.
# Why: every faster stateless teacher measured wedges at friction 0.2-0.3, and the 0.6x
# steps bar needs the fast entry nominally (docs/journal/, "A privileged teacher").
# The student sees only the wrench: it has to tell the two scenes apart from the
# chamfer's force history, through its GRU. Both gain sets approach at the cap down to
# 28 mm (above the highest first contact), at b2 below.
# Measured (seed 1, reporting seeds): the teacher 127 steps nominally (0.60x the paper
# guide's), 98 % at friction 0.3; its student 141 steps, 95 % at friction 0.3, 99 % at a
# 3 deg tilt: not shipped (models/insert then, at 50 mm/s: 147 steps, 99 %, 99 %).
# Train: `pegrl train recipes/insert-privileged.yaml [key=value ...]`.
base: insert-memory.yaml
name: insert-privileged
insert:
  guide:
    rim:
      approach_descent: -0.05         # m/s: the tool-speed cap in free space ...
      approach_slow_z: 0.028          # ... down to 28 mm, eq. 10's b2 below
    low_friction_below: 0.15          # the episode's friction at or below which ...
    low_friction_rim:                 # ... these gains act (RimGuideConfig's defaults else)
      approach_descent: -0.05
      approach_slow_z: 0.028
      entry_descent: -0.05            # the bore entry at the cap ...
      entry_force_gain: 0.005         # ... settling at 10 N where the peg resists
      bore_descent: -0.05             # the whole bore at the cap (no slow upper millimetre)
      bore_force_gain: 0.003
