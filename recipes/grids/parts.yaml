# The part family (`pegrl parts`, docs/parts.md), one condition a part, on the nominal
# scene: the recipe's per-episode randomisation off (the part fixes its own clearance),
# friction 0.05, the recipe's start rule (tilt and offset per axis), the peg's yaw held
# at the hole's. The training parts, then the held-out ones.
# Seeds: the screening range, 700000 + i (every choice is made there); the reporting
# range is touched only to report (`--seed 800000 --report`).
episodes: 30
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
  - {name: round-25, part: round-25}
  - {name: round-15, part: round-15}
  - {name: square-20, part: square-20}
  - {name: square-35, part: square-35}
  - {name: rectangle-24x12, part: rectangle-24x12}
  - {name: rectangle-36x18, part: rectangle-36x18}
  - {name: hexagon-14, part: hexagon-14}
  - {name: hexagon-27, part: hexagon-27}
  - {name: round-12, part: round-12}
  - {name: square-32, part: square-32}
  - {name: rectangle-30x15, part: rectangle-30x15}
  - {name: hexagon-18, part: hexagon-18}
