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
- `inference` (pegrl.policies.formats): single-observation latency (p50, p99, microseconds) of
  the exported controller module (raw SI observation -> action) in torch eager mode,
  TorchScript and ONNX Runtime (one intra-op thread each, as a controller loop runs it).
- `collector` (pegrl.train): collection alone, frames/s of the trainer's collector with 1,
  2, ... workers (`bench_collector`, docs/scaling.md).
- `threads` (pegrl.agents, pegrl.evaluation): what torch's intra-op thread count does to
  the stages of a run: pretraining steps, learner updates at the recipe's batch (alone,
  and while a second thread collects, as in training) and evaluation episodes, timed at
  each count, interleaved and repeated (`bench_threads`);
  the trainer's defaults (`train.pretrain.threads`, `train.threads`, `train.eval.threads`)
  come from it (docs/results.md).
"""

from __future__ import annotations

import copy
import os
import statistics
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import torch
from torch import nn

from pegrl.agents.networks import make_actor, make_critic
from pegrl.agents.pretrain import pretrain
from pegrl.collection.replay import make_replay_buffer, random_transitions
from pegrl.config import RecipeConfig, check_phase, load_recipe, with_overrides
from pegrl.core.threads import torch_threads
from pegrl.envs.factory import make_base_env, make_batched_env, make_env
from pegrl.evaluation.episodes import run_episodes
from pegrl.policies.formats import (
    INPUT_NAME,
    STATE_INPUT_NAME,
    controller_inputs,
    controller_policy,
    load_torchscript,
    raw_observations,
    write_onnx,
    write_torchscript,
)
from pegrl.policies.sources import load_policy
from pegrl.sim.phases import get_phase
from pegrl.sim.tasks import make_composer_env
from pegrl.train.factories import make_collector, make_exploration_policy, make_updater
from pegrl.train.workers import worker_weights

WRAPPER_BUDGET_MS = 0.25
"""The most the TorchRL wrapper may add to a raw composer step, ms (its design budget)."""


def _actions(phase: str, steps: int, num: int = 1, seed: int = 0) -> np.ndarray:
    dim = get_phase(phase).action_dim
    rng = np.random.RandomState(seed)
    return rng.uniform(-1.0, 1.0, size=(steps, num, dim)).astype(np.float32)


def _best(fn, repeats: int) -> float:
    return min(fn() for _ in range(repeats))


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
recipes/insert-robust.yaml and tare the sensor (bench only; on top of the given recipe)."""


def _machine_context(load_before: Sequence[float], t_start: float) -> dict[str, Any]:
    """What a benchmark's figures were measured under: CPUs, load before and after, wall
    time since `t_start` and the start date."""
    return {
        "cpus": os.cpu_count(),
        "load_before": list(load_before),
        "load_after": list(os.getloadavg()),
        "wall_s": time.time() - t_start,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(t_start)),
    }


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
    actions = _actions(phase, steps, 1, seed)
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

    times = {"raw": _best(raw, repeats)}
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
    par_actions = _actions(phase, steps, workers, seed)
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
    actions = _actions(phase, steps, 1, seed)[:, 0].astype(np.float64)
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
    t_env = _best(composer, repeats)
    env.task.before_step = original
    t_raw = _best(raw, repeats)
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


def _latencies_us(fn: Any, inputs: list[Any], warmup: int) -> np.ndarray:
    for x in inputs[:warmup]:
        fn(x)
    out = np.empty(len(inputs))
    for i, x in enumerate(inputs):
        t0 = time.perf_counter()
        fn(x)
        out[i] = time.perf_counter() - t0
    return out * 1e6


def bench_inference(
    phase: str = "insert",
    calls: int = 2000,
    recipe: RecipeConfig | None = None,
    src: str = "pretrained",
    seed: int = 0,
    warmup: int = 200,
) -> dict[str, Any]:
    """p50 / p99 latency of one `(1, obs_dim)` call of the exported actor per runtime (a
    recurrent one with its `(1, 1, hidden)` state as the second input).

    `recipe`: unused (the policy `src` carries the recipe that defines its inputs); taken
    so that every bench has one signature."""
    import onnxruntime as ort  # an optional dependency (pegrl[export]): only this bench

    check_phase(phase)
    module = controller_policy(load_policy(src, phase))
    obs = raw_observations(phase, calls, seed)
    singles = [controller_inputs(module, torch.from_numpy(obs[i : i + 1])) for i in range(calls)]
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            onnx_path, ts_path = Path(tmp) / "a.onnx", Path(tmp) / "a.pt"
            write_onnx(module, singles[0][0], onnx_path)
            write_torchscript(module, singles[0][0], ts_path)
            scripted = load_torchscript(ts_path)
            opts = ort.SessionOptions()
            opts.intra_op_num_threads = opts.inter_op_num_threads = 1
            session = ort.InferenceSession(str(onnx_path), opts, providers=["CPUExecutionProvider"])
        with torch.inference_mode():
            times = {
                "torch_eager": _latencies_us(lambda x: module(*x), singles, warmup),
                "torchscript": _latencies_us(lambda x: scripted(*x), singles, warmup),
            }
        names = [INPUT_NAME, STATE_INPUT_NAME][: len(singles[0])]
        feeds = [dict(zip(names, (t.numpy() for t in x), strict=True)) for x in singles]
        times["onnxruntime"] = _latencies_us(lambda f: session.run(None, f), feeds, warmup)
    finally:
        torch.set_num_threads(threads)
    return {
        "phase": phase,
        "source": src,
        "calls": calls,
        "threads": 1,
        "latency_us": {
            name: {"p50": float(np.percentile(t, 50)), "p99": float(np.percentile(t, 99))}
            for name, t in times.items()
        },
    }


# --------------------------------------------------------------------------------------
# Threads
# --------------------------------------------------------------------------------------


def _filled_replay(cfg: RecipeConfig, obs_dim: int, act_dim: int, rows: int) -> Any:
    """The recipe's replay buffer holding `rows` random transitions (the learner's timing
    does not depend on the values)."""
    rb = make_replay_buffer(cfg)
    rb.extend(random_transitions(rows, obs_dim, act_dim, torch.Generator().manual_seed(0)))
    return rb


def bench_threads(
    phase: str = "insert",
    recipe: RecipeConfig | None = None,
    threads: Sequence[int] = (1, 2),
    repeats: int = 3,
    pretrain_steps: int = 100,
    updates: int = 30,
    episodes: int = 2,
    seed: int = 0,
) -> dict[str, Any]:
    """Seconds per unit of each training stage at each intra-op thread count in `threads`:

    - `pretrain`: one pretraining step (`pegrl.agents.pretrain.pretrain`: an Adam step of
      the actor and one of each twin critic at `train.pretrain.batch_size`), over
      `pretrain_steps` steps;
    - `learn`: one learner update as the training loop does it (sample the recipe's
      replay buffer at `train.replay.batch_size`, `TD3Updater.update`, write the
      priorities back), over `updates` updates;
    - `learn_collecting`: the same while a second thread steps an env with a copy of the
      actor, as `pegrl.train.collector.BackgroundCollector` does during training (the
      learner then shares the cores with the physics);
    - `eval`: one agent step of deterministic evaluation episodes of the pretrained actor
      (`run_episodes`), over `episodes` episodes.

    Each repeat times every stage at every count, the counts in alternating order, so a
    change in the machine's load hits all of them alike; the figures are the mean, the
    median, the best and the worst over `repeats`, with the load average before and
    after. `best_threads` is, per stage, the count with the lowest mean: the expected
    time, which counts the rounds where another process took a core (there, with two
    threads on two cores, every op waits for the descheduled thread).
    """
    check_phase(phase)
    cfg = with_overrides(recipe or load_recipe(), {"phase": phase})
    env = make_env(phase, cfg, seed=seed)
    obs_dim = env.observation_spec["observation"].shape[-1]
    action_spec = env.action_spec
    act_dim = action_spec.shape[-1]
    actor = make_actor(cfg, obs_dim, action_spec)
    critics = nn.ModuleList([make_critic(cfg, obs_dim, act_dim) for _ in range(2)])
    pcfg = with_overrides(
        cfg,
        {
            "train.pretrain.steps": pretrain_steps,
            "train.pretrain.samples": max(cfg.train.pretrain.batch_size * 20, 5000),
        },
    )
    parts = int(cfg.train.pretrain.actor) + int(cfg.train.pretrain.critic)
    gen = torch.Generator().manual_seed(seed)
    pretrain(pcfg, phase, actor, list(critics), gen)  # warm-up; the eval actor is pretrained
    updater = make_updater(cfg, actor, critics, action_spec)
    rb = _filled_replay(cfg, obs_dim, act_dim, max(4 * cfg.train.replay.batch_size, 4096))
    max_steps = cfg.phase_config(phase).max_steps

    def time_pretrain() -> float:
        t0 = time.perf_counter()
        pretrain(pcfg, phase, actor, list(critics), gen)
        return (time.perf_counter() - t0) / pretrain_steps

    def time_learn() -> float:
        t0 = time.perf_counter()
        for _ in range(updates):
            updater.update_from(rb)
        return (time.perf_counter() - t0) / updates

    collect_env = make_env(phase, cfg, seed=seed + 1)
    collect_actor = copy.deepcopy(actor)

    def time_learn_collecting() -> float:
        stop = threading.Event()

        def collect() -> None:
            with torch.no_grad():
                while not stop.is_set():
                    collect_env.rollout(20, collect_actor, break_when_any_done=False)

        thread = threading.Thread(target=collect, daemon=True)
        thread.start()
        try:
            time.sleep(0.05)  # the collector is stepping before the timing starts
            return time_learn()
        finally:
            stop.set()
            thread.join()

    def time_eval() -> float:
        t0 = time.perf_counter()
        records = run_episodes(env, actor, episodes, seed, max_steps)
        return (time.perf_counter() - t0) / sum(r.steps for r in records)

    stages: dict[str, Callable[[], float]] = {
        "pretrain": time_pretrain,
        "learn": time_learn,
        "learn_collecting": time_learn_collecting,
        "eval": time_eval,
    }
    for fn in stages.values():  # warm-up at the first count
        with torch_threads(threads[0]):
            fn()
    samples: dict[str, dict[int, list[float]]] = {k: {t: [] for t in threads} for k in stages}
    load_before = os.getloadavg()
    t_start = time.time()
    for r in range(repeats):
        order = list(threads) if r % 2 == 0 else list(reversed(threads))
        for name, fn in stages.items():
            for t in order:
                with torch_threads(t):
                    samples[name][t].append(fn())
    env.close()
    collect_env.close()
    figures = {
        name: {
            str(t): {
                "mean_s": statistics.fmean(v),
                "median_s": statistics.median(v),
                "best_s": min(v),
                "worst_s": max(v),
                "all_s": v,
            }
            for t, v in per.items()
        }
        for name, per in samples.items()
    }
    best = {
        name: min(threads, key=lambda t, per=per: statistics.fmean(per[t]))
        for name, per in samples.items()
    }
    return {
        "phase": phase,
        "recipe": cfg.name,
        "threads": list(threads),
        "repeats": repeats,
        "units": {
            "pretrain": f"per pretraining step (batch {cfg.train.pretrain.batch_size}, "
            f"{parts} regressions)",
            "learn": f"per learner update (batch {cfg.train.replay.batch_size})",
            "learn_collecting": f"per learner update (batch {cfg.train.replay.batch_size}) "
            "with a collector thread stepping the env",
            "eval": "per evaluation agent step",
        },
        "sizes": {
            "pretrain_steps": pretrain_steps,
            "updates": updates,
            "episodes": episodes,
            "actor_hidden": list(cfg.train.network.actor_hidden),
            "critic_hidden": list(cfg.train.network.critic_hidden),
        },
        "figures": figures,
        "best_threads": best,
        **_machine_context(load_before, t_start),
        "torch": torch.__version__,
    }


def _cpu_seconds(pids: Sequence[int]) -> float:
    """CPU seconds (user + system) used so far by this process and the processes `pids`."""
    total = time.process_time()
    tick = os.sysconf("SC_CLK_TCK")
    for pid in pids:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / tick  # utime, stime (fields 14, 15)
    return total


def _time_collector(
    cfg: RecipeConfig, actor: nn.Module, workers: int, batches: int, seed: int
) -> dict[str, Any]:
    """`bench_collector`'s figures for one worker count."""
    wcfg = with_overrides(cfg, {"train.collector.workers": workers})
    cc = wcfg.train.collector
    explore = make_exploration_policy(
        wcfg, copy.deepcopy(actor), torch.Generator().manual_seed(seed)
    )
    remote = workers > 1 or cc.backend != "local"
    t0 = time.perf_counter()
    collector = make_collector(wcfg, explore, (batches + 1) * cc.frames_per_batch, session=0)
    try:
        batch_iter = iter(collector)
        next(batch_iter)  # start-up and the first episode's reset
        startup = time.perf_counter() - t0
        pids = [p.pid for p in getattr(collector, "procs", [])]  # local worker processes
        cpu0, t1 = _cpu_seconds(pids), time.perf_counter()
        collected = 0
        for _ in range(batches):
            if remote:
                collector.update_policy_weights_(worker_weights(explore))
            collected += next(batch_iter).numel()
        seconds, cpu = time.perf_counter() - t1, _cpu_seconds(pids) - cpu0
    finally:
        collector.shutdown()
    return {
        "workers": workers,
        "frames": collected,
        "seconds": seconds,
        "frames_per_s": collected / seconds,
        # CPU time of this process and the local workers: the cost of a frame whatever
        # else the machine runs (Ray actors are not counted: None)
        "cpu_ms_per_frame": 1e3 * cpu / collected if cc.backend == "local" else None,
        "startup_s": startup,
    }


def bench_collector(
    recipe: RecipeConfig | None = None,
    workers: Sequence[int] = (1, 2),
    frames: int = 2000,
    seed: int = 0,
) -> dict[str, Any]:
    """Collection alone, frames/s against the number of collector workers (docs/scaling.md).

    For each count in `workers`, the trainer's own collector (`pegrl.train.factories.
    make_collector` on the recipe with `train.collector.workers` set, on the recipe's
    `train.collector.backend`) with the trainer's guided exploration policy (a fresh actor,
    the recipe's epsilon) collects `frames` steps (whole batches) after one warm-up batch,
    at `train.threads` torch threads as in training; before every batch the weights go to
    the workers as in training (`update_policy_weights_`), so the figure includes the
    weight sync. Nothing learns: this is the collection ceiling, what a learner fast
    enough would be fed. `startup_s` is the time to build the collector and collect its
    first batch (worker start-up included); `cpu_ms_per_frame` the CPU time a frame cost
    (this process and the local workers): on a shared machine frames/s follows the share
    of the cores the run gets, the CPU cost per frame much less."""
    cfg = recipe or load_recipe()
    batches = max(1, -(-frames // cfg.train.collector.frames_per_batch))
    env = make_env(cfg.phase, cfg, seed=seed)
    actor = make_actor(cfg, env.observation_spec["observation"].shape[-1], env.action_spec)
    env.close()
    load_before = os.getloadavg()
    t_start = time.time()
    figures = []
    for count in workers:
        with torch_threads(cfg.train.threads):  # as the training loop collects
            figures.append(_time_collector(cfg, actor, int(count), batches, seed))
    for f in figures:
        f["speedup"] = f["frames_per_s"] / figures[0]["frames_per_s"]
    return {
        "phase": cfg.phase,
        "recipe": cfg.name,
        "backend": cfg.train.collector.backend,
        "frames_per_batch": cfg.train.collector.frames_per_batch,
        "epsilon": cfg.train.guidance.epsilon,
        "figures": figures,
        **_machine_context(load_before, t_start),
    }
