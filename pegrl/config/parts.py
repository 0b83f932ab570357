"""The part family (docs/parts.md): named pegs and holes as overrides of `sim.geometry`.

A part is a cross-section (`sim.geometry.shape`), its hole's size across the x flats, a
rectangle's aspect and the radial clearance. Every part keeps the shipped part's chamfer
profile (7.5 mm wide, `chamfer_depth` deep: 15 deg) and depths, so that what changes
from part to part is the cross-section alone. `pegrl parts` lists the family;
`--part NAME` on a command (or the overrides `Part.overrides` writes) plays one.

`check_geometry` is the recipe check of a part's geometry (`pegrl.config.validation`
calls it at load). `part_channel_values` is what an insert agent told its part
(`insert.observe_part`) reads of it.

The family is in two sets: `training` parts (4 shapes x 2 sizes, 10-40 mm, clearances
0.015-0.04 mm) for a policy to learn on, and `held_out` parts that no training run may
use, to measure how a policy takes a part it was not trained on.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from pegrl.config.checks import one_of, positive
from pegrl.config.sim import SHAPES, GeometryConfig
from pegrl.errors import PegrlError

if TYPE_CHECKING:
    from pegrl.config.schema import RecipeConfig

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
            "sim.parts": None,  # this part alone, also on a recipe that names a family
        }

    def overrides(self) -> list[str]:
        """`override_values` as `key=value` overrides."""
        return [
            f"{key}={'null' if value is None else value}"
            for key, value in self.override_values().items()
        ]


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


TRAINING_PARTS: tuple[str, ...] = tuple(p.name for p in PARTS if not p.held_out)
"""The training parts' names: what `sim.parts` names for a generalist (docs/parts.md)."""


def check_parts(names: list[str] | None) -> None:
    """`sim.parts`: null, or a list of distinct part names; a one-line `PegrlError`."""
    if names is None:
        return
    if not names:
        raise PegrlError("sim.parts is an empty list: name parts (`pegrl parts`) or null")
    for name in names:
        get_part(name)
    if len(set(names)) != len(names):
        raise PegrlError(f"sim.parts names a part twice: {list(names)}")


def part_of(cfg: RecipeConfig) -> Part | None:
    """The catalogue part whose geometry `cfg.sim.geometry` is (every value its overrides
    set), or None."""
    g = cfg.sim.geometry
    for part in PARTS:
        values = part.override_values().items()
        if all(
            getattr(g, k.rsplit(".", 1)[1]) == v for k, v in values if k.startswith("sim.geometry.")
        ):
            return part
    return None


def refuse_held_out(cfg: RecipeConfig) -> None:
    """A one-line `PegrlError` when `cfg` would train on a held-out part (by `sim.parts`,
    or by a geometry that is a held-out part's): those measure what training never saw."""
    if cfg.sim.parts:
        parts = [get_part(name) for name in cfg.sim.parts]
    else:
        parts = [p for p in (part_of(cfg),) if p is not None]
    held = [p.name for p in parts if p.held_out]
    if held:
        raise PegrlError(
            f"{', '.join(held)}: held-out part(s), for measuring only (`pegrl parts`); "
            f"train on the training parts ({', '.join(TRAINING_PARTS)})"
        )


def check_geometry(cfg: RecipeConfig) -> None:
    """The part's geometry (`sim.geometry`) and what depends on it: a one-line
    `PegrlError` naming the first impossible value."""
    g = cfg.sim.geometry
    one_of("sim.geometry.shape", g.shape, SHAPES)
    if not 0 < g.aspect <= 1:
        raise PegrlError(f"sim.geometry.aspect must be in (0, 1], got {g.aspect}")
    if g.aspect != 1 and g.shape != "rectangle":
        raise PegrlError(
            f"sim.geometry.aspect ({g.aspect}) is for shape: rectangle, got shape: {g.shape}"
        )
    positive(
        {
            "sim.geometry.peg_diameter": g.peg_diameter,
            "sim.geometry.peg_length": g.peg_length,
            "sim.geometry.hole_diameter": g.hole_diameter,
            "sim.geometry.hole_depth": g.hole_depth,
            "sim.geometry.chamfer_depth": g.chamfer_depth,
            "sim.geometry.goal_depth": g.goal_depth,
            "sim.geometry.wall_thickness": g.wall_thickness,
            "sim.geometry.bottom_thickness": g.bottom_thickness,
        }
    )
    if g.peg_diameter >= g.hole_diameter:
        raise PegrlError(
            f"sim.geometry.peg_diameter ({g.peg_diameter}) must be smaller than "
            f"sim.geometry.hole_diameter ({g.hole_diameter}): clearance "
            f"{g.radial_clearance * 1e3:.4f} mm is not positive"
        )
    if g.chamfer_top_diameter <= g.hole_diameter:
        raise PegrlError(
            f"sim.geometry.chamfer_top_diameter ({g.chamfer_top_diameter}) must exceed "
            f"sim.geometry.hole_diameter ({g.hole_diameter})"
        )
    if not g.chamfer_depth < g.goal_depth < g.hole_depth:
        raise PegrlError(
            "sim.geometry: need chamfer_depth < goal_depth < hole_depth, got "
            f"{g.chamfer_depth} / {g.goal_depth} / {g.hole_depth}"
        )
    if g.peg_length <= g.goal_depth:
        raise PegrlError(
            f"sim.geometry.peg_length ({g.peg_length}) cannot reach goal_depth ({g.goal_depth})"
        )
    short_peg = g.aspect * g.hole_diameter - 2 * g.radial_clearance
    if g.shape == "rectangle" and short_peg <= 0:
        raise PegrlError(
            f"sim.geometry.aspect ({g.aspect}): the peg's short side "
            f"({short_peg * 1e3:.4f} mm) is not positive"
        )
    if g.bore_segments < 8:
        raise PegrlError(f"sim.geometry.bore_segments must be >= 8, got {g.bore_segments}")
    chamfer_width = 0.5 * (g.chamfer_top_diameter - g.peg_diameter)
    if not 0 < cfg.search.handover_lateral <= chamfer_width:
        raise PegrlError(
            f"search.handover_lateral ({cfg.search.handover_lateral}) must be in "
            f"(0, {chamfer_width:.6g}]: the hand-over lies inside the chamfer"
        )


PART_CHANNELS: tuple[str, ...] = (
    *(f"shape_{shape}" for shape in SHAPES),
    "size",
    "short_side",
    "clearance",
)
"""The channels `insert.observe_part` appends to the insert observation, in order. None
starts with a vector prefix of the mirror rule (p, F, v, T, w; `pegrl.agents.symmetry`):
they are scalars, which no mirror changes."""
PART_SIZE_SCALE = 0.040
"""The size, m, that the size channels read as 1: the family's holes (12-36 mm) at 0.3-0.9."""
PART_CLEARANCE_SCALE = 50e-6
"""The radial clearance, m, that the clearance channel reads as 1: the family's 15-40 um
at 0.3-0.8."""


def part_channel_values(geometry: GeometryConfig) -> tuple[float, ...]:
    """`PART_CHANNELS` of the part `geometry` builds, already scaled to about [0, 1]: the
    shape's one-hot (`SHAPES` order), the hole's size across its x flats and its short side
    (aspect x size; the size itself but for a rectangle) over `PART_SIZE_SCALE`, and the
    nominal radial clearance over `PART_CLEARANCE_SCALE`. The hole's sizes, not the peg's:
    they name the part as `pegrl parts` does (the peg is the hole less the clearance)."""
    size = geometry.hole_diameter
    return (
        *(float(geometry.shape == shape) for shape in SHAPES),
        size / PART_SIZE_SCALE,
        geometry.aspect * size / PART_SIZE_SCALE,
        geometry.radial_clearance / PART_CLEARANCE_SCALE,
    )


def played_geometries(cfg: RecipeConfig) -> list[GeometryConfig]:
    """The geometry of every part `cfg` plays: each of `sim.parts`, as its family member is
    built (`pegrl.sim.family.part_recipe`), else `sim.geometry` alone."""
    if not cfg.sim.parts:
        return [cfg.sim.geometry]
    out = []
    for name in cfg.sim.parts:
        values = get_part(name).override_values().items()
        geometry = {k.rsplit(".", 1)[1]: v for k, v in values if k.startswith("sim.geometry.")}
        out.append(replace(cfg.sim.geometry, **geometry))
    return out


def part_channel_rows(cfg: RecipeConfig) -> list[tuple[float, ...]]:
    """`part_channel_values` of every part `cfg` plays (`played_geometries`), in order: what
    pretraining draws the part channels from."""
    return [part_channel_values(g) for g in played_geometries(cfg)]
