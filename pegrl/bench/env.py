"""Speed figures of the simulation and the TorchRL env (`pegrl bench physics|env`): printed
by the command, never asserted by timed tests.

- `env` (pegrl.envs): agent steps/s of the raw composer env, the TorchRL `ComposerEnv`,
  the TorchRL env with the recipe's default transforms (`make_env`; the default recipe
  has no noise, so its chain is deadband + scale for search, scale for insert), the same
  with every transform active (all noise on), with the randomisation's machinery and the
  tare on the same episodes (`nominal_randomization`) and with every `sim.randomize`
  quantity drawn over the insert-robust ranges and the tare (`RANDOMIZED`), each against
  the default chain as `randomization_*_slowdown`, and a 2-worker `ParallelEnv` (total steps/s
  of both workers); plus the wrapper cost in ms/step over the raw env (target <= 0.25
  ms), measured inside the TorchRL loop as the thread CPU time spent outside the
  composer env's own step/reset (the figure checked against the budget: steady on a
  shared machine), and in wall-clock time both that way and as the difference of the
  raw and TorchRL loops. Every variant replays the same seeded action sequence from the same env
  seed, so all do the same physics; each figure is the best of `repeats` timed runs.
- `physics` (pegrl.sim): raw `mj_step` rate of the scene against the composer env with the
  same substeps, and their ratio.
"""

from __future__ import annotations

import time
from typing import Any

import mujoco
import numpy as np
import torch

from pegrl.bench.timing import best_of, seeded_actions
from pegrl.config import RecipeConfig, check_phase, load_recipe, with_overrides
from pegrl.envs.factory import make_base_env, make_batched_env, make_env
from pegrl.sim.tasks import make_composer_env

WRAPPER_BUDGET_MS = 0.25
"""The most the TorchRL wrapper may add to a raw composer step, ms (its design budget)."""

NOISY = {
    "env.transforms": ["action_noise", "sensor_noise", "deadband", "scale"],
    "env.position_noise.gaussian_std": 1e-4,
    "env.force_noise.gaussian_std": 0.5,
    "env.force_noise.uniform_half_width": 0.5,
    "env.torque_noise.gaussian_std": 0.02,
    "env.torque_noise.uniform_half_width": 0.02,
    "env.action_noise.gaussian_std": 0.05,
}
"""Recipe overrides that make every transform of the chain active (bench only)."""

RANDOMIZED = {
    "sim.randomize.friction": [0.02, 0.35],
    "sim.randomize.clearance": [1.0e-5, 1.0e-4],
    "sim.randomize.holder_stiffness_scale": [0.5, 2.0],
    "sim.randomize.peg_mass": [0.16, 0.24],
    "sim.randomize.start_tilt_deg": [0.0, 3.0],
    "sim.randomize.start_lateral": [0.0, 0.0015],
    "sim.randomize.force_bias": [0.0, 1.0],
    "sim.randomize.torque_bias": [0.0, 0.05],
    "env.tare": True,
}
"""Recipe overrides that randomise every `sim.randomize` quantity over the ranges of
recipes/history/insert-robust.yaml and tare the sensor (bench only; on top of the given recipe)."""


def nominal_randomization(cfg: RecipeConfig) -> dict[str, Any]:
    """Overrides that run the randomisation's machinery at every episode (model writes,
    `mj_setConst`, the `randomized` keys) and the tare, with every model quantity fixed at
    the recipe's own value: a fixed value draws nothing, so the episodes are exactly the
    default env's (measured: the same lengths and contacts), and the time difference is
    the machinery's cost alone. (The F/T bias is left out: its direction is a draw.)"""
    sim = cfg.sim
    return {
        "sim.randomize.friction": [sim.contact.friction],
        "sim.randomize.clearance": [sim.geometry.radial_clearance],
        "sim.randomize.holder_stiffness_scale": [1.0],
        "sim.randomize.peg_mass": [sim.holder.peg_mass],
        "env.tare": True,
    }


def _time_randomize_scene(cfg: RecipeConfig, phase: str, seed: int, calls: int = 200) -> float:
    """Thread CPU ms of one `PegTask.randomize_scene` (draws, model writes, `mj_setConst`)
    over the insert-robust ranges, the best of `calls`."""
    env = make_composer_env(with_overrides(cfg, {**RANDOMIZED, "env.tare": False}), phase, seed)
    env.reset()
    task, physics, random_state = env.task, env.physics, np.random.RandomState(seed)
    best = float("inf")
    for _ in range(calls):
        c0 = time.thread_time()
        task.randomize_scene(physics, random_state)
        best = min(best, time.thread_time() - c0)
    env.close()
    return 1e3 * best


def _time_raw(cfg: RecipeConfig, phase: str, actions: np.ndarray, seed: int) -> float:
    env = make_composer_env(cfg, phase, seed)
    env.reset()
    acts = actions[:, 0].astype(np.float64)
    t0 = time.perf_counter()
    for a in acts:
        if env.step(a).last():
            env.reset()
    dt = time.perf_counter() - t0
    env.close()
    return dt


class _Timed:
    """Wraps a callable and adds up the wall-clock and thread CPU seconds spent in it."""

    def __init__(self, fn: Any) -> None:
        self.fn = fn
        self.seconds = 0.0
        self.cpu_seconds = 0.0

    def __call__(self, *args: Any) -> Any:
        t0, c0 = time.perf_counter(), time.thread_time()
        out = self.fn(*args)
        self.seconds += time.perf_counter() - t0
        self.cpu_seconds += time.thread_time() - c0
        return out


def _time_torchrl(env: Any, actions: np.ndarray) -> tuple[float, float, float, float]:
    """The collector's inner loop (set the action, `step_and_maybe_reset`).

    Returns total wall seconds, the wall and thread-CPU seconds spent outside the
    composer env's own `step`/`reset` (single envs only, else NaN), and the total thread
    CPU seconds. The CPU figures are the steadiest on a shared machine: time descheduled
    counts in no bucket.
    """
    acts = torch.from_numpy(actions)
    inner = None
    if env.batch_size == torch.Size([]):
        acts = acts[:, 0]
        composer_env = env.composer_env
        inner = [_Timed(composer_env.step), _Timed(composer_env.reset)]
        composer_env.step, composer_env.reset = inner
    td = env.reset()
    if inner is not None:
        inner[1].seconds = inner[1].cpu_seconds = 0.0
    t0, c0 = time.perf_counter(), time.thread_time()
    for a in acts:
        td.set("action", a)
        _, td = env.step_and_maybe_reset(td)
    total, cpu = time.perf_counter() - t0, time.thread_time() - c0
    if inner is None:
        return total, float("nan"), float("nan"), cpu
    del composer_env.step, composer_env.reset  # back to the bound methods
    wall_out = total - inner[0].seconds - inner[1].seconds
    cpu_out = cpu - inner[0].cpu_seconds - inner[1].cpu_seconds
    return total, wall_out, cpu_out, cpu


def bench_env(
    phase: str = "insert",
    steps: int = 2000,
    recipe: RecipeConfig | None = None,
    repeats: int = 3,
    seed: int = 0,
) -> dict[str, Any]:
    """Steps/s of the four env variants and the wrapper cost (ms/step)."""
    check_phase(phase)
    cfg = recipe or load_recipe()
    actions = seeded_actions(phase, steps, 1, seed)
    base = make_base_env(cfg, phase, seed)
    full = make_env(phase, cfg, seed=seed)
    noisy = make_env(phase, cfg, seed=seed, **NOISY)
    randomized = make_env(phase, cfg, seed=seed, **RANDOMIZED)
    machinery = make_env(phase, cfg, seed=seed, **nominal_randomization(cfg))

    def raw() -> float:
        return _time_raw(cfg, phase, actions, seed)

    def torchrl_env() -> float:
        base.set_seed(seed)
        return _time_torchrl(base, actions)

    def transformed() -> float:
        full.set_seed(seed)
        return _time_torchrl(full, actions)

    def all_transforms() -> tuple[float, float, float, float]:
        noisy.set_seed(seed)
        return _time_torchrl(noisy, actions)

    def randomized_tared() -> tuple[float, float, float, float]:
        randomized.set_seed(seed)
        return _time_torchrl(randomized, actions)

    def nominal_randomized() -> tuple[float, float, float, float]:
        machinery.set_seed(seed)
        return _time_torchrl(machinery, actions)

    times = {"raw": best_of(raw, repeats)}
    runs: dict[str, list[tuple[float, float, float, float]]] = {
        name: [] for name in ("torchrl", "torchrl_transforms", "torchrl_all_transforms")
    }
    runs["torchrl_randomized"], runs["torchrl_nominal_randomized"] = [], []
    for _ in range(repeats):  # interleaved: the default and the randomised envs alternate
        runs["torchrl"].append(torchrl_env())
        runs["torchrl_transforms"].append(transformed())
        runs["torchrl_nominal_randomized"].append(nominal_randomized())
        runs["torchrl_randomized"].append(randomized_tared())
        runs["torchrl_all_transforms"].append(all_transforms())
    for name, r in runs.items():
        times[name] = min(x[0] for x in r)
    outside = {name: min(x[1] for x in r) for name, r in runs.items()}
    outside_cpu = {name: min(x[2] for x in r) for name, r in runs.items()}
    for env in (base, full, noisy, randomized, machinery):
        env.close()

    workers = 2
    par = make_batched_env(phase, workers, cfg, parallel=True, seed=seed)
    par_actions = seeded_actions(phase, steps, workers, seed)
    par.reset()  # starts the workers outside the timed runs

    def parallel() -> float:
        par.set_seed(seed)
        return _time_torchrl(par, par_actions)

    times["parallel_2"] = min(parallel()[0] for _ in range(repeats))
    par.close()

    per_step_ms = {k: 1e3 * v / steps for k, v in times.items()}
    result = {
        "phase": phase,
        "steps": steps,
        "repeats": repeats,
        "torch_threads": torch.get_num_threads(),
        "steps_per_s": {
            "raw_composer": steps / times["raw"],
            "torchrl_env": steps / times["torchrl"],
            "torchrl_env_default_transforms": steps / times["torchrl_transforms"],
            "torchrl_env_all_transforms_noisy": steps / times["torchrl_all_transforms"],
            "torchrl_env_nominal_randomized_tare": steps / times["torchrl_nominal_randomized"],
            "torchrl_env_randomized_tare": steps / times["torchrl_randomized"],
            "parallel_env_2_workers": workers * steps / times["parallel_2"],
        },
        "ms_per_step": per_step_ms,
        "wrapper_ms_per_step": per_step_ms["torchrl"] - per_step_ms["raw"],
        "wrapper_ms_per_step_in_loop": 1e3 * outside["torchrl"] / steps,
        "wrapper_cpu_ms_per_step_in_loop": 1e3 * outside_cpu["torchrl"] / steps,
        "default_transforms_cpu_ms_per_step": 1e3
        * (outside_cpu["torchrl_transforms"] - outside_cpu["torchrl"])
        / steps,
        "all_transforms_cpu_ms_per_step": 1e3
        * (outside_cpu["torchrl_all_transforms"] - outside_cpu["torchrl"])
        / steps,
        "wrapper_budget_ms": WRAPPER_BUDGET_MS,
    }
    # Time per step against the default chain's (> 1: slower), best wall-clock and best
    # thread CPU time (the steadier on a shared machine): the randomisation machinery on
    # the same episodes (its cost), and the insert-robust ranges (other scenes, other
    # episodes: random actions meet more or fewer contacts there).
    cpu = {name: min(x[3] for x in r) for name, r in runs.items()}
    variants = (("machinery", "torchrl_nominal_randomized"), ("ranges", "torchrl_randomized"))
    for name, key in variants:
        result[f"randomization_{name}_slowdown"] = times[key] / times["torchrl_transforms"]
        result[f"randomization_{name}_slowdown_cpu"] = cpu[key] / cpu["torchrl_transforms"]
    # The machinery's two parts on their own: per step outside the composer env (the
    # tare and the `randomized` keys), and per episode (the draws and model writes).
    result["randomization_cpu_ms_per_step"] = (
        1e3
        * (outside_cpu["torchrl_nominal_randomized"] - outside_cpu["torchrl_transforms"])
        / steps
    )
    result["randomization_cpu_ms_per_episode"] = _time_randomize_scene(cfg, phase, seed)
    result["wrapper_within_budget"] = result["wrapper_cpu_ms_per_step_in_loop"] <= WRAPPER_BUDGET_MS
    return result


def bench_physics(
    phase: str = "insert",
    steps: int = 2000,
    recipe: RecipeConfig | None = None,
    repeats: int = 3,
    seed: int = 0,
) -> dict[str, Any]:
    """Raw `mj_step` rate of the scene against the composer env with the same substeps.

    The composer env plays seeded random actions (resetting at episode ends); for every
    agent step it records the full integration state (qpos, qvel, act, ctrl, warm start)
    right after the controller has set the servo commands. The raw loop then restores each
    recorded state and calls `mujoco.mj_step` for the same substeps, so both loops
    integrate exactly the same contacts. Only the
    step calls are timed (resets, with their IK, are left out of both). The ratio is the
    composer overhead: hooks, controller, observables, rewards (designed to stay <= 1.3).
    """
    check_phase(phase)
    cfg = recipe or load_recipe()
    actions = seeded_actions(phase, steps, 1, seed)[:, 0].astype(np.float64)
    env = make_composer_env(cfg, phase, seed)
    env.reset()  # compiles the model
    substeps = env._n_sub_steps  # composer's own count: control period / timestep
    before: list[np.ndarray] = []
    original = env.task.before_step

    spec = mujoco.mjtState.mjSTATE_INTEGRATION  # qpos, qvel, act, ctrl, warm start, ...

    def recording_before_step(physics_, action, random_state):
        original(physics_, action, random_state)
        m, d = physics_.model.ptr, physics_.data.ptr
        state = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, state, spec)
        before.append(state)

    def composer() -> float:
        before.clear()
        env.random_state.seed(seed)  # every repeat plays the same episodes
        env.reset()
        elapsed = 0.0
        for a in actions:
            t0 = time.perf_counter()
            ts = env.step(a)
            elapsed += time.perf_counter() - t0
            if ts.last():
                env.reset()
        return elapsed

    def raw() -> float:
        physics = env.physics
        model, data = physics.model.ptr, physics.data.ptr
        elapsed = 0.0
        for state in before:
            mujoco.mj_setState(model, data, state, spec)
            t0 = time.perf_counter()
            for _ in range(substeps):
                mujoco.mj_step(model, data)
            elapsed += time.perf_counter() - t0
        return elapsed

    env.task.before_step = recording_before_step
    t_env = best_of(composer, repeats)
    env.task.before_step = original
    t_raw = best_of(raw, repeats)
    env.close()
    return {
        "phase": phase,
        "steps": steps,
        "substeps_per_step": substeps,
        "timestep_s": cfg.sim.physics.timestep,
        "raw_mj_steps_per_s": steps * substeps / t_raw,
        "raw_agent_steps_per_s": steps / t_raw,
        "composer_agent_steps_per_s": steps / t_env,
        "composer_over_raw": t_env / t_raw,
    }
