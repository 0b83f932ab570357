"""The numbers behind the claims: spreads over seeds and per-run measures of the annealing
tests' curves (method §7; the paper's Figs. 4-7)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pegrl.report.data import (
    COMPLETIONS_KEY,
    CURVES,
    MIN_EVAL_EPISODES,
    Budget,
    RecipeBudget,
    Run,
)

NOT_RUN = "not run"
"""What the report says wherever a value has no runs behind it (never an estimate)."""
REDUCED = "reduced budget"
"""The verdict of a claim measured on a run below its recipe's budget (method §7): what it
measured is shown, but it decides nothing."""


def shortfall(budget: Budget, recipe: RecipeBudget | None) -> list[str]:
    """Why a run is below the budget of its variant's recipe (empty: at the budget):
    fewer training frames or a smaller batch than the recipe's, a final evaluation on fewer
    than `MIN_EVAL_EPISODES` episodes, or a budget that cannot be read."""
    out = []
    if budget.eval_episodes is None:
        out.append("unfinished")
    elif budget.eval_episodes < MIN_EVAL_EPISODES:
        out.append(f"{budget.eval_episodes} < {MIN_EVAL_EPISODES} eval episodes")
    if recipe is None:
        return [*out, "no recipe to check it against"]
    if budget.frames is None or budget.frames < recipe.total_frames:
        out.append(f"{budget.frames or 0:,} of {recipe.total_frames:,} frames")
    if budget.batch_size is None:
        out.append("batch size unknown (no config.yaml)")
    elif budget.batch_size < recipe.batch_size:
        out.append(f"batch {budget.batch_size} < {recipe.batch_size}")
    return out


def budget_text(runs: Sequence[Run]) -> str:
    """One variant's runs' budget as the claims table states it: seeds, training frames,
    batch and final-evaluation episodes (a range where the runs differ)."""
    if not runs:
        return NOT_RUN

    def span(values: list[int | None], fmt: str = ",") -> str:
        known = sorted({v for v in values if v is not None})
        if not known:
            return "?"
        lo, hi = f"{known[0]:{fmt}}", f"{known[-1]:{fmt}}"
        return lo if lo == hi else f"{lo}-{hi}"

    b = [r.budget for r in runs]
    episodes = span([x.eval_episodes for x in b], "d")
    return (
        f"{len(runs)} seed(s), {span([x.frames for x in b])} frames, batch "
        f"{span([x.batch_size for x in b], 'd')}, {episodes} eval episodes"
    )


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


def finite(values: Sequence[float | None]) -> list[float]:
    """The values that are numbers (not None, not NaN or infinite)."""
    return [v for v in values if v is not None and math.isfinite(v)]


def mean_sd(values: Sequence[float | None]) -> tuple[float, float, int]:
    """Mean, sample s.d. (0 for one value) and count of the finite values."""
    arr = np.asarray(finite(values), dtype=float)
    if arr.size == 0:
        return math.nan, math.nan, 0
    sd = float(arr.std(ddof=1)) if arr.size > 1 else 0.0
    return float(arr.mean()), sd, int(arr.size)


def fmt_mean_sd(values: Sequence[float | None], fmt: str = ".3g", unit: str = "") -> str:
    """`mean ± s.d. unit (n=k)`, or "not run" without values."""
    m, sd, n = mean_sd(values)
    if n == 0:
        return NOT_RUN
    u = f" {unit}" if unit else ""
    if n == 1:
        return f"{m:{fmt}}{u} (n=1)"
    return f"{m:{fmt}} ± {sd:{fmt}}{u} (n={n})"


def final_values(runs: Sequence[Run], key: str) -> list[float]:
    """`key` of each run's final_eval.json, for the runs that have it."""
    return [r.final.get(key) for r in runs if r.final and r.final.get(key) is not None]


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
