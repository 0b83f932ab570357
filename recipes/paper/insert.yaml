# The paper's hole-insert experiment (method §1-§7), standing alone: no `base:`, every value
# of the scene and of the method written out here, so that a change to recipes/insert.yaml
# or to a default of pegrl/config/schema.py does not move the reproduction. The ablation
# variants (recipes/ablations/*.yaml) start from this file; `make ablations` runs them.
#
# Comments mark each value that is not the paper's:
#   DEVIATION: pegrl departs from the paper's stated value or rule (method, "Where pegrl
#              departs from the paper"; the measurement that made the change is named);
#   NOT GIVEN: the paper states no value; the one chosen and why.
# Values without a mark are the paper's own (its eqs., Algorithms 1-3 and §4 text).
# Left to the defaults on purpose: every noise level (0, the paper trains without noise,
# method §3) and every derived geometry key (the hand-over and start heights, hmax, the
# pz scale: computed from sim.geometry.goal_depth below).
name: paper-insert
phase: insert
seed: 0
sim:
  geometry:
    shape: round                # the paper's part: a cylinder in a round hole
    aspect: 1.0
    peg_diameter: 0.02495
    peg_length: 0.06            # DEVIATION: paper 10 mm, which cannot reach the 28.5 mm goal
    hole_diameter: 0.025
    hole_depth: 0.036
    chamfer_depth: 0.002
    chamfer_top_diameter: 0.04
    goal_depth: 0.0285
    wall_thickness: 0.012       # NOT GIVEN: thick enough that no allowed force pushes through
    bottom_thickness: 0.01      # NOT GIVEN
    edge_fillet: 0.0003         # DEVIATION: rounded chamfer-to-bore edge; guide 4/10 -> 8/10
    bore_segments: 32           # NOT GIVEN: 32 boxes tangent to the bore
    plate_half_width: 0.045     # NOT GIVEN
  holder:                       # DEVIATION: the paper's peg is rigid; a compliant holder
    compliant: true             # took the guide from 0/10 to 5/10 (a rigid one aborts on force)
    lateral_stiffness: 10000.0
    angular_stiffness: 20.0
    damping_ratio: 1.0
    peg_mass: 0.2               # NOT GIVEN: a 25 x 60 mm steel peg
  contact:
    friction: 0.05              # NOT GIVEN: lubricated steel; guide 0.80 (0.1) -> 0.95 (0.05)
    torsional_friction: 0.0001  # NOT GIVEN
    solref: [0.0005, 1.0]       # DEVIATION (MuJoCo, not Bullet): max penetration 0.0287 -> 0.0097 mm
    solimp: [0.99, 0.999, 0.0001, 0.5, 2.0]
    margin: 0.0
  physics:
    timestep: 0.00025           # DEVIATION: paper 5 ms (Bullet); MuJoCo needs solref >= 2 steps
    impratio: 10.0
    cone: elliptic
    integrator: implicitfast
    iterations: 50
    ccd_tolerance: 1.0e-09      # DEVIATION: MuJoCo's 1e-6 gave phantom 300-1000 N contacts
    ccd_iterations: 100
  arm:
    servo_kp: 3000.0
    servo_damping_ratio: 1.0
    hole_position: [0.45, 0.11, 0.1]
    dls_damping: 0.01
  control:
    max_linear_speed: 0.05      # NOT GIVEN: 50 mm/s sets a floor of 114 steps on the 28.5 mm stroke
    max_angular_speed: 0.2      # NOT GIVEN
    yaw_hold_gain: -5.0         # NOT GIVEN: neither agent commands yaw (round peg)
  parts: null                   # the paper's one part
search:                         # the insert experiment's pretraining draws no search state;
  control_period: 0.05          # the section is written out so that the recipe is the paper's
  max_steps: 20                 # whole scene (an assembly built from it searches like the paper)
  start_xy: 0.009
  start_z: [0.03, 0.0405]
  start_tilt_deg: 0.5           # NOT GIVEN: "small tilt"
  limit_xy: 0.009
  limit_z: [0.027, 0.0405]
  handover_lateral: 0.001       # DEVIATION: the paper hands over on height only; assembly 0.67 -> 1.00
  force_abort: 50.0
  reward:
    k: 0.5
    force_max: 50.0
    torque_max: 2.0
    position_max: 0.015
  guide:                        # NOT GIVEN (gains): tuned so the guide completes but is slow
    kx1: -10.0                  # DEVIATION in effect: b1 -0.02, kx1 -6 gave 0.71; these 1.00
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
  tilt_hold_gain: 0.0           # eq. 9: the agent commands the rotation alone
  start_yaw_deg: 0.0            # a round part: no yaw
  yaw_control: false            # eq. 9: five actions, six channels
  observe_part: false           # eq. 9's six channels: no part channels (pegrl's, for the part family)
  reward:
    k: 0.5
    force_max: 50.0
    torque_max: 2.0
    position_max: 0.015
  guide:                        # eq. 10; gains NOT GIVEN by the paper
    kx5: 0.004
    ky5: 0.004
    b2: -0.03
    kz5: 0.001                  # DEVIATION: eq. 10 has vz = b2; this term: force aborts 4-8/10 -> 0-1/10
    kx6: 0.3
    ky6: 0.3
    law: paper                  # eq. 10 as above; `rim` (pegrl's torque-located chamfer law) is not the paper's
    yaw_gain: 5.0               # unused without insert.yaw_control
    rim:                        # unused with law: paper (written out so that a new default cannot move the recipe)
      min_force: 2.0
      lateral_gain: 20.0
      entry_descent: -0.01
      bore_descent: null        # eq. 10's b2 and kz5 below the bore entry
      bore_force_gain: null
      bore_fast_z: null
      approach_descent: null    # eq. 10's b2 before the first contact too
      angular_gain: 10.0
      turn_torque: null         # no light push while turning (pegrl's, for turned parts)
      turn_descent: -0.003
      lateral_speed: null
    low_friction_below: null    # no privileged teacher (pegrl's; the paper's guide reads no scene fact)
    low_friction_rim:           # unused without low_friction_below (written out as rim is)
      min_force: 2.0
      lateral_gain: 20.0
      entry_descent: -0.01
      angular_gain: 10.0
      turn_torque: null
      turn_descent: -0.003
      lateral_speed: null
env:
  deadband: 0.0005              # NOT GIVEN (Fig. 1's a); search only: insert observes no px, py
train:
  network:
    actor_hidden: [256, 256]    # NOT GIVEN: TD3's (Fujimoto et al. 2018)
    critic_hidden: [256, 256]
    critic_tanh: false
    memory: none                # the paper's networks are memoryless (memory is its first future direction)
    memory_hidden: 32           # unused without memory
    memory_window: 0            # unused without memory (0: a recurrent actor carries its state)
    critic_privileged: false    # the paper's critics see what the actor sees
    equivariant: false          # the paper's actor: a plain MLP
  loss:
    gamma: 0.99                 # the plain-TD3 target's discount (the no-normret variant)
    normalized_return: true     # eq. 13
    normalized_gamma: 99.0      # DEVIATION: eq. 13's g; with 0.99 the actor withdrew in ~1,000 updates
    policy_noise: 0.2           # NOT GIVEN: TD3's sigma and c (eq. 19)
    noise_clip: 0.5
    tau: 0.005                  # NOT GIVEN: TD3's
    policy_delay: 2             # NOT GIVEN: TD3's
    actor_warmup_updates: 2000  # DEVIATION: without it a pretrained 10/10 actor fell to 0/10
    # DEVIATION: TD3+BC actor loss anchored on the guide (the paper: pure TD3 actor loss);
    # pure TD3 drifted a pretrained 10/10 actor to a withdrawing action in ~1,000 actor
    # steps. The paper-actor-loss and no-guidance-strict variants switch it off.
    guide_bc: true
    guide_bc_alpha: 1.0         # DEVIATION in the anchor: TD3+BC's 2.5 collapsed once after ~15k updates
    guide_bc_descent_weight: 0.02  # DEVIATION in the anchor: with 1 the actor kept the guide's speed
    guide_bc_schedule: constant # DEVIATION in the anchor (the paper has none): a fixed weight
    guide_bc_slower_weight: null  # the anchor on vz is symmetric here (the one-sided one is recipes/insert-robust.yaml's)
    guide_bc_filter: none       # the anchor acts on every sample (no Q-filter)
    actor_lr: 0.0001            # NOT GIVEN
    critic_lr: 0.0003           # NOT GIVEN
    # DEVIATION, not measured: eq. 14 is a squared error. With the normalised return every
    # TD error is below 2 and mostly below 1, where smooth L1 is half the squared error, and
    # Adam's step does not depend on the gradient's scale; only errors above 1 differ.
    loss_function: smooth_l1
  replay:
    capacity: 1000000
    batch_size: 1024
    prioritized: true           # DEVIATION: the paper samples at random (the uniform-replay variant)
    alpha: 0.6
    beta: 0.4
    slice_len: 16               # unused without memory (trajectory slices of a recurrent learner)
    burn_in: 8
    mirror: false
  collector:
    total_frames: 36000         # the experiment's budget; the no-guidance window is 25,000 steps
    frames_per_batch: 450       # one full-length episode
    init_random_frames: 2000    # NOT GIVEN
    updates_per_batch: 0        # UTD 1 (NOT GIVEN)
    exploration_std: 0.1        # NOT GIVEN
    # DEVIATION: the paper's action and learning threads run concurrently; sync mode is one
    # thread, bit-reproducible for a seed on one machine, so a later session can re-run and
    # check any run, and `pegrl ablations --jobs 2` fills 2 cores with one run on each.
    sync: true
  guidance:                     # Algorithm 3
    epsilon: 0.5
    threshold: 5
    # DEVIATION: the paper tests every 100 training episodes; 36,000 frames are ~180
    # episodes, so that would be one test: no curve (Figs. 4-7) and epsilon never halves.
    test_every_episodes: 10
    test_episodes: 10
    passes_to_halve: 3
    finetune_frames: 0          # no stage without the guide at the run's end
    converged_tests: 0          # Algorithm 3 trains to the budget
    converged_min_frames: 0
  pretrain:                     # the paper's §4
    actor: true
    critic: true
    samples: 50000              # NOT GIVEN
    steps: 2000                 # NOT GIVEN
    batch_size: 256             # NOT GIVEN
    lr: 0.001                   # NOT GIVEN
    done_reward: 0.7
    insert_z_margin: 0.001      # NOT GIVEN: states from 1 mm past the goal
    threads: 1
  selection:                    # the paper keeps the run's last actor; pegrl's best-tested
    every_frames: 0             # actor selection (off in recipes/insert.yaml too) stays off,
    episodes: 20                # so that the final evaluation is of the paper's actor
    seed: 20000
  logger:
    backend: csv                # metrics.csv is what the report and results/ keep
  eval:
    episodes: 100               # the final evaluation: 100 fresh seeds
    seed: 10000
    threads: 1
  curriculum:                   # the paper draws no scene (and has no curriculum)
    bins: 0
    mix: 0.5
  checkpoint_every: 20
  threads: 1
