"""The peg-in-hole composer task (docs/method.md, sections 1, 2 and 4).

Both phases share one scene and one step logic (`PegTask`); what differs (observation,
action, start distribution, allowed region, success test, reward terms) is the task's
`Phase` (`pegrl.sim.phases`), held by composition, so the hierarchical assembly
(`pegrl.sim.assembly`) switches phase by switching that one object. `physics` and
`random_state` are always passed in (composer style).
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
from dm_control import composer
from dm_control.composer.observation import observable

from pegrl.config import RecipeConfig
from pegrl.sim import rewards
from pegrl.sim.controller import CartesianVelocityController
from pegrl.sim.curriculum import SceneCurriculum
from pegrl.sim.entities import HoleBlock, Peg, UR5Arm
from pegrl.sim.environment import PegEnvironment
from pegrl.sim.family import PartFamilyEnvironment, make_family
from pegrl.sim.phases import PHASE_SPECS, AbortReason, PegState, Phase, get_phase
from pegrl.sim.randomize import SceneRandomizer, start_magnitudes, value_size

__all__ = ["AbortReason", "PegState", "PegTask", "make_composer_env", "make_task"]

# A comfortable tool-down UR5 posture above the hole (used as the IK seed).
_IK_SEED = np.array([0.0, -1.2, 1.8, -2.17, -1.5708, 0.0])


def rpy_from_matrix(rot: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return np.array(
        [
            math.atan2(rot[2, 1], rot[2, 2]),
            -math.asin(max(-1.0, min(1.0, rot[2, 0]))),
            math.atan2(rot[1, 0], rot[0, 0]),
        ]
    )


def matrix_from_rpy(roll: float, pitch: float, yaw: float = 0.0) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


class PegTask(composer.Task):
    """The scene, control and episode bookkeeping of a phase (`phase`: its name)."""

    def __init__(self, cfg: RecipeConfig, phase: str | None = None) -> None:
        self._cfg = cfg
        self.spec: Phase = get_phase(phase or cfg.phase, cfg)
        """The current phase's rules (`pegrl.sim.phases`)."""
        self._pc = self.spec.config(cfg)
        sim = cfg.sim
        self._geometry = sim.geometry

        self._arena = composer.Arena()
        self._arm = UR5Arm(sim.arm)
        self._peg = Peg(sim.geometry, sim.contact, sim.holder)
        self._hole = HoleBlock(sim.geometry, sim.contact)
        self._randomizer = SceneRandomizer(cfg, self._peg, self._hole)
        self.randomized: dict[str, float | np.ndarray] = {}
        """The current episode's randomised values by name (`pegrl.sim.randomize`; empty
        when nothing is randomised)."""
        self.randomized_vector = np.zeros(0)
        """The same values flat, in `randomized_names` order (what ComposerEnv packs)."""
        self._sensor_bias: np.ndarray | None = None
        self._friction = np.array([sim.contact.friction])
        """The episode's sliding friction of the peg-hole contact, (1,): the peg geom's
        compiled value, read back at every episode start (`initialize_episode`)."""
        self._arm.attach(self._peg, self._arm.flange)
        self._arena.attach(self._arm)
        hole_top = np.asarray(sim.arm.hole_position, dtype=float)
        # Task-frame origin: on the axis at the insertion goal (method §1).
        self._origin = hole_top - np.array([0.0, 0.0, sim.geometry.goal_depth])
        self._arena.attach(self._hole).pos = self._origin

        root = self._arena.mjcf_model
        opt = root.option
        opt.timestep = sim.physics.timestep
        opt.gravity = [0, 0, 0]  # method §1: the paper sets G = 0 (gravity compensation)
        opt.impratio = sim.physics.impratio
        opt.cone = sim.physics.cone
        opt.integrator = sim.physics.integrator
        opt.iterations = sim.physics.iterations
        opt.ccd_tolerance = sim.physics.ccd_tolerance
        opt.ccd_iterations = sim.physics.ccd_iterations
        opt.noslip_iterations = 0
        opt.flag.multiccd = "enable"
        root.visual.__getattr__("global").offwidth = 640
        root.visual.__getattr__("global").offheight = 480
        root.worldbody.add("light", pos=[0.5, 0.0, 1.5], dir=[0, 0, -1], diffuse=[0.7, 0.7, 0.7])
        root.worldbody.add(
            "camera",
            name="hole_closeup",
            # 12 cm from the bore's middle (14 mm above the goal), 20 deg above horizontal:
            # the whole 28.5 mm stroke is in view (pegrl render hides the near half of the
            # hole block, so the peg is seen inside the bore).
            pos=(self._origin + np.array([0.0, -0.1128, 0.0550])).tolist(),
            xyaxes=[1, 0, 0, 0, 0.342, 0.940],
        )

        self.set_timesteps(
            control_timestep=self._pc.control_period, physics_timestep=sim.physics.timestep
        )
        self._controller: CartesianVelocityController | None = None
        self.track_penetration = False
        """Record the deepest contact at every substep (costs time; `pegrl eval --penetration`
        sets it)."""
        self._state_cache: tuple[float, PegState] | None = None
        self._start_yaw = 0.0  # the yaw the episode started at (place_peg), rad
        self._set_travel = np.zeros(2)  # the tool's commanded (x, y) travel this phase, m
        self._reset_bookkeeping()

        self._task_observables = {
            "observation": observable.Generic(lambda p: self.spec.observe(self.sensed(p))),
            "position": observable.Generic(lambda p: self.state(p).position),
            "orientation": observable.Generic(lambda p: self.state(p).orientation),
            "force": observable.Generic(lambda p: self.state(p).force),
            "torque": observable.Generic(lambda p: self.state(p).torque),
            # privileged scene fact (no sensor gives it): for a teacher that reads it,
            # insert.guide.low_friction_below; never part of the agent's observation
            "friction": observable.Generic(lambda p: self._friction),
        }
        for obs in self._task_observables.values():
            obs.enabled = True

    # ---- composer plumbing --------------------------------------------------------------

    @property
    def phase(self) -> str:
        return self.spec.name

    @property
    def cfg(self) -> RecipeConfig:
        """The recipe the task was built from."""
        return self._cfg

    @property
    def action_dim(self) -> int:
        return self.spec.action_dim

    @property
    def action_names(self) -> tuple[str, ...]:
        return self.spec.action_names

    @property
    def observation_names(self) -> tuple[str, ...]:
        return self.spec.observation_names

    @property
    def reward_term_names(self) -> tuple[str, ...]:
        return self.spec.reward_term_names

    @property
    def randomized_names(self) -> tuple[str, ...]:
        """The recipe's randomised quantities (`sim.randomize` fields set), in order."""
        return self._randomizer.names

    @property
    def randomized_sizes(self) -> tuple[int, ...]:
        """How many numbers each of `randomized_names` records (3 for a bias vector)."""
        return tuple(value_size(n) for n in self._randomizer.names)

    def use_phase(self, phase: str) -> None:
        """Switch to `phase`'s rules and control period (the physics is not touched)."""
        self.spec = get_phase(phase, self._cfg)
        self._pc = self.spec.config(self._cfg)
        self.set_timesteps(
            control_timestep=self._pc.control_period,
            physics_timestep=self._cfg.sim.physics.timestep,
        )

    @property
    def root_entity(self) -> composer.Arena:
        return self._arena

    @property
    def task_observables(self) -> dict:
        return self._task_observables

    @property
    def arm(self) -> UR5Arm:
        return self._arm

    @property
    def peg(self) -> Peg:
        return self._peg

    @property
    def hole(self) -> HoleBlock:
        return self._hole

    @property
    def origin(self) -> np.ndarray:
        """World position of the task frame origin (the insertion goal)."""
        return self._origin

    def action_spec(self, physics):
        return self.spec.dm_action_spec()

    def after_compile(self, physics, random_state) -> None:
        bound = physics.bind(self._arm.joints)
        self._qpos_ids = np.array(bound.qposadr)
        self._dof_ids = np.array(bound.dofadr)
        self._tcp_id = int(physics.bind(self._peg.tcp).element_id)
        self._tool_id = int(physics.bind(self._peg.tool).element_id)
        holder = physics.bind(self._peg.holder_joints) if self._peg.holder_joints else None
        self._holder_qpos = np.array(holder.qposadr) if holder is not None else np.zeros(0, int)
        self._holder_dof = np.array(holder.dofadr) if holder is not None else np.zeros(0, int)
        self._ft_site_id = int(physics.bind(self._peg.ft_site).element_id)
        self._force_adr = int(physics.bind(self._peg.force_sensor).adr)
        self._torque_adr = int(physics.bind(self._peg.torque_sensor).adr)
        self._act_ids = np.array(physics.bind(self._arm.actuators).element_id)
        assert self._torque_adr == self._force_adr + 3  # sensors declared back to back
        self._ft_slice = slice(self._force_adr, self._force_adr + 6)
        self._raw_data = physics.data.ptr  # the raw MjData: cheapest access per substep
        self._raw_model = physics.model.ptr
        max_substeps = max(
            round(self._cfg.phase_config(p).control_period / self._cfg.sim.physics.timestep)
            for p in PHASE_SPECS
        )
        self._ft_buffer = np.zeros((max_substeps, 6))
        self._controller = CartesianVelocityController(
            physics,
            tcp_site_id=self._tool_id,
            dof_ids=self._dof_ids,
            actuator_ids=self._act_ids,
            joint_qpos_ids=self._qpos_ids,
            joint_range=np.array(bound.range),
            damping=self._cfg.sim.arm.dls_damping,
        )
        self._ik_seed = _IK_SEED.copy()
        self._randomizer.after_compile(physics)

    # ---- state -------------------------------------------------------------------------

    def state(self, physics) -> PegState:
        """The peg state at the current physics time (cached per time stamp)."""
        t = float(physics.data.time)
        if self._state_cache is not None and self._state_cache[0] == t:
            return self._state_cache[1]
        data = physics.data
        position = data.site_xpos[self._tcp_id] - self._origin
        rotation = data.site_xmat[self._tcp_id].reshape(3, 3).copy()
        if self._ft_count:
            wrench = self.wrench(physics, self._ft_sum / self._ft_count)
        else:
            wrench = self.wrench(physics)
        tool = data.site_xmat[self._tool_id].reshape(3, 3)
        state = PegState(
            position.copy(),
            rotation,
            rpy_from_matrix(rotation),
            wrench[:3],
            wrench[3:],
            rpy_from_matrix(tool),
            self._start_yaw,
            self._set_travel.copy(),
        )
        self._state_cache = (t, state)
        return state

    def sensed(self, physics) -> PegState:
        """The state as the F/T sensor reports it: the true state plus the episode's sensor
        bias on force and torque (`sim.randomize.force_bias`, `torque_bias`). The
        observation reads it; rewards, aborts and the raw `force`/`torque` stay true."""
        state = self.state(physics)
        bias = self._sensor_bias
        if bias is None:
            return state
        return dataclasses.replace(
            state, force=state.force + bias[:3], torque=state.torque + bias[3:]
        )

    def wrench(self, physics, sensor: np.ndarray | None = None) -> np.ndarray:
        """[F, T] the environment exerts on the peg, in the tool (TCP) frame.

        `sensor` is a raw [force, torque] reading in the sensor-site frame (default: the
        current one). MuJoCo's force/torque sensors give what the parent (flange) exerts on
        the child (peg); quasi-statically the environment exerts the opposite, hence the
        sign (a test checks that pressing down reads Fz > 0). Like a UR's TCP force, the
        torque is moved from the wrist sensor to the TCP (the peg tip): with the tip at
        (0, 0, L) in the sensor frame, T_tcp = T_sensor - (0, 0, L) x F. Both are expressed
        in the tool frame (method §1), which equals the task frame at zero tilt. The map is
        linear, so it commutes with averaging the readings over a step.
        """
        if sensor is None:
            sensor = self._raw_ft(physics)
        f, t = -sensor[:3], -sensor[3:]
        length = self._geometry.peg_length
        t_tcp = np.array([t[0] + length * f[1], t[1] - length * f[0], t[2]])
        # Sensor frame -> tool frame: the TCP site is the sensor frame turned 180 deg about x.
        flip = np.array([1.0, -1.0, -1.0])
        return np.concatenate([flip * f, flip * t_tcp])

    def _raw_ft(self, physics) -> np.ndarray:
        return physics.data.sensordata[self._ft_slice].copy()

    # ---- episode -----------------------------------------------------------------------

    def _reset_bookkeeping(self) -> None:
        self.steps = 0
        self.success = False
        self.abort_reason = AbortReason.NONE
        self.reward_terms: dict[str, float] = {}
        self.reward = 0.0
        self.max_penetration = 0.0
        self._peak_f2 = 0.0  # max instantaneous |F|^2 within the episode
        self._ft_sum = np.zeros(6)
        self._ft_count = 0

    def place_peg(
        self, physics, position: np.ndarray, roll: float, pitch: float, yaw: float = 0.0
    ) -> None:
        """Put the arm at rest with the tip at `position` and the given tilt and yaw about
        the hole's axis (IK); the arm then holds that yaw (`PegState.held_yaw`)."""
        target = self._origin + np.asarray(position, dtype=float)
        q = self._controller.solve_ik(
            physics, target, matrix_from_rpy(roll, pitch, yaw), self._ik_seed, iterations=200
        )
        self._start_yaw = float(yaw)
        physics.data.qpos[self._holder_qpos] = 0.0  # holder at rest, undeflected
        physics.data.qvel[self._dof_ids] = 0.0
        physics.data.qvel[self._holder_dof] = 0.0
        physics.data.act[self._controller.act_adr] = q  # servo targets = current pose: at rest
        self._controller.stop(physics)
        physics.forward()
        self._state_cache, self._set_travel = None, np.zeros(2)

    def _divergence_warnings(self, physics) -> int:
        """MuJoCo's count of bad qpos/qvel/qacc warnings (it resets the state on them)."""
        w = mujoco.mjtWarning
        bad = (w.mjWARN_BADQPOS, w.mjWARN_BADQVEL, w.mjWARN_BADQACC)
        return sum(int(physics.data.warning[b].number) for b in bad)

    def initialize_episode(self, physics, random_state) -> None:
        self._reset_bookkeeping()
        self._warnings_at_start = self._divergence_warnings(physics)
        self.randomize_scene(physics, random_state)
        self._friction = np.array([physics.bind(self._peg.geom).friction[0]])
        position, roll, pitch = self.spec.sample_start(
            self._cfg, random_state, **start_magnitudes(self.randomized)
        )
        yaw = self.spec.sample_yaw(self._cfg, random_state)
        self.place_peg(physics, position, roll, pitch, yaw)

    def use_curriculum(self, curriculum: SceneCurriculum | None) -> None:
        """Draw the ranged `sim.randomize` fields from `curriculum` from the next episode
        on (None: uniformly again; pegrl.sim.curriculum)."""
        self._randomizer.curriculum = curriculum

    def randomize_scene(self, physics, random_state) -> None:
        """Draw this episode's `sim.randomize` values and write them into the physics
        (nothing drawn or written when nothing is randomised)."""
        randomizer = self._randomizer
        if not randomizer.active:
            return
        self.randomized = randomizer.draw(random_state)
        randomizer.apply(physics, self.randomized)
        self._sensor_bias = randomizer.sensor_bias(self.randomized)
        self.randomized_vector = np.concatenate(
            [np.atleast_1d(self.randomized[n]) for n in randomizer.names]
        )
        self._state_cache = None

    def continue_episode(self, physics) -> None:
        """Start this task's episode bookkeeping from the current physics state: steps,
        success, abort, reward terms and peak force restart, while the arm, the peg, their
        velocities and the servo targets are left exactly as they are (no placement, no
        reset). The hierarchical assembly (pegrl.sim.assembly) calls it at the search ->
        insert hand-over."""
        self._reset_bookkeeping()
        self._warnings_at_start = self._divergence_warnings(physics)
        self._set_travel = np.zeros(2)
        if self._state_cache is not None:  # the hand-over's state: the insert's travel is 0
            t, held = self._state_cache
            self._state_cache = (t, dataclasses.replace(held, tool_travel=np.zeros(2)))

    def before_step(self, physics, action, random_state) -> None:
        action = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        twist = self.spec.tool_twist(self._cfg, self.state(physics), action)
        self._set_travel += twist[:2] * self._pc.control_period  # the arm's own set point
        self._controller.apply(physics, twist)
        self._ft_sum[:] = 0.0
        self._ft_count = 0

    def integrate(self, physics, substeps: int) -> None:
        """Advance the physics `substeps` steps, summing the F/T readings (PegEnvironment).

        The F/T reading of an agent step is the mean over its physics substeps: the
        sensor's anti-aliasing at the control rate. It keeps the impulse of an impact (a
        rigid peg on a stiff arm) but not its sub-millisecond spike. This is the physics
        rate, so only raw MuJoCo calls and array sums here (bench physics measures it);
        the calls are dm_control's legacy step (mj_step2, then mj_step1), so positions and
        sensors are up to date after each substep, as with `physics.step()`.
        """
        model, data = self._raw_model, self._raw_data
        readings = self._ft_buffer[:substeps]
        sensordata, ft = data.sensordata, self._ft_slice
        track = self.track_penetration
        for i in range(substeps):
            mujoco.mj_step2(model, data)
            mujoco.mj_step1(model, data)
            readings[i] = sensordata[ft]
            if track and data.ncon:
                deepest = -float(data.contact.dist[: data.ncon].min())
                if deepest > self.max_penetration:
                    self.max_penetration = deepest
        self._ft_sum += readings.sum(axis=0)
        self._ft_count += substeps
        f2 = float(np.max(np.einsum("ij,ij->i", readings[:, :3], readings[:, :3])))
        if f2 > self._peak_f2:
            self._peak_f2 = f2

    @property
    def peak_force(self) -> float:
        """Max instantaneous |F| over every physics substep of the episode, N."""
        return math.sqrt(self._peak_f2)

    def after_step(self, physics, random_state) -> None:
        self.steps += 1
        data = physics.data
        diverged = self._divergence_warnings(physics) > self._warnings_at_start
        if diverged or not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
            self.abort_reason = AbortReason.UNSTABLE
            self.reward, self.reward_terms = -1.0, {}
            return
        state = self.state(physics)
        terms = self.spec.reward_terms(self._cfg, state)
        self.reward_terms = {k: float(v) for k, v in terms.items()}
        # Safety first: a step that both completes and breaks a limit counts as an abort.
        self.abort_reason = self.spec.check_abort(self._cfg, state)
        self.success = self.abort_reason == AbortReason.NONE and self.spec.check_success(
            self._cfg, state
        )
        if self.abort_reason != AbortReason.NONE:
            self.reward = -1.0
        elif self.success:
            self.reward = rewards.success_reward(self.steps, self._pc.max_steps)
        else:
            self.reward = self.reward_terms["total"]

    @property
    def terminated(self) -> bool:
        return self.success or self.abort_reason != AbortReason.NONE

    def get_reward(self, physics) -> float:
        return float(self.reward)

    def get_discount(self, physics) -> float:
        # Terminal states (success, abort) have discount 0; the step limit is a
        # truncation and keeps discount 1 so that the critic bootstraps (method §4).
        return 0.0 if self.terminated else 1.0

    def should_terminate_episode(self, physics) -> bool:
        return self.terminated or self.steps >= self._pc.max_steps


def make_task(cfg: RecipeConfig, phase: str | None = None) -> PegTask:
    """The composer task of `phase` (default: the recipe's phase)."""
    return PegTask(cfg, phase)


def make_composer_env(
    cfg: RecipeConfig, phase: str | None = None, seed: int | None = None
) -> composer.Environment | PartFamilyEnvironment:
    """A composer.Environment for one phase, seeded (default: the recipe's seed); with
    `sim.parts`, a `PartFamilyEnvironment` of one per part, the part drawn per episode."""
    random_state = np.random.RandomState(cfg.seed if seed is None else seed)

    def build(recipe: RecipeConfig) -> PegEnvironment:
        return PegEnvironment(
            make_task(recipe, phase),
            random_state=random_state,
            strip_singleton_obs_buffer_dim=True,
            recompile_mjcf_every_episode=False,  # the MJCF never changes between episodes
            raise_exception_on_physics_error=False,
            time_limit=float("inf"),
        )

    return make_family(cfg, build, random_state) if cfg.sim.parts else build(cfg)
