# generalist-turn-ft-pc.yaml (the reported generalist's recipe) taught by the turning
# teacher with its chamfer correction held while |Tz| > 0.01 N m (docs/rectangles.md,
# "Sliding while turning"): the candidate teacher of that screen, 239 of 240 on the
# training parts' hard condition against the teacher's 237, two of its three LATERAL
# aborts gone. Nothing else changes.
# Train: `pegrl train recipes/experiments/generalist-turn-ft-pc-hold.yaml seed=S name=generalist-turn-ft-pc-hold-sS`.
base: generalist-turn-ft-pc.yaml
name: generalist-turn-ft-pc-hold
insert:
  guide:
    rim:
      lateral_hold_tz: 0.01
