# The shipped hole-insert agent (`make train-insert`; models/insert is the median of its
# five seeds), written out whole: no `base:`, every value of the scene and of the method
# here, so that what `make train-insert` trains is what this file says
# (tests/test_shipped_recipe.py pins it to the recipe models/insert/policy.yaml records).
# Left to the geometry on purpose: the derived keys (start and hand-over heights, the rim
# law's heights, the pz scale).
#
# What it adds to the paper's method (recipes/paper/insert.yaml; each value that differs is
# marked `# paper recipe: ...`): scenes randomised per episode (friction, clearance, holder
# stiffness, peg mass, start tilt and offset, sensor bias) with a sensor tare; the rim law
# as the teacher (guide and TD3+BC anchor); a GRU memory over the last 16 observations;
# an insert tool that may move at 75 mm/s (insert.max_linear_speed; the search agent
# keeps 50 mm/s), with the learning's noise and anchor in the same m/s; a tilt hold on the
# arm's own tilt (insert.tilt_hold_gain, the search phase's inner orientation loop carried
# into the insert phase); a third of the updates (150 per 450-frame batch); and a budget
# that stops when two annealing tests in a row complete every episode
# (train.guidance.converged_tests). The last actor is shipped (train.selection off). Why
# each value is what it is, with the measurements: docs/robustness.md ("The shipped
# recipe") and the dated entries of docs/journal/.
# Train: `pegrl train recipes/insert.yaml [key=value ...]`.
name: insert
phase: insert
seed: 0
sim:
  geometry:
    shape: round
    aspect: 1.0
    peg_diameter: 0.02495
    peg_length: 0.06
    hole_diameter: 0.025
    hole_depth: 0.036
    chamfer_depth: 0.002
    chamfer_top_diameter: 0.04
    goal_depth: 0.0285
    wall_thickness: 0.012
    bottom_thickness: 0.01
    edge_fillet: 0.0003
    bore_segments: 32
    plate_half_width: 0.045
  holder:
    compliant: true
    lateral_stiffness: 10000.0
    angular_stiffness: 20.0
    damping_ratio: 1.0
    peg_mass: 0.2
  contact:
    friction: 0.05
    torsional_friction: 0.0001
    solref: [0.0005, 1.0]
    solimp: [0.99, 0.999, 0.0001, 0.5, 2.0]
    margin: 0.0
  physics:
    timestep: 0.00025
    impratio: 10.0
    cone: elliptic
    integrator: implicitfast
    iterations: 50
    ccd_tolerance: 1.0e-09
    ccd_iterations: 100
  arm:
    servo_kp: 3000.0
    servo_damping_ratio: 1.0
    hole_position: [0.45, 0.11, 0.1]
    dls_damping: 0.01
  control:
    max_linear_speed: 0.05
    max_angular_speed: 0.2
    yaw_hold_gain: -5.0
  randomize:
    friction: [0.02, 0.45]                  # paper recipe: null
    clearance: [1.0e-05, 0.0001]            # paper recipe: null
    holder_stiffness_scale: [0.5, 2.0]      # paper recipe: null
    peg_mass: [0.16, 0.24]                  # paper recipe: null
    start_tilt_deg: [0.0, 3.5]              # paper recipe: null
    start_lateral: [0.0, 0.0015]            # paper recipe: null
    force_bias: [0.0, 1.0]                  # paper recipe: null
    torque_bias: [0.0, 0.05]                # paper recipe: null
  parts: null                               # one part, sim.geometry's (a family: pegrl parts)
search:
  control_period: 0.05
  max_steps: 20
  start_xy: 0.009
  start_z: [0.03, 0.0405]
  start_tilt_deg: 0.5
  limit_xy: 0.009
  limit_z: [0.027, 0.0405]
  handover_lateral: 0.001
  force_abort: 50.0
  max_linear_speed: null
  reward:
    k: 0.5
    force_max: 50.0
    torque_max: 2.0
    position_max: 0.015
  guide:
    kx1: -10.0
    kx2: 0.0
    ky1: -10.0
    ky2: 0.0
    b1: -0.015
    kx3: -5.0
    kx4: 0.0
    ky3: -5.0
    ky4: 0.0
  observation_scale: [100.0, 100.0, 100.0, 0.02, 0.02, 0.02]
insert:
  control_period: 0.005
  max_steps: 450
  start_lateral: 0.001
  start_tilt_deg: 2.0
  limit_z: 0.0295
  limit_tilt_deg: 4.0
  limit_lateral: 0.002
  success_z: 0.0
  force_abort: 50.0
  tilt_hold_gain: -10.0                     # paper recipe: 0.0
  max_linear_speed: 0.075                   # paper recipe: null
  start_yaw_deg: 0.0
  yaw_control: false
  observe_part: false                       # told no part (recipes/experiments/generalist-turn-tz-told.yaml)
  reward:
    k: 0.5
    force_max: 50.0
    torque_max: 2.0
    position_max: 0.015
  guide:
    law: rim                                # paper recipe: paper
    kx5: 0.004
    ky5: 0.004
    b2: -0.03
    kz5: 0.001
    kx6: 0.3
    ky6: 0.3
    yaw_gain: 5.0
    rim:
      min_force: 2.0
      lateral_gain: 20.0
      approach_descent: null
      approach_slow_z: null
      entry_descent: -0.01
      entry_force_gain: null
      bore_descent: -0.075                  # paper recipe: null
      bore_force_gain: 0.0045               # paper recipe: null
      bore_fast_z: 0.0235                   # paper recipe: null
      angular_gain: 10.0
      turn_torque: null                     # the turning push: off (recipes/experiments/generalist-turn.yaml)
      turn_descent: -0.003
      lateral_speed: null
    low_friction_below: null
    low_friction_rim:
      min_force: 2.0
      lateral_gain: 20.0
      approach_descent: null
      approach_slow_z: null
      entry_descent: -0.01
      entry_force_gain: null
      bore_descent: null
      bore_force_gain: null
      bore_fast_z: null
      angular_gain: 10.0
      turn_torque: null
      turn_descent: -0.003
      lateral_speed: null
env:
  transforms: [action_noise, sensor_noise, deadband, scale]
  deadband: 0.0005
  position_noise:
    gaussian_std: 0.0
    uniform_half_width: 0.0
    bias: 0.0
  force_noise:
    gaussian_std: 0.0
    uniform_half_width: 0.0
    bias: 0.0
  torque_noise:
    gaussian_std: 0.0
    uniform_half_width: 0.0
    bias: 0.0
  action_noise:
    gaussian_std: 0.0
    uniform_half_width: 0.0
    bias: 0.0
  tare: true                                # paper recipe: false
  history: 1
train:
  network:
    actor_hidden: [256, 256]
    critic_hidden: [256, 256]
    critic_tanh: false
    memory: gru                             # paper recipe: none
    memory_hidden: 32
    memory_window: 16                       # paper recipe: 0
    critic_privileged: false
    equivariant: true                       # paper recipe: false
  loss:
    gamma: 0.99
    normalized_return: true
    normalized_gamma: 99.0
    policy_noise: 0.1333                    # paper recipe: 0.2
    noise_clip: 0.3333                      # paper recipe: 0.5
    tau: 0.005
    policy_delay: 2
    actor_warmup_updates: 2000
    guide_bc: true
    guide_bc_descent_weight: 1.0            # paper recipe: 0.02
    guide_bc_slower_weight: 1.0             # paper recipe: null
    guide_bc_alpha: 0.15                    # paper recipe: 1.0
    guide_bc_schedule: constant
    guide_bc_filter: none
    actor_lr: 0.0001
    critic_lr: 0.0003
    loss_function: smooth_l1
  replay:
    capacity: 1000000
    batch_size: 2048                        # paper recipe: 1024
    prioritized: true
    alpha: 0.6
    beta: 0.4
    slice_len: 16
    burn_in: 8
    mirror: false
  collector:
    total_frames: 36000
    frames_per_batch: 450
    init_random_frames: 2000
    updates_per_batch: 150                  # paper recipe: 0
    exploration_std: 0.0667                 # paper recipe: 0.1
    sync: false                             # paper recipe: true
    workers: 1
    backend: local
    ray_address: null
  guidance:
    epsilon: 0.5
    threshold: 5
    test_every_episodes: 100                # paper recipe: 10
    test_episodes: 10
    passes_to_halve: 3
    finetune_frames: 0
    converged_tests: 2                      # paper recipe: 0
    converged_min_frames: 0
  pretrain:
    actor: true
    critic: true
    samples: 50000
    steps: 2000
    batch_size: 256
    lr: 0.001
    done_reward: 0.7
    insert_z_margin: 0.001
    threads: 1
  logger:
    backend: wandb                          # paper recipe: csv
    project: pegrl
    log_every: 1
  eval:
    episodes: 100
    seed: 10000
    threads: 1
  selection:
    every_frames: 0
    episodes: 20
    seed: 20000
  curriculum:
    bins: 0
    mix: 0.5
  checkpoint_every: 20
  threads: 1
  device: auto
  cuda_graph: false
  compile: false
