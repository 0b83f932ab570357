"""The method §7 ablation study behind `pegrl ablations`: several seeds per variant, resumable,
completed over as many sessions and machines as it takes.

Each variant is a recipe in `recipes/ablations/<variant>.yaml` (all with
`base: ../paper/insert.yaml`, the paper's recipe); run `(variant, seed)` is trained as
`runs/abl-<variant>-s<seed>` with `seed=<seed> name=abl-<variant>-s<seed>` overrides. Every
finished run is copied into `results/<name>/` (`pegrl.results`), the repository's record,
and the driver decides for every run from `results/` first, then from the run folder:

| state                                              | action                             |
|----------------------------------------------------|------------------------------------|
| `results/<name>/final_eval.json` present           | skip (in results/)                 |
| `runs/<name>/final_eval.json` present              | collect it into results/           |
| `config.yaml` and `checkpoint.pt` present          | `pegrl train --resume runs/<name>` |
| folder exists, but no checkpoint (killed early)    | train afresh with `--overwrite`    |
| no folder                                          | train afresh                       |

Each run is its own `pegrl train` process (a crash in one run does not take the others
down), `jobs` of them at a time (each then with `train.threads=1`, so that two runs on two
cores do not fight for them); how a command is started is one function (`Launch`), the
seam for a distributed launcher. Ctrl-C (exit 130: every run in flight checkpoints) stops
the driver; a failed run is reported and the driver goes on with the others. Each session
appends to `results/driver-log.jsonl` (`pegrl.results.append_log`) a session record (the
command line, the machine, its start and end) and one record per run (command, start, end,
wall time, exit status), which `pegrl report` quotes.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import yaml

from pegrl.errors import PegrlError
from pegrl.progress import Progress
from pegrl.resources import recipes_dir
from pegrl.results import RESULTS_DIR, append_log, collect_run, is_collected
from pegrl.runinfo import cpu_model
from pegrl.runs import CHECKPOINT_FILE, CONFIG_FILE, FINAL_EVAL_FILE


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
) -> list[PlannedRun]:
    """The action for each (variant, seed), variant-major, decided from `results_dir` and
    the run folders. `overrides` (normalised `key=value`) go to fresh runs; resumed runs
    keep their saved recipe. With `jobs > 1` every command gets `PARALLEL_OVERRIDES`."""
    for o in overrides or []:
        if o.split("=", 1)[0] in DRIVER_KEYS:
            raise PegrlError(f"ablations: override {o!r} is set by the driver per run")
    runs_dir, recipes_dir = Path(runs_dir), Path(recipes_dir)
    if not seeds:
        raise PegrlError("ablations: no seeds given")
    parallel = list(PARALLEL_OVERRIDES) if jobs > 1 else []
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


class Child(Protocol):
    """A launched run as the dispatcher sees it (`subprocess.Popen` is one)."""

    def poll(self) -> int | None:
        """The exit status, None while it runs."""


Launch = Callable[[list[str]], Child]
"""Starts one `pegrl` command (its argument list, `python -m pegrl.cli` prepended by the
caller) and returns at once. The local launcher is `subprocess.Popen`: the children share
the driver's process group, so Ctrl-C reaches them and each checkpoints (exit 130)."""

POLL_S = 0.5
"""How often the dispatcher looks at the runs in flight, s."""


def _stamp(t: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z", time.localtime(t))


def execute(
    runs: list[PlannedRun],
    runs_dir: str | Path = "runs",
    progress: bool | None = None,
    *,
    results_dir: str | Path = RESULTS_DIR,
    jobs: int = 1,
    launch: Launch = subprocess.Popen,
    argv: list[str] | None = None,
) -> int:
    """Run the planned commands, `jobs` at a time (`python -m pegrl.cli ...` through
    `launch`), and collect every finished run into `results_dir`; 0 if all finished, 130 if
    a run was interrupted (the driver starts no new run and waits for those in flight), 1
    if any failed. `progress` (`pegrl.progress.Progress`, on stderr: a bar on a terminal,
    else a line after each run) counts the runs done out of those planned, the ones
    already in results/ included. `argv` (the driver's own command line) goes in the log."""
    if jobs < 1:
        raise PegrlError(f"ablations: --jobs {jobs}: must be >= 1")
    skipped = sum(run.action == "skip" for run in runs)
    session = {
        "session": _stamp(time.time()),
        "command": " ".join(argv) if argv else None,
        "jobs": jobs,
        "machine": machine_info(),
        "runs_dir": str(runs_dir),
    }
    append_log(results_dir, {"event": "session-start", **session})
    t0 = time.time()
    with Progress(len(runs), "ablations", "run", initial=skipped, enabled=progress) as bar:
        rc = _Dispatcher(runs, Path(results_dir), bar, session["session"], launch).run(jobs)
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


class _Dispatcher:
    """Keeps up to `jobs` runs in flight and records each one as it ends."""

    def __init__(
        self,
        runs: list[PlannedRun],
        results_dir: Path,
        bar: Progress,
        session: str,
        launch: Launch,
    ) -> None:
        self.queue = list(runs)
        self.results_dir = results_dir
        self.bar = bar
        self.session = session
        self.launch = launch
        self.failed: list[str] = []
        self.interrupted = False
        self.flight: list[tuple[PlannedRun, Child, float]] = []

    def run(self, jobs: int) -> int:
        while self.queue or self.flight:
            try:
                while self.queue and len(self.flight) < jobs and not self.interrupted:
                    self._start(self.queue.pop(0))
                if self.interrupted and not self.flight:
                    break
                self._reap()
                if self.flight:
                    time.sleep(POLL_S)
            except KeyboardInterrupt:  # the children got it too: wait for their checkpoints
                self.interrupted = True
        if self.interrupted:
            return 130
        if self.failed:
            print(f"pegrl ablations: failed runs: {', '.join(self.failed)}", flush=True)
            return 1
        return 0

    def _start(self, run: PlannedRun) -> None:
        print(f"pegrl ablations: {run.describe()}", flush=True)
        if run.action == "skip":
            return
        if not run.trains:  # finished on this machine, not yet in results/
            self._collect(run)
            self.bar.update(1, last=run.name, failed=len(self.failed))
            return
        child = self.launch([sys.executable, "-m", "pegrl.cli", *run.command])
        self.flight.append((run, child, time.time()))

    def _reap(self) -> None:
        for entry in list(self.flight):
            run, child, t0 = entry
            rc = child.poll()
            if rc is None:
                continue
            self.flight.remove(entry)
            self._record(run, rc, t0)

    def _record(self, run: PlannedRun, rc: int, t0: float) -> None:
        t1 = time.time()
        append_log(
            self.results_dir,
            {
                "event": "run",
                "session": self.session,
                "run": run.name,
                "action": run.action,
                "command": "pegrl " + " ".join(run.command),
                "returncode": rc,
                "started": _stamp(t0),
                "ended": _stamp(t1),
                "wall_s": round(t1 - t0, 1),
            },
        )
        if rc == 130:
            self.interrupted = True
            print(f"pegrl ablations: {run.name} interrupted; rerun to resume", flush=True)
            return
        if rc != 0:
            self.failed.append(run.name)
            print(f"pegrl ablations: {run.name} failed (exit {rc})", flush=True)
        else:
            self._collect(run)
        self.bar.update(1, last=run.name, failed=len(self.failed))

    def _collect(self, run: PlannedRun) -> None:
        try:
            done = collect_run(run.run_dir, self.results_dir)
        except PegrlError as exc:  # e.g. results/ holds another run of that name
            self.failed.append(run.name)
            print(f"pegrl ablations: {run.name} not collected: {exc}", flush=True)
            return
        print(f"pegrl ablations: collected {done.describe()}", flush=True)
