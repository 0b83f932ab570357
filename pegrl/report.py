"""`pegrl report`: docs/report.md and docs/figures/*.png from existing runs (no training).

Inputs, all optional (whatever is missing is reported as "not run", never estimated):

- ablation runs `runs/abl-<variant>-s<seed>/` (`pegrl ablations`): `metrics.csv` (the
  annealing tests' `eval/completion_rate`, `eval/mean_reward_per_step`,
  `eval/steps_to_complete`, `eval/completions` rows, x-axis `step` = training environment
  steps) and `final_eval.json`;
- robustness results `runs/abl-full-s<seed>/robustness/actor.json` and their force traces
  (`pegrl eval RUN --noise ...`, pegrl.robustness);
- a guide evaluation JSON (default `runs/guide-insert/robustness/guide.json`, written by
  `pegrl eval recipes/insert.yaml --guide --out runs/guide-insert`; a `pegrl guide --json`
  or `pegrl eval --json` output with a top-level `mean_steps` works too);
- `runs/ablations.log` (the commands the driver launched and their machine).

Figures (matplotlib Agg, PNG), like the paper's:

- `<variant>-curves.png` (Figs. 4-7): completion rate, mean reward per step and steps to
  complete of the annealing tests against training steps; the mean over seeds with a
  ±1 s.d. band and each seed as a thin line. Seeds test at different steps, so each seed's
  curve is held at its latest test (a step function) on the union of test steps, and
  a seed counts only up to its last test. The guide's mean steps are a dashed line.
- `forces-<setting>.png` (Figs. 8a, 9, 10): Fx, Fy, Fz over one assembly of the full
  method (lowest seed with robustness results), without noise and under each setting;
  `forces-guide.png` the guide's noise-free assembly when a guide trace exists.

The claims table has one row per SPEC §7 claim with the paper's figure, pegrl's measured
value (mean ± s.d. over seeds, n = seeds), the criterion applied and whether it holds.
"""

from __future__ import annotations

import json
import math
import re
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pegrl.errors import PegrlError

EXPERIMENTS: list[tuple[str, str, str]] = [
    ("full", "full method", "Fig. 4"),
    ("no-normret", "without the normalised return", "Fig. 5"),
    ("no-guidance", "without guidance", "Fig. 6"),
    ("no-pretrain", "without pretraining", "Fig. 7"),
    ("uniform-replay", "uniform replay (pegrl's own ablation)", "none"),
    ("paper-actor-loss", "the paper's actor loss, no guide anchor (pegrl's own)", "none"),
]
"""(variant, title, the paper's figure)."""

CURVES: dict[str, tuple[str, str]] = {
    "completion": ("eval/completion_rate", "completion rate (%)"),
    "reward": ("eval/mean_reward_per_step", "mean reward per step (-)"),
    "steps": ("eval/steps_to_complete", "steps to complete (steps of 5 ms)"),
}
"""Curve name -> (metrics.csv key, axis label)."""
COMPLETIONS_KEY = "eval/completions"
X_LABEL = "training steps (environment steps collected)"
DEFAULT_GUIDE_JSON = "guide-insert/robustness/guide.json"
NOT_RUN = "not run"

# Criteria applied to the paper's qualitative claims (stated in the report).
FULL_SUCCESS_MIN = 0.95
STEPS_VS_EARLY_MAX = 0.6  # paper: "half" (0.5)
STEPS_VS_GUIDE_MAX = 0.35  # paper: "a quarter" (0.25)
FEW_COMPLETIONS_MAX = 0.1  # "only a few": under 10% of test episodes
NO_GUIDANCE_WINDOW = 25_000
NO_PRETRAIN_WINDOW = 16_000
PEAK_RATIO_TOL = 0.25  # "peak force about unchanged": within +-25%
NOISE_SUCCESS_MIN = 0.9


# --------------------------------------------------------------------------------------
# Data
# --------------------------------------------------------------------------------------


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

    @property
    def name(self) -> str:
        return self.path.name


def _dedup_series(rows: list[tuple[int, float]]) -> tuple[np.ndarray, np.ndarray]:
    """Rows in file order; a resumed session re-logs steps after its checkpoint, so a row at
    a step not above the previous one replaces the rows from that step on."""
    out: list[tuple[int, float]] = []
    for step, value in rows:
        while out and out[-1][0] >= step:
            out.pop()
        out.append((step, value))
    return np.array([s for s, _ in out], dtype=float), np.array([v for _, v in out], dtype=float)


def load_run(variant: str, seed: int, path: Path) -> Run:
    """Read `path/metrics.csv` (the curve keys) and `path/final_eval.json`."""
    from pegrl.runs import FINAL_EVAL_FILE, METRICS_FILE, read_metrics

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
            if row["key"] in series:
                series[row["key"]].append((row["step"], row["value"]))
    run.curves = {k: _dedup_series(v) for k, v in series.items()}
    final = path / FINAL_EVAL_FILE
    if final.is_file():
        try:
            run.final = json.loads(final.read_text())
        except ValueError:
            raise PegrlError(f"{final}: not valid JSON") from None
    return run


def find_runs(runs_dir: Path, variant: str) -> list[Run]:
    """The runs `abl-<variant>-s<seed>` under `runs_dir`, by seed."""
    pattern = re.compile(rf"^abl-{re.escape(variant)}-s(\d+)$")
    found = []
    if runs_dir.is_dir():
        for p in runs_dir.iterdir():
            m = pattern.match(p.name)
            if m and p.is_dir():
                found.append(load_run(variant, int(m.group(1)), p))
    return sorted(found, key=lambda r: r.seed)


def held_on_grid(
    curves: Sequence[tuple[np.ndarray, np.ndarray]],
) -> tuple[np.ndarray, np.ndarray]:
    """Each curve held at its latest point on the union of their x values: (grid, values of
    shape [curves, grid]); NaN before a curve's first point and after its last."""
    xs = [c[0] for c in curves if len(c[0])]
    if not xs:
        return np.zeros(0), np.zeros((len(curves), 0))
    grid = np.unique(np.concatenate(xs))
    out = np.full((len(curves), grid.size), np.nan)
    for i, (x, y) in enumerate(curves):
        if not len(x):
            continue
        idx = np.searchsorted(x, grid, side="right") - 1
        ok = (idx >= 0) & (grid <= x[-1])
        out[i, ok] = y[idx[ok]]
    return grid, out


def mean_sd(values: Sequence[float]) -> tuple[float, float, int]:
    """Mean, sample s.d. (0 for one value) and count of the finite values."""
    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if arr.size == 0:
        return math.nan, math.nan, 0
    sd = float(arr.std(ddof=1)) if arr.size > 1 else 0.0
    return float(arr.mean()), sd, int(arr.size)


def fmt_mean_sd(values: Sequence[float], fmt: str = ".3g", unit: str = "") -> str:
    """`mean ± s.d. unit (n=k)`, or "not run" without values."""
    m, sd, n = mean_sd(values)
    if n == 0:
        return NOT_RUN
    u = f" {unit}" if unit else ""
    if n == 1:
        return f"{m:{fmt}}{u} (n=1)"
    return f"{m:{fmt}} ± {sd:{fmt}}{u} (n={n})"


def load_guide_steps(path: Path) -> float | None:
    """The guide's mean steps to complete from a guide evaluation JSON (robustness format:
    the `none` setting; else a top-level `mean_steps`): None without the file (or without
    a noise-free result), NaN when the guide completed no episode."""
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except ValueError:
        raise PegrlError(f"{path}: not valid JSON") from None
    if isinstance(data, dict) and "settings" in data:
        for s in data["settings"]:
            if s.get("setting") == "none":
                steps = s.get("mean_steps")
                return math.nan if steps is None else float(steps)
        return None
    if not isinstance(data, dict) or "mean_steps" not in data:
        return None
    return math.nan if data["mean_steps"] is None else float(data["mean_steps"])


# --------------------------------------------------------------------------------------
# Per-run measurements for the claims
# --------------------------------------------------------------------------------------


def first_completion_step(run: Run) -> float:
    """Training step of the first test with a completion (NaN if none)."""
    x, y = run.curves[CURVES["completion"][0]]
    hit = np.nonzero(y > 0)[0]
    return float(x[hit[0]]) if hit.size else math.nan


def early_steps(run: Run) -> float:
    """Steps to complete at the first test with completions (NaN if none)."""
    x, y = run.curves[CURVES["steps"][0]]
    ok = np.nonzero(np.isfinite(y))[0]
    return float(y[ok[0]]) if ok.size else math.nan


def volatility(run: Run) -> float:
    """Mean |change| of the completion rate between consecutive tests from the first
    completion on (NaN with fewer than two such tests)."""
    x, y = run.curves[CURVES["completion"][0]]
    hit = np.nonzero(y > 0)[0]
    if not hit.size or y.size - hit[0] < 2:
        return math.nan
    return float(np.mean(np.abs(np.diff(y[hit[0] :]))))


def window_completion_rate(run: Run, window: int) -> float:
    """Mean completion rate of the tests at steps <= window (NaN before the run reaches
    the window's end)."""
    if run.max_step < window:
        return math.nan
    x, y = run.curves[CURVES["completion"][0]]
    sel = x <= window
    return float(y[sel].mean()) if sel.any() else math.nan


def window_completion_rate_bound(run: Run, window: int) -> float:
    """A lower bound on `window_completion_rate` for a run stopped before the window's end:
    its mean test completion rate so far times reached / window, i.e. as if the tests went
    on at the same cadence and completed nothing more. Equal to the rate once reached."""
    x, y = run.curves[CURVES["completion"][0]]
    if not len(x):
        return math.nan
    return float(y.mean()) * min(1.0, run.max_step / window)


def window_completions(run: Run, window: int) -> float:
    """Completed test episodes at steps <= window (NaN before the run reaches it)."""
    if run.max_step < window:
        return math.nan
    x, y = run.curves[COMPLETIONS_KEY]
    return float(y[x <= window].sum())


# --------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_curves(runs: list[Run], title: str, path: Path, guide_steps: float | None = None) -> None:
    """Completion rate, mean reward per step and steps to complete against training steps
    (mean ± s.d. over seeds, each seed thin) as one PNG."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), sharex=True)
    for ax, (name, (key, label)) in zip(axes, CURVES.items(), strict=True):
        scale = 100.0 if name == "completion" else 1.0
        curves = [r.curves[key] for r in runs]
        for r, (x, y) in zip(runs, curves, strict=True):
            ax.plot(
                x, y * scale, lw=0.7, alpha=0.5, marker=".", ms=3, drawstyle="steps-post",
                label=f"seed {r.seed}",
            )  # fmt: skip
        grid, held = held_on_grid(curves)
        if grid.size:
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", category=RuntimeWarning)
                mean = np.nanmean(held, axis=0) * scale
                sd = (np.nanstd(held, axis=0, ddof=1) if len(runs) > 1 else 0 * mean) * scale
            ax.step(grid, mean, where="post", color="k", lw=1.6, label=f"mean (n={len(runs)})")
            ax.fill_between(grid, mean - sd, mean + sd, step="post", color="k", alpha=0.15)
        if name == "steps" and guide_steps is not None and math.isfinite(guide_steps):
            ax.axhline(guide_steps, color="tab:red", ls="--", lw=1.2, label="guide alone")
        if name == "completion":
            ax.set_ylim(-5, 105)
        if not any(np.isfinite(c[1]).any() for c in curves):
            ax.text(0.5, 0.5, "no completed test episode", transform=ax.transAxes, ha="center")
        ax.set_xlabel(X_LABEL)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].legend(fontsize=8, loc="best")
    fig.suptitle(f"{title}: annealing tests of the deterministic actor")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_forces(trace_csv: Path, title: str, path: Path) -> None:
    """Fx, Fy, Fz (N) against time (s) of one assembly trace."""
    from pegrl.robustness import read_trace

    t = read_trace(trace_csv)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4))
    for key, lab in (("fx_n", "Fx"), ("fy_n", "Fy"), ("fz_n", "Fz")):
        ax.plot(t["time_s"], t[key], lw=1.1, label=lab)
    ax.set_xlabel("time in the assembly (s)")
    ax.set_ylabel("contact force on the peg (N)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------


@dataclass
class ClaimRow:
    """One row of the claims table."""

    experiment: str
    claim: str
    paper: str
    measured: str
    criterion: str
    holds: str
    figure: str

    def markdown(self) -> str:
        cells = [self.experiment, self.claim, self.paper, self.measured, self.criterion]
        return "| " + " | ".join([*cells, self.holds, self.figure]) + " |"


@dataclass
class ReportResult:
    """What `build_report` wrote and measured."""

    path: Path
    figures: list[Path]
    rows: list[ClaimRow]
    runs: dict[str, list[Run]]


def _verdict(ok: bool | None) -> str:
    return NOT_RUN if ok is None else ("holds" if ok else "does not hold")


def _finite(values: Sequence[float]) -> list[float]:
    return [v for v in values if v is not None and math.isfinite(v)]


def _final(runs: list[Run], key: str) -> list[float]:
    return [r.final.get(key) for r in runs if r.final and r.final.get(key) is not None]


def _robustness(runs_dir: Path) -> list[tuple[int, Path, dict[str, Any]]]:
    """(seed, folder, actor.json) of the full-method runs with robustness results."""
    out = []
    for r in find_runs(runs_dir, "full"):
        p = r.path / "robustness" / "actor.json"
        if p.is_file():
            try:
                out.append((r.seed, p.parent, json.loads(p.read_text())))
            except ValueError:
                raise PegrlError(f"{p}: not valid JSON") from None
    return out


def _read_settings(path: Path) -> dict[str, dict[str, Any]]:
    """setting label -> result of a robustness JSON (`pegrl eval ... --noise`); {} if none."""
    if not path.is_file():
        return {}
    try:
        return {s["setting"]: s for s in json.loads(path.read_text())["settings"]}
    except (ValueError, KeyError, TypeError):
        raise PegrlError(f"{path}: not a robustness result (pegrl eval --noise)") from None


def comparison_lines(main_run: Path, guide_path: Path) -> list[str]:
    """Markdown table: the main run's actor against the guide, setting by setting, on the
    seeds both robustness JSONs share (`make main-robustness`, `make guide-eval`); a note
    when either is missing or their seeds differ."""
    actor = _read_settings(main_run / "robustness" / "actor.json")
    guide = _read_settings(guide_path)
    if "none" not in actor or "none" not in guide:
        return [f"{NOT_RUN} (needs `{main_run}/robustness/actor.json` and `{guide_path}`)"]
    a0, g0 = actor["none"], guide["none"]
    if (a0["seed"], a0["episodes"]) != (g0["seed"], g0["episodes"]):
        return [f"{NOT_RUN}: actor and guide were evaluated on different seeds"]
    lines = [
        f"`{main_run}` (deterministic actor) and the guide on the same {a0['episodes']} "
        f"seeds from {a0['seed']}; steps ratio = actor / guide mean steps (paper: about "
        "0.25, a quarter of the guide's).",
        "",
        "| setting | actor success | guide success | actor steps | guide steps | steps ratio "
        "| actor peak / RMS \\|F\\| (N) | guide peak / RMS \\|F\\| (N) |",
        "|---|---|---|---|---|---|---|---|",
    ]

    def steps(r: dict[str, Any]) -> str:
        return "-" if r.get("mean_steps") is None else f"{r['mean_steps']:.1f}"

    for label, a in actor.items():
        g = guide.get(label)
        if g is None:
            continue
        ratio = (
            f"{a['mean_steps'] / g['mean_steps']:.2f}"
            if a.get("mean_steps") and g.get("mean_steps")
            else "-"
        )
        lines.append(
            f"| {label} | {100 * a['success_rate']:.0f}% | {100 * g['success_rate']:.0f}% "
            f"| {steps(a)} | {steps(g)} | {ratio} "
            f"| {a['peak_force_n']:.1f} / {a['rms_force_n']:.2f} "
            f"| {g['peak_force_n']:.1f} / {g['rms_force_n']:.2f} |"
        )
    return lines


def claim_rows(
    runs: dict[str, list[Run]],
    guide_steps: float | None,
    robust: list[tuple[int, Path, dict[str, Any]]],
    fig: dict[str, str],
) -> list[ClaimRow]:
    """The SPEC §7 claims with pegrl's measured values."""
    rows: list[ClaimRow] = []
    full = runs["full"]
    full_done = [r for r in full if r.final]

    # Full method (Fig. 4).
    succ = _final(full_done, "success_rate")
    m, _, n = mean_sd(succ)
    rows.append(ClaimRow(
        "full method", "completion rate rises to 100%", "100% (Fig. 4a)",
        (fmt_mean_sd([100 * s for s in succ], ".1f", "%") + " final eval") if succ else NOT_RUN,
        f"mean >= {100 * FULL_SUCCESS_MIN:.0f}%",
        _verdict(None if n == 0 else m >= FULL_SUCCESS_MIN),
        fig.get("full", NOT_RUN),
    ))  # fmt: skip
    ratios = []
    for r in full_done:
        late, early = r.final.get("mean_steps"), early_steps(r)
        if late is not None and math.isfinite(early) and early > 0:
            ratios.append(late / early)
    m, _, n = mean_sd(ratios)
    rows.append(ClaimRow(
        "full method", "steps to complete fall to half of early training", "x0.5 (Fig. 4c)",
        (fmt_mean_sd(ratios, ".2f") + " final / first completing test") if ratios else NOT_RUN,
        f"ratio <= {STEPS_VS_EARLY_MAX}", _verdict(None if n == 0 else m <= STEPS_VS_EARLY_MAX),
        fig.get("full", NOT_RUN),
    ))  # fmt: skip
    g_ratios = []
    if guide_steps is None:
        guide_txt = "; guide eval not run"
    elif not math.isfinite(guide_steps):
        guide_txt = "; the guide completed no episode"
    else:
        guide_txt = f"; guide {guide_steps:.1f} steps"
        g_ratios = [s / guide_steps for s in _final(full_done, "mean_steps")]
    m, _, n = mean_sd(g_ratios)
    rows.append(ClaimRow(
        "full method", "steps to complete a quarter of the guide alone's", "x0.25 (Fig. 4c)",
        (fmt_mean_sd(g_ratios, ".2f") + " final / guide" if n else NOT_RUN) + guide_txt,
        f"ratio <= {STEPS_VS_GUIDE_MAX}", _verdict(None if n == 0 else m <= STEPS_VS_GUIDE_MAX),
        fig.get("full", NOT_RUN),
    ))  # fmt: skip

    # Without the normalised return (Fig. 5).
    nn = runs["no-normret"]
    nn_done = [r for r in nn if r.final]
    first_nn = _finite([first_completion_step(r) for r in nn])
    first_full = _finite([first_completion_step(r) for r in full])
    succ_nn = _final(nn_done, "success_rate")
    ok = None
    if first_nn and succ_nn:
        later = not first_full or mean_sd(first_nn)[0] > mean_sd(first_full)[0]
        ok = later and mean_sd(succ_nn)[0] >= FULL_SUCCESS_MIN
    full_first_txt = fmt_mean_sd(first_full, ".0f") if first_full else NOT_RUN
    rows.append(ClaimRow(
        "without normalised return", "first completion only at ~2,000 training steps, then 100%",
        "~2,000 steps, then 100% (Fig. 5)",
        (f"first completion at {fmt_mean_sd(first_nn, '.0f')} steps (full: {full_first_txt}); "
         f"final {fmt_mean_sd([100 * s for s in succ_nn], '.1f', '%')}") if nn else NOT_RUN,
        f"later than the full method, final >= {100 * FULL_SUCCESS_MIN:.0f}%", _verdict(ok),
        fig.get("no-normret", NOT_RUN),
    ))  # fmt: skip
    vol_nn = _finite([volatility(r) for r in nn])
    vol_full = _finite([volatility(r) for r in full])
    ok = None if not (vol_nn and vol_full) else mean_sd(vol_nn)[0] > mean_sd(vol_full)[0]
    rows.append(ClaimRow(
        "without normalised return", "more volatile", "more volatile (Fig. 5)",
        (f"mean absolute test-to-test change of completion rate {fmt_mean_sd(vol_nn, '.3f')} "
         f"(full: {fmt_mean_sd(vol_full, '.3f')})") if vol_nn else NOT_RUN,
        "larger than the full method's", _verdict(ok), fig.get("no-normret", NOT_RUN),
    ))  # fmt: skip

    # Without guidance (Fig. 6).
    ng = runs["no-guidance"]
    rates = _finite([window_completion_rate(r, NO_GUIDANCE_WINDOW) for r in ng])
    counts = _finite([window_completions(r, NO_GUIDANCE_WINDOW) for r in ng])
    m, _, n = mean_sd(rates)
    reached = max((r.max_step for r in ng), default=0)
    ok = None if n == 0 else m < FEW_COMPLETIONS_MAX
    if n:
        measured = (
            f"{fmt_mean_sd([100 * x for x in rates], '.1f', '%')} of test episodes, "
            f"{fmt_mean_sd(counts, '.1f')} completions"
        )
    elif ng:
        # Shorter runs: a lower bound on the window's rate can still refute "only a few".
        bounds = _finite([window_completion_rate_bound(r, NO_GUIDANCE_WINDOW) for r in ng])
        measured = f"{NOT_RUN} to {NO_GUIDANCE_WINDOW:,} (runs reached {reached} steps)"
        if bounds:
            measured = (
                f">= {fmt_mean_sd([100 * b for b in bounds], '.1f', '%')} of test episodes "
                f"(lower bound: runs reached {reached} of {NO_GUIDANCE_WINDOW:,} steps, later "
                "tests counted as failures)"
            )
            if mean_sd(bounds)[0] >= FEW_COMPLETIONS_MAX:
                ok = False
    else:
        measured = NOT_RUN
    rows.append(ClaimRow(
        "without guidance", f"only a few completions in {NO_GUIDANCE_WINDOW:,} training steps",
        "a few (Fig. 6)", measured, f"< {100 * FEW_COMPLETIONS_MAX:.0f}% of test episodes",
        _verdict(ok), fig.get("no-guidance", NOT_RUN),
    ))  # fmt: skip

    # Without pretraining (Fig. 7).
    npt = runs["no-pretrain"]
    counts = _finite([window_completions(r, NO_PRETRAIN_WINDOW) for r in npt])
    reached = max((r.max_step for r in npt), default=0)
    measured = (
        f"{fmt_mean_sd(counts, '.1f')} completed test episodes (max {max(counts):.0f})"
        if counts
        else (f"{NOT_RUN} (runs reached {reached} steps)" if npt else NOT_RUN)
    )
    rows.append(ClaimRow(
        "without pretraining", f"no completion within {NO_PRETRAIN_WINDOW:,} training steps",
        "none (Fig. 7)", measured, "0 completions in every seed",
        _verdict(None if not counts else max(counts) == 0), fig.get("no-pretrain", NOT_RUN),
    ))  # fmt: skip

    # pegrl's own ablations (no paper claim): final success and steps only.
    for variant, name, claim in (
        ("uniform-replay", "uniform replay", "(no paper claim: pegrl's own ablation)"),
        ("paper-actor-loss", "paper's actor loss",
         "(no paper claim: pegrl's TD3+BC guide anchor removed)"),
    ):  # fmt: skip
        done = [r for r in runs[variant] if r.final]
        succ = _final(done, "success_rate")
        rows.append(ClaimRow(
            name, claim, "-",
            (f"final {fmt_mean_sd([100 * s for s in succ], '.1f', '%')}, steps "
             f"{fmt_mean_sd(_final(done, 'mean_steps'), '.1f')}") if succ else NOT_RUN,
            "-", "n/a" if succ else NOT_RUN, fig.get(variant, NOT_RUN),
        ))  # fmt: skip

    # Noise (Figs. 9, 10).
    labels: list[str] = []
    for _, _, data in robust:
        for s in data["settings"]:
            if s["setting"] != "none" and s["setting"] not in labels:
                labels.append(s["setting"])
    if not labels:
        rows.append(ClaimRow(
            "noise on control or F/T", "forces fluctuate more, peak about unchanged, "
            "task still completed", "Figs. 9, 10", NOT_RUN, "-", NOT_RUN, NOT_RUN,
        ))  # fmt: skip
    for label in labels:
        fl, pk, sc = [], [], []
        for _, _, data in robust:
            by = {s["setting"]: s for s in data["settings"]}
            if label in by and "none" in by:
                base, s = by["none"], by[label]
                if base["force_fluctuation_n"] > 0:
                    fl.append(s["force_fluctuation_n"] / base["force_fluctuation_n"])
                if base["peak_force_n"] > 0:
                    pk.append(s["peak_force_n"] / base["peak_force_n"])
                sc.append(s["success_rate"])
        ok = None
        if fl and pk and sc:
            ok = (
                mean_sd(fl)[0] > 1
                and abs(mean_sd(pk)[0] - 1) <= PEAK_RATIO_TOL
                and mean_sd(sc)[0] >= NOISE_SUCCESS_MIN
            )
        rows.append(ClaimRow(
            f"noise {label}", "forces fluctuate more, peak about unchanged, task still completed",
            "Fig. 10 vs Fig. 9",
            f"fluctuation x{fmt_mean_sd(fl, '.2f')}, peak x{fmt_mean_sd(pk, '.2f')}, "
            f"success {fmt_mean_sd([100 * x for x in sc], '.1f', '%')}",
            f"fluctuation ratio > 1, peak ratio within 1 ± {PEAK_RATIO_TOL}, "
            f"success >= {100 * NOISE_SUCCESS_MIN:.0f}%",
            _verdict(ok), fig.get(f"forces-{label}", NOT_RUN),
        ))  # fmt: skip
    return rows


def _commands(runs_dir: Path) -> list[str]:
    from pegrl.ablations import DEFAULT_SEEDS, plan

    lines = [
        "make ablations    # pegrl ablations --seeds " + " ".join(map(str, DEFAULT_SEEDS)),
        "make guide-eval   # pegrl eval recipes/insert.yaml --guide --out runs/guide-insert",
        "make robustness   # pegrl eval runs/abl-full-s<seed> --noise ... (each finished seed)",
        "make report       # pegrl report",
        "",
        "# per run, as `make ablations` launches them (fresh runs; interrupted ones resume",
        "# with `pegrl train --resume runs/<name>`):",
    ]
    try:
        planned = plan(runs_dir=runs_dir)
    except PegrlError:
        planned = []
    for p in planned:
        recipe = f"recipes/ablations/{p.variant}.yaml"
        lines.append(f"pegrl train {recipe} seed={p.seed} name={p.name} --runs-dir {runs_dir}")
    return lines


def _launch_log(runs_dir: Path) -> tuple[list[str], list[dict[str, Any]]]:
    """Commands launched by the driver and the distinct machines, from ablations.log."""
    from pegrl.ablations import LOG_FILE

    path = runs_dir / LOG_FILE
    lines, machines = [], []
    if path.is_file():
        for raw in path.read_text().splitlines():
            try:
                rec = json.loads(raw)
            except ValueError:
                continue
            lines.append(f"{rec.get('started', '?')}  {rec.get('command')}  -> exit "
                         f"{rec.get('returncode')} after {rec.get('wall_s')} s")  # fmt: skip
            if rec.get("machine") and rec["machine"] not in machines:
                machines.append(rec["machine"])
    return lines, machines


BUDGET_KEYS = (
    "train.collector.total_frames",
    "train.replay.batch_size",
    "train.collector.sync",
    "train.guidance.test_every_episodes",
    "train.eval.episodes",
)
"""The recipe values that set a run's budget, listed in the report per distinct setting."""


def _budget_lines(runs: dict[str, list[Run]]) -> list[str]:
    """One line per distinct budget (BUDGET_KEYS read from each run's config.yaml)."""
    import yaml
    from omegaconf import OmegaConf

    from pegrl.runs import CONFIG_FILE

    budgets: dict[tuple, list[str]] = {}
    for variant_runs in runs.values():
        for r in variant_runs:
            try:
                cfg = OmegaConf.create(yaml.safe_load((r.path / CONFIG_FILE).read_text()) or {})
            except (OSError, yaml.YAMLError):
                continue
            values = tuple(OmegaConf.select(cfg, key, default=None) for key in BUDGET_KEYS)
            budgets.setdefault(values, []).append(r.name)
    return [
        "- "
        + ", ".join(f"`{k}={v}`" for k, v in zip(BUDGET_KEYS, values, strict=True))
        + f": {len(names)} run(s) ({', '.join(names)})"
        for values, names in budgets.items()
    ]


def _machine_line(m: dict[str, Any]) -> str:
    parts = [f"{m.get('cpu')} ({m.get('cpus')} CPUs)", str(m.get("os"))]
    parts.append(f"Python {m.get('python')}, torch {m.get('torch', '?')}")
    if m.get("cuda"):
        parts.append(f"GPU {m['cuda']}")
    return f"`{m.get('host')}`: " + "; ".join(parts)


def build_report(
    runs_dir: str | Path = "runs",
    out: str | Path = "docs/report.md",
    figures_dir: str | Path | None = None,
    guide_json: str | Path | None = None,
    main_run: str | Path | None = None,
    notes: str | Path | None = None,
) -> ReportResult:
    """Write the report and its figures from whatever runs exist; returns what it wrote.
    `main_run` (default `runs_dir/insert`, the `make train-insert` run) is compared with the
    guide on the same seeds, with and without noise. `notes` (a markdown file, e.g.
    docs/report-notes.md) is quoted as the Discussion section."""
    from pegrl.ablations import machine_info

    runs_dir, out = Path(runs_dir), Path(out)
    fig_dir = Path(figures_dir) if figures_dir else out.parent / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    guide_path = Path(guide_json) if guide_json else runs_dir / DEFAULT_GUIDE_JSON
    main_run = Path(main_run) if main_run else runs_dir / "insert"
    guide_steps = load_guide_steps(guide_path)
    runs = {v: find_runs(runs_dir, v) for v, _, _ in EXPERIMENTS}
    robust = _robustness(runs_dir)

    def rel(p: Path) -> str:
        try:
            return str(p.resolve().relative_to(out.parent.resolve()))
        except ValueError:
            return str(p.resolve())

    figures: list[Path] = []
    fig_ref: dict[str, str] = {}
    for variant, title, _ in EXPERIMENTS:
        if runs[variant]:
            p = fig_dir / f"{variant}-curves.png"
            plot_curves(runs[variant], title, p, guide_steps)
            figures.append(p)
            fig_ref[variant] = f"[{p.name}]({rel(p)})"
    trace_seed = None
    if robust:
        trace_seed, folder, data = robust[0]
        for s in data["settings"]:
            trace = folder / s.get("trace", "")
            if s.get("trace") and trace.is_file():
                p = fig_dir / f"forces-{s['setting']}.png"
                what = "no noise" if s["setting"] == "none" else s["setting"]
                what += ", completed" if s.get("trace_success") else ", not completed"
                plot_forces(trace, f"full method, seed {trace_seed}: {what}", p)
                figures.append(p)
                fig_ref[f"forces-{s['setting']}"] = f"[{p.name}]({rel(p)})"
    guide_trace = guide_path.parent / "guide-none.csv"
    if guide_trace.is_file():
        p = fig_dir / "forces-guide.png"
        plot_forces(guide_trace, "guide alone: no noise", p)
        figures.append(p)

    rows = claim_rows(runs, guide_steps, robust, fig_ref)
    md: list[str] = [
        "# pegrl: reproduction report (SPEC §7)",
        "",
        f"Built by `pegrl report` on {time.strftime('%Y-%m-%d %H:%M')} from `{runs_dir}/` "
        "(no training). Every number below is read from the run folders; a claim without runs "
        'says "not run". Spread: mean ± sample s.d. over seeds, n = seeds.',
        "",
        "## Claims",
        "",
        "| experiment | claim (SPEC §7) | paper | pegrl measured | criterion | verdict | figure |",
        "|---|---|---|---|---|---|---|",
        *[r.markdown() for r in rows],
        "",
        "Measures: *final eval* = `final_eval.json` (the run's deterministic actor on "
        "`train.eval.episodes` fresh seeds); curves and first completions come from the "
        "annealing tests (`eval/*` rows of `metrics.csv`, `guidance.test_episodes` episodes "
        "every `guidance.test_every_episodes` training episodes). Fluctuation = RMS of the "
        "step-to-step change of the contact force vector; ratios are against the same run's "
        "noise-free (`none`) evaluation. Control noise is in normalised action units (1 = full "
        "speed), F/T noise in N (forces) and N m (torques).",
        "",
        "## Runs",
        "",
        "| experiment | run | training steps reached | final success | final mean steps |",
        "|---|---|---|---|---|",
    ]
    for variant, title, _ in EXPERIMENTS:
        if not runs[variant]:
            md.append(f"| {title} | {NOT_RUN} | - | - | - |")
        for r in runs[variant]:
            if r.final:
                st = r.final.get("mean_steps")
                succ = f"{100 * r.final['success_rate']:.1f}%"
                steps = "-" if st is None else f"{st:.1f}"
            else:
                succ, steps = "unfinished", "-"
            md.append(f"| {title} | `{r.name}` | {r.max_step} | {succ} | {steps} |")
    md += ["", "## Figures", ""]
    for variant, title, paper_fig in EXPERIMENTS:
        if variant in fig_ref:
            md.append(
                f"- {title} (paper {paper_fig}): "
                f"![{variant}]({rel(fig_dir / f'{variant}-curves.png')})"
            )
        else:
            md.append(f"- {title} (paper {paper_fig}): {NOT_RUN}")
    forces = [k for k in fig_ref if k.startswith("forces-")]
    if forces:
        md.append(f"- contact forces over one assembly, full method seed {trace_seed} "
                  "(paper Figs. 8a, 9, 10):")  # fmt: skip
        for k in forces:
            md.append(f"  - {k.removeprefix('forces-')}: {fig_ref[k]}")
    else:
        md.append(f"- contact forces with and without noise (paper Figs. 9, 10): {NOT_RUN}")
    if guide_trace.is_file():
        md.append(
            f"- guide alone, no noise: [forces-guide.png]({rel(fig_dir / 'forces-guide.png')})"
        )
    if guide_steps is None:
        gtxt = NOT_RUN
    elif math.isfinite(guide_steps):
        gtxt = f"{guide_steps:.1f}"
    else:
        gtxt = "none (the guide completed no episode)"
    md += ["", f"Guide reference (dashed line): mean steps to complete {gtxt} "
           f"(from `{guide_path}`).", ""]  # fmt: skip
    md += ["## Learned insertion policy against the guide", ""]
    md += [*comparison_lines(main_run, guide_path), ""]
    if notes is not None and Path(notes).is_file():
        # Why pegrl disagrees where it does: written by people from the measured runs.
        md += ["## Discussion", "", f"From `{notes}`:", "", Path(notes).read_text().strip(), ""]
    md += ["## Commands", "", "```", *_commands(runs_dir), "```", ""]
    launched, machines = _launch_log(runs_dir)
    if launched:
        md += ["Launched by the driver (`runs/ablations.log`):", "", "```", *launched, "```", ""]
    budget = _budget_lines(runs)
    if budget:
        md += ["## Budget", "", "What the runs were trained with (their `config.yaml`):", ""]
        md += [*budget, ""]
    md += ["## Machine", ""]
    if machines:
        md += ["Training runs:", *[f"- {_machine_line(m)}" for m in machines], ""]
    else:
        md += ["Training runs: no driver log (`runs/ablations.log`), machine not recorded.", ""]
    md += [f"Report built on: {_machine_line(machine_info())}", ""]

    from pegrl.io import atomic_write_text

    atomic_write_text(out, "\n".join(md))
    return ReportResult(out, figures, rows, runs)


def run_report_command(args: Any) -> int:
    """`pegrl report [--runs-dir runs] [--out docs/report.md] [--figures DIR]`."""
    result = build_report(
        args.runs_dir, args.out, args.figures, args.guide_json, args.main_run, args.notes
    )
    done = sum(1 for r in result.rows if r.holds not in (NOT_RUN,))
    print(
        f"pegrl: wrote {result.path} ({len(result.rows)} claims, {done} measured) and "
        f"{len(result.figures)} figure(s)"
    )
    return 0
