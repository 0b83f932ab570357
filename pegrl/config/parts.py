"""The part family (docs/parts.md): named pegs and holes as overrides of `sim.geometry`.

A part is a cross-section (`sim.geometry.shape`), its hole's size across the x flats, a
rectangle's aspect and the radial clearance. Every part keeps the shipped part's chamfer
profile (7.5 mm wide, `chamfer_depth` deep: 15 deg) and depths, so that what changes
from part to part is the cross-section alone. `pegrl parts` lists the family;
`--part NAME` on a command (or the overrides `Part.overrides` writes) plays one.

The family is in two sets: `training` parts (4 shapes x 2 sizes, 10-40 mm, clearances
0.015-0.04 mm) for a policy to learn on, and `held_out` parts that no training run may
use, to measure how a policy takes a part it was not trained on.
"""

from __future__ import annotations

from dataclasses import dataclass

from pegrl.errors import PegrlError

CHAMFER_WIDTH = 0.0075
"""Width of every part's chamfer at the top face, m (the shipped part's (40 - 25) / 2 mm)."""


@dataclass(frozen=True)
class Part:
    """One peg and its hole, SI units."""

    name: str
    shape: str
    """`sim.geometry.shape`."""
    size: float
    """The hole's size across its x flats (diameter, side, long side, across flats), m."""
    clearance: float
    """Radial clearance at every face, m."""
    aspect: float = 1.0
    """Rectangle: the hole's short side over its long side."""
    held_out: bool = False
    """True: for measuring only, never trained on."""

    @property
    def dimensions(self) -> str:
        """The hole's size in mm (`30 x 15` for a rectangle)."""
        size = f"{self.size * 1e3:g}"
        return f"{size} x {self.aspect * self.size * 1e3:g}" if self.shape == "rectangle" else size

    def override_values(self) -> dict[str, object]:
        """The `sim.geometry` values that build this part, by dotted key (peg and chamfer
        sizes rounded to the nanometre, so that round-25 is the shipped recipe's own
        numbers)."""
        return {
            "sim.geometry.shape": self.shape,
            "sim.geometry.aspect": self.aspect,
            "sim.geometry.peg_diameter": round(self.size - 2 * self.clearance, 9),
            "sim.geometry.hole_diameter": self.size,
            "sim.geometry.chamfer_top_diameter": round(self.size + 2 * CHAMFER_WIDTH, 9),
        }

    def overrides(self) -> list[str]:
        """`override_values` as `key=value` overrides."""
        return [f"{key}={value}" for key, value in self.override_values().items()]


PARTS: tuple[Part, ...] = (
    Part("round-25", "round", 0.025, 25e-6),  # the shipped part: 24.95 mm in 25.00 mm
    Part("round-15", "round", 0.015, 20e-6),
    Part("square-20", "square", 0.020, 20e-6),
    Part("square-35", "square", 0.035, 35e-6),
    Part("rectangle-24x12", "rectangle", 0.024, 25e-6, aspect=0.5),
    Part("rectangle-36x18", "rectangle", 0.036, 40e-6, aspect=0.5),
    Part("hexagon-14", "hexagon", 0.014, 15e-6),
    Part("hexagon-27", "hexagon", 0.027, 30e-6),
    Part("round-12", "round", 0.012, 15e-6, held_out=True),
    Part("square-32", "square", 0.032, 30e-6, held_out=True),
    Part("rectangle-30x15", "rectangle", 0.030, 25e-6, aspect=0.5, held_out=True),
    Part("hexagon-18", "hexagon", 0.018, 20e-6, held_out=True),
)
"""The family: the training parts, then the held-out ones."""


def get_part(name: str) -> Part:
    """The part called `name`; an unknown name is a one-line `PegrlError` listing them."""
    for part in PARTS:
        if part.name == name:
            return part
    names = ", ".join(p.name for p in PARTS)
    raise PegrlError(f"unknown part {name!r}; the parts are {names} (`pegrl parts`)")
