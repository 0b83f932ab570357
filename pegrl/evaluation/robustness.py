"""Robustness evaluation (method §7 last row, paper Figs. 9-10): a policy under control,
force-sensor or torque-sensor noise.

    pegrl eval runs/abl-full-s0 --noise gaussian:control:0.1 uniform:force:0.5 bias:torque:0.05
    pegrl eval runs/abl-full-s0 --noise-sweep gaussian:force:0,1,2,5
    pegrl eval recipes/paper/insert.yaml --guide --episodes 2 --set insert.max_steps=40

A noise spec is `KIND:TARGET:LEVEL`:

| part   | values                                                                        |
|--------|-------------------------------------------------------------------------------|
| KIND   | `gaussian` (std), `uniform` (half width), `bias` (constant offset)            |
| TARGET | `control`: the commanded action, `env.action_noise`, normalised action units  |
|        | (1 = full speed: 50 mm/s, 0.2 rad/s by default), clipped to [-1, 1];          |
|        | `force`: Fx, Fy, Fz of the observation, `env.force_noise`, N;                 |
|        | `torque`: Tx, Ty of the observation, `env.torque_noise`, N m;                 |
|        | `ft`: both groups with the same number (N on the forces, N m on the torques:  |
|        | a 1 N bias is small, a 1 N m torque bias is not), as before they were apart  |
| LEVEL  | a number (>= 0 for gaussian and uniform)                                      |

Several specs joined by `+` act together as one setting (`gaussian:force:1+bias:torque:0.05`).
A sweep `KIND:TARGET:L1,L2,...` is one setting per level. Each setting is evaluated
separately, from the run's recipe with its control, force and torque noise zeroed and then
the setting's values set (so `none`, always evaluated first, means no control, force or
torque noise).
The env's own noise transforms (`pegrl.envs.transforms`, method §3) do the work; the forces
reported are the true contact forces (the env's raw `force` key), not the noisy readings.

Per setting: success_rate, wilson_low, mean_steps (successful episodes), peak_force_n
(largest |F| over all steps), rms_force_n (RMS of |F| over all steps of all episodes),
force_fluctuation_n (RMS of the step-to-step change of the force vector: how much the
contact force fluctuates), mean_abs_force_n, mean_reward_per_step, aborts. One force
trace per setting (the first successful episode, else the first) is written as CSV
`step,time_s,fx_n,fy_n,fz_n,pz_mm` to `OUT/robustness/<policy>-<setting>.csv`, and all
figures to `OUT/robustness/<policy>.json` (merged by setting with an earlier file). OUT is
the run folder (or `--out`; for a recipe file with `--guide`, `runs/guide-<name>`).
"""

from __future__ import annotations

import contextlib
import csv
import functools
import io
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tensordict import TensorDictBase

from pegrl.config import RecipeConfig, with_overrides
from pegrl.core.dispatch import HERE, Placement, dispatch
from pegrl.core.threads import torch_threads
from pegrl.envs.factory import make_env
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import episode_record, rollout_episode, summarize
from pegrl.io import atomic_write_json, atomic_write_text, portable_text

KINDS: dict[str, str] = {
    "gaussian": "gaussian_std",
    "uniform": "uniform_half_width",
    "bias": "bias",
}
"""Noise kind -> `NoiseConfig` field."""
TARGETS: dict[str, tuple[str, ...]] = {
    "control": ("action_noise",),
    "force": ("force_noise",),
    "torque": ("torque_noise",),
    "ft": ("force_noise", "torque_noise"),
}
"""Noise target -> the `EnvConfig` noise group(s) it sets."""
TARGET_TRANSFORM: dict[str, str] = {
    "control": "action_noise",
    "force": "sensor_noise",
    "torque": "sensor_noise",
    "ft": "sensor_noise",
}
"""Noise target -> the `env.transforms` entry that applies it."""
UNITS: dict[str, str] = {
    "control": "normalised action units (1 = full speed), clipped to [-1, 1]",
    "force": "N on Fx, Fy, Fz",
    "torque": "N m on Tx, Ty",
    "ft": "the same number in N on Fx, Fy, Fz and in N m on Tx, Ty",
}
ROBUSTNESS_DIR = "robustness"
TRACE_HEADER = ["step", "time_s", "fx_n", "fy_n", "fz_n", "pz_mm"]


@dataclass(frozen=True)
class NoiseSpec:
    """One noise value: `kind` on `target` at `level` (see the module table)."""

    kind: str
    target: str
    level: float

    @property
    def keys(self) -> tuple[str, ...]:
        """The recipe keys it sets, e.g. `("env.force_noise.gaussian_std",)`; `ft` sets
        the force and the torque group's."""
        return tuple(f"env.{group}.{KINDS[self.kind]}" for group in TARGETS[self.target])

    @property
    def label(self) -> str:
        return f"{self.kind}-{self.target}-{self.level:g}"

    @property
    def text(self) -> str:
        return f"{self.kind}:{self.target}:{self.level:g}"


@dataclass(frozen=True)
class NoiseSetting:
    """Noise values that act together (no specs: the noise-free baseline `none`)."""

    specs: tuple[NoiseSpec, ...] = ()

    @property
    def label(self) -> str:
        active = [s for s in self.specs if s.level != 0]
        return "+".join(s.label for s in active) if active else "none"

    def overrides(self) -> dict[str, float]:
        return {key: s.level for s in self.specs for key in s.keys}


def _parse_level(text: str, spec: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise PegrlError(f"noise spec {spec!r}: level {text!r} is not a number") from None
    if not math.isfinite(value):
        raise PegrlError(f"noise spec {spec!r}: level must be finite, got {text!r}")
    return value


def _parse_parts(text: str) -> tuple[str, str, str]:
    parts = text.strip().split(":")
    if len(parts) != 3 or not all(parts):
        raise PegrlError(
            f"noise spec {text!r} must look like KIND:TARGET:LEVEL, e.g. gaussian:force:1"
        )
    kind, target, level = (p.strip() for p in parts)
    if kind not in KINDS:
        raise PegrlError(f"noise spec {text!r}: unknown kind {kind!r} (expected {'|'.join(KINDS)})")
    if target not in TARGETS:
        raise PegrlError(
            f"noise spec {text!r}: unknown target {target!r} (expected {'|'.join(TARGETS)})"
        )
    return kind, target, level


def _make_spec(kind: str, target: str, level: float, text: str) -> NoiseSpec:
    if kind != "bias" and level < 0:
        raise PegrlError(f"noise spec {text!r}: {kind} level must be >= 0, got {level:g}")
    return NoiseSpec(kind, target, level)


def parse_noise_spec(text: str) -> NoiseSpec:
    """`KIND:TARGET:LEVEL` -> `NoiseSpec`; a one-line `PegrlError` naming a bad spec."""
    kind, target, level = _parse_parts(text)
    return _make_spec(kind, target, _parse_level(level, text), text)


def parse_noise_setting(text: str) -> NoiseSetting:
    """Specs joined by `+` -> one `NoiseSetting` (each recipe key at most once: `ft`
    overlaps `force` and `torque`)."""
    specs = tuple(parse_noise_spec(part) for part in text.split("+"))
    keys = [key for s in specs for key in s.keys]
    twice = sorted({key for key in keys if keys.count(key) > 1})
    if twice:
        raise PegrlError(f"noise setting {text!r} sets {', '.join(twice)} twice")
    return NoiseSetting(specs)


def parse_noise_sweep(text: str) -> list[NoiseSetting]:
    """`KIND:TARGET:L1,L2,...` -> one setting per level, in the given order."""
    kind, target, levels = _parse_parts(text)
    values = [_parse_level(v.strip(), text) for v in levels.split(",")]
    return [NoiseSetting((_make_spec(kind, target, v, text),)) for v in values]


def build_settings(
    noise: list[str] | None = None, sweeps: list[str] | None = None
) -> list[NoiseSetting]:
    """The settings to evaluate: `none` first, then `--noise` settings, then sweep levels;
    duplicates (by label, so a 0 level is `none`) dropped."""
    settings = [NoiseSetting()]
    settings += [parse_noise_setting(t) for t in (noise or [])]
    for text in sweeps or []:
        settings += parse_noise_sweep(text)
    seen: set[str] = set()
    out = []
    for s in settings:
        if s.label not in seen:
            seen.add(s.label)
            out.append(s)
    return out


def setting_recipe(cfg: RecipeConfig, setting: NoiseSetting) -> RecipeConfig:
    """`cfg` with control, force and torque noise zeroed, then `setting`'s values applied."""
    groups = dict.fromkeys(group for groups in TARGETS.values() for group in groups)
    zero = {f"env.{group}.{field}": 0.0 for group in groups for field in KINDS.values()}
    for spec in setting.specs:
        transform = TARGET_TRANSFORM[spec.target]
        if spec.level != 0 and transform not in cfg.env.transforms:
            raise PegrlError(
                f"noise spec {spec.text!r} needs {transform!r} in env.transforms "
                f"(the recipe has {', '.join(cfg.env.transforms)})"
            )
    return with_overrides(cfg, {**zero, **setting.overrides()})


# --------------------------------------------------------------------------------------
# Evaluation
# --------------------------------------------------------------------------------------


def _forces(td: TensorDictBase) -> np.ndarray:
    """(steps, 3) true contact force Fx, Fy, Fz (N) of a rollout."""
    return td["next", "force"].reshape(-1, 3).double().cpu().numpy()


def evaluate_setting(
    cfg: RecipeConfig,
    setting: NoiseSetting,
    actor: Any | None,
    episodes: int,
    seed: int,
) -> tuple[dict[str, Any], list[list[float]]]:
    """Evaluate `actor` (None: the guide) for `episodes` episodes under `setting`.

    Returns the setting's figures and the force-trace rows (`TRACE_HEADER`) of one episode
    (the first successful one, else the first). A setting is a unit of `pegrl.core.dispatch`:
    its figures depend on the recipe, the setting and the seeds alone, not on where it runs.
    """
    scfg = setting_recipe(cfg, setting)
    with (
        torch_threads(scfg.train.eval.threads),  # the same wherever the setting runs
        contextlib.closing(make_env(scfg.phase, recipe=scfg, seed=seed)) as env,
    ):
        pc = scfg.phase_config()
        policy = GuidePolicy.from_env(env) if actor is None else actor
        records, trace_td, trace_seed, trace_success = [], None, seed, False
        sq_sum, n_steps, d_sq_sum, n_diffs = 0.0, 0, 0.0, 0
        for i in range(episodes):
            td = rollout_episode(env, policy, seed + i, pc.max_steps)
            s = episode_record(td, seed + i)
            records.append(s)
            f = _forces(td)
            sq_sum += float((f**2).sum())
            n_steps += f.shape[0]
            if f.shape[0] > 1:
                d_sq_sum += float((np.diff(f, axis=0) ** 2).sum())
                n_diffs += f.shape[0] - 1
            if trace_td is None or (s.success and not trace_success):
                trace_td, trace_seed, trace_success = td, seed + i, s.success
    out = summarize(records)
    # each episode's peak step-mean |F|: what the report's peak-ratio interval is built on
    out["episode_peak_force_n"] = [r.peak_force_n for r in records]
    out["rms_force_n"] = math.sqrt(sq_sum / max(n_steps, 1))
    out["force_fluctuation_n"] = math.sqrt(d_sq_sum / n_diffs) if n_diffs else 0.0
    out["setting"] = setting.label
    out["noise"] = [
        {
            "kind": s.kind,
            "target": s.target,
            "level": s.level,
            "keys": list(s.keys),
            "unit": UNITS[s.target],
        }
        for s in setting.specs
        if s.level != 0
    ]
    out["seed"] = seed
    out["max_steps"] = pc.max_steps
    f = _forces(trace_td)
    pz = trace_td["next", "position"].reshape(-1, 3)[:, 2].double().cpu().numpy()
    dt = pc.control_period
    rows = [
        [k + 1, (k + 1) * dt, float(f[k, 0]), float(f[k, 1]), float(f[k, 2]), 1e3 * float(pz[k])]
        for k in range(f.shape[0])
    ]
    out["trace_seed"] = trace_seed
    out["trace_success"] = trace_success
    return out, rows


def write_trace(path: Path, rows: list[list[float]]) -> None:
    """The force trace as CSV (`TRACE_HEADER`), atomically."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(TRACE_HEADER)
    for r in rows:
        w.writerow([int(r[0]), *(f"{v:.6g}" for v in r[1:])])
    atomic_write_text(path, buf.getvalue())


def read_trace(path: str | Path) -> dict[str, np.ndarray]:
    """A trace CSV as {column: float array}."""
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=float)
    data = np.atleast_1d(data)
    return {name: np.asarray(data[name], dtype=float) for name in data.dtype.names or ()}


def run_robustness(
    cfg: RecipeConfig,
    actor: Any | None,
    settings: list[NoiseSetting],
    episodes: int,
    seed: int,
    out_dir: str | Path,
    source: str,
    progress: bool = True,
    placement: Placement = HERE,
    resume: bool = False,
) -> dict[str, Any]:
    """Evaluate every setting where `placement` says (`pegrl.core.dispatch`: this process, local
    workers, Ray tasks; one unit per setting), write one trace per setting and the merged
    JSON (`out_dir`/robustness/<policy>.json, merged by setting with an earlier file) as
    each setting comes back, so that an interrupted evaluation keeps what it finished;
    with `resume`, settings the JSON already holds on the same `seed` and `episodes` are
    not evaluated again (listed under "resumed" in the result). `progress` prints one line
    per setting on stderr and shows the settings done (`pegrl.core.progress.Progress`: a bar on
    a terminal, a log line every 30 s otherwise)."""
    policy = "guide" if actor is None else "actor"
    folder = Path(out_dir) / ROBUSTNESS_DIR
    folder.mkdir(parents=True, exist_ok=True)
    json_path = folder / f"{policy}.json"
    previous: dict[str, Any] = {}
    if json_path.is_file():
        try:
            previous = {s["setting"]: s for s in json.loads(json_path.read_text())["settings"]}
        except (ValueError, KeyError, TypeError):
            previous = {}
    resumed = [
        s.label
        for s in settings
        if resume
        and s.label in previous
        and (previous[s.label].get("seed"), previous[s.label].get("episodes")) == (seed, episodes)
    ]
    todo = [s for s in settings if s.label not in resumed]
    before = list(previous)  # an earlier file's settings keep their places

    def write() -> dict[str, Any]:
        # new settings after those, in the settings' order, whatever ended first
        labels = [*before, *(s.label for s in settings if s.label in previous)]
        result = {
            "policy": policy,
            "source": portable_text(source),
            "phase": cfg.phase,
            "units": UNITS,
            "settings": [previous[k] for k in dict.fromkeys(labels)],
        }
        atomic_write_json(json_path, result)
        return result

    def gather(i: int, evaluated: tuple[dict[str, Any], list[list[float]]]) -> dict[str, Any]:
        summary, rows = evaluated
        trace = folder / f"{policy}-{todo[i].label}.csv"
        write_trace(trace, rows)
        summary["trace"] = trace.name
        previous[todo[i].label] = summary
        write()
        if progress:
            print(format_setting(summary), file=sys.stderr, flush=True)
        return {"success_rate": summary["success_rate"]}

    evaluate = functools.partial(evaluate_setting, cfg, actor=actor, episodes=episodes, seed=seed)
    names = [f"setting {s.label}" for s in todo]
    # gather stores and writes every setting as it ends
    dispatch(
        evaluate, todo, names, placement, desc="robustness", unit="setting",
        on_result=gather, progress=None if progress else False,
    )  # fmt: skip
    result = write()
    result["path"] = str(json_path)
    result["resumed"] = resumed
    return result


def format_setting(s: dict[str, Any]) -> str:
    """One line of a setting's figures."""
    steps = "-" if s["mean_steps"] is None else f"{s['mean_steps']:.1f}"
    return (
        f"{s['setting']:>28}: success {s['success_rate']:.3f} ({s['episodes']} ep), "
        f"mean steps {steps}, peak |F| {s['peak_force_n']:.2f} N, "
        f"RMS |F| {s['rms_force_n']:.2f} N, fluctuation {s['force_fluctuation_n']:.2f} N"
    )
