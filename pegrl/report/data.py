"""Reading run folders back for the report: nothing here measures or formats.

Every reader returns what is on disk or says it is absent (None, empty); it never
estimates a missing result, so the report can say "not run" (method §7).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from omegaconf import OmegaConf

from pegrl.config import load_recipe
from pegrl.errors import PegrlError
from pegrl.runs.folder import CONFIG_FILE, FINAL_EVAL_FILE, METRICS_FILE, read_metrics
from pegrl.runs.results import read_log

CURVES: dict[str, tuple[str, str]] = {
    "completion": ("eval/completion_rate", "completion rate (%)"),
    "reward": ("eval/mean_reward_per_step", "mean reward per step (-)"),
    "steps": ("eval/steps_to_complete", "steps to complete (steps of 5 ms)"),
}
"""Curve name -> (metrics.csv key, axis label): the annealing tests' curves of the
paper's Figs. 4-7."""
COMPLETIONS_KEY = "eval/completions"
DEFAULT_GUIDE_JSON = "guide-insert/robustness/guide.json"
"""The guide evaluation under `runs_dir` (`make guide-eval`)."""
ROBUSTNESS_JSON = Path("robustness") / "actor.json"
"""A run's robustness result (`pegrl eval RUN --noise ...`), relative to the run folder."""
TRACE_COLUMNS = ("step", "time_s", "fx_n", "fy_n", "fz_n", "pz_mm")
"""The header of a force-trace CSV as `pegrl eval --noise` writes it (one assembly)."""
BUDGET_KEYS = (
    "train.collector.total_frames",
    "train.replay.batch_size",
    "train.collector.sync",
    "train.guidance.test_every_episodes",
    "train.eval.episodes",
)
"""The recipe values that set a run's budget, listed in the report per distinct setting."""
MIN_EVAL_EPISODES = 20
"""A final (or noise) evaluation on fewer episodes decides no claim (method §7)."""


@dataclass(frozen=True)
class Budget:
    """What a run was trained and evaluated with, read from its files (None: not there)."""

    frames: int | None = None
    """Training frames reached: the final evaluation's `frames`, else the last metrics step."""
    total_frames: int | None = None
    """`train.collector.total_frames` of its config.yaml."""
    batch_size: int | None = None
    """`train.replay.batch_size` of its config.yaml."""
    eval_episodes: int | None = None
    """Episodes of its final evaluation (None while unfinished)."""


@dataclass(frozen=True)
class RecipeBudget:
    """The budget a variant's recipe sets, against which its runs are checked."""

    total_frames: int
    batch_size: int


def recipe_budget(recipe: Path) -> RecipeBudget | None:
    """The total frames and batch size of a recipe file; None without the file."""
    if not recipe.is_file():
        return None
    cfg = load_recipe(recipe)
    return RecipeBudget(cfg.train.collector.total_frames, cfg.train.replay.batch_size)


@dataclass
class Run:
    """One ablation run folder, read back."""

    variant: str
    seed: int
    path: Path
    curves: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    """metrics.csv key -> (steps, values), one entry per test, resumed sessions deduped."""
    final: dict[str, Any] | None = None
    """final_eval.json, None while the run is unfinished."""
    max_step: int = 0
    """Largest `step` in metrics.csv (training steps reached)."""
    budget: Budget = field(default_factory=Budget)
    """What it was trained and evaluated with."""

    @property
    def name(self) -> str:
        return self.path.name


@dataclass
class RobustnessResult:
    """A full-method run's robustness JSON (`pegrl eval RUN --noise ...`, method §7 noise
    experiments: the paper's Figs. 9, 10)."""

    seed: int
    folder: Path
    """The folder holding the JSON and its force traces."""
    data: dict[str, Any]
    """The JSON as written; `data["settings"]` lists one result per noise setting."""

    @property
    def settings(self) -> list[dict[str, Any]]:
        return self.data["settings"]


def _dedup_series(rows: list[tuple[int, float]]) -> tuple[np.ndarray, np.ndarray]:
    """Rows in file order; a resumed session re-logs steps after its checkpoint, so a row at
    a step not above the previous one replaces the rows from that step on."""
    out: list[tuple[int, float]] = []
    for step, value in rows:
        while out and out[-1][0] >= step:
            out.pop()
        out.append((step, value))
    return np.array([s for s, _ in out], dtype=float), np.array([v for _, v in out], dtype=float)


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except ValueError:
        raise PegrlError(f"{path}: not valid JSON") from None


def load_run(variant: str, seed: int, path: Path, also: Callable[[str], bool] | None = None) -> Run:
    """Read `path/metrics.csv` (the curve keys, and every key for which `also(key)` is
    true) and `path/final_eval.json`."""
    run = Run(variant, seed, path)
    wanted = {key for key, _ in CURVES.values()} | {COMPLETIONS_KEY}
    series: dict[str, list[tuple[int, float]]] = {k: [] for k in wanted}
    metrics = path / METRICS_FILE
    if metrics.is_file():
        try:
            rows = read_metrics(metrics)
        except (KeyError, ValueError) as exc:
            raise PegrlError(f"{metrics}: not a pegrl metrics file ({exc})") from None
        for row in rows:
            run.max_step = max(run.max_step, row["step"])
            if row["key"] in series or (also is not None and also(row["key"])):
                series.setdefault(row["key"], []).append((row["step"], row["value"]))
    run.curves = {k: _dedup_series(v) for k, v in series.items()}
    final = path / FINAL_EVAL_FILE
    if final.is_file():
        run.final = _read_json(final)
    run.budget = read_budget(run)
    return run


def _read_config(path: Path) -> Any:
    """A run's config.yaml as an OmegaConf tree (None: missing or unreadable)."""
    try:
        return OmegaConf.create(yaml.safe_load((path / CONFIG_FILE).read_text()) or {})
    except (OSError, yaml.YAMLError, ValueError):
        return None


def read_budget(run: Run) -> Budget:
    """The run's `Budget` from its config.yaml, final_eval.json and metrics."""
    cfg = _read_config(run.path)

    def key(name: str) -> int | None:
        value = None if cfg is None else OmegaConf.select(cfg, name, default=None)
        return value if isinstance(value, int) else None

    final = run.final or {}
    frames = final.get("frames") if isinstance(final.get("frames"), int) else None
    episodes = final.get("episodes") if isinstance(final.get("episodes"), int) else None
    return Budget(
        frames if frames is not None else (run.max_step or None),
        key("train.collector.total_frames"),
        key("train.replay.batch_size"),
        episodes,
    )


def find_runs(dirs: Sequence[Path], variant: str) -> list[Run]:
    """The runs `abl-<variant>-s<seed>` in `dirs`, by seed; where two folders hold the same
    run name, the first of `dirs` wins (results/ before runs/)."""
    pattern = re.compile(rf"^abl-{re.escape(variant)}-s(\d+)$")
    found: dict[str, Run] = {}
    for folder in dirs:
        if not folder.is_dir():
            continue
        for p in sorted(folder.iterdir()):
            m = pattern.match(p.name)
            if m and p.is_dir() and p.name not in found:
                found[p.name] = load_run(variant, int(m.group(1)), p)
    return sorted(found.values(), key=lambda r: r.seed)


def load_guide_steps(path: Path) -> float | None:
    """The guide's mean steps to complete from a guide evaluation JSON (robustness format:
    the `none` setting; else a top-level `mean_steps`): None without the file (or without
    a noise-free result), NaN when the guide completed no episode."""
    if not path.is_file():
        return None
    data = _read_json(path)
    if isinstance(data, dict) and "settings" in data:
        for s in data["settings"]:
            if s.get("setting") == "none":
                steps = s.get("mean_steps")
                return math.nan if steps is None else float(steps)
        return None
    if not isinstance(data, dict) or "mean_steps" not in data:
        return None
    return math.nan if data["mean_steps"] is None else float(data["mean_steps"])


def robustness_results(runs: list[Run]) -> list[RobustnessResult]:
    """The robustness results of `runs` (the full method's, by seed) that have one."""
    out = []
    for r in runs:
        p = r.path / ROBUSTNESS_JSON
        if p.is_file():
            out.append(RobustnessResult(r.seed, p.parent, _read_json(p)))
    return out


def read_settings(path: Path) -> dict[str, dict[str, Any]]:
    """setting label -> result of a robustness JSON (`pegrl eval ... --noise`); {} if none."""
    return read_robustness(path)[0]


def read_robustness(path: Path) -> tuple[dict[str, dict[str, Any]], str | None]:
    """A robustness JSON (`pegrl eval SRC --noise`) read once: its settings (setting label
    -> result; {} if there is no file) and the policy source it names (None if none)."""
    if not path.is_file():
        return {}, None
    try:
        data = json.loads(path.read_text())
        settings = {s["setting"]: s for s in data["settings"]}
    except (ValueError, KeyError, TypeError):
        raise PegrlError(f"{path}: not a robustness result (pegrl eval --noise)") from None
    source = data.get("source")
    return settings, str(source) if source else None


def read_trace(path: str | Path) -> dict[str, np.ndarray]:
    """A force-trace CSV (`TRACE_COLUMNS`) as {column: float array}.

    Read here rather than through the evaluation package: the report only reads what the
    evaluation wrote, and so stays independent of it."""
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=float)
    data = np.atleast_1d(data)
    return {name: np.asarray(data[name], dtype=float) for name in data.dtype.names or ()}


def read_launch_log(results_dir: Path) -> list[dict[str, Any]]:
    """The records the ablation driver appended to `results_dir/driver-log.jsonl`
    (`pegrl.runs.results.read_log`): sessions (machine, command line) and runs."""
    return read_log(results_dir)


def read_budgets(runs: dict[str, list[Run]]) -> dict[tuple[Any, ...], list[str]]:
    """Distinct budgets (the `BUDGET_KEYS` values of each run's config.yaml, None where a
    key is unset) -> the names of the runs trained with it; runs without a readable
    config.yaml are left out."""
    budgets: dict[tuple[Any, ...], list[str]] = {}
    for variant_runs in runs.values():
        for r in variant_runs:
            cfg = _read_config(r.path)
            if cfg is None:
                continue
            values = tuple(OmegaConf.select(cfg, key, default=None) for key in BUDGET_KEYS)
            budgets.setdefault(values, []).append(r.name)
    return budgets
