"""Cross-sections of the part family (docs/parts.md): a peg and its hole as convex polygons.

A cross-section is a list of faces, face i with its outward normal at angle
theta_i = 2 pi i / n about the hole's axis (face 0 faces +x) and its distance from the
axis (its apothem). The hole block is built face by face from these (`pegrl.sim.entities`:
one bore box, one chamfer box, one top-ring box and one edge capsule per face), so every
shape has the same clearance at each face and the same chamfer profile:

- round: n = `bore_segments` equal faces at the bore radius (the free region is the
  inscribed polygon; the peg is a true cylinder);
- square and hexagon: 4 and 6 equal faces at half the size across flats;
- rectangle: 4 faces, the long side's half size on faces 0 and 2 (+-x), the short side's
  (`aspect` times the hole's long side, less the same clearance for the peg) on 1 and 3.

A box or capsule along face i must reach the corners it shares with faces i - 1 and
i + 1 at its own offset; `reach` gives that half length. For equal faces it is
`offset * tan(pi / n)`, the expression the round hole was built with before the family
existed, so the round part's model is unchanged bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pegrl.config import GeometryConfig


@dataclass(frozen=True)
class CrossSection:
    """A convex cross-section: face i's normal at `theta(i)`, its offset `offsets[i]`."""

    offsets: tuple[float, ...]

    @property
    def n(self) -> int:
        return len(self.offsets)

    def theta(self, i: int) -> float:
        """Face i's outward normal angle about the axis, rad (face 0 faces +x)."""
        return 2 * math.pi * i / self.n

    def shifted(self, by: float) -> tuple[float, ...]:
        """Every face's offset plus `by` (the section grown outward by `by`)."""
        return tuple(d + by for d in self.offsets)


def reach(offsets: tuple[float, ...], i: int) -> float:
    """Half length along face i of a box or capsule at `offsets[i]` that reaches the
    corners with its neighbours at their `offsets` (the larger of the two: overlaps are
    material either way, a gap would be a hole in the wall)."""
    n = len(offsets)
    neighbour = max(offsets[i - 1], offsets[(i + 1) % n])
    return neighbour * math.tan(math.pi / n)


def _faces(geometry: GeometryConfig, long_half: float, short_half: float) -> tuple[float, ...]:
    if geometry.shape == "rectangle":
        return (long_half, short_half, long_half, short_half)
    return (long_half,) * geometry.faces  # equal faces (round: bore_segments of them)


def hole_section(geometry: GeometryConfig) -> CrossSection:
    """The straight bore's faces: half of `hole_diameter` (and, for a rectangle, half of
    `aspect * hole_diameter` on the short faces)."""
    g = geometry
    return CrossSection(_faces(g, g.hole_diameter / 2, g.aspect * g.hole_diameter / 2))


def peg_section(geometry: GeometryConfig) -> CrossSection:
    """The peg's faces: the hole's less the radial clearance on every face (for round,
    the cylinder's radius on each of the bore's faces)."""
    g = geometry
    c = g.radial_clearance
    return CrossSection(_faces(g, g.peg_diameter / 2, g.aspect * g.hole_diameter / 2 - c))


def chamfer_section(geometry: GeometryConfig) -> CrossSection:
    """The chamfer's faces at the top face: the bore's plus the chamfer's width (round:
    half of `chamfer_top_diameter` itself)."""
    g = geometry
    if g.shape == "round":
        return CrossSection((g.chamfer_top_diameter / 2,) * g.bore_segments)
    width = 0.5 * (g.chamfer_top_diameter - g.hole_diameter)
    return CrossSection(hole_section(g).shifted(width))
