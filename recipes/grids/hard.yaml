# The hard grid: the scenes where the shipped policy and its teacher (the rim law) fail.
# Every scene is fixed (the recipe's per-episode randomisation is off: `overrides` below),
# so a condition's figures are that scene's and nothing else's. Its conditions:
# - nominal: the recipe's own start rule (tilt uniform in +-insert.start_tilt_deg per
#   axis, offset uniform in +-insert.start_lateral), friction 0.05, radial clearance 25 um;
# - the 16 corners of the training box of recipes/insert.yaml's sim.randomize (friction
#   0.02 | 0.45, radial clearance 10 | 100 um, start tilt 0 | 3.5 deg, start offset
#   0 | 1.5 mm, each at exactly that value, the tilt and offset in a uniform direction;
#   holder stiffness and peg mass nominal), named f<friction>-c<clearance um>-t<deg>-l<mm>;
# - each hard end alone (the others nominal);
# - levels outside the box: friction 0.5, tilt 4 deg, clearance 5 um, a rigid holder, and
#   friction 0.3 + tilt 3 deg + offset 1.5 mm (each inside the box).
# Why a scene is hard (docs/robustness.md, "Where the teacher fails"): above a friction of
# about tan(15 deg) = 0.27 the 15 deg chamfer holds a rim pushed straight down (the
# friction cone contains the chamfer's normal), and a tilt above the clearance's
# jamming angle wedges the peg at the bore entry.
# Seeds: the screening range of the learn-past-the-teacher work, 700000-700999 (every
# choice is made there); the reporting range 800000-800999 is touched only to report:
# `pegrl grid run SRC recipes/grids/hard.yaml --seed 800000 --episodes 100 --report ...`.
episodes: 20
seed: 700000
overrides:
  - sim.randomize.friction=null
  - sim.randomize.clearance=null
  - sim.randomize.holder_stiffness_scale=null
  - sim.randomize.peg_mass=null
  - sim.randomize.start_tilt_deg=null
  - sim.randomize.start_lateral=null
  - sim.randomize.force_bias=null
  - sim.randomize.torque_bias=null
conditions:
  - name: nominal
    overrides: {}
  # the corners of the training box
  - name: f0.02-c10-t0-l0
    overrides:
      sim.contact.friction: 0.02
      sim.randomize.clearance: [1.0e-05]
      sim.randomize.start_tilt_deg: [0.0]
      sim.randomize.start_lateral: [0.0]
  - name: f0.02-c10-t0-l1.5
    overrides:
      sim.contact.friction: 0.02
      sim.randomize.clearance: [1.0e-05]
      sim.randomize.start_tilt_deg: [0.0]
      sim.randomize.start_lateral: [0.0015]
  - name: f0.02-c10-t3.5-l0
    overrides:
      sim.contact.friction: 0.02
      sim.randomize.clearance: [1.0e-05]
      sim.randomize.start_tilt_deg: [3.5]
      sim.randomize.start_lateral: [0.0]
  - name: f0.02-c10-t3.5-l1.5
    overrides:
      sim.contact.friction: 0.02
      sim.randomize.clearance: [1.0e-05]
      sim.randomize.start_tilt_deg: [3.5]
      sim.randomize.start_lateral: [0.0015]
  - name: f0.02-c100-t0-l0
    overrides:
      sim.contact.friction: 0.02
      sim.randomize.clearance: [1.0e-04]
      sim.randomize.start_tilt_deg: [0.0]
      sim.randomize.start_lateral: [0.0]
  - name: f0.02-c100-t0-l1.5
    overrides:
      sim.contact.friction: 0.02
      sim.randomize.clearance: [1.0e-04]
      sim.randomize.start_tilt_deg: [0.0]
      sim.randomize.start_lateral: [0.0015]
  - name: f0.02-c100-t3.5-l0
    overrides:
      sim.contact.friction: 0.02
      sim.randomize.clearance: [1.0e-04]
      sim.randomize.start_tilt_deg: [3.5]
      sim.randomize.start_lateral: [0.0]
  - name: f0.02-c100-t3.5-l1.5
    overrides:
      sim.contact.friction: 0.02
      sim.randomize.clearance: [1.0e-04]
      sim.randomize.start_tilt_deg: [3.5]
      sim.randomize.start_lateral: [0.0015]
  - name: f0.45-c10-t0-l0
    overrides:
      sim.contact.friction: 0.45
      sim.randomize.clearance: [1.0e-05]
      sim.randomize.start_tilt_deg: [0.0]
      sim.randomize.start_lateral: [0.0]
  - name: f0.45-c10-t0-l1.5
    overrides:
      sim.contact.friction: 0.45
      sim.randomize.clearance: [1.0e-05]
      sim.randomize.start_tilt_deg: [0.0]
      sim.randomize.start_lateral: [0.0015]
  - name: f0.45-c10-t3.5-l0
    overrides:
      sim.contact.friction: 0.45
      sim.randomize.clearance: [1.0e-05]
      sim.randomize.start_tilt_deg: [3.5]
      sim.randomize.start_lateral: [0.0]
  - name: f0.45-c10-t3.5-l1.5
    overrides:
      sim.contact.friction: 0.45
      sim.randomize.clearance: [1.0e-05]
      sim.randomize.start_tilt_deg: [3.5]
      sim.randomize.start_lateral: [0.0015]
  - name: f0.45-c100-t0-l0
    overrides:
      sim.contact.friction: 0.45
      sim.randomize.clearance: [1.0e-04]
      sim.randomize.start_tilt_deg: [0.0]
      sim.randomize.start_lateral: [0.0]
  - name: f0.45-c100-t0-l1.5
    overrides:
      sim.contact.friction: 0.45
      sim.randomize.clearance: [1.0e-04]
      sim.randomize.start_tilt_deg: [0.0]
      sim.randomize.start_lateral: [0.0015]
  - name: f0.45-c100-t3.5-l0
    overrides:
      sim.contact.friction: 0.45
      sim.randomize.clearance: [1.0e-04]
      sim.randomize.start_tilt_deg: [3.5]
      sim.randomize.start_lateral: [0.0]
  - name: f0.45-c100-t3.5-l1.5
    overrides:
      sim.contact.friction: 0.45
      sim.randomize.clearance: [1.0e-04]
      sim.randomize.start_tilt_deg: [3.5]
      sim.randomize.start_lateral: [0.0015]
  # each hard end alone
  - name: friction-0.45
    overrides:
      sim.contact.friction: 0.45
  - name: clearance-10um
    overrides:
      sim.randomize.clearance: [1.0e-05]
  - name: tilt-3.5deg
    overrides:
      sim.randomize.start_tilt_deg: [3.5]
  - name: lateral-1.5mm
    overrides:
      sim.randomize.start_lateral: [0.0015]
  # outside the box
  - name: friction-0.5
    overrides:
      sim.contact.friction: 0.5
  # roll and pitch each uniform in +-4 deg (a magnitude of 4 would start at the tilt
  # abort, insert.limit_tilt_deg)
  - name: tilt-4deg
    overrides:
      insert.start_tilt_deg: 4.0
  - name: clearance-5um
    overrides:
      sim.randomize.clearance: [5.0e-06]
  - name: rigid-holder
    overrides:
      sim.holder.compliant: false
  - name: f0.3-t3-l1.5
    overrides:
      sim.contact.friction: 0.3
      sim.randomize.start_tilt_deg: [3.0]
      sim.randomize.start_lateral: [0.0015]
