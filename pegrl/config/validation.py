"""`validate(cfg)`: every check of a recipe, run once when it is loaded.

Each check raises a one-line `PegrlError` naming the field and its value, so that a bad
recipe fails before a run folder, a network or an environment exists.
"""

from __future__ import annotations

import math

from pegrl.config.checks import at_least as _at_least
from pegrl.config.checks import one_of as _one_of
from pegrl.config.checks import positive as _positive
from pegrl.config.checks import within as _within
from pegrl.config.learning import CollectorConfig
from pegrl.config.parts import PART_CHANNELS, check_geometry, check_parts
from pegrl.config.phases import NoiseConfig, RimGuideConfig
from pegrl.config.schema import PHASES, RecipeConfig, check_phase
from pegrl.core.extras import require
from pegrl.errors import PegrlError

LOGGER_BACKENDS = ("wandb", "csv", "tensorboard", "none")
"""`train.logger.backend` values: wandb (offline unless WANDB_MODE=online), csv,
tensorboard (event files under the run folder's `tensorboard/`), none."""
CONES = ("elliptic", "pyramidal")
INTEGRATORS = ("Euler", "implicit", "implicitfast", "RK4")
LOSS_FUNCTIONS = ("l1", "l2", "smooth_l1")
NOISE_GROUPS = ("position_noise", "force_noise", "torque_noise", "action_noise")
"""The `env.*` noise groups (`NoiseConfig`), each checked alike."""
COLLECTOR_BACKENDS = ("local", "ray")
"""`train.collector.backend` values: local (worker processes on this machine), ray."""
DEVICES = ("auto", "cpu", "cuda")
"""`train.device` values (auto: cuda when torch.cuda.is_available())."""
GUIDE_BC_SCHEDULES = ("constant", "epsilon")
"""`train.loss.guide_bc_schedule` values (`pegrl.agents.updater.TD3Updater.set_anchor_scale`)."""
GUIDE_BC_FILTERS = ("none", "q")
"""`train.loss.guide_bc_filter` values (`pegrl.agents.updater.TD3Updater._guide_bc_loss`)."""
INSERT_GUIDE_LAWS = ("paper", "rim")
"""`insert.guide.law` values (`pegrl.sim.guide.insert_guide_action`): `paper`, eq. 10;
`rim`, eq. 10 with the torque-driven chamfer correction of `insert.guide.rim`."""
MEMORY_KINDS = ("none", "gru")
"""`train.network.memory` values (pegrl.agents.memory)."""

MAX_HISTORY = 16
"""The longest `env.history` (a stack of 16 insert frames is 96 inputs; replay memory grows
with it, since every transition stores both stacks)."""


def _check_physics(cfg: RecipeConfig) -> None:
    sim = cfg.sim
    c = sim.contact
    if not (math.isfinite(c.friction) and c.friction >= 0):
        raise PegrlError(f"sim.contact.friction must be a number >= 0, got {c.friction}")
    if len(c.solref) != 2:
        raise PegrlError(
            f"sim.contact.solref needs 2 values (timeconst, dampratio), got {c.solref}"
        )
    if len(c.solimp) != 5:
        raise PegrlError(f"sim.contact.solimp needs 5 values, got {c.solimp}")
    _positive(
        {
            "sim.physics.timestep": sim.physics.timestep,
            "sim.control.max_linear_speed": sim.control.max_linear_speed,
            "sim.control.max_angular_speed": sim.control.max_angular_speed,
            "sim.holder.peg_mass": sim.holder.peg_mass,
            "sim.holder.lateral_stiffness": sim.holder.lateral_stiffness,
            "sim.holder.angular_stiffness": sim.holder.angular_stiffness,
        }
        | {
            f"{phase}.max_linear_speed": speed
            for phase in PHASES
            if (speed := cfg.phase_config(phase).max_linear_speed) is not None
        }
    )
    _one_of("sim.physics.cone", sim.physics.cone, CONES)
    _one_of("sim.physics.integrator", sim.physics.integrator, INTEGRATORS)


def _randomize_limits(cfg: RecipeConfig) -> dict[str, tuple[float, bool, float, str]]:
    """Per `sim.randomize` field: (lowest value, whether it is allowed, the bound every
    value must stay below, what that bound is)."""
    g, pc, inf = cfg.sim.geometry, cfg.insert, math.inf
    room = 0.5 * (g.chamfer_top_diameter - g.peg_diameter)
    return {
        "friction": (0.0, True, inf, ""),
        "clearance": (0.0, False, room, "the chamfer's top radius minus the peg radius"),
        "holder_stiffness_scale": (0.0, False, inf, ""),
        "peg_mass": (0.0, False, inf, ""),
        "start_tilt_deg": (0.0, True, pc.limit_tilt_deg, "insert.limit_tilt_deg"),
        "start_lateral": (0.0, True, pc.limit_lateral, "insert.limit_lateral"),
        "force_bias": (0.0, True, inf, ""),
        "torque_bias": (0.0, True, inf, ""),
    }


def _check_randomize(cfg: RecipeConfig) -> None:
    randomize = cfg.sim.randomize
    for name, (low, low_ok, high, high_what) in _randomize_limits(cfg).items():
        values = getattr(randomize, name)
        if values is None:
            continue
        key = f"sim.randomize.{name}"
        if len(values) not in (1, 2) or not all(math.isfinite(v) for v in values):
            raise PegrlError(f"{key} needs [low, high] or [value] (finite), got {values}")
        if values[0] > values[-1]:
            raise PegrlError(f"{key}: low {values[0]} is above high {values[-1]}")
        if values[0] < low or (values[0] == low and not low_ok):
            raise PegrlError(f"{key} must be {'>=' if low_ok else '>'} {low:g}, got {values}")
        if values[-1] >= high:
            raise PegrlError(f"{key} must stay below {high_what} ({high:g}), got {values}")
    if randomize.holder_stiffness_scale is not None and not cfg.sim.holder.compliant:
        raise PegrlError(
            "sim.randomize.holder_stiffness_scale needs sim.holder.compliant: true "
            "(a welded peg has no holder stiffness to scale)"
        )


def _check_phases(cfg: RecipeConfig) -> None:
    _within("insert.start_yaw_deg", cfg.insert.start_yaw_deg, 0.0, 45.0)
    if not math.isfinite(cfg.insert.guide.yaw_gain):
        raise PegrlError(f"insert.guide.yaw_gain must be finite, got {cfg.insert.guide.yaw_gain}")
    for phase in PHASES:
        pc = cfg.phase_config(phase)
        _positive({f"{phase}.control_period": pc.control_period})
        ratio = pc.control_period / cfg.sim.physics.timestep
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise PegrlError(
                f"{phase}.control_period ({pc.control_period}) must be a whole multiple of "
                f"sim.physics.timestep ({cfg.sim.physics.timestep})"
            )
        if pc.max_steps < 1:
            raise PegrlError(f"{phase}.max_steps must be >= 1, got {pc.max_steps}")
        _check_scale_width(cfg, phase)
        if not 0 < pc.reward.k < 1:
            raise PegrlError(f"{phase}.reward.k must be in (0, 1), got {pc.reward.k}")
        _positive(
            {
                f"{phase}.reward.force_max": pc.reward.force_max,
                f"{phase}.reward.torque_max": pc.reward.torque_max,
                f"{phase}.reward.position_max": pc.reward.position_max,
                f"{phase}.reward.depth_max": pc.reward.depth_max,
                f"{phase}.force_abort": pc.force_abort,
            }
        )


def _check_scale_width(cfg: RecipeConfig, phase: str) -> None:
    """`<phase>.observation_scale` has one value per observation channel: 6, insert's Tz
    (yaw_control) and the part channels (observe_part) after them."""
    told = phase == "insert" and cfg.insert.observe_part
    width = 6 + (phase == "insert" and cfg.insert.yaw_control) + len(PART_CHANNELS) * told
    got = len(cfg.phase_config(phase).observation_scale)
    if got == width:
        return
    why = ""
    if told:  # the part channels arrive scaled: say what their entries are
        why = (
            f" (insert.observe_part appends the {len(PART_CHANNELS)} part channels "
            f"{', '.join(PART_CHANNELS)} after the sensor ones; they arrive scaled: 1.0 each)"
        )
    raise PegrlError(f"{phase}.observation_scale needs {width} values, got {got}{why}")


def _check_insert_guide(cfg: RecipeConfig) -> None:
    gain = cfg.insert.tilt_hold_gain
    if not (math.isfinite(gain) and gain <= 0):
        raise PegrlError(
            f"insert.tilt_hold_gain must be <= 0 (a gain > 0 tilts the peg further), got {gain}"
        )
    travel = cfg.insert.lateral_travel
    if travel is not None and not (math.isfinite(travel) and travel > 0):
        raise PegrlError(f"insert.lateral_travel must be > 0 m (or null: no wall), got {travel}")
    guide = cfg.insert.guide
    _one_of("insert.guide.law", guide.law, INSERT_GUIDE_LAWS)
    _check_rim(guide.rim, "insert.guide.rim")
    if guide.privileged:
        below = guide.low_friction_below
        if not (isinstance(below, (int, float)) and math.isfinite(below) and below >= 0):
            raise PegrlError(
                f"insert.guide.low_friction_below must be a finite number >= 0, got {below!r}"
            )
        if guide.law != "rim":
            raise PegrlError(
                f"insert.guide.low_friction_below needs insert.guide.law rim, got {guide.law!r}"
            )
        _check_rim(guide.low_friction_rim, "insert.guide.low_friction_rim")


def _check_rim(rim: RimGuideConfig, prefix: str) -> None:
    """The `rim` law's gains at `prefix` (`insert.guide.rim` or `.low_friction_rim`)."""
    gains = {
        f"{prefix}.rim_z": rim.rim_z,
        f"{prefix}.entry_z": rim.entry_z,
        f"{prefix}.min_force": rim.min_force,
        f"{prefix}.lateral_gain": rim.lateral_gain,
        f"{prefix}.entry_descent": rim.entry_descent,
        f"{prefix}.angular_gain": rim.angular_gain,
        f"{prefix}.turn_descent": rim.turn_descent,
    }
    optional = {  # None: eq. 10's b2 and kz5 (bore, entry, approach), entry_z for bore_fast_z
        f"{prefix}.bore_descent": rim.bore_descent,
        f"{prefix}.bore_force_gain": rim.bore_force_gain,
        f"{prefix}.entry_force_gain": rim.entry_force_gain,
        f"{prefix}.bore_fast_z": rim.bore_fast_z,
        f"{prefix}.approach_descent": rim.approach_descent,
        f"{prefix}.approach_slow_z": rim.approach_slow_z,
        f"{prefix}.turn_torque": rim.turn_torque,
        f"{prefix}.lateral_speed": rim.lateral_speed,
        f"{prefix}.lateral_hold_tz": rim.lateral_hold_tz,
    }
    gains.update({key: value for key, value in optional.items() if value is not None})
    for key, value in gains.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise PegrlError(f"{key} must be a finite number, got {value!r}")
    non_negative = (
        "min_force",
        "lateral_gain",
        "angular_gain",
        "bore_force_gain",
        "entry_force_gain",
        "turn_torque",
        "lateral_hold_tz",
    )
    _at_least({k: gains[k] for k in (f"{prefix}.{n}" for n in non_negative) if k in gains}, 0.0)
    descents = ("entry_descent", "bore_descent", "approach_descent", "turn_descent")
    for key in (f"{prefix}.{name}" for name in descents):
        if key in gains and not gains[key] < 0:
            raise PegrlError(f"{key} must be < 0 (down), got {gains[key]}")
    _positive({k: gains[k] for k in (f"{prefix}.lateral_speed",) if k in gains})
    if not rim.entry_z < rim.rim_z:
        raise PegrlError(
            f"{prefix}.entry_z ({rim.entry_z}) must lie below {prefix}.rim_z ({rim.rim_z})"
        )
    if rim.approach_slow_z is not None and not rim.approach_slow_z > rim.rim_z:
        raise PegrlError(
            f"{prefix}.approach_slow_z ({rim.approach_slow_z}) must lie above "
            f"{prefix}.rim_z ({rim.rim_z})"
        )
    if rim.bore_fast_z is not None and not rim.bore_fast_z <= rim.entry_z:
        raise PegrlError(
            f"{prefix}.bore_fast_z ({rim.bore_fast_z}) must not lie above "
            f"{prefix}.entry_z ({rim.entry_z})"
        )


def _check_env(cfg: RecipeConfig) -> None:
    if cfg.env.deadband < 0:
        raise PegrlError(f"env.deadband must be >= 0, got {cfg.env.deadband}")
    for group in NOISE_GROUPS:
        noise: NoiseConfig = getattr(cfg.env, group)
        for name in ("gaussian_std", "uniform_half_width"):
            if not getattr(noise, name) >= 0:
                raise PegrlError(f"env.{group}.{name} must be >= 0, got {getattr(noise, name)}")
        if not math.isfinite(noise.bias):
            raise PegrlError(f"env.{group}.bias must be finite, got {noise.bias}")
    history = cfg.env.history
    if isinstance(history, bool) or not isinstance(history, int) or not 1 <= history <= MAX_HISTORY:
        raise PegrlError(f"env.history must be an integer in [1, {MAX_HISTORY}], got {history!r}")


def _check_train(cfg: RecipeConfig) -> None:
    t = cfg.train
    n, lo, r, c, g, p = t.network, t.loss, t.replay, t.collector, t.guidance, t.pretrain
    _one_of("train.logger.backend", t.logger.backend, LOGGER_BACKENDS)
    _one_of("train.loss.loss_function", lo.loss_function, LOSS_FUNCTIONS)
    _check_collector(c)
    _one_of("train.device", t.device, DEVICES)
    if t.cuda_graph and t.device == "cpu":
        raise PegrlError("train.cuda_graph=true needs train.device cuda (or auto on a GPU)")
    if t.compile and t.cuda_graph:
        raise PegrlError("train.compile=true and train.cuda_graph=true: choose one")
    if r.mirror and n.critic_privileged:
        raise PegrlError(
            "train.replay.mirror=true and train.network.critic_privileged=true: the "
            "privileged scene state has no mirror here; choose one"
        )
    if n.critic_privileged and cfg.sim.parts:
        raise PegrlError(
            "train.network.critic_privileged=true and sim.parts: the privileged state "
            "holds one part's clearance; choose one"
        )
    for key, widths in (("actor_hidden", n.actor_hidden), ("critic_hidden", n.critic_hidden)):
        if not widths or any(w < 1 for w in widths):
            raise PegrlError(f"train.network.{key} needs one or more widths >= 1, got {widths}")
    _at_least(
        {
            "train.collector.total_frames": c.total_frames,
            "train.collector.frames_per_batch": c.frames_per_batch,
            "train.guidance.test_every_episodes": g.test_every_episodes,
            "train.guidance.test_episodes": g.test_episodes,
            "train.guidance.passes_to_halve": g.passes_to_halve,
            "train.loss.policy_delay": lo.policy_delay,
            "train.replay.batch_size": r.batch_size,
            "train.replay.capacity": r.capacity,
            "train.pretrain.samples": p.samples,
            "train.pretrain.steps": p.steps,
            "train.pretrain.batch_size": p.batch_size,
            "train.eval.episodes": t.eval.episodes,
            "train.selection.episodes": t.selection.episodes,
            "train.checkpoint_every": t.checkpoint_every,
            "train.threads": t.threads,
            "train.pretrain.threads": p.threads,
            "train.eval.threads": t.eval.threads,
            "train.logger.log_every": t.logger.log_every,
        },
        1,
    )
    _at_least(
        {
            "train.collector.updates_per_batch": c.updates_per_batch,
            "train.collector.init_random_frames": c.init_random_frames,
            "train.collector.exploration_std": c.exploration_std,
            "train.guidance.threshold": g.threshold,
            "train.loss.actor_warmup_updates": lo.actor_warmup_updates,
            "train.loss.normalized_gamma": lo.normalized_gamma,
            "train.loss.policy_noise": lo.policy_noise,
            "train.loss.noise_clip": lo.noise_clip,
            "train.loss.guide_bc_descent_weight": lo.guide_bc_descent_weight,
            "train.loss.guide_bc_alpha": lo.guide_bc_alpha,
            "train.replay.alpha": r.alpha,
            "train.pretrain.insert_z_margin": p.insert_z_margin,
            "train.selection.every_frames": t.selection.every_frames,
            "train.selection.seed": t.selection.seed,
        },
        0,
    )
    _positive(
        {
            "train.loss.actor_lr": lo.actor_lr,
            "train.loss.critic_lr": lo.critic_lr,
            "train.pretrain.lr": p.lr,
        }
    )
    _check_memory(cfg)
    _check_curriculum(cfg)
    _at_least(
        {
            "train.guidance.converged_tests": g.converged_tests,
            "train.guidance.converged_min_frames": g.converged_min_frames,
        },
        0,
    )
    if not 0 <= g.finetune_frames <= c.total_frames:
        raise PegrlError(
            f"train.guidance.finetune_frames must be in [0, train.collector.total_frames = "
            f"{c.total_frames}], got {g.finetune_frames}"
        )
    if c.total_frames < c.init_random_frames:
        raise PegrlError(
            f"train.collector.total_frames ({c.total_frames}) is below "
            f"train.collector.init_random_frames ({c.init_random_frames}): the run would "
            "collect and never learn (0 updates)"
        )
    _within("train.loss.gamma", lo.gamma, 0.0, 1.0)
    _within("train.loss.tau", lo.tau, 0.0, 1.0)
    _within("train.replay.beta", r.beta, 0.0, 1.0)
    _within("train.guidance.epsilon", g.epsilon, 0.0, 1.0)
    _one_of("train.loss.guide_bc_schedule", lo.guide_bc_schedule, GUIDE_BC_SCHEDULES)
    _one_of("train.loss.guide_bc_filter", lo.guide_bc_filter, GUIDE_BC_FILTERS)
    if lo.guide_bc_slower_weight is not None:
        _at_least({"train.loss.guide_bc_slower_weight": lo.guide_bc_slower_weight}, 0)
    if lo.guide_bc_schedule == "epsilon" and g.epsilon == 0:
        raise PegrlError(
            "train.loss.guide_bc_schedule=epsilon needs train.guidance.epsilon > 0 "
            "(the anchor's weight is epsilon over it)"
        )


def _check_curriculum(cfg: RecipeConfig) -> None:
    """`train.curriculum`: bins >= 0, mix in [0, 1]; on, it needs the one local collector
    worker it is shared with (pegrl.sim.curriculum). Without a ranged `sim.randomize`
    field it has nothing to weigh and changes nothing: a policy trained with one is
    evaluated on fixed scenes that way; so is a part curriculum without a family of two
    parts or more (a policy trained with one, played on one part)."""
    cur, cc = cfg.train.curriculum, cfg.train.collector
    _within("train.curriculum.mix", cur.mix, 0.0, 1.0)
    _at_least({"train.curriculum.bins": cur.bins}, 0)
    weighs = {  # what the curriculum weighs, by the key that turns it on
        "train.curriculum.bins > 0": cur.bins,
        "train.curriculum.parts": cur.parts and len(cfg.sim.parts or ()) > 1,
    }
    for key in (k for k, on in weighs.items() if on):
        if cc.workers > 1 or cc.backend != "local":
            raise PegrlError(
                f"{key} needs train.collector.workers=1 and backend local "
                "(the curriculum is shared with the collector's env in this process)"
            )


def _check_memory(cfg: RecipeConfig) -> None:
    """`train.network.memory` and the slices its learner samples (pegrl.agents.memory)."""
    n, r = cfg.train.network, cfg.train.replay
    _one_of("train.network.memory", n.memory, MEMORY_KINDS)
    if n.memory == "none":
        if n.memory_window:
            raise PegrlError(
                f"train.network.memory_window={n.memory_window} needs train.network.memory: "
                "gru (a memoryless actor reads the current observation only)"
            )
        return
    if cfg.env.history > 1:
        raise PegrlError(
            f"train.network.memory={n.memory} and env.history={cfg.env.history}: choose one "
            "memory (the GRU reads the single frames)"
        )
    _at_least(
        {"train.network.memory_hidden": n.memory_hidden, "train.replay.slice_len": r.slice_len}, 1
    )
    _at_least({"train.replay.burn_in": r.burn_in}, 0)
    if not r.burn_in < r.slice_len:
        raise PegrlError(
            f"train.replay.burn_in ({r.burn_in}) must be below train.replay.slice_len "
            f"({r.slice_len}): the losses use the steps after the burn-in"
        )
    if not 0 <= n.memory_window <= r.slice_len:
        raise PegrlError(
            f"train.network.memory_window ({n.memory_window}) must be 0 (the carried state) "
            f"or 1 to train.replay.slice_len ({r.slice_len}): the learner trains the GRU on "
            "slices of slice_len steps from a zero state"
        )
    if r.batch_size % r.slice_len:
        raise PegrlError(
            f"train.replay.batch_size ({r.batch_size}) must be a multiple of "
            f"train.replay.slice_len ({r.slice_len}) with train.network.memory={n.memory} "
            "(a batch is whole slices)"
        )
    if n.equivariant and not n.memory_window:
        raise PegrlError(
            "train.network.equivariant=true with train.network.memory=gru needs "
            "train.network.memory_window >= 1 (a carried GRU state has no half turn)"
        )
    if cfg.train.cuda_graph or cfg.train.compile:
        raise PegrlError(
            f"train.network.memory={n.memory} runs eager: train.cuda_graph and train.compile "
            "are for the memoryless networks"
        )


def _check_collector(c: CollectorConfig) -> None:
    """The collector's workers: each collects frames_per_batch / workers steps per batch."""
    _one_of("train.collector.backend", c.backend, COLLECTOR_BACKENDS)
    _at_least({"train.collector.workers": c.workers}, 1)
    if c.frames_per_batch % c.workers:
        raise PegrlError(
            f"train.collector.frames_per_batch ({c.frames_per_batch}) must be a multiple of "
            f"train.collector.workers ({c.workers}): each worker collects an equal share"
        )
    if c.ray_address is not None and not c.ray_address.strip():
        raise PegrlError("train.collector.ray_address must be null or an address, got ''")


def validate(cfg: RecipeConfig) -> RecipeConfig:
    """Reject impossible values with a one-line `PegrlError` naming the field; returns
    `cfg` (unchanged) so that it can be chained."""
    check_phase(cfg.phase)
    if not 0 <= cfg.seed < 2**31:
        raise PegrlError(f"seed must be in [0, 2**31), got {cfg.seed}")
    check_geometry(cfg)
    check_parts(cfg.sim.parts)
    _check_physics(cfg)
    _check_phases(cfg)
    _check_insert_guide(cfg)
    _check_randomize(cfg)
    _check_env(cfg)
    _check_train(cfg)
    return cfg


def require_extras(cfg: RecipeConfig) -> None:
    """The optional packages a recipe's training needs (`train.logger.backend=tensorboard`,
    `train.collector.backend=ray`), checked before a run folder is made: a one-line
    `PegrlError` naming the `pip install 'pegrl[...]'` that fixes it. Not part of `validate`:
    a run trained with TensorBoard can be evaluated where tensorboard is not installed."""
    if cfg.train.logger.backend == "tensorboard":
        require("train.logger.backend=tensorboard", "tensorboard")
    if cfg.train.collector.backend == "ray":
        require("train.collector.backend=ray", "ray")
