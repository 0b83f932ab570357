"""The typed recipe schema: `RecipeConfig`, one dataclass per recipe section, a docstring
per field.

A recipe YAML mirrors these dataclasses key for key; the sections live beside this module,
one per part of the method: `sim` (the scene, method §1), `phases` (search and insert:
rewards, guides, noise, method §2, §4, §5), `envs` (the TorchRL transforms, method §3) and
`learning` (TD3, replay, collection, guidance, pretraining, evaluation, method §6). Every
default is the paper's scene and method (docs/method.md); geometry is in SI units (metres,
radians unless a name ends in `_deg`). Values tied to the geometry default to `None` and are
derived from it by `RecipeConfig.__post_init__` (the insertion goal depth is written once,
in `GeometryConfig.goal_depth`), so overriding the geometry moves them along.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

from pegrl.config.envs import EnvConfig
from pegrl.config.learning import TrainConfig
from pegrl.config.parts import PART_CHANNELS
from pegrl.config.phases import InsertConfig, SearchConfig
from pegrl.config.sim import ControlConfig, SimConfig
from pegrl.errors import PegrlError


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
        "insert.observation_scale": [1.0 / top, 0.02, 0.02, 0.02, 0.5, 0.5]
        + ([0.5] if cfg.insert.yaw_control else [])
        + [1.0] * (len(PART_CHANNELS) if cfg.insert.observe_part else 0),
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
