"""The two phases of the assembly, each described once (docs/method.md, section 2).

A `Phase` says what one agent observes (channel names, in vector order), what it commands
(action names), how its episodes start, when they abort or succeed, which reward terms it
earns, how its guide acts, and over which states its networks are pretrained. The composer
tasks (`pegrl.sim.tasks`) hold one by composition, and the transforms, policies,
pretraining and benchmarks read their sizes and names from it, so that no other module
asks `phase == "search"`.

Every rule is a pure function of the recipe and a `PegState` (or of observation vectors,
for pretraining), in SI units.
"""

from __future__ import annotations

import abc
import dataclasses
import enum
import functools
import math

import numpy as np
from dm_env import specs

from pegrl.config import InsertConfig, RecipeConfig, SearchConfig, check_phase, deg
from pegrl.config.parts import PART_CHANNELS, part_channel_rows, part_channel_values
from pegrl.sim import guide, rewards
from pegrl.sim.controller import travel_wall


class AbortReason(enum.IntEnum):
    """Why an episode was aborted (reward -1, terminated); 0 = not aborted."""

    NONE = 0
    FORCE = 1
    LATERAL = 2
    HEIGHT = 3
    TILT = 4
    UNSTABLE = 5

    @property
    def description(self) -> str:
        return _ABORT_DESCRIPTIONS[self]


_ABORT_DESCRIPTIONS = {
    AbortReason.NONE: "not aborted",
    AbortReason.FORCE: "|Fz| above force_abort",
    AbortReason.LATERAL: "px or py out of the allowed region",
    AbortReason.HEIGHT: "pz out of the allowed region (search: too low or too high; "
    "insert: withdrawn)",
    AbortReason.TILT: "roll or pitch beyond the tilt limit (insert)",
    AbortReason.UNSTABLE: "the physics diverged",
}


@dataclasses.dataclass
class PegState:
    """The peg's true state in the task frame (SI units)."""

    position: np.ndarray
    """Tip centre p = (px, py, pz), m."""
    rotation: np.ndarray
    """3x3, the TCP frame in the task frame."""
    orientation: np.ndarray
    """(alpha, beta, gamma) = roll, pitch, yaw, rad."""
    force: np.ndarray
    """F the environment exerts on the peg, at the TCP, tool frame, N."""
    torque: np.ndarray
    """T likewise, N m."""
    tool_orientation: np.ndarray | None = None
    """(roll, pitch, yaw) of the commanded tool frame (the undeflected holder's tip), rad,
    what the arm's joint encoders give; None: `orientation` (no holder compliance)."""
    held_yaw: float = 0.0
    """The yaw the arm holds where the agent does not command it: the episode's start yaw
    (`Phase.sample_yaw`), rad; the arm knows it from its own joints."""
    tool_travel: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))
    """(x, y), m: how far the arm has been commanded to carry the tool sideways since the
    phase began, the sum of its commanded vx, vy times the step (its own set point, which
    the servos follow; `insert.lateral_travel`)."""

    @property
    def tool_tilt(self) -> np.ndarray:
        """(roll, pitch) of the tool frame, rad: the arm's own tilt, deployable."""
        own = self.orientation if self.tool_orientation is None else self.tool_orientation
        return own[:2]


FRICTION_KEY = "friction"
"""The scene entry (the episode's contact friction, a scene fact no sensor gives) that a
privileged teacher reads (`insert.guide.low_friction_below`)."""


class Phase(abc.ABC):
    """One phase's observation, action, start, abort, success, reward and guide."""

    name: str
    observation_names: tuple[str, ...]
    """The observation vector's channels, in order."""
    action_names: tuple[str, ...]
    """The normalised action's axes, in order; each in [-1, 1]."""
    reward_term_names: tuple[str, ...]
    """The named step-reward terms (`total` is their weighted sum)."""
    descent_axis: int = 2
    """Index of vz in the action (both phases): the axis the TD3+BC anchor may loosen."""

    @property
    def obs_dim(self) -> int:
        return len(self.observation_names)

    @property
    def action_dim(self) -> int:
        return len(self.action_names)

    def dm_action_spec(self) -> specs.BoundedArray:
        """The composer (dm_env) action spec: `action_dim` values in [-1, 1], named."""
        return specs.BoundedArray(
            (self.action_dim,), np.float64, -1.0, 1.0, name="\t".join(self.action_names)
        )

    @abc.abstractmethod
    def config(self, cfg: RecipeConfig) -> SearchConfig | InsertConfig:
        """The recipe section of this phase."""

    def guide_scene_keys(self, cfg: RecipeConfig) -> tuple[str, ...]:
        """The scene entries (beside the observation) the phase's guide reads under `cfg`:
        none, but for a privileged insert teacher. The collector's guide takes them as inputs
        and the replay keeps them, so that the learner re-evaluates the teacher on replayed
        steps (the TD3+BC anchor)."""
        return ()

    draws_start: bool = True
    """Whether `sample_start` takes the `sim.randomize` start magnitudes (tilt, lateral)."""

    def start_rule(self, cfg: RecipeConfig) -> dict[str, dict[str, float]]:
        """The phase's own start limits (`pegrl.sim.randomize.scene_of`): the tilt (deg)
        and lateral offset (m), each uniform within +-v per axis (`{"per_axis": v}`)."""
        pc = self.config(cfg)
        return {
            "start_tilt_deg": {"per_axis": pc.start_tilt_deg},
            "start_lateral": {"per_axis": pc.start_lateral},
        }

    # ---- the task's rules, on the true state ------------------------------------------

    @abc.abstractmethod
    def observe(self, state: PegState) -> np.ndarray:
        """The observation vector (SI units, `observation_names` order)."""

    @abc.abstractmethod
    def sample_start(
        self,
        cfg: RecipeConfig,
        random_state: np.random.RandomState,
        tilt: float | None = None,
        lateral: float | None = None,
    ) -> tuple[np.ndarray, float, float]:
        """Start tip position (task frame, m) and roll, pitch (rad).

        `tilt` (rad) and `lateral` (m) are an episode's randomised start magnitudes
        (`sim.randomize.start_tilt_deg`, `start_lateral`), each replacing the phase's own
        rule for that quantity where the phase has one; None keeps the phase's rule."""

    @abc.abstractmethod
    def tool_twist(self, cfg: RecipeConfig, state: PegState, action: np.ndarray) -> np.ndarray:
        """World-frame TCP twist [vx, vy, vz, wx, wy, wz] commanded by a normalised action."""

    def inner_loops(self, cfg: RecipeConfig) -> list[str]:
        """What the arm adds to this phase's commanded twist (`tool_twist`), in words, for
        a deployment to run as the policy was trained with it (controller.yaml)."""
        gain = cfg.sim.control.yaw_hold_gain
        return [
            f"wz = {gain:g} x (yaw - its start) (rad/s per rad): the yaw held where the "
            "episode started (0 unless insert.start_yaw_deg)"
        ]

    def sample_yaw(self, cfg: RecipeConfig, random_state: np.random.RandomState) -> float:
        """The start yaw about the hole's axis, rad, uniform within +-insert.start_yaw_deg,
        drawn after `sample_start` (0 and no draw when that is 0, so that the other draws
        do not move). Both phases draw it: the arm holds it through the search, which
        hands the peg over with the yaw it started with."""
        limit = deg(cfg.insert.start_yaw_deg)
        return float(random_state.uniform(-limit, limit)) if limit > 0 else 0.0

    @abc.abstractmethod
    def reward_terms(self, cfg: RecipeConfig, state: PegState) -> dict[str, np.ndarray]:
        """The step's reward terms by name, `total` included."""

    @abc.abstractmethod
    def check_abort(self, cfg: RecipeConfig, state: PegState) -> AbortReason:
        """The first limit `state` breaks, or `AbortReason.NONE`."""

    @abc.abstractmethod
    def check_success(self, cfg: RecipeConfig, state: PegState) -> bool:
        """The phase's success test."""

    # ---- on observation vectors (the guide, pretraining) -------------------------------

    @abc.abstractmethod
    def guide_action(
        self, cfg: RecipeConfig, observation: np.ndarray, friction: np.ndarray | None = None
    ) -> np.ndarray:
        """The guide's normalised action on physical observations (..., obs_dim);
        `friction` (..., 1), the scene's contact friction, for a privileged insert teacher
        (`insert.guide.low_friction_below`; None: no scene)."""

    @abc.abstractmethod
    def state_ranges(self, cfg: RecipeConfig) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) of the uniform pretraining distribution over observations."""

    def part_rows(self, cfg: RecipeConfig) -> np.ndarray | None:
        """The part channels of every part `cfg` plays, (parts, channels), which pretraining
        draws whole rows of (the last columns of its states); None: no part channels."""
        return None

    @abc.abstractmethod
    def observation_reward(self, cfg: RecipeConfig, obs: np.ndarray) -> np.ndarray:
        """The step reward's `total` on observation vectors (n, obs_dim) -> (n,)."""

    @abc.abstractmethod
    def observation_done(self, cfg: RecipeConfig, obs: np.ndarray) -> np.ndarray:
        """The success test on observation vectors (n, obs_dim) -> (n,) bool."""

    def __repr__(self) -> str:
        return f"Phase({self.name!r})"


def _yaw_hold(cfg: RecipeConfig, state: PegState) -> float:
    # A round peg's yaw is irrelevant, and an agent without insert.yaw_control does not
    # command it: hold it where it started (0 but for a drawn start yaw) so that the arm
    # does not drift about the hole axis.
    return cfg.sim.control.yaw_hold_gain * float(state.orientation[2] - state.held_yaw)


def tilt_roll_pitch(tilt: float, azimuth: float) -> tuple[float, float]:
    """Roll and pitch (R = Ry(pitch) Rx(roll)) that tilt the peg axis by `tilt` (rad) from
    the hole axis towards `azimuth` (rad, from +x): the axis R e_z = (cos r sin p, -sin r,
    cos r cos p) equals (sin t cos a, sin t sin a, cos t), so cos r cos p = cos t."""
    s = math.sin(tilt)
    return -math.asin(s * math.sin(azimuth)), math.atan2(s * math.cos(azimuth), math.cos(tilt))


def _handover_point(cfg: RecipeConfig) -> np.ndarray:
    return np.array([0.0, 0.0, cfg.search.success_z])


class SearchPhase(Phase):
    """Hole search: bring the tip from above the block into the chamfer, centred within
    the insert phase's start region (the hand-over)."""

    name = "search"
    observation_names = ("px", "py", "pz", "Fx", "Fy", "Fz")
    action_names = ("vx", "vy", "vz")
    reward_term_names = ("force", "position", "total")

    def config(self, cfg: RecipeConfig) -> SearchConfig:
        return cfg.search

    def observe(self, state: PegState) -> np.ndarray:
        return np.concatenate([state.position, state.force])

    draws_start = False  # its own start rule always (sample_start, below)

    def start_rule(self, cfg):
        pc = cfg.search
        return {
            "start_tilt_deg": {"per_axis": pc.start_tilt_deg},
            "start_lateral": {"per_axis": pc.start_xy},
        }

    def sample_start(self, cfg, random_state, tilt=None, lateral=None):
        # The search start region (+-start_xy) is its own task and its tilt is held by the
        # inner loop: the insert start's randomised magnitudes do not apply here.
        pc = cfg.search
        xy = random_state.uniform(-pc.start_xy, pc.start_xy, size=2)
        z = random_state.uniform(pc.start_z[0], pc.start_z[1])
        tilt = random_state.uniform(-deg(pc.start_tilt_deg), deg(pc.start_tilt_deg), size=2)
        return np.array([xy[0], xy[1], z]), float(tilt[0]), float(tilt[1])

    def tool_twist(self, cfg, state, action):
        v = action * cfg.control(self.name).max_linear_speed
        # The inner orientation loop (eq. 4, the rotational part of eq. 5) holds the tilt.
        w_xy = guide.search_orientation_hold(state.orientation, state.torque, cfg.search.guide)
        return np.concatenate([v, w_xy, [_yaw_hold(cfg, state)]])

    def inner_loops(self, cfg):
        g = cfg.search.guide
        return [
            *super().inner_loops(cfg),
            f"[wx, wy] = [{g.kx3:g} roll + {g.kx4:g} Tx, {g.ky3:g} pitch + {g.ky4:g} Ty] "
            "(rad/s; eq. 5's rotational part, on the TCP's tilt and torque)",
        ]

    def reward_terms(self, cfg, state):
        return rewards.search_reward_terms(
            state.force, state.position, _handover_point(cfg), cfg.search.reward
        )

    def check_abort(self, cfg, state):
        pc, p = cfg.search, state.position
        if abs(state.force[2]) > pc.force_abort:
            return AbortReason.FORCE
        if abs(p[0]) >= pc.limit_xy or abs(p[1]) >= pc.limit_xy:
            return AbortReason.LATERAL
        if not pc.limit_z[0] < p[2] < pc.limit_z[1]:
            return AbortReason.HEIGHT
        return AbortReason.NONE

    def check_success(self, cfg, state):
        pc = cfg.search
        return bool(rewards.handover_reached(state.position, pc.success_z, pc.handover_lateral))

    def guide_action(self, cfg, observation, friction=None):
        return guide.search_guide_action(observation, cfg.search.guide, cfg.control(self.name))

    def state_ranges(self, cfg):
        # px, py in +-limit_xy and pz in limit_z (the allowed region); each force in
        # +-force_abort, the largest |Fz| that does not abort (Fx, Fy use the same bound).
        pc = cfg.search
        f = pc.force_abort
        low = [-pc.limit_xy, -pc.limit_xy, pc.limit_z[0], -f, -f, -f]
        high = [pc.limit_xy, pc.limit_xy, pc.limit_z[1], f, f, f]
        return np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)

    def observation_reward(self, cfg, obs):
        s = np.asarray(obs, dtype=np.float64)
        terms = rewards.search_reward_terms(
            s[:, 3:6], s[:, 0:3], _handover_point(cfg), cfg.search.reward
        )
        return np.asarray(terms["total"], dtype=np.float64)

    def observation_done(self, cfg, obs):
        pc = cfg.search
        s = np.asarray(obs, dtype=np.float64)
        return rewards.handover_reached(s[:, 0:3], pc.success_z, pc.handover_lateral)


class InsertPhase(Phase):
    """Hole insert: push the peg from the chamfer to the goal depth (pz <= 0).

    `yaw` (`insert.yaw_control`, `get_phase(name, cfg)`): the agent also commands the
    yaw rate (action wz) and observes the torque about the axis (channel Tz), for a
    non-round part that starts turned off its hole (docs/parts.md). `part`
    (`insert.observe_part`): the part channels' values (`PART_CHANNELS`), appended after
    the sensor channels of every observation; None: not told its part."""

    name = "insert"
    reward_term_names = ("force", "torque", "depth", "total")

    def __init__(self, yaw: bool = False, part: tuple[float, ...] | None = None) -> None:
        self.yaw = yaw
        self.part = part
        self.sensor_names = ("pz", "Fx", "Fy", "Fz", "Tx", "Ty") + (("Tz",) if yaw else ())
        """The sensor channels, the observation's first columns (what the guide reads)."""
        self.observation_names = self.sensor_names + (PART_CHANNELS if part is not None else ())
        self.action_names = ("vx", "vy", "vz", "wx", "wy") + (("wz",) if yaw else ())
        self._part = np.asarray(part if part is not None else (), dtype=np.float64)

    def config(self, cfg: RecipeConfig) -> InsertConfig:
        return cfg.insert

    def guide_scene_keys(self, cfg: RecipeConfig) -> tuple[str, ...]:
        return (FRICTION_KEY,) if cfg.insert.guide.privileged else ()

    def observe(self, state: PegState) -> np.ndarray:
        torque = state.torque if self.yaw else state.torque[:2]
        return np.concatenate([state.position[2:3], state.force, torque, self._part])

    def sample_start(self, cfg, random_state, tilt=None, lateral=None):
        pc = cfg.insert
        if lateral is None:
            xy = random_state.uniform(-pc.start_lateral, pc.start_lateral, size=2)
        else:
            azimuth = random_state.uniform(0.0, 2 * math.pi)
            xy = lateral * np.array([math.cos(azimuth), math.sin(azimuth)])
        if tilt is None:
            limit = deg(pc.start_tilt_deg)
            roll, pitch = (float(a) for a in random_state.uniform(-limit, limit, size=2))
        else:
            roll, pitch = tilt_roll_pitch(tilt, random_state.uniform(0.0, 2 * math.pi))
        return np.array([xy[0], xy[1], pc.start_z]), roll, pitch

    def tool_twist(self, cfg, state, action):
        control = cfg.control(self.name)
        v = action[:3] * control.max_linear_speed
        # the travel wall (insert.lateral_travel; docs/rectangles.md, "A travel limit")
        if (travel := cfg.insert.lateral_travel) is not None:
            v[:2] = travel_wall(v[:2], state.tool_travel, travel, cfg.insert.control_period)
        # The tilt hold (insert.tilt_hold_gain, beyond the paper): the search phase's inner
        # orientation loop (eq. 4) on the arm's own tilt, added to whatever the controller
        # commands, so that a peg that starts tilted is levelled before the bore wedges it.
        w_xy = action[3:5] * control.max_angular_speed + cfg.insert.tilt_hold_gain * state.tool_tilt
        wz = action[5] * control.max_angular_speed if self.yaw else _yaw_hold(cfg, state)
        return np.concatenate([v, w_xy, [wz]])

    def inner_loops(self, cfg):
        loops = [] if self.yaw else super().inner_loops(cfg)
        if gain := cfg.insert.tilt_hold_gain:
            loops.append(
                f"[wx, wy] += {gain:g} x [roll, pitch] of the tool frame from the arm's "
                "joints (rad/s per rad; insert.tilt_hold_gain)"
            )
        if (travel := cfg.insert.lateral_travel) is not None:
            loops.append(
                f"[vx, vy] clipped so that the tool's set point stays within +-{travel:g} m "
                "of where the insert began, on each axis (insert.lateral_travel)"
            )
        return loops

    def reward_terms(self, cfg, state):
        return rewards.insert_reward_terms(
            state.force, state.torque, state.position[2], cfg.insert.reward
        )

    def check_abort(self, cfg, state):
        pc, p = cfg.insert, state.position
        if abs(state.force[2]) > pc.force_abort:
            return AbortReason.FORCE
        if abs(p[0]) > pc.limit_lateral or abs(p[1]) > pc.limit_lateral:
            return AbortReason.LATERAL
        if p[2] > pc.limit_z:
            return AbortReason.HEIGHT
        tilt = deg(pc.limit_tilt_deg)
        if abs(state.orientation[0]) > tilt or abs(state.orientation[1]) > tilt:
            return AbortReason.TILT
        return AbortReason.NONE

    def check_success(self, cfg, state):
        return bool(state.position[2] <= cfg.insert.success_z)

    def guide_action(self, cfg, observation, friction=None):
        control, gains = cfg.control(self.name), cfg.insert.guide
        # the sensor columns only: the laws read Tz by the width (the rim law's turn)
        observation = observation[..., : len(self.sensor_names)]
        action = guide.insert_guide_action(observation, gains, control, friction)
        if not self.yaw:
            return action
        wz = guide.yaw_compliance(observation[..., 6:7], gains, control)
        return np.concatenate([action, wz], axis=-1)

    def state_ranges(self, cfg):
        # pz from a little past full insertion (so that some drawn states count as done)
        # up to limit_z; forces in +-force_max and torques in +-torque_max, the ranges over
        # which the reward limiters are not saturated.
        pc = cfg.insert
        f, t = pc.reward.force_max, pc.reward.torque_max
        z_low = pc.success_z - cfg.train.pretrain.insert_z_margin
        low = [z_low, -f, -f, -f, -t, -t] + [-t] * self.yaw
        high = [pc.limit_z, f, f, f, t, t] + [t] * self.yaw
        rows = self.part_rows(cfg)
        if rows is not None:  # the parts played: what a part channel can read
            low, high = low + list(rows.min(0)), high + list(rows.max(0))
        return np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)

    def part_rows(self, cfg):
        if self.part is None:
            return None
        return np.asarray(part_channel_rows(cfg), dtype=np.float64)

    def observation_reward(self, cfg, obs):
        # Without yaw the insert agent observes Tx, Ty only: |T| is taken over those two
        # (Tz = 0); with it over all three.
        s = np.asarray(obs, dtype=np.float64)
        if self.yaw:
            torque = s[:, 4:7]
        else:
            torque = np.concatenate([s[:, 4:6], np.zeros((len(s), 1))], axis=1)
        terms = rewards.insert_reward_terms(s[:, 1:4], torque, s[:, 0], cfg.insert.reward)
        return np.asarray(terms["total"], dtype=np.float64)

    def observation_done(self, cfg, obs):
        return np.asarray(obs, dtype=np.float64)[:, 0] <= cfg.insert.success_z


SEARCH = SearchPhase()
INSERT = InsertPhase()
INSERT_YAW = InsertPhase(yaw=True)
"""The insert phase of a recipe with `insert.yaw_control` (wz commanded, Tz observed)."""
PHASE_SPECS: dict[str, Phase] = {SEARCH.name: SEARCH, INSERT.name: INSERT}
"""The phase descriptions by name, in assembly order (the insert one without yaw)."""


@functools.cache
def _told_insert(yaw: bool, part: tuple[float, ...]) -> InsertPhase:
    return InsertPhase(yaw, part)


def get_phase(name: str, cfg: RecipeConfig | None = None) -> Phase:
    """The `Phase` called `name` as the recipe `cfg` plays it (the insert phase with yaw
    under `insert.yaw_control`, told `sim.geometry`'s part under `insert.observe_part`;
    None: neither); a one-line `PegrlError` for an unknown name."""
    spec = PHASE_SPECS[check_phase(name)]
    if spec is not INSERT or cfg is None:
        return spec
    if cfg.insert.observe_part:
        return _told_insert(bool(cfg.insert.yaw_control), part_channel_values(cfg.sim.geometry))
    return INSERT_YAW if cfg.insert.yaw_control else spec
