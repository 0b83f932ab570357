"""One run's learning curves as PNGs (`pegrl plot RUN`), from its metrics.csv.

- `<name>-tests.png`: the annealing tests' completion rate, mean reward per step and steps
  to complete against training steps, drawn by the report's own figure
  (`pegrl.report.figures.plot_curves`, the paper's Figs. 4-7) for this one run.
- `<name>-reward-terms.png`: each named reward term (`reward/<term>`, the mean per step
  of a collector batch) against training steps.
- `<name>-train.png`: the training episodes' reward (`train/episode_reward`) and steps
  (`train/episode_steps`) against training steps.

Resumed sessions re-log steps after their checkpoint; the report's reader keeps the last
session's rows (`pegrl.report.data.load_run`), so the curves do not fold back.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from pegrl.errors import PegrlError
from pegrl.report.data import Run, load_run
from pegrl.report.figures import X_LABEL, plot_curves, pyplot
from pegrl.runs.folder import CONFIG_FILE, METRICS_FILE

REWARD_PREFIX = "reward/"
TRAIN_KEYS: dict[str, str] = {
    "train/episode_reward": "episode reward (-)",
    "train/episode_steps": "episode steps",
}
"""The training-episode curves of `<name>-train.png`, key -> axis label."""


def _wanted(key: str) -> bool:
    return key.startswith(REWARD_PREFIX) or key in TRAIN_KEYS


def read_run_curves(run_dir: str | Path) -> Run:
    """The run's curves (the report's test curves, every `reward/<term>`, `TRAIN_KEYS`)."""
    path = Path(run_dir)
    if not (path / METRICS_FILE).is_file():
        raise PegrlError(f"{path}: no {METRICS_FILE} (not a pegrl run folder, or not started)")
    seed = 0
    if (path / CONFIG_FILE).is_file():
        # the seed only labels the run's line: a config that no longer loads is no reason
        # to refuse the plot, so it is read as plain YAML, not as a checked recipe
        data = yaml.safe_load((path / CONFIG_FILE).read_text(errors="replace"))
        if isinstance(data, dict) and isinstance(data.get("seed"), int):
            seed = data["seed"]
    return load_run(path.name, seed, path, also=_wanted)


def _line_figure(run: Run, keys: dict[str, str], title: str, out: Path) -> None:
    """One panel per key (value against training steps)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(keys), figsize=(5 * len(keys), 4), squeeze=False)
    for ax, (key, label) in zip(axes[0], keys.items(), strict=True):
        x, y = run.curves.get(key, (np.array([]), np.array([])))
        if x.size:
            ax.plot(x, y, lw=1.0, marker=".", ms=3)
        else:
            ax.text(0.5, 0.5, f"no {key} logged", transform=ax.transAxes, ha="center")
        ax.set_xlabel(X_LABEL)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def _terms_figure(run: Run, title: str, out: Path) -> None:
    """Every `reward/<term>` as one line on one axis (they share the reward's scale)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    terms = sorted(k for k in run.curves if k.startswith(REWARD_PREFIX))
    for key in terms:
        x, y = run.curves[key]
        style = {"color": "k", "lw": 1.6} if key.endswith("/total") else {"lw": 1.0}
        ax.plot(x, y, label=key[len(REWARD_PREFIX) :], **style)
    if terms:
        ax.legend(fontsize=8, loc="best")
    else:
        ax.text(0.5, 0.5, "no reward/<term> logged", transform=ax.transAxes, ha="center")
    ax.set_xlabel(X_LABEL)
    ax.set_ylabel("reward term per step (collector batch mean)")
    ax.grid(alpha=0.3)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_run(run_dir: str | Path, out_dir: str | Path | None = None) -> list[Path]:
    """Draw the run's curves into `out_dir` (default: the run folder); returns the PNGs."""
    run = read_run_curves(run_dir)
    out = Path(run_dir) if out_dir is None else Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".{run.name}-plot.tmp"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise PegrlError(f"cannot write plots to {out}: {exc.strerror or exc}") from None
    paths = [out / f"{run.name}-{kind}.png" for kind in ("tests", "reward-terms", "train")]
    plot_curves([run], run.name, paths[0])
    _terms_figure(run, f"{run.name}: reward terms of the collected steps", paths[1])
    _line_figure(run, TRAIN_KEYS, f"{run.name}: training episodes", paths[2])
    return paths
