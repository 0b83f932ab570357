"""The report's figures (matplotlib Agg, PNG), drawn like the paper's.

- `<variant>-curves.png` (Figs. 4-7): completion rate, mean reward per step and steps to
  complete of the annealing tests against training steps; the mean over seeds with a
  ±1 s.d. band and each seed as a thin line. Seeds test at different steps, so each seed's
  curve is held at its latest test (a step function) on the union of test steps, and
  a seed counts only up to its last test. The guide's mean steps are a dashed line, the
  training steps the paper's claim names (e.g. Fig. 6's 25,000) dotted ones; the x axis
  spans the variant's recipe budget, and the title states the runs' budget.
- `variants-completion.png`: every variant's mean completion rate (±1 s.d. band) on one
  axis, the ablations at a glance.
- `forces-<setting>.png` (Figs. 8a, 9, 10): Fx, Fy, Fz over one assembly of the full
  method (lowest seed with robustness results), without noise and under each setting;
  `forces-guide.png` the guide's noise-free assembly when a guide trace exists.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pegrl.experiments.ablations import VARIANTS
from pegrl.report.data import CURVES, RecipeBudget, RobustnessResult, Run, read_trace
from pegrl.report.stats import budget_text, held_on_grid

X_LABEL = "training steps (environment steps collected)"
GUIDE_TRACE = "guide-none.csv"
"""The guide's noise-free force trace, beside the guide evaluation JSON."""


def pyplot() -> Any:
    """matplotlib.pyplot on the headless Agg backend.

    Imported here, not at the top: the backend must be chosen before pyplot is first
    imported, and `import pegrl.report` should not load matplotlib."""
    import matplotlib  # here, not at the top: the backend is chosen before pyplot loads

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after matplotlib.use (see above)

    return plt


Mark = tuple[float, str]
"""A training step to draw as a dotted vertical line, and its legend label."""


def mean_band(curves: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, ...]:
    """(grid, mean, s.d.) of the curves held on the union of their steps
    (`held_on_grid`); s.d. 0 for one curve, NaN where no curve has a value."""
    grid, held = held_on_grid(curves)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", category=RuntimeWarning)
        mean = np.nanmean(held, axis=0) if grid.size else np.zeros(0)
        sd = np.nanstd(held, axis=0, ddof=1) if len(curves) > 1 else np.zeros_like(mean)
    return grid, mean, sd


def plot_curves(
    runs: list[Run],
    title: str,
    path: Path,
    guide_steps: float | None = None,
    marks: list[Mark] | tuple[Mark, ...] = (),
    x_max: float | None = None,
) -> None:
    """Completion rate, mean reward per step and steps to complete against training steps
    (mean ± s.d. over seeds, each seed thin) as one PNG; `marks` as dotted lines, the x
    axis to `x_max` when given (the recipe's budget)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), sharex=True)
    for ax, (name, (key, label)) in zip(axes, CURVES.items(), strict=True):
        scale = 100.0 if name == "completion" else 1.0
        curves = [r.curves[key] for r in runs]
        for r, (x, y) in zip(runs, curves, strict=True):
            ax.plot(
                x, y * scale, lw=0.7, alpha=0.5, marker=".", ms=3, drawstyle="steps-post",
                label=f"seed {r.seed}",
            )  # fmt: skip
        grid, mean, sd = mean_band(curves)
        if grid.size:
            mean, sd = mean * scale, sd * scale
            ax.step(grid, mean, where="post", color="k", lw=1.6, label=f"mean (n={len(runs)})")
            ax.fill_between(grid, mean - sd, mean + sd, step="post", color="k", alpha=0.15)
        if name == "steps" and guide_steps is not None and math.isfinite(guide_steps):
            ax.axhline(guide_steps, color="tab:red", ls="--", lw=1.2, label="guide alone")
        for step, text in marks:
            ax.axvline(step, color="tab:blue", ls=":", lw=1.2, label=text)
        if x_max is not None:
            ax.set_xlim(0, x_max)
        if name == "completion":
            ax.set_ylim(-5, 105)
        if not any(np.isfinite(c[1]).any() for c in curves):
            ax.text(0.5, 0.5, "no completed test episode", transform=ax.transAxes, ha="center")
        ax.set_xlabel(X_LABEL)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].legend(fontsize=8, loc="best")
    fig.suptitle(f"{title}: annealing tests of the deterministic actor\n{budget_text(runs)}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_variants(runs: dict[str, list[Run]], path: Path, x_max: float | None = None) -> None:
    """Every variant's mean completion rate (±1 s.d. over its seeds) on one axis."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 4.8))
    key = CURVES["completion"][0]
    for variant in VARIANTS.values():
        grid, mean, sd = mean_band([r.curves[key] for r in runs.get(variant.name, [])])
        if not grid.size:
            continue
        n = len(runs[variant.name])
        (line,) = ax.step(grid, 100 * mean, where="post", lw=1.4, label=f"{variant.title} (n={n})")
        ax.fill_between(grid, 100 * (mean - sd), 100 * (mean + sd), step="post",
                        color=line.get_color(), alpha=0.12)  # fmt: skip
    ax.set_ylim(-5, 105)
    if x_max is not None:
        ax.set_xlim(0, x_max)
    ax.set_xlabel(X_LABEL)
    ax.set_ylabel(CURVES["completion"][1])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title("completion rate of the annealing tests, every variant (mean ± s.d. over seeds)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_forces(trace_csv: Path, title: str, path: Path) -> None:
    """Fx, Fy, Fz (N) against time (s) of one assembly trace."""
    t = read_trace(trace_csv)
    plt = pyplot()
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


@dataclass
class DrawnFigures:
    """The figures `draw_figures` wrote."""

    paths: list[Path] = field(default_factory=list)
    """Every PNG, in drawing order."""
    by_key: dict[str, Path] = field(default_factory=dict)
    """Figure key -> PNG: a variant for its curves, `forces-<setting>` for the full
    method's forces (the guide's forces have no key)."""
    trace_seed: int | None = None
    """The full-method seed whose force traces were drawn."""
    guide_forces: Path | None = None


def draw_figures(
    runs: dict[str, list[Run]],
    robustness: list[RobustnessResult],
    guide_trace: Path,
    guide_steps: float | None,
    fig_dir: Path,
    recipes: dict[str, RecipeBudget | None] | None = None,
    marks: dict[str, list[Mark]] | None = None,
) -> DrawnFigures:
    """The curves of every variant with runs (to its recipe's budget in `recipes`, with
    its `marks`) and all variants together, the forces of the lowest full-method seed with
    robustness results and the guide's forces when `guide_trace` exists."""
    drawn = DrawnFigures()
    recipes, marks = recipes or {}, marks or {}
    budgets = [b.total_frames for b in recipes.values() if b is not None]
    for variant in VARIANTS.values():
        if runs[variant.name]:
            p = fig_dir / f"{variant.name}-curves.png"
            budget = recipes.get(variant.name)
            x_max = None if budget is None else budget.total_frames
            plot_curves(runs[variant.name], variant.title, p, guide_steps,
                        marks.get(variant.name, ()), x_max)  # fmt: skip
            drawn.paths.append(p)
            drawn.by_key[variant.name] = p
    if sum(bool(r) for r in runs.values()) > 1:
        p = fig_dir / "variants-completion.png"
        plot_variants(runs, p, max(budgets) if budgets else None)
        drawn.paths.append(p)
        drawn.by_key["variants"] = p
    if robustness:
        result = robustness[0]
        drawn.trace_seed = result.seed
        for s in result.settings:
            trace = result.folder / s.get("trace", "")
            if s.get("trace") and trace.is_file():
                p = fig_dir / f"forces-{s['setting']}.png"
                what = "no noise" if s["setting"] == "none" else s["setting"]
                what += ", completed" if s.get("trace_success") else ", not completed"
                plot_forces(trace, f"full method, seed {result.seed}: {what}", p)
                drawn.paths.append(p)
                drawn.by_key[f"forces-{s['setting']}"] = p
    if guide_trace.is_file():
        p = fig_dir / "forces-guide.png"
        plot_forces(guide_trace, "guide alone: no noise", p)
        drawn.paths.append(p)
        drawn.guide_forces = p
    return drawn
