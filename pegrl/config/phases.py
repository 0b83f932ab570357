"""The recipe's `search` and `insert` sections (method §2, §4, §5): each phase's reward terms,
sensor noise, guide controller and start, step limit and success.
"""

from __future__ import annotations

from dataclasses import dataclass, field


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
    lateral_speed: float | None = None
    """The most lateral speed the chamfer correction -lateral_gain c may command, m/s
    (its direction kept); None: the tool's speed cap. A turned square's or rectangle's
    corner rests far from the tip centre (up to half its diagonal), and the full
    correction carries the peg past insert.limit_lateral in a few steps (docs/turning.md,
    "A turning push"). Must be > 0."""
    lateral_hold_tz: float | None = None
    """|Tz|, N m, above which the chamfer correction is held (0) while the peg turns (with
    insert.yaw_control): a turned square's or rectangle's corner puts the contact far from
    the tip centre whatever the peg's offset, and the correction read from it slides the
    peg sideways, up to a LATERAL abort (docs/rectangles.md, "Sliding while turning"); None:
    never held. Screened at 0.01 N m: 239 of 240 hard against the turning teacher's 237.
    Must be >= 0."""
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
    friction 0.3 loses episodes: docs/journal/, "Where the steps go"). Where the rim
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
    friction 0.3 (docs/journal/, "A force-limited entry"). Must be >= 0."""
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
    the peg slips free (docs/journal/, "A slow upper bore"). Must not lie above
    entry_z."""
    angular_gain: float = 10.0
    """wx, wy per unit Tx, Ty below rim_z, rad/s/(N m) (eq. 10's kx6, ky6 there; zero
    above rim_z, where the torque says where the rim rests, not how the peg is tilted).
    Must be >= 0."""
    turn_torque: float | None = None
    """With insert.yaw_control, the |Tz| (N m) above which the push down the chamfer is
    turn_descent instead of eq. 10's b2: a turned peg resting on the chamfer turns to its
    hole only while the push is light, for friction on the rim resists the turn in
    proportion to the push (docs/turning.md, "A turning push"). None: b2 throughout, as
    without yaw control (a round peg, or no Tz channel, never turns). Must be >= 0."""
    turn_descent: float = -0.003
    """The chamfer's constant descent while |Tz| > turn_torque, m/s (< 0: down): with
    kz5 = 0.001 m/s per N the push settles near 3 N instead of b2's 30 N (-0.003: the
    most completions of a turned part at friction 0.3 among -0.015 to -0.003)."""


@dataclass
class InsertGuideConfig:
    """Hole-insert guide gains, eq. 10 (same units as the search guide)."""

    law: str = "paper"
    """Which insert guide law acts (`pegrl.sim.guide.INSERT_GUIDE_LAWS`): `paper`, eq. 10
    with these gains; `rim`, eq. 10 with the torque-driven chamfer correction of
    `insert.guide.rim` (docs/journal/, "The best scripted controller"). Guided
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
    yaw_gain: float = 5.0
    """With insert.yaw_control, either law's yaw compliance: wz = yaw_gain x Tz,
    rad/s per N m (> 0 turns the peg the way its hole's faces push it). 5: on square-20
    started 5 deg off (screening seeds 700000-700009) 0.5 completes 7 of 10, 2 and 5 all
    10, 5 the faster (140 steps; docs/parts.md)."""
    low_friction_below: float | None = None
    """A privileged teacher: the episode's contact friction (the scene's `friction` entry,
    which no sensor measures) at or below which the `rim` law acts with
    `low_friction_rim` instead of `rim`; None: `rim` everywhere. Where the peg slides
    freely a bore entry at the tool-speed cap inserts as surely as the slow one, and at
    friction 0.2-0.3 it wedges (docs/journal/, "A privileged teacher"); a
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
    tilt_hold_gain: float = 0.0
    """rad/s per rad, <= 0: the tool's roll and pitch rate gains gain x the arm's own tilt
    (its joint encoders' tool frame, not the peg's true pose), on top of every
    controller's wx, wy: the search phase's inner orientation loop (eq. 4) in the insert
    phase, so a peg that starts tilted is levelled before the bore wedges it. 0: off, the
    paper's insert (eq. 9: the controller commands the rotation alone)."""
    lateral_travel: float | None = None
    """m, > 0: the arm keeps the tool within +-this of where the insert began, on each of
    x and y (a wall on its own set point, not the peg's true pose): whatever any
    controller commands, a step's sideways move ends on the wall at most. With
    start_lateral + lateral_travel <= limit_lateral the arm does not carry the peg past
    the LATERAL limit but by the servos' lag (up to 0.14 mm) and the holder's deflection
    (docs/rectangles.md, "A travel limit"). None: no wall, the paper's insert."""
    max_linear_speed: float | None = None
    """Tool speed for |action| = 1 on this phase's translational axes, m/s; None:
    sim.control.max_linear_speed. A phase's own value, because the two agents share one
    cell but not one action scale: a policy trained at one speed acts at another in the
    assembly otherwise (the scene comes from the insert policy's recipe). The speed cap sets
    the insert stroke's floor (28.5 mm at 50 mm/s: 114 steps of 5 ms; docs/journal/,
    "A faster tool in the bore"); eq. 10's gains are in m/s and do not change with it."""
    start_yaw_deg: float = 0.0
    """Start yaw of the peg about the hole's axis, uniform within +-this, deg: a
    non-round part's faces turned off its hole's (docs/parts.md). The search phase starts
    with it too and hands it over (the arm holds its yaw). 0: no draw, the peg starts
    with its faces on the hole's."""
    yaw_control: bool = False
    """The agent commands the yaw rate (a sixth action, wz, at sim.control.
    max_angular_speed) and observes the torque about the peg's axis (a seventh channel,
    Tz): what turns a non-round peg to its hole. False: the arm holds the yaw it starts
    with (sim.control.yaw_hold_gain), the round part's five actions and six channels."""
    observe_part: bool = False
    """The observation also names the part being played (a generalist told its part,
    docs/parts.md's family): seven channels appended after the sensor ones, constant over
    an episode and derived from sim.geometry (each family member's own part; a held-out
    part's under --part): a one-hot of the shape (shape_round, shape_square,
    shape_rectangle, shape_hexagon), the hole's size across its x flats / 40 mm (size),
    its short side / 40 mm (short_side: aspect x size; size but for a rectangle) and the
    nominal radial clearance / 0.05 mm (clearance; sim.randomize.clearance's draw is not
    told), already scaled (`pegrl.config.parts.part_channel_values`). No noise, tare,
    deadband or mirror acts on them, and the guide never reads them. False: the sensor
    channels alone, a policy that can take a part it was not told about."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    guide: InsertGuideConfig = field(default_factory=InsertGuideConfig)
    observation_scale: list[float] | None = None
    """Per-channel scale of [pz, Fx, Fy, Fz, Tx, Ty] (and Tz with yaw_control, then the
    part channels with observe_part) seen by the networks; None: [1 / goal_depth, 0.02,
    0.02, 0.02, 0.5, 0.5] (pz in strokes, F / 50 N, T / 2 N m; Tz's 0.5 after them; 1.0
    for each part channel, which arrives scaled)."""
