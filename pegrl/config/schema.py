"""The typed recipe schema: one dataclass per recipe section, a docstring per field.

A recipe YAML mirrors these dataclasses key for key. Every default is the paper's scene
and method (docs/method.md); geometry is in SI units (metres, radians unless a name ends
in `_deg`). Values tied to the geometry default to `None` and are derived from it by
`RecipeConfig.__post_init__` (the insertion goal depth is written once, in
`GeometryConfig.goal_depth`), so overriding the geometry moves them along.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

from pegrl.errors import PegrlError

# --------------------------------------------------------------------------------------
# Simulation (method §1)
# --------------------------------------------------------------------------------------


@dataclass
class GeometryConfig:
    """Peg and hole dimensions (method §1), in metres."""

    peg_diameter: float = 0.02495
    """Peg (cylinder) diameter."""
    peg_length: float = 0.060
    """Peg length; 60 mm so that it can reach the 28.5 mm insertion depth (method §1)."""
    hole_diameter: float = 0.02500
    """Straight-bore diameter; radial clearance = (hole - peg) / 2."""
    hole_depth: float = 0.036
    """Total hole depth from the top face, chamfer included."""
    chamfer_depth: float = 0.002
    """Axial depth of the entry chamfer."""
    chamfer_top_diameter: float = 0.040
    """Chamfer diameter at the top face."""
    goal_depth: float = 0.0285
    """Insertion goal below the top face; the task-frame origin sits there (method §1)."""
    wall_thickness: float = 0.012
    """Radial thickness of each bore wall box (thick, so no allowed force pushes through)."""
    bottom_thickness: float = 0.010
    """Thickness of the plate closing the bottom of the hole."""
    edge_fillet: float = 0.0003
    """Radius of the rounded edge between chamfer and bore, m. A machined edge is broken;
    in the simulation a ring of capsules tangent to both faces gives the peg's rim and side
    a well-defined contact normal there (box corners do not, so the rim can rest on the
    corner with a vertical normal and neither slide nor sense a lateral force)."""
    bore_segments: int = 32
    """Number of boxes tangent to the bore (and tilted boxes in the chamfer ring)."""
    plate_half_width: float = 0.045
    """Half width of the square hole block."""

    @property
    def radial_clearance(self) -> float:
        return 0.5 * (self.hole_diameter - self.peg_diameter)


@dataclass
class HolderConfig:
    """How the peg is held below the F/T sensor.

    The peg never slips (method §1), but a real holder (gripper fingers, sensor, tool plate)
    is not infinitely stiff; in the simulation that compliance is what lets a rigid steel
    peg on a stiff position-servoed arm survive a two-point contact in a 25 um clearance
    (docs/results.md measures the guide with and without it). Modelled as a spring-damper
    whose compliance centre is the peg tip (lateral slides and roll/pitch hinges there).
    """

    compliant: bool = True
    """False: peg welded to the sensor (infinitely stiff holder)."""
    lateral_stiffness: float = 10_000.0
    """Lateral stiffness at the tip, N/m."""
    angular_stiffness: float = 20.0
    """Roll/pitch stiffness about the tip, N m/rad."""
    damping_ratio: float = 1.0
    """Damping of each holder axis as a fraction of critical."""
    peg_mass: float = 0.2
    """Peg mass, kg (a 25 x 60 mm steel peg is about 0.23 kg)."""


@dataclass
class ContactConfig:
    """Contact model between peg and hole (method §8: a stiff, low-penetration setting)."""

    friction: float = 0.05
    """Sliding friction coefficient (lubricated steel). The 15 deg chamfer self-locks above
    ~0.27 (method §8); docs/results.md measures the guide at 0.05, 0.1 and 0.15."""
    torsional_friction: float = 0.0001
    """Torsional friction (MuJoCo condim 4/6 second coefficient)."""
    solref: list[float] = field(default_factory=lambda: [0.0005, 1.0])
    """MuJoCo contact solref (time constant, damping ratio). An impact at speed v
    penetrates about v * timeconst, so 0.5 ms keeps a 35 mm/s impact under half the
    clearance; MuJoCo needs timeconst >= 2 timesteps."""
    solimp: list[float] = field(default_factory=lambda: [0.99, 0.999, 0.0001, 0.5, 2.0])
    """MuJoCo contact solimp (dmin, dmax, width, midpoint, power)."""
    margin: float = 0.0
    """Contact margin; 0 so that contacts are exactly at touching distance."""


@dataclass
class PhysicsConfig:
    """MuJoCo solver options."""

    timestep: float = 0.00025
    """Physics timestep, s; 0.25 ms allows the 0.5 ms contact time constant (solref)."""
    impratio: float = 10.0
    """Frictional-to-normal impedance ratio (elliptic cones), reduces slip."""
    cone: str = "elliptic"
    """Friction cone: elliptic or pyramidal."""
    integrator: str = "implicitfast"
    """MuJoCo integrator."""
    iterations: int = 50
    """Constraint solver iterations."""
    ccd_tolerance: float = 1e-9
    """Convex-collision (GJK/EPA) tolerance, m. MuJoCo's default 1e-6 is coarser than the
    sub-micron penetrations of a 25 um clearance: EPA then stops early and reports
    phantom contacts with flipped normals on neighbouring bore faces (hundreds of N of
    internal force). 1 nm removes them."""
    ccd_iterations: int = 100
    """Convex-collision iteration cap."""


@dataclass
class ArmConfig:
    """UR5 servo and placement parameters."""

    servo_kp: float = 3000.0
    """Joint position-servo stiffness, N m / rad."""
    servo_damping_ratio: float = 1.0
    """Joint damping as a multiple of the critical value for each joint's armature."""
    hole_position: list[float] = field(default_factory=lambda: [0.45, 0.11, 0.10])
    """World position of the hole axis on the top face of the hole block (base at origin)."""
    dls_damping: float = 0.01
    """Damped-least-squares regularisation lambda of the Jacobian inverse."""


@dataclass
class ControlConfig:
    """Cartesian velocity command (method §1: action in [-1, 1] per axis -> tool speed).

    The search phase's inner orientation loop (eq. 4) uses the rotational gains of eq. 5,
    `search.guide.kx3 / kx4 / ky3 / ky4`, for the agent's actions as for the guide's."""

    max_linear_speed: float = 0.05
    """Tool speed for |action| = 1 on a translational axis, m/s."""
    max_angular_speed: float = 0.2
    """Tool speed for |action| = 1 on a rotational axis, rad/s."""
    yaw_hold_gain: float = -5.0
    """wz = gain * yaw, rad/s per rad: holds the peg's yaw at 0 in both phases (a round
    peg's yaw is irrelevant and neither agent commands it)."""


@dataclass
class RandomizeConfig:
    """Per-episode domain randomisation of the scene (method, "Beyond the paper").

    Each field is None (not randomised: the nominal scene above, the default), `[low,
    high]` (drawn uniformly at every episode start from the task's random state) or `[v]`
    (fixed at v, no draw). Values are written into the compiled MuJoCo model in place
    (`pegrl.sim.randomize`), so no episode recompiles. Each episode's drawn values are in
    the TorchRL env's output under `("randomized", name)` and in `PegTask.randomized`."""

    friction: list[float] | None = None
    """Sliding friction coefficient of the peg-hole contact (replaces
    sim.contact.friction), >= 0."""
    clearance: list[float] | None = None
    """Radial clearance, hole radius - peg radius, m (nominal (hole_diameter -
    peg_diameter) / 2 = 2.5e-5): the hole's whole profile (bore, edge fillet, chamfer, top
    ring) is offset radially by the difference to the nominal clearance."""
    holder_stiffness_scale: list[float] | None = None
    """Factor on sim.holder.lateral_stiffness and angular_stiffness; the damping keeps
    sim.holder.damping_ratio. Needs sim.holder.compliant."""
    peg_mass: list[float] | None = None
    """Peg mass, kg (replaces sim.holder.peg_mass; the inertia scales with it)."""
    start_tilt_deg: list[float] | None = None
    """Insert start tilt magnitude, deg: the angle between peg and hole axes, about an
    axis of uniform direction (replaces insert.start_tilt_deg's per-axis rule). The search
    phase keeps its own start rule."""
    start_lateral: list[float] | None = None
    """Insert start lateral offset magnitude, m, in a uniform direction (replaces
    insert.start_lateral's per-axis rule). The search phase keeps its own start rule."""
    force_bias: list[float] | None = None
    """Magnitude of a per-episode F/T sensor force bias, N, in a direction uniform on the
    sphere (tool frame): added to the observation's Fx, Fy, Fz, not to the true force the
    reward and the abort tests read."""
    torque_bias: list[float] | None = None
    """Magnitude of a per-episode sensor torque bias, N m, direction uniform on the sphere;
    added to the observation's torque channels like force_bias."""


@dataclass
class SimConfig:
    """The physical scene: geometry, contacts, solver, arm and controller."""

    geometry: GeometryConfig = field(default_factory=GeometryConfig)
    holder: HolderConfig = field(default_factory=HolderConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    arm: ArmConfig = field(default_factory=ArmConfig)
    control: ControlConfig = field(default_factory=ControlConfig)
    randomize: RandomizeConfig = field(default_factory=RandomizeConfig)


# --------------------------------------------------------------------------------------
# Phases (method §2, §4, §5)
# --------------------------------------------------------------------------------------


@dataclass
class RewardConfig:
    """Reward scales (method §4); each `*_max` is the limiter's xmax."""

    k: float = 0.5
    """Weight K of the contact terms; (1 - K) weighs the position / depth term."""
    force_max: float = 50.0
    """Force limiter xmax, N."""
    torque_max: float = 2.0
    """Torque limiter xmax (cube-root limiter g), N m."""
    position_max: float = 0.015
    """Search position limiter xmax, m (distance to the hand-over point)."""
    depth_max: float | None = None
    """Insert depth term hmax, m; None: sim.geometry.goal_depth (the full stroke)."""


@dataclass
class NoiseConfig:
    """Additive noise on one group of channels (method §3). Units of the raw channel."""

    gaussian_std: float = 0.0
    """Standard deviation of zero-mean Gaussian noise."""
    uniform_half_width: float = 0.0
    """Half width of zero-mean uniform noise."""
    bias: float = 0.0
    """Constant offset."""


@dataclass
class SearchGuideConfig:
    """Hole-search guide gains, eq. 5 (SI: v in m/s, w in rad/s, p in m, F in N, T in N m)."""

    kx1: float = -10.0
    """vx per unit px, 1/s (eq. 5; < 0 drives px to 0)."""
    kx2: float = 0.0
    """vx per unit Fx, m/s/N (eq. 5; > 0 complies with the contact)."""
    ky1: float = -10.0
    """vy per unit py, 1/s (eq. 5)."""
    ky2: float = 0.0
    """vy per unit Fy, m/s/N (eq. 5)."""
    b1: float = -0.015
    """Constant descent, m/s: slow enough that a +-9 mm offset is centred to within
    handover_lateral before the tip sinks below limit_z from the lowest start."""
    kx3: float = -5.0
    """wx per unit roll alpha, 1/s (eq. 5, the inner orientation loop of eq. 4)."""
    kx4: float = 0.0
    """wx per unit Tx, rad/s/(N m) (eq. 5)."""
    ky3: float = -5.0
    """wy per unit pitch beta, 1/s (eq. 5)."""
    ky4: float = 0.0
    """wy per unit Ty, rad/s/(N m) (eq. 5)."""


@dataclass
class RimGuideConfig:
    """Gains of the `rim` insert guide law (`pegrl.sim.guide.rim_insert_action`, method §5):
    eq. 10 plus a lateral correction from the torque while the rim rests on the chamfer, a
    slow entry into the bore and a faster rotational compliance inside it. SI units."""

    rim_z: float | None = None
    """Tip height above which the rim may rest on the chamfer or the rounded edge, m; None:
    where the edge fillet meets the straight bore (goal_depth - chamfer_depth -
    edge_fillet, 26.2 mm at the defaults). Above it, with Fz > min_force, the law moves the
    peg away from the side the torque puts the contact on."""
    min_force: float = 2.0
    """Fz, N, above which the torque is read as the rim's contact (below it there is no
    contact to locate, and T / Fz is noise)."""
    lateral_gain: float = 20.0
    """Lateral speed per metre of contact offset, 1/s: v_xy = -lateral_gain c, with
    c = (-Ty, Tx) / Fz the contact point relative to the tip centre (T = r x F for a
    vertical contact force). Must be >= 0."""
    approach_descent: float | None = None
    """Constant descent above rim_z while the rim touches nothing (Fz <= min_force), m/s
    (< 0: down); None: eq. 10's b2. The tip starts in free space above the chamfer, where
    no force limits the speed: a value at the tool-speed cap shortens the approach, and
    the first contact (Fz > min_force) hands vz back to eq. 10's b2 + kz5 Fz."""
    approach_slow_z: float | None = None
    """Tip height below which the approach is back at eq. 10's b2 before any contact, m;
    None: approach_descent down to the first contact. The speed the rim meets the chamfer
    with sets the force peak there (approach_descent at the cap alone: +7 N), so a fast
    approach that slows down above the highest first contact was meant to keep the time in
    free space and the gentle first touch; measured, it does not (+1.7 N at 28 mm, and
    friction 0.3 loses episodes: docs/robustness.md, "Where the steps go"). Where the rim
    first touches: the chamfer's foot
    (26.5 mm at the defaults) plus 0.27 mm per mm of lateral offset (the 15 deg chamfer)
    plus r sin(tilt) (a tilt lowers the rim edge: 0.44 mm at 2 deg), 27.2 mm for the
    nominal start's 1 mm and 2 deg. Must lie above rim_z."""
    entry_z: float | None = None
    """Tip height down to which the entry into the bore is slow, m; None: 2 mm below the
    bore's top edge (24.5 mm at the defaults). Between entry_z and rim_z,
    vz = entry_descent + entry_force_gain Fz."""
    entry_descent: float = -0.01
    """Constant descent in the bore entry, m/s (< 0: down); slower than b2, so that the
    rotational compliance rights a tilted peg before two-point contact wedges it."""
    entry_force_gain: float | None = None
    """Force-limiting term in the bore entry, m/s/N: vz = entry_descent + entry_force_gain
    Fz, so that the entry settles at |Fz| = -entry_descent / entry_force_gain where the peg
    resists; None: kz5. A fast entry_descent with a gain that keeps that force (-0.03 and
    0.003: 10 N, as -0.01 with kz5) is fast where the peg slides in freely and slow where it
    drags; measured, it removes the force aborts of a fast entry but not its wedges at
    friction 0.3 (docs/robustness.md, "A force-limited entry"). Must be >= 0."""
    bore_descent: float | None = None
    """Constant descent below bore_fast_z (unset: entry_z), m/s (< 0: down), where the bore
    guides the peg and the contact force is small; None: eq. 10's b2, as on the chamfer. A
    faster value shortens the stroke without pushing harder on the chamfer, where the force
    peaks."""
    bore_force_gain: float | None = None
    """Force-limiting term below entry_z, m/s/N: vz = bore_descent + bore_force_gain Fz, so
    a peg jammed in the bore settles at |Fz| = -bore_descent / bore_force_gain; None: kz5.
    Must be >= 0."""
    bore_fast_z: float | None = None
    """Tip height below which the bore descends at bore_descent, m; None: entry_z (the whole
    bore below the entry). Between entry_z and bore_fast_z the descent is eq. 10's b2 (with
    bore_force_gain): at high friction the peg sticks and slips in the first millimetre
    below the entry, and a fast descent there lurches into the next stick at > 50 N when
    the peg slips free (docs/robustness.md, "A slow upper bore"). Must not lie above
    entry_z."""
    angular_gain: float = 10.0
    """wx, wy per unit Tx, Ty below rim_z, rad/s/(N m) (eq. 10's kx6, ky6 there; zero
    above rim_z, where the torque says where the rim rests, not how the peg is tilted).
    Must be >= 0."""


@dataclass
class InsertGuideConfig:
    """Hole-insert guide gains, eq. 10 (same units as the search guide)."""

    law: str = "paper"
    """Which insert guide law acts (`pegrl.sim.guide.INSERT_GUIDE_LAWS`): `paper`, eq. 10
    with these gains; `rim`, eq. 10 with the torque-driven chamfer correction of
    `insert.guide.rim` (docs/robustness.md, "The best scripted controller"). Guided
    exploration, pretraining and every evaluation of the guide use the law selected here."""

    kx5: float = 0.004
    """vx per unit Fx, m/s/N (eq. 10; > 0 complies with the contact)."""
    ky5: float = 0.004
    """vy per unit Fy, m/s/N (eq. 10)."""
    b2: float = -0.03
    """Constant descent of eq. 10, m/s (< 0: down)."""
    kz5: float = 0.001
    """Force-limiting term of vz = b2 + kz5 Fz (m/s/N); 0 is the paper's eq. 10 exactly."""
    kx6: float = 0.3
    """wx per unit Tx, rad/s/(N m) (eq. 10)."""
    ky6: float = 0.3
    """wy per unit Ty, rad/s/(N m) (eq. 10)."""
    rim: RimGuideConfig = field(default_factory=RimGuideConfig)
    """Gains of the `rim` law (used only when law is `rim`)."""
    low_friction_below: float | None = None
    """A privileged teacher: the episode's contact friction (the scene's `friction` entry,
    which no sensor measures) at or below which the `rim` law acts with
    `low_friction_rim` instead of `rim`; None: `rim` everywhere. Where the peg slides
    freely a bore entry at the tool-speed cap inserts as surely as the slow one, and at
    friction 0.2-0.3 it wedges (docs/robustness.md, "A privileged teacher"); a
    recurrent student, which sees only the wrench, is meant to tell the two apart from
    the chamfer's force history. Without a scene (pretraining's drawn states) `rim`
    acts. Needs law `rim`; >= 0."""
    low_friction_rim: RimGuideConfig = field(default_factory=RimGuideConfig)
    """Gains of the `rim` law where the friction is at or below `low_friction_below`
    (a complete set: fields left out take `RimGuideConfig`'s defaults, not `rim`'s)."""

    @property
    def privileged(self) -> bool:
        """Whether the guide reads the scene's friction (`low_friction_below` set): the one
        test the guide module and the replay buffer make."""
        return self.low_friction_below is not None


@dataclass
class SearchConfig:
    """Hole-search phase (method §2 left column)."""

    control_period: float = 0.050
    """Agent step, s (20 steps = 1 s)."""
    max_steps: int = 20
    """Agent steps before the episode is truncated (20 x 50 ms = 1 s)."""
    start_xy: float = 0.009
    """Start px, py uniform in (-start_xy, start_xy)."""
    start_z: list[float] = field(default_factory=lambda: [0.030, 0.0405])
    """Start pz range (low, high)."""
    start_tilt_deg: float = 0.5
    """Start roll/pitch uniform within +-this."""
    limit_xy: float = 0.009
    """Allowed |px|, |py| (exclusive)."""
    limit_z: list[float] = field(default_factory=lambda: [0.027, 0.0405])
    """Allowed pz range (exclusive)."""
    success_z: float | None = None
    """Hand-over height: success when pz <= this with |px|, |py| <= handover_lateral;
    None: the top face of the hole plate (sim.geometry.goal_depth in the task frame)."""
    handover_lateral: float = 0.001
    """Hand-over tolerance on |px|, |py|, m. method §2 says only 'inside the chamfer'; the
    insert agent starts within +-insert.start_lateral and aborts past insert.limit_lateral,
    so a hand-over further out than its start region fails in the assembly (docs/results.md).
    Must lie inside the chamfer: <= (chamfer_top_diameter - peg_diameter) / 2."""
    force_abort: float = 50.0
    """Abort when |Fz| exceeds this, N."""
    max_linear_speed: float | None = None
    """Tool speed for |action| = 1 on this phase's translational axes, m/s; None:
    sim.control.max_linear_speed (see InsertConfig.max_linear_speed)."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    guide: SearchGuideConfig = field(default_factory=SearchGuideConfig)
    observation_scale: list[float] = field(
        default_factory=lambda: [100.0, 100.0, 100.0, 0.02, 0.02, 0.02]
    )
    """Per-channel scale of [px, py, pz, Fx, Fy, Fz] seen by the networks (m -> cm, N / 50)."""


@dataclass
class InsertConfig:
    """Hole-insert phase (method §2 right column)."""

    control_period: float = 0.005
    """Agent step, s (450 steps = 2.25 s)."""
    max_steps: int = 450
    """Agent steps before the episode is truncated (450 x 5 ms = 2.25 s)."""
    start_z: float | None = None
    """Start tip height; None: at the chamfer top (sim.geometry.goal_depth)."""
    start_lateral: float = 0.001
    """Start px, py uniform within +-this."""
    start_tilt_deg: float = 2.0
    """Start roll/pitch uniform within +-this."""
    limit_z: float = 0.0295
    """Abort when pz rises above this (withdrawn)."""
    limit_tilt_deg: float = 4.0
    """Abort when |roll| or |pitch| exceeds this."""
    limit_lateral: float = 0.002
    """Abort when |px| or |py| exceeds this."""
    success_z: float = 0.0
    """Success when pz <= this (28.5 mm deep)."""
    force_abort: float = 50.0
    """Abort when |Fz| exceeds this, N."""
    max_linear_speed: float | None = None
    """Tool speed for |action| = 1 on this phase's translational axes, m/s; None:
    sim.control.max_linear_speed. A phase's own value, because the two agents share one
    cell but not one action scale: a policy trained at one speed acts at another in the
    assembly otherwise (the scene comes from the insert policy's recipe). The speed cap sets
    the insert stroke's floor (28.5 mm at 50 mm/s: 114 steps of 5 ms; docs/robustness.md,
    "A faster tool in the bore"); eq. 10's gains are in m/s and do not change with it."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    guide: InsertGuideConfig = field(default_factory=InsertGuideConfig)
    observation_scale: list[float] | None = None
    """Per-channel scale of [pz, Fx, Fy, Fz, Tx, Ty] seen by the networks; None:
    [1 / goal_depth, 0.02, 0.02, 0.02, 0.5, 0.5] (pz in strokes, F / 50 N, T / 2 N m)."""


# --------------------------------------------------------------------------------------
# TorchRL environment (method §3)
# --------------------------------------------------------------------------------------


@dataclass
class EnvConfig:
    """Observation/action processing chain (method §3)."""

    transforms: list[str] = field(
        default_factory=lambda: ["action_noise", "sensor_noise", "deadband", "scale"]
    )
    """Transforms applied, in this order, after the raw env. Names: deadband, sensor_noise,
    action_noise, scale (see pegrl.envs.transforms.TRANSFORMS)."""
    deadband: float = 0.0005
    """Deadband half width a on px, py, m (method §3)."""
    position_noise: NoiseConfig = field(default_factory=NoiseConfig)
    """Noise on the position channels (m)."""
    force_noise: NoiseConfig = field(default_factory=NoiseConfig)
    """Noise on the force channels Fx, Fy, Fz, N."""
    torque_noise: NoiseConfig = field(default_factory=NoiseConfig)
    """Noise on the torque channels Tx, Ty (about the peg tip), N m. A recipe or a run's
    config.yaml written before forces and torques were separated names one group,
    `env.ft_noise`: it still loads, its values applied to both groups (with a warning)."""
    action_noise: NoiseConfig = field(default_factory=NoiseConfig)
    """Noise on the commanded action (normalised units, kept in [-1, 1])."""
    tare: bool = False
    """Zero the F/T channels at every reset, as a cell zeroes its sensor in free space
    before an insertion: the reset observation's forces and torques are subtracted from
    every observation of the episode (`pegrl.envs.transforms.SensorTare`, after the sensor
    noise, before the scale). The exported controller does not tare: the cell does."""
    history: int = 1
    """Observation history: the policy sees the last `history` processed observations
    stacked along the channels, oldest first and the current frame last (TorchRL's
    `CatFrames` at the end of the chain, after the scale; at reset the stack is the first
    frame repeated). 1 = the memoryless observation of method §2; 1 to 16. The networks
    take `history` x channels inputs, the guide acts on the current frame only, and
    pretraining shows the networks a still history (the drawn state repeated, as at
    reset). Not exportable above 1."""


# --------------------------------------------------------------------------------------
# Learning (method §6)
# --------------------------------------------------------------------------------------


@dataclass
class NetworkConfig:
    actor_hidden: list[int] = field(default_factory=lambda: [256, 256])
    """Hidden layer widths of the actor MLP."""
    critic_hidden: list[int] = field(default_factory=lambda: [256, 256])
    """Hidden layer widths of each critic MLP."""
    critic_tanh: bool = False
    """Squash the critic output with tanh (only with loss.normalized_return; the plain-TD3
    ablation is never squashed). Off by default: abort targets are exactly -1, where tanh
    saturates (see pegrl.agents.td3.make_critic)."""
    memory: str = "none"
    """none | gru. gru: the actor and each critic read the observation history through
    a GRU of `memory_hidden` units (TorchRL's GRUModule when acting; trained on trajectory
    slices of `train.replay.slice_len` steps, pegrl.agents.memory). Not with
    `env.history > 1` (one memory at a time)."""
    memory_hidden: int = 32
    """Hidden units of each GRU (`memory: gru`). 32: with 64 the GRUs' backward over the
    slices dominates the update (6 updates/s beside another training, against about 8
    with 32; docs/robustness.md, "Memory: a recurrent policy")."""
    memory_window: int = 0
    """How far back the acting GRU actor reads (`memory: gru`). 0: its state is carried
    over the whole episode (TorchRL's GRUModule, one step at a time). K >= 1: at every step
    the GRU re-reads the episode's last K observations from a zero state, the horizon the
    learner trains it on (slices of `train.replay.slice_len` steps from zero); at most
    slice_len. Why: a state carried for hundreds of steps is one the learner never saw,
    and it can drift (docs/robustness.md, "Acting on the trained horizon"). An acting
    setting, not a weight: a trained recurrent policy may be evaluated with another."""

    @property
    def recurrent(self) -> bool:
        """Whether the networks carry a memory (`memory` is not none): the one test the
        replay, the learner, the transforms and the loop make."""
        return self.memory != "none"


@dataclass
class LossConfig:
    gamma: float = 0.99
    """Discount."""
    normalized_return: bool = True
    """Use the normalised target y = (r + g Q') / (1 + g) (eq. 13); false = plain TD3."""
    normalized_gamma: float = 99.0
    """g of eq. 13. The normalised target is y = (1 - b) r + b Q' with b = g / (1 + g), its
    effective discount; Q stays in (-1, 1) for any g >= 0. With g = gamma = 0.99, b is
    about 0.5: a horizon of two 5 ms steps, too short to see an abort coming (measured:
    the actor then drifts to a withdrawing action within ~1,000 updates). g = 99 gives
    b = 0.99, the plain target's horizon."""
    policy_noise: float = 0.2
    """Target policy smoothing std sigma (eq. 19)."""
    noise_clip: float = 0.5
    """Target policy smoothing clip c (eq. 19)."""
    tau: float = 0.005
    """Soft target update rate (eq. 16)."""
    policy_delay: int = 2
    """Actor (and target) update every this many critic updates."""
    actor_warmup_updates: int = 2000
    """Critic-only updates before the first actor step. The pretrained critic regresses
    immediate rewards (method §6), which do not depend on the action, so its action gradient
    is noise until it has fitted real transitions; an actor step before that undoes the
    actor's pretraining (measured: a pretrained actor completing 10/10 fell to 0/10)."""
    guide_bc: bool = True
    """TD3+BC actor loss (Fujimoto & Gu 2021) with the guide as the behaviour anchor:
    -alpha Q(s, pi(s)) / mean|Q| + |pi(s) - guide(s)|^2. At a 5 ms step one action changes
    the next state by a fraction of a millimetre, so the critic's action gradient is
    mostly approximation noise, and Adam follows noise at full step size: with the pure
    TD3 actor loss a pretrained actor completing 10/10 drifted to a saturated withdrawing
    action within ~1,000 actor steps (docs/results.md). False = the paper's actor loss."""
    guide_bc_descent_weight: float = 1.0
    """Weight of the descent axis vz (action 2 in both phases) in the TD3+BC anchor
    sum_i w_i (pi_i(s) - guide_i(s))^2; the other axes weigh 1. The anchor pulls with
    2 w (pi - guide) against the Q term's alpha dQ/da / mean|Q|, and at a 5 ms step dQ/dvz
    is about 0.01 per unit action (docs/results.md): with w = 1 the actor stays within
    ~0.02 of the guide's descent, with w = 0.02 the critic can speed it up while the
    guide's compliance (vx, vy, wx, wy) stays anchored."""
    guide_bc_slower_weight: float | None = None
    """Weight of vz in the TD3+BC anchor where the actor descends slower than the guide
    (pi_vz(s) > guide_vz(s): a slower descent, a stop or a withdrawal); where it descends
    faster, `guide_bc_descent_weight` holds. None = `guide_bc_descent_weight` both ways.
    The loose vz weight exists to let the critic speed the descent up; both ways it also
    lets noise-level Q slopes (~0.01 per unit vz at a 5 ms step) turn the descent around,
    and once tanh saturates at vz = +1 no gradient brings it back (measured on the
    randomised recipe: HEIGHT aborts from ~8,000 frames on; docs/results.md, "Why the
    robust recipe collapsed"). 1 anchors the slower side like the other axes."""
    guide_bc_alpha: float = 1.0
    """alpha of the TD3+BC actor loss, the weight of the normalised Q term (their default
    2.5 let the actor collapse once, after ~15k updates at batch 1024; docs/results.md)."""
    guide_bc_schedule: str = "constant"
    """Weight of the TD3+BC anchor over training: `constant` (1, always) or `epsilon` (the
    annealer's current epsilon over `train.guidance.epsilon`, so that the anchor halves each
    time the annealing test halves epsilon and the actor may leave the guide where the
    guide fails; needs `train.guidance.epsilon` > 0). It acts only where epsilon is halved:
    at Algorithm 3's test every 100 episodes a 36,000-frame run tests once or twice and never
    halves. Measured with tests every 20 episodes (docs/robustness.md, "The paper's
    annealing, made to fire", two seeds): the teacher's speed, peaks on the grid the
    same or lower, and no gain where the teacher fails."""
    actor_lr: float = 1e-4
    """Adam learning rate of the actor."""
    critic_lr: float = 3e-4
    """Adam learning rate of the twin critics."""
    loss_function: str = "smooth_l1"
    """Critic regression loss passed to TorchRL's TD3Loss: l1 | l2 | smooth_l1."""


@dataclass
class ReplayConfig:
    capacity: int = 1_000_000
    """FIFO capacity (method §6)."""
    batch_size: int = 1024
    """Transitions per TD3 update."""
    prioritized: bool = True
    """TorchRL prioritised replay (priority = TD error); false = uniform."""
    alpha: float = 0.6
    """Prioritisation exponent (0 = uniform; Schaul et al. 2016)."""
    beta: float = 0.4
    """Importance-sampling exponent of the prioritised sampler."""
    slice_len: int = 16
    """`train.network.memory: gru`: steps of one trajectory per sampled slice (TorchRL's
    SliceSampler); batch_size is then slices x slice_len rows. Unused without memory."""
    burn_in: int = 8
    """`train.network.memory: gru`: the first steps of each slice only warm the GRUs up
    from zero (R2D2's burn-in); the losses use the other slice_len - burn_in. A state
    younger than burn_in + 1 steps is then in no loss, and the actor acts from such states
    in every episode's first burn_in steps (a window or a carried state starts from zero
    at reset): 0 trains every age from 1 to slice_len (docs/robustness.md, "Training the
    episode's first steps")."""


@dataclass
class CollectorConfig:
    total_frames: int = 60_000
    """Environment steps to collect in total."""
    frames_per_batch: int = 450
    """Steps per collector batch."""
    init_random_frames: int = 2_000
    """Steps collected before the first update."""
    updates_per_batch: int = 0
    """Gradient updates per batch; 0 = as many as frames in the batch (UTD 1)."""
    exploration_std: float = 0.1
    """Std of the Gaussian exploration noise added to the actor's action."""
    sync: bool = False
    """True: collect and learn in one thread (exactly reproducible); false: concurrent."""
    workers: int = 1
    """Collector workers, each with its own environment and its own seeds (method §6,
    guided exploration in every worker). 1: one environment in the trainer's process (the
    reproducible reference path); more: TorchRL's multi-process (backend local) or Ray
    (backend ray) collector gathering frames_per_batch / workers steps from each worker per
    batch, so frames_per_batch must be a multiple of workers (docs/scaling.md)."""
    backend: str = "local"
    """Where the collector workers run: local (processes on this machine) | ray (Ray actors:
    TorchRL's RayCollector, on a cluster or a local Ray instance; pip install 'pegrl[ray]')."""
    ray_address: str | None = None
    """Ray cluster to join with backend ray (ray.init(address=...)); None: the RAY_ADDRESS
    environment variable if set, else a Ray instance started on this machine."""


@dataclass
class GuidanceConfig:
    """Guided exploration with adaptive annealing (method §6, Algorithm 3)."""

    epsilon: float = 0.5
    """Initial probability of taking the guide's action (0 disables guidance)."""
    threshold: int = 5
    """Initial completion threshold N."""
    test_every_episodes: int = 100
    """Run a test every this many training episodes."""
    test_episodes: int = 10
    """Deterministic test episodes per test."""
    passes_to_halve: int = 3
    """Consecutive passes that halve epsilon (and raise N by one)."""


@dataclass
class PretrainConfig:
    """Pretraining on guide data (method §6)."""

    actor: bool = True
    """Regress the actor on guide actions over uniformly drawn states."""
    critic: bool = True
    """Regress the critics on immediate rewards (gamma = 0)."""
    samples: int = 50_000
    """Uniformly drawn states (and actions) per data set."""
    steps: int = 2_000
    """Gradient steps per network."""
    batch_size: int = 256
    """Minibatch size of the pretraining regressions."""
    lr: float = 1e-3
    """Adam learning rate of the pretraining regressions."""
    done_reward: float = 0.7
    """Reward target at done states (method §6)."""
    insert_z_margin: float = 0.001
    """Insert pretraining draws pz from success_z - this up to limit_z, so that a few drawn
    states lie past the goal and count as done, m."""
    threads: int = 1
    """torch intra-op threads while pretraining (set by the trainer for this stage). One:
    on a shared 2-core machine two threads made a step 16x slower on average
    (docs/results.md, `pegrl bench threads`)."""


@dataclass
class LoggerConfig:
    backend: str = "wandb"
    """wandb | tensorboard | csv | none. wandb runs offline unless WANDB_MODE=online;
    tensorboard writes RUN/tensorboard/ (TorchRL's TensorboardLogger)."""
    project: str = "pegrl"
    """wandb project name."""
    log_every: int = 1
    """Log every this many collector batches."""


@dataclass
class EvalConfig:
    episodes: int = 100
    """Episodes of the final evaluation."""
    seed: int = 10_000
    """Seed of the final evaluation (fresh seeds, distinct from training)."""
    threads: int = 1
    """torch intra-op threads for evaluation episodes (the annealing tests and the final
    evaluation): one, the actor's batch-1 inference gains nothing from a second
    (docs/results.md, `pegrl bench threads`)."""


@dataclass
class SelectionConfig:
    """Which actor a run keeps: the last one, or the best tested one (docs/method.md, "Where
    pegrl departs from the paper").

    A run's tested completion rate can swing between 0.0 and 1.0 within a few batches
    (docs/results.md, "Why seed 0 differs"), so the last actor is one draw of a bimodal
    outcome. With `every_frames > 0` the run tests the deterministic actor on one fixed set
    of start states every `every_frames` frames (and once more at the end) and keeps the
    best; these tests feed nothing back into training (the annealer has its own)."""

    every_frames: int = 0
    """Frames between selection tests; 0 = off: the run keeps its last actor (the paper's
    method)."""
    episodes: int = 20
    """Episodes of each selection test, the same start states every time."""
    seed: int = 20_000
    """First episode seed of the selection tests (episodes seed .. seed + episodes - 1;
    distinct from train.eval.seed and from the annealing tests' derived seeds)."""


@dataclass
class TrainConfig:
    network: NetworkConfig = field(default_factory=NetworkConfig)
    loss: LossConfig = field(default_factory=LossConfig)
    replay: ReplayConfig = field(default_factory=ReplayConfig)
    collector: CollectorConfig = field(default_factory=CollectorConfig)
    guidance: GuidanceConfig = field(default_factory=GuidanceConfig)
    pretrain: PretrainConfig = field(default_factory=PretrainConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    selection: SelectionConfig = field(default_factory=SelectionConfig)
    checkpoint_every: int = 20
    """Checkpoint every this many collector batches."""
    threads: int = 1
    """torch intra-op threads of the learner (TD3 updates; pretraining and evaluation have
    their own: train.pretrain.threads, train.eval.threads). One: on 2 cores a second
    thread makes a lone update 1.5x faster on an idle machine but 7-26x slower while
    another process holds a core, and beside training's collector thread it is 1.1-1.2x
    slower (docs/results.md, `pegrl bench threads`)."""
    device: str = "auto"
    """Device of the learner: its networks, target networks, optimisers and the replay
    buffer's storage. auto | cpu | cuda (auto: cuda when torch.cuda.is_available()).
    Pretraining, collection and evaluation stay on the CPU with MuJoCo; the collector's
    and the tests' copies of the actor take the learner's weights across devices."""
    cuda_graph: bool = False
    """Capture the TD3 update in CUDA graphs (TensorDict's CudaGraphModule): fewer kernel
    launches per update on a GPU. Needs the learner on cuda."""
    compile: bool = False
    """torch.compile the TD3 update's critic and actor losses, forward and backward
    (TorchInductor; some 30 s of compilation at the first updates). Not bit-identical to the eager
    update (fused kernels round differently, the smoothing noise comes from Inductor's
    generator), so off by default; measured in docs/results.md, "Learner speed". Not
    with train.cuda_graph."""


@dataclass
class RecipeConfig:
    """A complete pegrl recipe."""

    name: str = "pegrl"
    """Run name (runs/<name>/)."""
    phase: str = "insert"
    """search | insert."""
    seed: int = 0
    """Seed of every random draw of the run."""
    sim: SimConfig = field(default_factory=SimConfig)
    search: SearchConfig = field(default_factory=SearchConfig)
    insert: InsertConfig = field(default_factory=InsertConfig)
    env: EnvConfig = field(default_factory=EnvConfig)
    train: TrainConfig = field(default_factory=TrainConfig)

    def __post_init__(self) -> None:
        # Geometry-tied defaults (None) follow sim.geometry.goal_depth.
        for key, value in _derived_values(self).items():
            section, _, name = key.rpartition(".")
            owner = _lookup(self, section)
            if getattr(owner, name) is None:
                setattr(owner, name, value)

    @property
    def derived_keys(self) -> tuple[str, ...]:
        """Dotted keys whose values are what the geometry derives (left to it, or set to
        the same number, as a run's saved config.yaml does): an override of the geometry
        re-derives them (`pegrl.config.with_overrides`)."""
        return tuple(
            key for key, value in _derived_values(self).items() if _lookup(self, key) == value
        )

    def phase_config(self, phase: str | None = None) -> SearchConfig | InsertConfig:
        """The SearchConfig or InsertConfig of `phase` (default: this recipe's phase)."""
        # the recipe's sections are named after the phases
        return getattr(self, check_phase(phase or self.phase))

    def control(self, phase: str | None = None) -> ControlConfig:
        """`sim.control` as `phase` acts with it: the phase's own `max_linear_speed` where
        set (default phase: this recipe's)."""
        speed = self.phase_config(phase).max_linear_speed
        if speed is None:
            return self.sim.control
        return replace(self.sim.control, max_linear_speed=speed)


PHASES = ("search", "insert")
"""The two phases of the assembly (docs/method.md, the spatial hierarchy); what each one
observes, commands and counts as success is `pegrl.sim.phases`."""


def _lookup(cfg: Any, dotted: str) -> Any:
    node = cfg
    for part in dotted.split("."):
        node = getattr(node, part)
    return node


RIM_ENTRY_DEPTH = 0.002
"""Depth below the bore's top edge down to which the `rim` guide law enters slowly, m (the
default of `insert.guide.rim.entry_z`)."""


def _derived_values(cfg: RecipeConfig) -> dict[str, Any]:
    """The geometry-tied defaults: the task frame's origin is the insertion goal, so the top
    face of the hole plate (the chamfer top, where insertion starts and search hands over)
    sits at z = goal_depth, which is also the insert stroke; the `rim` guide law's heights
    follow the bore's top edge (goal_depth - chamfer_depth)."""
    g = cfg.sim.geometry
    top = g.goal_depth
    bore_top = top - g.chamfer_depth  # where the straight bore starts
    return {
        "search.success_z": top,
        "search.reward.depth_max": top,
        "insert.start_z": top,
        "insert.reward.depth_max": top,
        "insert.observation_scale": [1.0 / top, 0.02, 0.02, 0.02, 0.5, 0.5],
        "insert.guide.rim.rim_z": bore_top - g.edge_fillet,
        "insert.guide.rim.entry_z": bore_top - RIM_ENTRY_DEPTH,
        "insert.guide.low_friction_rim.rim_z": bore_top - g.edge_fillet,
        "insert.guide.low_friction_rim.entry_z": bore_top - RIM_ENTRY_DEPTH,
    }


def check_phase(phase: str) -> str:
    if phase not in PHASES:
        raise PegrlError(f"unknown phase {phase!r}: expected one of {', '.join(PHASES)}")
    return phase


def deg(x: float) -> float:
    """Degrees to radians (config fields ending in `_deg`)."""
    return math.radians(x)
