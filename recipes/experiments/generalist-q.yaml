# The generalist (generalist.yaml) with the Q-filtered anchor (docs/method.md, "Beyond the
# paper: a learner free to leave its teacher"): the behaviour-cloning term acts only where
# the critic rates the teacher's action above the actor's. Why here: at friction 0.3 the
# teacher's yaw compliance (wz = 5 Tz) cycles every three steps (-1, -0.3, +1) against the
# holder's twist and the chamfer's friction, and turns a hexagon 2-4 deg in 450 steps;
# the actor has a memory (the GRU) and could keep turning one way, where its anchor lets it.
# Train: `pegrl train recipes/experiments/generalist-q.yaml seed=S name=generalist-q-sS`.
base: generalist.yaml
name: generalist-q
train:
  loss:
    guide_bc_filter: q
