"""The method §7 ablation study behind `pegrl ablations`: several seeds per variant, resumable.

Each variant is a recipe in `recipes/ablations/<variant>.yaml` (all with
`base: ../insert.yaml`); run `(variant, seed)` is trained as `runs/abl-<variant>-s<seed>`
with `seed=<seed> name=abl-<variant>-s<seed>` overrides. The driver is long-running and
can be stopped and restarted at any time; for every run it decides from the run folder:

| folder state                                   | action                               |
|------------------------------------------------|--------------------------------------|
| `final_eval.json` present                      | skip (finished)                      |
| `config.yaml` and `checkpoint.pt` present      | `pegrl train --resume runs/<name>`   |
| folder exists, but no checkpoint (killed early)| train afresh with `--overwrite`      |
| no folder                                      | train afresh                         |

Runs go one after the other, each in its own `pegrl train` process (a crash in one run
does not take the others down). Ctrl-C in a run (exit 130: the run has checkpointed) stops
the driver; a failed run is reported and the driver goes on with the next one. Every
launched command is appended, with the machine it ran on, to `runs/ablations.log`
(JSON lines), which `pegrl report` quotes.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pegrl.errors import PegrlError
from pegrl.progress import Progress
from pegrl.resources import recipes_dir
from pegrl.runinfo import cpu_model
from pegrl.runs import CHECKPOINT_FILE, CONFIG_FILE, FINAL_EVAL_FILE


@dataclass(frozen=True)
class Variant:
    """One method §7 ablation: what its recipe switches and how the report names it."""

    name: str
    """The recipe is `recipes/ablations/<name>.yaml`; runs are `abl-<name>-s<seed>`."""
    description: str
    """What the recipe changes against `recipes/insert.yaml`."""
    title: str
    """The report's name for the experiment (runs table, figure titles)."""
    paper_figure: str
    """The paper's figure it reproduces, "none" for pegrl's own ablations."""


VARIANTS: dict[str, Variant] = {
    v.name: v
    for v in (
        Variant(
            "full",
            "full method (normalised return, guidance, pretraining, prioritised replay)",
            "full method",
            "Fig. 4",
        ),
        Variant(
            "no-normret",
            "without the normalised return (train.loss.normalized_return=false)",
            "without the normalised return",
            "Fig. 5",
        ),
        Variant(
            "no-guidance",
            "without guidance (train.guidance.epsilon=0)",
            "without guidance",
            "Fig. 6",
        ),
        Variant(
            "no-pretrain",
            "without pretraining (train.pretrain.actor=false, critic=false)",
            "without pretraining",
            "Fig. 7",
        ),
        Variant(
            "uniform-replay",
            "uniform replay (train.replay.prioritized=false)",
            "uniform replay (pegrl's own ablation)",
            "none",
        ),
        Variant(
            "paper-actor-loss",
            "the paper's pure TD3 actor loss (train.loss.guide_bc=false)",
            "the paper's actor loss, no guide anchor (pegrl's own)",
            "none",
        ),
    )
}
"""The ablation table, variant name -> Variant, in the report's order: the driver runs
these and `pegrl report` reads their runs back."""

DEFAULT_SEEDS = (0, 1, 2)
RECIPES_DIR = recipes_dir() / "ablations"
"""The variants' recipes (the source checkout's or the installed wheel's)."""
LOG_FILE = "ablations.log"
DRIVER_KEYS = ("name", "seed")
"""Recipe keys the driver sets per run; an extra override may not touch them."""


def run_name(variant: str, seed: int) -> str:
    """`abl-<variant>-s<seed>`."""
    return f"abl-{variant}-s{seed}"


def check_variants(variants: list[str] | None) -> list[str]:
    """The variants to run (all by default), rejecting unknown names."""
    if not variants:
        return list(VARIANTS)
    for v in variants:
        if v not in VARIANTS:
            raise PegrlError(
                f"unknown ablation variant {v!r}: expected one of {', '.join(VARIANTS)}"
            )
    return list(dict.fromkeys(variants))


@dataclass
class PlannedRun:
    """What the driver will do for one (variant, seed)."""

    variant: str
    seed: int
    name: str
    run_dir: Path
    action: str
    """skip | resume | restart | train."""
    command: list[str] = field(default_factory=list)
    """The `pegrl ...` argument list (empty for skip)."""

    def describe(self) -> str:
        """One line: action, run name and the command."""
        if self.action == "skip":
            return f"skip     {self.name} (finished: {self.run_dir}/final_eval.json)"
        return f"{self.action:<8} {self.name}: pegrl {' '.join(self.command)}"


def _check_existing(run_dir: Path, name: str, seed: int) -> None:
    """A folder being resumed must be the run we mean (same name and seed)."""
    try:
        saved = yaml.safe_load((run_dir / CONFIG_FILE).read_text()) or {}
    except (OSError, yaml.YAMLError):
        raise PegrlError(f"{run_dir}/{CONFIG_FILE}: unreadable, cannot resume") from None
    if saved.get("name") != name or saved.get("seed") != seed:
        raise PegrlError(
            f"{run_dir}: holds run {saved.get('name')!r} seed {saved.get('seed')!r}, "
            f"expected {name!r} seed {seed}"
        )


def plan(
    variants: list[str] | None = None,
    seeds: list[int] | tuple[int, ...] = DEFAULT_SEEDS,
    runs_dir: str | Path = "runs",
    recipes_dir: str | Path = RECIPES_DIR,
    overrides: list[str] | None = None,
) -> list[PlannedRun]:
    """The action for each (variant, seed), variant-major, decided from the run folders.
    `overrides` (normalised `key=value`) go to fresh runs; resumed runs keep their saved
    recipe."""
    for o in overrides or []:
        if o.split("=", 1)[0] in DRIVER_KEYS:
            raise PegrlError(f"ablations: override {o!r} is set by the driver per run")
    runs_dir, recipes_dir = Path(runs_dir), Path(recipes_dir)
    if not seeds:
        raise PegrlError("ablations: no seeds given")
    out: list[PlannedRun] = []
    for variant in check_variants(variants):
        recipe = recipes_dir / f"{variant}.yaml"
        if not recipe.is_file():
            raise PegrlError(f"ablation recipe not found: {recipe}")
        for seed in seeds:
            out.append(
                plan_run(recipe, variant, seed, run_name(variant, seed), runs_dir, overrides)
            )
    return out


def plan_run(
    recipe: Path,
    label: str,
    seed: int,
    name: str,
    runs_dir: Path,
    overrides: list[str] | None = None,
) -> PlannedRun:
    """The action for training `recipe` with `seed` as `runs_dir/name`, decided from the
    run folder (the table above); `label` is what the run is reported under (the variant,
    or the recipe's name for `pegrl seeds`)."""
    run_dir = runs_dir / name
    base = [str(recipe), f"seed={seed}", f"name={name}", *(overrides or [])]
    fresh = ["train", *base, "--runs-dir", str(runs_dir)]
    if (run_dir / FINAL_EVAL_FILE).is_file():
        return PlannedRun(label, seed, name, run_dir, "skip")
    if (run_dir / CONFIG_FILE).is_file() and (run_dir / CHECKPOINT_FILE).is_file():
        _check_existing(run_dir, name, seed)
        return PlannedRun(label, seed, name, run_dir, "resume", ["train", "--resume", str(run_dir)])
    if run_dir.exists() and any(run_dir.iterdir()):
        return PlannedRun(label, seed, name, run_dir, "restart", [*fresh, "--overwrite"])
    return PlannedRun(label, seed, name, run_dir, "train", fresh)


def machine_info() -> dict[str, Any]:
    """Host, OS, CPU model and count, Python/torch versions (for the report)."""
    info: dict[str, Any] = {
        "host": platform.node(),
        "os": platform.platform(),
        "cpu": cpu_model(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
    }
    try:
        # Imported here, not at the top: the driver itself needs no torch (every run is its
        # own `pegrl train` process), and a machine without torch still gets the rest.
        import torch

        info["torch"] = torch.__version__
        info["cuda"] = torch.cuda.get_device_name(0) if torch.cuda.is_available() else None
    except Exception:  # torch missing or no driver: the rest is still useful
        pass
    return info


def _log(runs_dir: Path, record: dict[str, Any]) -> None:
    runs_dir.mkdir(parents=True, exist_ok=True)
    with (runs_dir / LOG_FILE).open("a") as fh:
        fh.write(json.dumps(record, sort_keys=True) + "\n")


def _run_child(cmd: list[str]) -> tuple[int, bool]:
    """Run `cmd` to its end; (exit status, whether Ctrl-C was pressed meanwhile).

    Ctrl-C reaches the child too (same process group): `pegrl train` then checkpoints and
    exits 130, so the driver waits for it instead of killing it (`subprocess.call` would).
    """
    proc = subprocess.Popen(cmd)
    interrupted = False
    while True:
        try:
            return proc.wait(), interrupted
        except KeyboardInterrupt:
            interrupted = True


def execute(
    runs: list[PlannedRun], runs_dir: str | Path = "runs", progress: bool | None = None
) -> int:
    """Run the planned commands one by one (`python -m pegrl.cli ...`); 0 if all finished,
    130 if a run was interrupted (the driver stops there), 1 if any failed. `progress`
    (`pegrl.progress.Progress`, on stderr: a bar on a terminal, else a line after each
    run) counts the runs done out of those planned, the finished ones skipped included."""
    skipped = sum(run.action == "skip" for run in runs)
    with Progress(len(runs), "ablations", "run", initial=skipped, enabled=progress) as bar:
        return _execute(runs, Path(runs_dir), bar)


def _execute(runs: list[PlannedRun], runs_dir: Path, bar: Progress) -> int:
    machine = machine_info()
    failed: list[str] = []
    for run in runs:
        print(f"pegrl ablations: {run.describe()}", flush=True)
        if run.action == "skip":
            continue
        t0 = time.time()
        rc, interrupted = _run_child([sys.executable, "-m", "pegrl.cli", *run.command])
        _log(
            runs_dir,
            {
                "run": run.name,
                "action": run.action,
                "command": "pegrl " + " ".join(run.command),
                "returncode": rc,
                "started": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(t0)),
                "wall_s": round(time.time() - t0, 1),
                "machine": machine,
            },
        )
        if rc == 130 or interrupted:
            print(f"pegrl ablations: {run.name} interrupted; rerun to resume", flush=True)
            return 130
        if rc != 0:
            failed.append(run.name)
            print(f"pegrl ablations: {run.name} failed (exit {rc})", flush=True)
        bar.update(1, last=run.name, failed=len(failed))
    if failed:
        print(f"pegrl ablations: failed runs: {', '.join(failed)}", flush=True)
        return 1
    return 0
