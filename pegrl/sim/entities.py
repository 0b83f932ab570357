"""dm_control composer entities of the scene: the UR5 arm, the peg and the hole block.

Each entity builds its MJCF in `_build` from the recipe (method §1) and exposes the handles
the task needs. Geometry is in SI units; the hole is built from convex boxes because MuJoCo
collides convex shapes only (method §1: bore ring, tilted chamfer ring, top ring, bottom).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from dm_control import composer, mjcf
from mujoco import mju_mat2Quat

from pegrl.config import ArmConfig, ContactConfig, GeometryConfig, HolderConfig
from pegrl.core.resources import asset_path
from pegrl.errors import PegrlError
from pegrl.sim.sections import chamfer_section, hole_section, peg_section, reach

# assets/ur5.xml of the source checkout or of the wheel (pegrl.core.resources)
UR5_XML = asset_path("ur5.xml")
ASSETS = UR5_XML.parent

# Rough joint-space inertia seen by each servo in the working pose (kg m^2, armature
# included); used only to pick a critically damped kv = 2 sqrt(kp I) per joint.
_UR5_JOINT_INERTIA = (2.5, 2.5, 0.6, 0.12, 0.12, 0.1)

# Collision filtering: the peg collides with the hole and nothing else collides at all.
PEG_CONTYPE, PEG_CONAFFINITY = 1, 0
HOLE_CONTYPE, HOLE_CONAFFINITY = 0, 1


class UR5Arm(composer.Entity):
    """The UR5 of assets/ur5.xml with recipe servo gains."""

    def _build(self, arm: ArmConfig, xml_path: Path = UR5_XML) -> None:
        if not Path(xml_path).is_file():
            raise PegrlError(f"UR5 model not found: {xml_path}")
        self._mjcf_root = mjcf.from_path(str(xml_path))
        self._joints = self._mjcf_root.find_all("joint")
        self._actuators = self._mjcf_root.find_all("actuator")
        for actuator, inertia in zip(self._actuators, _UR5_JOINT_INERTIA, strict=True):
            actuator.kp = arm.servo_kp
            actuator.kv = 2.0 * arm.servo_damping_ratio * math.sqrt(arm.servo_kp * inertia)
        self._flange = self._mjcf_root.find("site", "flange")

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root

    @property
    def joints(self) -> list:
        return self._joints

    @property
    def actuators(self) -> list:
        return self._actuators

    @property
    def flange(self):
        """Attachment site of the tool (z out of the flange)."""
        return self._flange


def tip_inertia(mass: float, radius: float, length: float) -> float:
    """A solid cylinder's moment of inertia about a diameter of its tip face, kg m^2:
    m (3 r^2 + h^2) / 12 about its centre, plus m (h / 2)^2 (parallel axes)."""
    return mass * (3 * radius**2 + length**2) / 12 + mass * (length / 2) ** 2


def holder_damping(stiffness: float, inertia: float, ratio: float) -> float:
    """Damping of a holder axis: `ratio` times critical, 2 sqrt(k m), for stiffness k and
    the mass (slide) or inertia (hinge) it carries."""
    return 2 * ratio * math.sqrt(stiffness * inertia)


def contact_surface(
    contact: ContactConfig, contype: int, conaffinity: int, rgba: list[float]
) -> dict:
    """The geom attributes of a colliding surface, the peg's or the hole's: its collision
    filter and colour, and the recipe's contact model (`sim.contact`), the same on both."""
    return dict(
        contype=contype,
        conaffinity=conaffinity,
        condim=4,
        friction=[contact.friction, contact.torsional_friction, 0.0001],
        solref=contact.solref,
        solimp=contact.solimp,
        margin=contact.margin,
        rgba=rgba,
    )


def peg_shapes(geometry: GeometryConfig) -> list[dict]:
    """The peg's convex geoms for `geometry.shape` (type, size, quat), each framed at the
    peg's centre with z along its axis, whose union is the peg: a cylinder (round), a box
    (square, rectangle: the hole's faces less the clearance,
    `pegrl.sim.sections.peg_section`) or, for a hexagon, three boxes turned by 0, 60 and
    120 deg about the axis, each as wide as the hexagon across its flats and as long as a
    side (their corners are the hexagon's, so the union is the prism exactly). Boxes
    rather than a mesh: MuJoCo's box-box collision gives a flat face on a flat face up to
    8 contact points, where a convex mesh gets one (mujoco 4.0.1), and a peg resting on
    one point of a flat face rocks."""
    half = geometry.peg_length / 2
    section = peg_section(geometry)
    if geometry.shape == "round":
        return [dict(type="cylinder", size=[geometry.peg_diameter / 2, half])]
    if geometry.shape in ("square", "rectangle"):
        return [dict(type="box", size=[section.offsets[0], section.offsets[1], half])]
    apothem = section.offsets[0]
    side = apothem * math.tan(math.pi / 6)  # half a side
    return [
        dict(
            type="box",
            size=[apothem, side, half],
            quat=[math.cos(turn / 2), 0.0, 0.0, math.sin(turn / 2)],
        )
        for turn in (0.0, math.pi / 3, 2 * math.pi / 3)
    ]


class Peg(composer.Entity):
    """A peg (`sim.geometry.shape`, `peg_shapes`) in a holder on the flange, behind a
    6-axis force/torque sensor.

    Holder frame: origin at the flange face, z along the peg towards its tip. The F/T
    sensor site is the holder's attachment point (method §1). The peg hangs from the holder
    either welded or through the holder compliance (`HolderConfig`), whose centre is the
    tip. Two tool sites sit at the tip centre with z pointing back up the peg (aligned with
    the task frame at zero tilt and yaw): `tool` on the holder (what the controller moves)
    and `tcp` on the peg (the true tip, what the task observes).
    """

    def _build(self, geometry: GeometryConfig, contact: ContactConfig, holder: HolderConfig):
        self._mjcf_root = mjcf.RootElement(model="peg")
        length = geometry.peg_length
        radius, half = geometry.peg_diameter / 2, length / 2
        holder_body = self._mjcf_root.worldbody.add("body", name="holder")
        self._ft_site = holder_body.add("site", name="ft_site", size=[0.004], group=4)
        tip_frame = dict(pos=[0, 0, length], quat=[0, 1, 0, 0], size=[0.002])
        self._tool = holder_body.add("site", name="tool", group=4, **tip_frame)
        body = holder_body.add("body", name="peg")
        self._body = body
        mass = holder.peg_mass
        if holder.compliant:
            # Spring-dampers at the tip, damped at damping_ratio for the peg's mass and its
            # inertia about the tip.
            zeta = holder.damping_ratio
            lateral = dict(
                type="slide",
                stiffness=holder.lateral_stiffness,
                damping=holder_damping(holder.lateral_stiffness, mass, zeta),
            )
            angular = dict(
                type="hinge",
                pos=[0, 0, length],
                stiffness=holder.angular_stiffness,
                damping=holder_damping(
                    holder.angular_stiffness, tip_inertia(mass, radius, length), zeta
                ),
            )
            body.add("joint", name="holder_x", axis=[1, 0, 0], **lateral)
            body.add("joint", name="holder_y", axis=[0, 1, 0], **lateral)
            body.add("joint", name="holder_roll", axis=[1, 0, 0], **angular)
            body.add("joint", name="holder_pitch", axis=[0, 1, 0], **angular)
        shapes = peg_shapes(geometry)
        self._geoms = [
            body.add(
                "geom",
                name="peg" if i == 0 else f"peg_{i}",
                **shape,
                pos=[0, 0, half],
                # the peg's mass shared by its geoms (a hexagon's three overlap at its
                # centre: its inertia is a few % off a prism's; only the holder's damping
                # reads it, through tip_inertia)
                mass=mass / len(shapes),
                **contact_surface(contact, PEG_CONTYPE, PEG_CONAFFINITY, [0.85, 0.55, 0.2, 1]),
            )
            for i, shape in enumerate(shapes)
        ]
        self._geom = self._geoms[0]
        self._tcp = body.add("site", name="tcp", **tip_frame)
        self._force = self._mjcf_root.sensor.add("force", name="ft_force", site=self._ft_site)
        self._torque = self._mjcf_root.sensor.add("torque", name="ft_torque", site=self._ft_site)
        self._holder_joints = body.find_all("joint")

    @property
    def body(self):
        """The peg's own body (below the holder compliance)."""
        return self._body

    @property
    def tool(self):
        """The commanded tool point: the tip centre of an undeflected holder."""
        return self._tool

    @property
    def holder_joints(self) -> list:
        return self._holder_joints

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root

    @property
    def geom(self):
        """The peg's first geom (its only one but for a hexagon)."""
        return self._geom

    @property
    def geoms(self) -> list:
        """Every geom of the peg (`peg_shapes`)."""
        return self._geoms

    @property
    def tcp(self):
        """Tool centre point: the peg tip centre, z up the peg axis."""
        return self._tcp

    @property
    def ft_site(self):
        return self._ft_site

    @property
    def force_sensor(self):
        return self._force

    @property
    def torque_sensor(self):
        return self._torque


def hole_boxes(geometry: GeometryConfig) -> list[dict]:
    """Convex boxes whose union is a block with a chamfered blind hole (method §1).

    Coordinates are in the task frame: z up the hole axis, origin at the insertion goal
    (`goal_depth` below the top face). Returns dicts with name, size (half extents), pos,
    quat (w, x, y, z). The hole is built face by face of its cross-section
    (`pegrl.sim.sections`): each bore box has its inner face on the face's line, so the
    radial clearance at every face is exactly `hole_diameter / 2 - peg_diameter / 2`
    (round: the free region is the polygon inscribed in the bore's circle).
    """
    g = geometry
    bore = hole_section(g)
    chamfer = chamfer_section(g)
    n = bore.n
    top = g.goal_depth  # z of the top face
    bore_top = top - g.chamfer_depth  # where the straight bore starts
    bottom = top - g.hole_depth  # hole bottom
    r_out = max(g.plate_half_width, max(chamfer.offsets) + g.wall_thickness)
    boxes: list[dict] = []
    bore_outer = bore.shifted(g.wall_thickness)
    top_outer = (r_out,) * n

    def ring_box(name: str, i: int, r_in: float, outer: tuple[float, ...], z0: float, z1: float):
        theta = bore.theta(i)
        r_outer = outer[i]
        half_tan = reach(outer, i)  # covers the outer corners: no gaps
        rc = 0.5 * (r_in + r_outer)
        boxes.append(
            dict(
                name=f"{name}_{i}",
                size=[0.5 * (r_outer - r_in), half_tan, 0.5 * (z1 - z0)],
                pos=[rc * math.cos(theta), rc * math.sin(theta), 0.5 * (z0 + z1)],
                quat=[math.cos(theta / 2), 0, 0, math.sin(theta / 2)],
            )
        )

    rho = g.edge_fillet
    thickness = g.wall_thickness / 2  # normal thickness of a chamfer box
    for i in range(n):
        r_bore, r_chamfer = bore.offsets[i], chamfer.offsets[i]
        slope = math.atan2(g.chamfer_depth, r_chamfer - r_bore)  # from horizontal (~15 deg)
        # Edge fillet of radius rho tangent to the bore wall (r = r_bore) and to the chamfer
        # plane through (r_bore, bore_top): centre (r_bore + rho, z_fillet), touching the
        # wall at z_fillet and the chamfer at (r_low, z_low).
        z_fillet = bore_top - rho * (1 - math.sin(slope)) / math.cos(slope)
        r_low = r_bore + rho * (1 - math.sin(slope))
        z_low = z_fillet + rho * math.cos(slope)
        slant = math.hypot(r_chamfer - r_low, top - z_low)
        ring_box("bore", i, r_bore, bore_outer, bottom, z_fillet if rho else bore_top)
        ring_box("top", i, r_chamfer, top_outer, bore_top - g.wall_thickness, top)
        # Chamfer: a box whose upper face lies on the chamfer's plane along the face's
        # centre line, from (r_low, z_low) to (r_chamfer, top).
        theta = bore.theta(i)
        radial = np.array([math.cos(theta), math.sin(theta), 0.0])
        up = np.array([0.0, 0.0, 1.0])
        along = math.cos(slope) * radial + math.sin(slope) * up  # outward up the slope
        normal = -math.sin(slope) * radial + math.cos(slope) * up  # into the free space
        face_mid = 0.5 * (r_low + r_chamfer) * radial + 0.5 * (z_low + top) * up
        centre = face_mid - 0.5 * thickness * normal
        # Box axes: x along the slope, y tangential, z along the face normal.
        tangent = np.cross(normal, along)
        rot = np.column_stack([along, tangent, normal])
        quat = np.zeros(4)
        mju_mat2Quat(quat, rot.flatten())
        boxes.append(
            dict(
                name=f"chamfer_{i}",
                size=[0.5 * slant, reach(chamfer.offsets, i), 0.5 * thickness],
                pos=centre.tolist(),
                quat=quat.tolist(),
            )
        )
    boxes.append(
        dict(
            name="bottom",
            size=[r_out, r_out, 0.5 * g.bottom_thickness],
            pos=[0.0, 0.0, bottom - 0.5 * g.bottom_thickness],
            quat=[1.0, 0, 0, 0],
        )
    )
    return boxes


def edge_capsules(geometry: GeometryConfig) -> list[dict]:
    """Capsules (one per face of the bore) rounding the chamfer-to-bore edge
    (`edge_fillet`).

    Each lies along its face at r_bore + rho, so it is tangent to the bore wall and the
    chamfer; neighbours overlap at their caps. Returns dicts with name, size (radius,
    half length), pos, quat.
    """
    g = geometry
    rho = g.edge_fillet
    if rho <= 0:
        return []
    bore, chamfer = hole_section(g), chamfer_section(g)
    centres = bore.shifted(rho)
    capsules = []
    for i in range(bore.n):
        r_bore = bore.offsets[i]
        slope = math.atan2(g.chamfer_depth, chamfer.offsets[i] - r_bore)
        z_fillet = g.goal_depth - g.chamfer_depth - rho * (1 - math.sin(slope)) / math.cos(slope)
        rc = centres[i]
        theta = bore.theta(i)
        # Capsule axis (local z) along the tangent: rotate z onto (-sin, cos, 0).
        quat = np.zeros(4)
        tangent = np.array([-math.sin(theta), math.cos(theta), 0.0])
        radial = np.array([math.cos(theta), math.sin(theta), 0.0])
        rot = np.column_stack([radial, np.array([0.0, 0.0, -1.0]), tangent])
        mju_mat2Quat(quat, rot.flatten())
        capsules.append(
            dict(
                name=f"edge_{i}",
                size=[rho, reach(centres, i)],
                pos=[rc * math.cos(theta), rc * math.sin(theta), z_fillet],
                quat=quat.tolist(),
            )
        )
    return capsules


class HoleBlock(composer.Entity):
    """The block with the chamfered hole: `hole_boxes` and `edge_capsules`, task frame."""

    def _build(self, geometry: GeometryConfig, contact: ContactConfig) -> None:
        self._mjcf_root = mjcf.RootElement(model="hole")
        body = self._mjcf_root.worldbody.add("body", name="hole")
        surface = contact_surface(contact, HOLE_CONTYPE, HOLE_CONAFFINITY, [0.55, 0.6, 0.65, 1])
        self._geoms = [body.add("geom", type="box", **surface, **b) for b in hole_boxes(geometry)]
        self._geoms += [
            body.add("geom", type="capsule", **surface, **c) for c in edge_capsules(geometry)
        ]
        # The task frame itself: origin at the insertion goal, z up the hole axis.
        self._goal = body.add("site", name="goal", size=[0.001], rgba=[0, 1, 0, 1], group=4)

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root

    @property
    def geoms(self) -> list:
        return self._geoms

    @property
    def ring_geoms(self) -> list:
        """The geoms around the axis (bore, chamfer, top ring, edge fillet), each centred on
        its own radial line: every geom but the bottom plate."""
        return [g for g in self._geoms if g.name != "bottom"]

    @property
    def goal(self):
        return self._goal
