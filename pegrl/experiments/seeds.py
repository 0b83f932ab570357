"""`pegrl seeds` / `make seeds`: one recipe trained on several seeds, and the spread.

A recipe that works on one seed and collapses on another is what a user meets the first
time they run it (docs/journal/, "Why seed 0 differs"), so the shipped insert recipe is
judged on five seeds, not one. The driver

1. trains `RECIPE` once per seed as `<runs-dir>/<name>-s<seed>` through the ablation
   driver's resumable plan (finished runs skipped, interrupted ones resumed:
   `pegrl.experiments.ablations`);
2. copies each finished run's small files (config.yaml, run.yaml, metrics.csv,
   final_eval.json; no checkpoint, replay or logger folders) into `<out>/<run>/`
   (`pegrl.runs.results.collect_run`, which the driver calls as each run ends; a run already
   there is skipped), so that the figures survive a new machine and the next session can
   add a seed;
3. runs the guide on the same evaluation seeds as the runs' final evaluations
   (`train.eval.seed`, `train.eval.episodes`: seeds no training run or test learns from);
4. writes `<out>/seeds.json`, `<out>/seeds.md` (one row per seed: the kept actor, the last
   actor where the run selects one (`train.selection`), the guide; then the spread over
   seeds) and `<out>/seeds.png`.

Steps 2-4 read only `<out>/`, so `pegrl seeds --table-only` rebuilds the table on a machine
that has none of the run folders.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pegrl.config import RecipeConfig, load_recipe
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import evaluate_policy, wilson_lower_bound
from pegrl.io import atomic_write_json, atomic_write_text
from pegrl.report.figures import pyplot
from pegrl.report.stats import mean_sd
from pegrl.runs.folder import CONFIG_FILE, FINAL_EVAL_FILE, METRICS_FILE, read_metrics
from pegrl.runs.results import RESULT_FILES, collect_run

__all__ = [
    "RESULT_FILES",
    "SeedRow",
    "collect_run",
    "guide_on_eval_seeds",
    "seed_rows",
    "spread",
    "write_table",
]

GUIDE_FILE = "guide.json"
TABLE_JSON, TABLE_MD, TABLE_PNG = "seeds.json", "seeds.md", "seeds.png"


@dataclass
class SeedRow:
    """One seed's figures, read from its results folder."""

    run: str
    seed: int
    frames: int
    batch_size: int
    episodes: int
    """Episodes of the final evaluation."""
    kept: dict[str, Any]
    """The final evaluation of the actor the run keeps (final_eval.json's top level)."""
    last: dict[str, Any] | None
    """The last actor's final evaluation where the run selects (else the kept one is it)."""
    selected_at: int | None
    """Frames at which the kept actor was tested best (None: the run keeps its last)."""
    wall_s: float | None
    """The run's training wall time (metrics.csv time/wall_s), s."""


def _wall_s(folder: Path) -> float | None:
    path = folder / METRICS_FILE
    if not path.is_file():
        return None
    walls = [r["value"] for r in read_metrics(path) if r["key"] == "time/wall_s"]
    return max(walls) if walls else None


def seed_rows(out_dir: Path) -> list[SeedRow]:
    """A `SeedRow` per run folder in `out_dir` (sorted by seed)."""
    rows = []
    for folder in sorted(p for p in out_dir.iterdir() if (p / FINAL_EVAL_FILE).is_file()):
        final = json.loads((folder / FINAL_EVAL_FILE).read_text())
        cfg = load_recipe(folder / CONFIG_FILE)
        selection = final.get("selection")
        rows.append(
            SeedRow(
                run=folder.name,
                seed=cfg.seed,
                frames=int(final.get("frames", 0)),
                batch_size=cfg.train.replay.batch_size,
                episodes=int(final["episodes"]),
                kept=final,
                last=final.get("last"),
                selected_at=None if selection is None else int(selection["frames"]),
                wall_s=_wall_s(folder),
            )
        )
    return sorted(rows, key=lambda r: r.seed)


def guide_on_eval_seeds(cfg: RecipeConfig, out_dir: Path) -> dict[str, Any]:
    """The guide's figures on the final evaluation's seeds of `cfg` (cached in
    `out_dir/guide.json` for those seeds and that episode count)."""
    e = cfg.train.eval
    path = out_dir / GUIDE_FILE
    if path.is_file():
        cached = json.loads(path.read_text())
        if (cached.get("seed"), cached.get("episodes")) == (e.seed, e.episodes):
            return cached
    guide = evaluate_policy(cfg, GuidePolicy(cfg.phase, cfg), e.episodes, e.seed)
    atomic_write_json(path, guide)
    return guide


def _successes(summary: dict[str, Any]) -> int:
    return round(summary["success_rate"] * summary["episodes"])


def spread(rows: Sequence[SeedRow]) -> dict[str, Any]:
    """Mean, s.d., min and max over the seeds of the kept and last actors' success rates
    and mean steps, and the seeds whose kept actor reaches 95 %."""
    out: dict[str, Any] = {"seeds": [r.seed for r in rows]}
    for which in ("kept", "last"):
        summaries = [getattr(r, which) or r.kept for r in rows]
        rates = [s["success_rate"] for s in summaries]
        steps = [s["mean_steps"] for s in summaries]
        m, sd, n = mean_sd(rates)
        ms, sds, _ = mean_sd(steps)
        out[which] = {
            "success_mean": m, "success_sd": sd, "n": n,
            "success_min": min(rates) if rates else None,
            "success_max": max(rates) if rates else None,
            "steps_mean": ms, "steps_sd": sds,
            "seeds_at_95": sum(rate >= 0.95 for rate in rates),
        }  # fmt: skip
    return out


def _cell(summary: dict[str, Any]) -> str:
    k, n = _successes(summary), summary["episodes"]
    steps = summary["mean_steps"]
    steps_s = "-" if steps is None else f"{steps:.1f}"
    return f"{k}/{n} ({wilson_lower_bound(k, n):.3f}) | {steps_s} | {summary['peak_force_n']:.1f}"


def write_table(
    rows: Sequence[SeedRow], guide: dict[str, Any], out_dir: Path, title: str, command: str
) -> dict[str, Any]:
    """seeds.json, seeds.md and seeds.png in `out_dir`; returns the JSON's contents."""
    if not rows:
        raise PegrlError(f"{out_dir}: no finished runs to tabulate")
    s = spread(rows)
    data = {"title": title, "command": command, "spread": s, "guide": guide,
            "runs": [r.__dict__ for r in rows]}  # fmt: skip
    atomic_write_json(out_dir / TABLE_JSON, data)
    head = "success (Wilson 95 % low) | mean steps | peak step-mean abs F (N)"
    lines = [
        f"# {title}",
        "",
        f"Made by `{command}`. Final evaluation of each run: {rows[0].episodes} episodes "
        f"from seed {guide['seed']} (no training run or test uses them), the guide on the "
        "same seeds. *kept*: the actor the run keeps (the best tested one where the run "
        "selects, `train.selection`); *last*: the actor it ended with.",
        "",
        f"| seed | frames | batch | kept: {head} | selected at | last: success | wall (min) |",
        "|---:|---:|---:|---|---:|---:|---:|---|---:|",
    ]
    for r in rows:
        last = r.last or r.kept
        wall = "-" if r.wall_s is None else f"{r.wall_s / 60:.1f}"
        at = "-" if r.selected_at is None else str(r.selected_at)
        lines.append(
            f"| {r.seed} | {r.frames} | {r.batch_size} | {_cell(r.kept)} | {at} | "
            f"{_successes(last)}/{last['episodes']} | {wall} |"
        )
    lines.append(f"| guide | - | - | {_cell(guide)} | - | - | - |")
    lines += ["", "Spread over seeds (success rate; mean steps of the successes):", ""]
    lines += ["| actor | mean ± s.d. | min | max | seeds >= 95 % | steps mean ± s.d. |"]
    lines += ["|---|---|---:|---:|---:|---|"]
    for which in ("kept", "last"):
        w = s[which]
        lines.append(
            f"| {which} | {w['success_mean']:.3f} ± {w['success_sd']:.3f} | "
            f"{w['success_min']:.2f} | {w['success_max']:.2f} | {w['seeds_at_95']}/{w['n']} | "
            f"{w['steps_mean']:.1f} ± {w['steps_sd']:.1f} |"
        )
    atomic_write_text(out_dir / TABLE_MD, "\n".join(lines) + "\n")
    _plot(rows, guide, out_dir / TABLE_PNG, title)
    return data


def _plot(rows: Sequence[SeedRow], guide: dict[str, Any], path: Path, title: str) -> None:
    """Success rate per seed, kept and last actor, with the guide's as a line."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.2))
    x = range(len(rows))
    width = 0.38
    ax.bar([i - width / 2 for i in x], [r.kept["success_rate"] for r in rows], width,
           label="kept actor")  # fmt: skip
    ax.bar([i + width / 2 for i in x], [(r.last or r.kept)["success_rate"] for r in rows],
           width, label="last actor")  # fmt: skip
    ax.axhline(guide["success_rate"], color="k", ls="--", lw=1, label="guide")
    ax.set_xticks(list(x), [f"seed {r.seed}" for r in rows])
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("final success rate")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    shutil.move(tmp, path)
