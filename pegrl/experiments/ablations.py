"""The method §7 ablation study behind `pegrl ablations`: several seeds per variant, resumable,
completed over as many sessions and machines as it takes.

Each variant is a recipe in `recipes/ablations/<variant>.yaml` (all with
`base: ../paper/insert.yaml`, the paper's recipe); run `(variant, seed)` is trained as
`runs/abl-<variant>-s<seed>` with `seed=<seed> name=abl-<variant>-s<seed>` overrides. Every
finished run is copied into `results/<name>/` (`pegrl.runs.results`), the repository's record,
and the driver decides for every run from `results/` first, then from the run folder:

| state                                              | action                             |
|----------------------------------------------------|------------------------------------|
| `results/<name>/final_eval.json` present           | skip (in results/)                 |
| `runs/<name>/final_eval.json` present              | collect it into results/           |
| `config.yaml` and `checkpoint.pt` present          | `pegrl train --resume runs/<name>` |
| folder exists, but no checkpoint (killed early)    | train afresh with `--overwrite`    |
| no folder                                          | train afresh                       |

Each run is its own `pegrl train` process (a crash in one run does not take the others
down), started by `train_unit` where `pegrl.core.dispatch` places it: `jobs` of them at a time
on this machine, or one Ray task each on a Ray cluster (`ray`: `local`, `auto` or an
address; the commands then name absolute paths, and the finished run's small files come
back to this machine's run folder, `bring_back`, whether or not the node shares its
disk). With several runs at once each gets `train.threads=1`, so that two runs on two
cores do not fight for them. Ctrl-C (exit 130: every run in flight checkpoints) stops
the driver; a failed run is reported and the driver goes on with the others. Each session
appends to `results/driver-log.jsonl` (`pegrl.runs.results.append_log`) a session record (the
command line, the machine, its start and end) and one record per run (command, start, end,
wall time, exit status), which `pegrl report` quotes.
"""

from __future__ import annotations

import functools
import os
import platform
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pegrl.core.dispatch import Placement, dispatch
from pegrl.core.resources import recipes_dir
from pegrl.errors import PegrlError
from pegrl.io import atomic_write_bytes, portable_path, portable_text
from pegrl.runs.folder import CHECKPOINT_FILE, CONFIG_FILE, FINAL_EVAL_FILE
from pegrl.runs.info import cpu_model
from pegrl.runs.results import RESULTS_DIR, append_log, collect_run, is_collected, result_files


@dataclass(frozen=True)
class Variant:
    """One method §7 ablation: what its recipe switches and how the report names it."""

    name: str
    """The recipe is `recipes/ablations/<name>.yaml`; runs are `abl-<name>-s<seed>`."""
    description: str
    """What the recipe changes against `recipes/paper/insert.yaml`."""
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
            "without guided exploration, the guide anchor kept (train.guidance.epsilon=0)",
            "without guidance, anchor kept",
            "Fig. 6",
        ),
        Variant(
            "no-guidance-strict",
            "without any online use of the guide (train.guidance.epsilon=0, "
            "train.loss.guide_bc=false)",
            "without guidance, strict (no anchor)",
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
these (every one with `DEFAULT_SEEDS`, at its recipe's budget) and `pegrl report` reads
their runs back."""

DEFAULT_SEEDS = (0, 1, 2)
RECIPES_DIR = recipes_dir() / "ablations"
"""The variants' recipes (the source checkout's or the installed wheel's)."""
DRIVER_KEYS = ("name", "seed")
"""Recipe keys the driver sets per run; an extra override may not touch them."""
PARALLEL_OVERRIDES = ("train.threads=1",)
"""Added to every run's command when several run at once: one learner thread per run."""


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
    """skip | collect | resume | restart | train."""
    command: list[str] = field(default_factory=list)
    """The `pegrl ...` argument list (empty for skip and collect)."""

    def describe(self) -> str:
        """One line: action, run name and the command."""
        if self.action == "skip":
            return f"skip     {self.name} (finished)"
        if self.action == "collect":
            return f"collect  {self.name} (finished: {self.run_dir}/{FINAL_EVAL_FILE})"
        return f"{self.action:<8} {self.name}: pegrl {' '.join(self.command)}"

    @property
    def trains(self) -> bool:
        """Whether the run needs a `pegrl train` process."""
        return bool(self.command)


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
    results_dir: str | Path = RESULTS_DIR,
    jobs: int = 1,
    ray: str | None = None,
) -> list[PlannedRun]:
    """The action for each (variant, seed), variant-major, decided from `results_dir` and
    the run folders. `overrides` (normalised `key=value`) go to fresh runs; resumed runs
    keep their saved recipe. With `jobs > 1` or on Ray (`ray`: an address, see `execute`)
    every command gets `PARALLEL_OVERRIDES`; on Ray the paths are absolute (a Ray worker
    does not run in this folder)."""
    for o in overrides or []:
        if o.split("=", 1)[0] in DRIVER_KEYS:
            raise PegrlError(f"ablations: override {o!r} is set by the driver per run")
    runs_dir, recipes_dir = Path(runs_dir), Path(recipes_dir)
    if ray is not None:
        runs_dir, recipes_dir = runs_dir.resolve(), recipes_dir.resolve()
    if not seeds:
        raise PegrlError("ablations: no seeds given")
    parallel = list(PARALLEL_OVERRIDES) if jobs > 1 or ray is not None else []
    out: list[PlannedRun] = []
    for variant in check_variants(variants):
        recipe = recipes_dir / f"{variant}.yaml"
        if not recipe.is_file():
            raise PegrlError(f"ablation recipe not found: {recipe}")
        for seed in seeds:
            name = run_name(variant, seed)
            out.append(
                plan_run(recipe, variant, seed, name, runs_dir, overrides, results_dir, parallel)
            )
    return out


def plan_run(
    recipe: Path,
    label: str,
    seed: int,
    name: str,
    runs_dir: Path,
    overrides: list[str] | None = None,
    results_dir: str | Path | None = None,
    extra: Sequence[str] = (),
) -> PlannedRun:
    """The action for training `recipe` with `seed` as `runs_dir/name`, decided from
    `results_dir` (when given) and the run folder (the table above); `label` is what the
    run is reported under (the variant, or the recipe's name for `pegrl seeds`). `extra`
    overrides go to every command, resumed ones included (`PARALLEL_OVERRIDES`)."""
    run_dir = runs_dir / name
    base = [str(recipe), f"seed={seed}", f"name={name}", *(overrides or []), *extra]
    fresh = ["train", *base, "--runs-dir", str(runs_dir)]
    if results_dir is not None and is_collected(results_dir, name):
        return PlannedRun(label, seed, name, run_dir, "skip")
    if (run_dir / FINAL_EVAL_FILE).is_file():
        return PlannedRun(label, seed, name, run_dir, "skip" if results_dir is None else "collect")
    if (run_dir / CONFIG_FILE).is_file() and (run_dir / CHECKPOINT_FILE).is_file():
        _check_existing(run_dir, name, seed)
        cmd = ["train", "--resume", str(run_dir), *extra]
        return PlannedRun(label, seed, name, run_dir, "resume", cmd)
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


@dataclass(frozen=True)
class RunOutcome:
    """How one `pegrl train` process ended (`train_unit`)."""

    returncode: int
    started: float
    ended: float
    """Wall-clock start and end, s since the epoch."""
    files: dict[str, bytes] = field(default_factory=dict)
    """The finished run's result files (`pegrl.runs.results.result_files`), relative to its
    folder, brought back from where it ran (Ray); empty locally."""


INTERRUPT_WAIT_S = 2.0
"""After a Ray task is cancelled, how long its `pegrl train` gets to notice a Ctrl-C of its
own before the task forwards one (twice would cut its checkpoint short)."""


def train_unit(run: PlannedRun, bring_back: bool = False) -> RunOutcome:
    """One run's `pegrl train` process (`python -m pegrl.cli ...`) where this unit runs
    (`pegrl.core.dispatch`), to its end. `bring_back`: return the finished run's result files
    (a Ray node may not share this machine's disk). A KeyboardInterrupt (a cancelled Ray
    task; a local child gets Ctrl-C from the terminal itself) is passed on to the process
    as SIGINT, so that it checkpoints and exits 130."""
    t0 = time.time()
    child = subprocess.Popen([sys.executable, "-m", "pegrl.cli", *run.command])
    try:
        rc = child.wait()
    except KeyboardInterrupt:
        try:
            rc = child.wait(timeout=INTERRUPT_WAIT_S)
        except subprocess.TimeoutExpired:
            child.send_signal(signal.SIGINT)
            rc = child.wait()
    files: dict[str, bytes] = {}
    if bring_back and rc == 0:
        files = {f: (run.run_dir / f).read_bytes() for f in result_files(run.run_dir)}
    return RunOutcome(rc, t0, time.time(), files)


def _stamp(t: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z", time.localtime(t))


def execute(
    runs: list[PlannedRun],
    runs_dir: str | Path = "runs",
    progress: bool | None = None,
    *,
    results_dir: str | Path = RESULTS_DIR,
    jobs: int = 1,
    ray: str | None = None,
    argv: list[str] | None = None,
) -> int:
    """Run the planned commands, `jobs` at a time on this machine or as Ray tasks on
    `ray` (`pegrl.core.dispatch`: `local`, `auto` or a cluster address), and collect every
    finished run into `results_dir`; 0 if all finished, 130 if a run was interrupted (the
    driver starts no new run and waits for those in flight; on Ray it interrupts them, and
    each checkpoints), 1 if any failed. `progress` (`pegrl.core.progress.Progress`, on stderr:
    a bar on a terminal, else a line after each run) counts the runs done out of those
    planned, the ones already in results/ included. `argv` (the driver's own command line)
    goes in the log."""
    if jobs < 1:
        raise PegrlError(f"ablations: --jobs {jobs}: must be >= 1")
    placement = Placement(jobs=jobs, ray=ray)
    session = {
        "session": _stamp(time.time()),
        "command": portable_text(" ".join(argv)) if argv else None,
        "jobs": jobs,
        "ray": ray,
        "machine": machine_info(),
        "runs_dir": portable_path(runs_dir),
    }
    append_log(results_dir, {"event": "session-start", **session})
    t0 = time.time()
    driver = _Driver(Path(results_dir), session["session"])
    rc = driver.run(runs, placement, progress)
    append_log(
        results_dir,
        {
            "event": "session-end",
            "session": session["session"],
            "ended": _stamp(time.time()),
            "wall_s": round(time.time() - t0, 1),
            "returncode": rc,
        },
    )
    return rc


class _Driver:
    """Collects what is finished, dispatches the runs that train, records each as it ends."""

    def __init__(self, results_dir: Path, session: str) -> None:
        self.results_dir = results_dir
        self.session = session
        self.failed: list[str] = []

    def run(self, runs: list[PlannedRun], placement: Placement, progress: bool | None) -> int:
        for run in runs:
            print(f"pegrl ablations: {run.describe()}", flush=True)
            if run.action == "collect":  # finished on this machine, not yet in results/
                self._collect(run)
        trains = [run for run in runs if run.trains]
        unit = functools.partial(train_unit, bring_back=placement.ray is not None)
        try:
            dispatch(
                unit,
                trains,
                [run.name for run in trains],
                placement,
                desc="ablations",
                unit="run",
                on_result=lambda i, outcome: self._record(trains[i], outcome),
                in_threads=True,  # each unit's work is its own `pegrl train` process
                initial=len(runs) - len(trains),
                progress=progress,
            )
        except KeyboardInterrupt:  # every run in flight got it too, and checkpointed
            return 130
        if self.failed:
            print(f"pegrl ablations: failed runs: {', '.join(self.failed)}", flush=True)
            return 1
        return 0

    def _record(self, run: PlannedRun, outcome: RunOutcome) -> dict[str, Any]:
        """Log the run, bring back and collect it when it finished; raises
        KeyboardInterrupt for an interrupted one (the driver then stops, as on Ctrl-C)."""
        rc = outcome.returncode
        append_log(
            self.results_dir,
            {
                "event": "run",
                "session": self.session,
                "run": run.name,
                "action": run.action,
                "command": "pegrl " + " ".join(run.command),
                "returncode": rc,
                "started": _stamp(outcome.started),
                "ended": _stamp(outcome.ended),
                "wall_s": round(outcome.ended - outcome.started, 1),
            },
        )
        if rc == 130:
            print(f"pegrl ablations: {run.name} interrupted; rerun to resume", flush=True)
            raise KeyboardInterrupt
        if rc != 0:
            self.failed.append(run.name)
            print(f"pegrl ablations: {run.name} failed (exit {rc})", flush=True)
        else:
            bring_back(run.run_dir, outcome.files)
            self._collect(run)
        return {"failed": len(self.failed)}

    def _collect(self, run: PlannedRun) -> None:
        try:
            done = collect_run(run.run_dir, self.results_dir)
        except PegrlError as exc:  # e.g. results/ holds another run of that name
            self.failed.append(run.name)
            print(f"pegrl ablations: {run.name} not collected: {exc}", flush=True)
            return
        print(f"pegrl ablations: collected {done.describe()}", flush=True)


def bring_back(run_dir: Path, files: dict[str, bytes]) -> list[str]:
    """Write the result files a run sent back into `run_dir` where they are missing or
    differ (a Ray node without this machine's disk); the same files (a run on this
    machine, a shared disk) are left alone. Returns the files written."""
    written = []
    for name, data in sorted(files.items()):
        path = run_dir / name
        if path.is_file() and path.read_bytes() == data:
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(path, data)
        written.append(name)
    return written
