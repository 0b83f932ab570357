# The scene conditions of recipes/grids/robustness.yaml without its four sensor-bias rows:
# for a policy with env.tare (recipes/insert-robust.yaml), whose tare subtracts a constant
# bias (up to float rounding; tests/test_tare.py), those rows are the nominal row again
# (results/grids/robust-rim-s0: the same figures in all four). Used for the robust policy's
# ablations (pegrl grid run SRC recipes/grids/robustness-scene.yaml --episodes 50
# --controllers policy ...; docs/robustness.md).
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
