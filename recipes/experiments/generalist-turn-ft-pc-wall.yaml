# generalist-turn-ft-pc.yaml (the reported generalist's recipe) with the travel wall in
# training: the arm keeps the tool within 1 mm of where the insert began on each axis
# (insert.lateral_travel; docs/rectangles.md, "A travel limit"), below the teacher and the
# actor alike. With the 1 mm start offset that is the 2 mm LATERAL limit: the turning
# teacher's slide on a turned rectangle (its corner's contact read as an offset) stops on
# the wall instead of aborting. Nothing else changes.
# Train: `pegrl train recipes/experiments/generalist-turn-ft-pc-wall.yaml seed=S name=generalist-turn-ft-pc-wall-sS`.
base: generalist-turn-ft-pc.yaml
name: generalist-turn-ft-pc-wall
insert:
  lateral_travel: 0.001
