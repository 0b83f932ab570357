"""Per-episode domain randomisation of the scene (docs/method.md, "Beyond the paper").

`SceneRandomizer` draws the recipe's `sim.randomize` values from the task's random state
at every episode start and writes them into the compiled `physics.model` in place (no
recompile):

- `friction`: `geom_friction[:, 0]` of the peg's geoms and of every hole geom (MuJoCo takes the
  larger of a pair's two, so the contact gets exactly this);
- `clearance`: `geom_pos` of the hole's ring geoms (bore, edge fillet, chamfer, top
  ring), each moved along its own radial line by the difference to the nominal
  clearance: the bore radius is exactly peg radius + clearance and the profile keeps its
  shape (the chamfer's top diameter moves by twice that difference);
- `holder_stiffness_scale`: `jnt_stiffness` of the four holder joints, and their
  `dof_damping` at `sim.holder.damping_ratio` for the episode's peg mass;
- `peg_mass`: `body_mass` and `body_inertia` of the peg (and the holder damping);
- `start_tilt_deg`, `start_lateral`: the insert phase's start rule
  (`pegrl.sim.phases.InsertPhase.sample_start`);
- `force_bias`, `torque_bias`: `sensor_bias`, added to the observation's F/T channels.

MuJoCo derives constants from these values when it compiles: the bodies' collision
bounds (their bounding-volume hierarchy), the subtree masses, the solver's inverse
weights. (In a minimal model, a box of a static multi-geom body moved out of its compiled
bounds was not collided with, mujoco 4.0.1.) So after writing the model the randomiser
calls `mj_setConst`, which recomputes them as the compiler does (on the nominal model it
changes nothing) and leaves the state at `qpos0`: the task places the peg afterwards.

Only the ranged fields draw, in the order of `RANDOMIZED`; with nothing randomised (the
default) nothing is drawn and the model is not touched, so the nominal scene's episodes
are unchanged.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from pegrl.config import RandomizeConfig, RecipeConfig
from pegrl.sim.curriculum import SceneCurriculum
from pegrl.sim.entities import HoleBlock, Peg, holder_damping, tip_inertia
from pegrl.sim.phases import PHASE_SPECS

RANDOMIZED: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(RandomizeConfig))
"""The randomisable quantities, in drawing order (`sim.randomize` field names)."""
VECTORS = ("force_bias", "torque_bias")
"""The quantities recorded as 3-vectors (tool frame); the others are scalars."""
_MODEL_FIELDS = ("friction", "clearance", "holder_stiffness_scale", "peg_mass")


def randomized_names(randomize: RandomizeConfig) -> tuple[str, ...]:
    """The fields of `randomize` that are set (ranged or fixed), in `RANDOMIZED` order."""
    return tuple(name for name in RANDOMIZED if getattr(randomize, name) is not None)


def value_size(name: str) -> int:
    """How many numbers a randomised quantity records (3 for a bias vector, else 1)."""
    return 3 if name in VECTORS else 1


def _draw(bounds: list[float], random_state: np.random.RandomState) -> float:
    """`[v]` -> v (no draw); `[low, high]` -> uniform in it."""
    if len(bounds) == 1:
        return float(bounds[0])
    return float(random_state.uniform(bounds[0], bounds[1]))


def unit_vector(random_state: np.random.RandomState) -> np.ndarray:
    """A direction uniform on the sphere (a normalised 3-D Gaussian draw)."""
    while True:
        v = random_state.normal(size=3)
        norm = float(np.linalg.norm(v))
        if norm > 1e-12:
            return v / norm


class SceneRandomizer:
    """Draws an episode's `sim.randomize` values and writes them into the physics.

    Args:
        cfg: the recipe (its `sim.randomize`, `sim.holder`, `sim.geometry`).
        peg, hole: the scene's entities (their MJCF elements are bound after compiling).
    """

    def __init__(self, cfg: RecipeConfig, peg: Peg, hole: HoleBlock) -> None:
        self._randomize = cfg.sim.randomize
        self._holder = cfg.sim.holder
        self._geometry = cfg.sim.geometry
        self._peg, self._hole = peg, hole
        self.names = randomized_names(self._randomize)
        """The randomised quantities (set fields), in drawing order."""
        self._writes_model = any(n in self.names for n in _MODEL_FIELDS)
        self.curriculum: SceneCurriculum | None = None
        """Where the ranged fields draw from instead of uniformly (`PegTask.use_curriculum`)."""

    @property
    def active(self) -> bool:
        """True when anything is randomised."""
        return bool(self.names)

    def after_compile(self, physics) -> None:
        """Bind the model rows and remember the compiled (nominal) values."""
        model = physics.model
        peg_geoms = np.array(physics.bind(self._peg.geoms).element_id)
        hole_geoms = np.array(physics.bind(self._hole.geoms).element_id)
        self._friction_ids = np.concatenate([peg_geoms, hole_geoms])
        self._ring_ids = np.array(physics.bind(self._hole.ring_geoms).element_id)
        ring_pos = model.geom_pos[self._ring_ids].copy()
        radial = ring_pos.copy()
        radial[:, 2] = 0.0
        radial /= np.linalg.norm(radial, axis=1, keepdims=True)
        self._ring_pos, self._ring_radial = ring_pos, radial
        self._peg_body = int(physics.bind(self._peg.body).element_id)
        self._peg_inertia = model.body_inertia[self._peg_body].copy()
        joints = {j.name: physics.bind(j) for j in self._peg.holder_joints}
        self._lateral = [joints[n] for n in ("holder_x", "holder_y") if n in joints]
        self._angular = [joints[n] for n in ("holder_roll", "holder_pitch") if n in joints]

    def draw(self, random_state: np.random.RandomState) -> dict[str, float | np.ndarray]:
        """The episode's values by name, drawn in `RANDOMIZED` order (SI units; the tilt in
        degrees; a bias is its vector: the drawn magnitude times a uniform direction)."""
        values: dict[str, float | np.ndarray] = {}
        curriculum = self.curriculum
        for name in self.names:
            if curriculum is not None and name in curriculum.ranges:
                value = curriculum.draw(name, random_state)
            else:
                value = _draw(getattr(self._randomize, name), random_state)
            values[name] = value * unit_vector(random_state) if name in VECTORS else value
        return values

    def apply(self, physics, values: dict[str, float | np.ndarray]) -> None:
        """Write `values` (from `draw`) into `physics.model`; refresh what depends on it."""
        if not self._writes_model:
            return
        model = physics.model
        if "friction" in values:
            model.geom_friction[self._friction_ids, 0] = values["friction"]
        if "clearance" in values:
            widen = float(values["clearance"]) - self._geometry.radial_clearance
            model.geom_pos[self._ring_ids] = self._ring_pos + widen * self._ring_radial
        mass = float(values.get("peg_mass", self._holder.peg_mass))
        if "peg_mass" in values:
            model.body_mass[self._peg_body] = mass
            model.body_inertia[self._peg_body] = self._peg_inertia * (mass / self._holder.peg_mass)
        if self._lateral and ("peg_mass" in values or "holder_stiffness_scale" in values):
            self._set_holder(float(values.get("holder_stiffness_scale", 1.0)), mass)
        # What the compiler derives from these values: collision bounds, subtree masses,
        # the solver's inverse weights (it resets qpos to qpos0: the peg is placed after).
        mujoco.mj_setConst(model.ptr, physics.data.ptr)

    def _set_holder(self, scale: float, mass: float) -> None:
        h, g = self._holder, self._geometry
        zeta = h.damping_ratio
        inertia = tip_inertia(mass, g.peg_diameter / 2, g.peg_length)
        for joints, stiffness, carried in (
            (self._lateral, h.lateral_stiffness, mass),
            (self._angular, h.angular_stiffness, inertia),
        ):
            k = scale * stiffness
            for joint in joints:
                joint.stiffness = k
                joint.damping = holder_damping(k, carried, zeta)

    def sensor_bias(self, values: dict[str, float | np.ndarray]) -> np.ndarray | None:
        """The episode's [force, torque] sensor bias (6, tool frame), or None (no bias)."""
        if not any(name in values for name in VECTORS):
            return None
        zero = np.zeros(3)
        return np.concatenate([values.get(name, zero) for name in VECTORS])


def start_magnitudes(values: dict[str, float | np.ndarray]) -> dict[str, float]:
    """The start-rule arguments of `Phase.sample_start` from an episode's values: `tilt`
    (rad) and `lateral` (m), each only when randomised."""
    out: dict[str, float] = {}
    if "start_tilt_deg" in values:
        out["tilt"] = math.radians(float(values["start_tilt_deg"]))
    if "start_lateral" in values:
        out["lateral"] = float(values["start_lateral"])
    return out


def scene_of(cfg: RecipeConfig) -> dict[str, object]:
    """The scene an episode of `cfg` plays, quantity by quantity (`RANDOMIZED` order): the
    `sim.randomize` range where it draws (`[low, high]`, or `[v]` fixed at v), else the
    recipe's own value (friction, radial clearance in m, holder stiffness scale 1.0 or
    "rigid", peg mass in kg, zero biases, the start's per-axis limits, `Phase.start_rule`).
    A phase that keeps its own start rule (`Phase.draws_start` false: the search) plays
    its limits whatever the start magnitudes' ranges. What an evaluation records as the
    scene it ran."""
    randomize = cfg.sim.randomize
    holder = cfg.sim.holder
    phase = PHASE_SPECS[cfg.phase]
    start = phase.start_rule(cfg)
    own: dict[str, object] = {
        "friction": cfg.sim.contact.friction,
        "clearance": cfg.sim.geometry.radial_clearance,
        "holder_stiffness_scale": 1.0 if holder.compliant else "rigid",
        "peg_mass": holder.peg_mass,
        "force_bias": 0.0,
        "torque_bias": 0.0,
        **start,
    }
    kept = () if phase.draws_start else tuple(start)
    scene = {
        name: own[name]
        if getattr(randomize, name) is None or name in kept
        else list(getattr(randomize, name))
        for name in RANDOMIZED
    }
    if cfg.sim.parts:  # a family: each part plays its own clearance (pegrl.sim.family)
        scene.update(clearance="per part", parts=list(cfg.sim.parts))
    return scene
