# Screening grid: four hard conditions at 30 episodes on seeds 600000+i, disjoint from the
# reporting grids' 500000+i, so that a candidate recipe is chosen on other episodes than
# the ones it is reported on (docs/journal/, "A faster teacher"). 30 episodes decide
# little: a 83 % screen row became 68 % on the 100 reporting episodes.
episodes: 30
seed: 600000  # held out: no training, evaluation or test uses 600000-600999
conditions:
  - name: nominal
    overrides: []
  - name: friction-0.3
    overrides: [sim.contact.friction=0.3]
  - name: tilt-3deg
    overrides: [insert.start_tilt_deg=3.0]
  - name: clearance-0.0125mm
    overrides: [sim.geometry.hole_diameter=0.024975]
