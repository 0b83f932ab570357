"""The recipe's `sim` section (method §1): the part's geometry, the hole's holder, contact,
physics, the arm, its Cartesian control and the per-episode scene randomisation; SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

SHAPES: tuple[str, ...] = ("round", "square", "rectangle", "hexagon")
"""The part cross-sections `sim.geometry.shape` takes."""
SHAPE_FACES: dict[str, int] = {"square": 4, "rectangle": 4, "hexagon": 6}
"""The faces of each polygonal cross-section (round: `sim.geometry.bore_segments`)."""


@dataclass
class GeometryConfig:
    """Peg and hole dimensions (method §1), in metres.

    The part's cross-section is `shape`; its size is measured across the flats that face
    +x and -x (the diameter of a round part), so the radial clearance, (hole_diameter -
    peg_diameter) / 2, is the gap at every face. `pegrl parts` lists a family of parts
    as overrides of these keys (docs/parts.md)."""

    shape: str = "round"
    """Cross-section of the peg and of its hole: round (a cylinder in a bore of
    bore_segments faces), square, rectangle (short side aspect x long side) or hexagon
    (sizes across flats, a flat facing +x). Every shape keeps the same clearance at each
    face and the same chamfer profile."""
    aspect: float = 1.0
    """Rectangle: the hole's short side (along y) over its long side (hole_diameter,
    along x), in (0, 1]; the peg's short side keeps the clearance of the long one. 1 for
    every other shape."""
    peg_diameter: float = 0.02495
    """Peg size across the x flats: the cylinder's diameter (round), the side (square),
    the long side (rectangle), across flats (hexagon)."""
    peg_length: float = 0.060
    """Peg length; 60 mm so that it can reach the 28.5 mm insertion depth (method §1)."""
    hole_diameter: float = 0.02500
    """Straight-bore size, measured as peg_diameter is; radial clearance = (hole - peg) /
    2."""
    hole_depth: float = 0.036
    """Total hole depth from the top face, chamfer included."""
    chamfer_depth: float = 0.002
    """Axial depth of the entry chamfer."""
    chamfer_top_diameter: float = 0.040
    """Chamfer size at the top face, measured as hole_diameter is (every face's chamfer
    is (chamfer_top_diameter - hole_diameter) / 2 wide)."""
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
    """Round: the number of boxes tangent to the bore (and tilted boxes in the chamfer
    ring). A polygonal part has one per face (4 or 6)."""
    plate_half_width: float = 0.045
    """Half width of the square hole block."""

    @property
    def radial_clearance(self) -> float:
        return 0.5 * (self.hole_diameter - self.peg_diameter)

    @property
    def faces(self) -> int:
        """The number of faces of the hole's cross-section (bore_segments for round)."""
        return SHAPE_FACES.get(self.shape) or self.bore_segments

    @property
    def yaw_period(self) -> float | None:
        """The smallest turn about the axis that maps the cross-section onto itself, rad
        (square pi/2, rectangle pi, hexagon pi/3); None for round (every yaw fits)."""
        if self.shape == "round":
            return None
        return math.pi if self.shape == "rectangle" else 2 * math.pi / self.faces

    def yaw_misalignment(self, yaw: float) -> float:
        """The peg's yaw off its nearest fit in the hole, rad, in [-period/2, period/2)
        (0 for round)."""
        period = self.yaw_period
        if period is None:
            return 0.0
        return (yaw + 0.5 * period) % period - 0.5 * period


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


RANDOMIZED_BY: dict[str, str] = {
    "sim.contact.friction": "friction",
    "sim.geometry.hole_diameter": "clearance",
    "sim.geometry.peg_diameter": "clearance",
    "sim.holder.compliant": "holder_stiffness_scale",
    "sim.holder.peg_mass": "peg_mass",
    "insert.start_tilt_deg": "start_tilt_deg",
    "insert.start_lateral": "start_lateral",
}
"""A scene value -> the `sim.randomize` field whose draw replaces it at every episode start.
An override of the value on a recipe that randomises it turns that draw off for the run
(`pegrl.config.with_overrides`): otherwise `sim.contact.friction=0.3` would be redrawn
every episode and change nothing. (Stiffness overrides are absent: the drawn scale
multiplies them, so they take effect.)"""


def nominal_overrides() -> list[str]:
    """`sim.randomize.<field>=null` for every field: the recipe's nominal scene, no draw
    (`--nominal` of the commands that play episodes)."""
    return [f"sim.randomize.{f.name}=null" for f in fields(RandomizeConfig)]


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
    parts: list[str] | None = None
    """A family of parts to play, by name (`pegrl parts`): every episode draws one of them
    uniformly, with the scene draws of `randomize` (each part at its own clearance, so the
    clearance draw is off). null: the one part `geometry` describes."""
