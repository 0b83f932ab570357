# The robustness grid of the insert policy (pegrl grid run SRC recipes/grids/robustness.yaml
# --out DIR): each condition is a set of recipe overrides on top of the policy's own recipe,
# played by the policy and by the guide on the same seeds (docs/robustness.md). Values are
# absolute SI numbers relative to the paper's scene (recipes/insert.yaml): friction 0.05,
# peg 24.95 mm in a 25.00 mm bore (0.025 mm radial clearance), holder 10 N/mm and
# 20 N m/rad, start within +-1 mm and +-2 deg.
episodes: 100
seed: 500000  # held out: no training, evaluation or test uses 500000-500999
conditions:
  - name: nominal
    overrides: []
  - name: friction-0.1
    overrides: [sim.contact.friction=0.1]
  - name: friction-0.2
    overrides: [sim.contact.friction=0.2]
  - name: friction-0.3
    overrides: [sim.contact.friction=0.3]
  # a constant offset on the force reading (N) alone, then on the torque reading (N m) alone
  - name: force-bias+1N
    overrides: [env.force_noise.bias=1.0]
  - name: force-bias-1N
    overrides: [env.force_noise.bias=-1.0]
  - name: torque-bias+0.05Nm
    overrides: [env.torque_noise.bias=0.05]
  - name: torque-bias-0.05Nm
    overrides: [env.torque_noise.bias=-0.05]
  - name: tilt-3deg
    overrides: [insert.start_tilt_deg=3.0]
  - name: lateral-1.5mm
    overrides: [insert.start_lateral=0.0015]
  # radial clearance c: hole diameter = peg diameter (24.95 mm) + 2 c
  - name: clearance-0.0125mm
    overrides: [sim.geometry.hole_diameter=0.024975]
  - name: clearance-0.1mm
    overrides: [sim.geometry.hole_diameter=0.02515]
  # the holder's lateral (N/m) and angular (N m/rad) stiffness together
  - name: holder-x0.5
    overrides: [sim.holder.lateral_stiffness=5000.0, sim.holder.angular_stiffness=10.0]
  - name: holder-x2
    overrides: [sim.holder.lateral_stiffness=20000.0, sim.holder.angular_stiffness=40.0]
