"""Starting, resuming and extending a run in its folder (`runs/<name>/`, pegrl.runs.folder).

- One trainer per folder: `train` and `resume` hold the folder's `RunLock` for the whole
  session; a second trainer gets a one-line error naming the holder's PID and changes
  nothing.
- Ctrl-C is wired to the session's stop flag: the first SIGINT ends the session after the
  current batch with a checkpoint (status "interrupted"), or, during pretraining, after
  the current pretraining step without one (status "interrupted", the run has no
  checkpoint: `--resume` pretrains again); a second one aborts at once.
- `resume` continues from the checkpoint with the saved config. Overrides may change the
  keys that do not alter what was learned so far (`pegrl.runs.folder.RESUME_MUTABLE`); raising
  `train.collector.total_frames` extends a finished run, which then trains on and
  evaluates again. A finished run resumed as it is does nothing (status "finished").
"""

from __future__ import annotations

import json
import shutil
import signal
import threading
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from pegrl.collection.annealing import stays_stopped
from pegrl.config import RecipeConfig, load_recipe, require_extras
from pegrl.errors import PegrlError
from pegrl.policies.export import export_run
from pegrl.runs.folder import (
    CHECKPOINT_FILE,
    CONFIG_FILE,
    FINAL_EVAL_FILE,
    POLICY_DIR,
    RunLock,
    load_checkpoint,
    resume_config,
    run_dir_of,
    run_files,
)
from pegrl.runs.info import save_run_config
from pegrl.train.loop import Trainer, TrainResult
from pegrl.train.state import Counters
from pegrl.train.threads import fit_threads

__all__ = ["prepare_run_dir", "resume", "sigint_stops", "train"]


@contextmanager
def sigint_stops(stop: threading.Event) -> Iterator[None]:
    """While inside: the first Ctrl-C sets `stop`, the second raises KeyboardInterrupt.
    Outside the main thread (where Python delivers no signals) it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        if stop.is_set():
            signal.signal(signal.SIGINT, signal.default_int_handler)
            raise KeyboardInterrupt
        stop.set()

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _refuse_existing(run_dir: Path, overwrite: bool) -> None:
    """A one-line refusal of a run folder that holds a run (without `overwrite`): a finished
    one can be extended, an unfinished one resumed."""
    if not run_files(run_dir) or overwrite:
        return
    if (run_dir / FINAL_EVAL_FILE).is_file():
        raise PegrlError(
            f"{run_dir} holds a finished run: train it on with `pegrl train --resume "
            f"{run_dir} train.collector.total_frames=N`, pick another name=..., or pass "
            "--overwrite"
        )
    raise PegrlError(
        f"{run_dir} already exists: resume it with `pegrl train --resume {run_dir}`, "
        "pick another name=..., or pass --overwrite"
    )


def prepare_run_dir(cfg: RecipeConfig, runs_dir: str | Path, overwrite: bool = False) -> Path:
    """Create `runs_dir/<cfg.name>/` and write the resolved `config.yaml` (atomic; each
    session then appends what it runs on to `run.yaml`, pegrl.runs.info). The
    caller holds the folder's `RunLock`: `--overwrite` empties the folder but keeps the lock
    file (a new one would be a different file, which a second trainer could lock too)."""
    run_dir = run_dir_of(runs_dir, cfg.name)
    _refuse_existing(run_dir, overwrite)
    for path in run_files(run_dir):
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink()
    run_dir.mkdir(parents=True, exist_ok=True)
    save_run_config(cfg, run_dir)
    return run_dir


def _trainer(cfg: RecipeConfig, run_dir: Path, progress: bool | None) -> Trainer:
    """The session's `Trainer`, its thread counts fitted to the free cores
    (`pegrl.train.threads`), which its first line says when it lowers one."""
    fitted, note = fit_threads(cfg)
    if note is not None:
        print(f"pegrl train: {note}", flush=True)
    return Trainer(fitted, run_dir, progress)


def train(
    cfg: RecipeConfig,
    runs_dir: str | Path = "runs",
    overwrite: bool = False,
    progress: bool | None = None,
) -> TrainResult:
    """Train a fresh run of `cfg` in `runs_dir/<cfg.name>/`."""
    run_dir = run_dir_of(runs_dir, cfg.name)
    require_extras(cfg)  # an optional package missing: one line, and no folder left behind
    fit_threads(cfg)  # more threads than cores: one line, before any folder
    _refuse_existing(run_dir, overwrite)  # before anything is created or locked
    run_dir.mkdir(parents=True, exist_ok=True)
    with RunLock(run_dir):
        prepare_run_dir(cfg, runs_dir, overwrite)
        trainer = _trainer(cfg, run_dir, progress)
        return _run_session(trainer)


def _finished_at(run_dir: Path) -> int | None:
    """The frames of the run's final evaluation (final_eval.json), or None."""
    try:
        final = json.loads((run_dir / FINAL_EVAL_FILE).read_text())
    except (OSError, ValueError):
        return None
    frames = final.get("frames") if isinstance(final, dict) else None
    return frames if isinstance(frames, int) else None


def resume(
    run_dir: str | Path,
    progress: bool | None = None,
    overrides: Sequence[str] | Mapping[str, Any] | None = None,
) -> TrainResult:
    """Continue a run from its latest checkpoint with its saved config (changed by
    `overrides` where `resume_config` allows; the new config.yaml is written before the
    session starts). A run folder with a config but no checkpoint (stopped during its
    first pretraining) starts afresh from its config. A finished run with nothing to add
    returns status "finished" and does no work (a changed `train.eval.*` evaluates it
    again)."""
    path = Path(run_dir)
    if not (path / CONFIG_FILE).is_file():
        raise PegrlError(f"{path}: not a pegrl run folder (no {CONFIG_FILE})")
    with RunLock(path):
        saved = load_recipe(path / CONFIG_FILE)
        has_checkpoint = (path / CHECKPOINT_FILE).is_file()
        state = load_checkpoint(path / CHECKPOINT_FILE) if has_checkpoint else None
        counters = Counters(**state["counters"]) if state is not None else Counters()
        cfg = resume_config(saved, overrides, counters.frames)
        finished = _finished_at(path) == counters.frames
        if (
            finished
            and (
                counters.frames >= cfg.train.collector.total_frames
                or stays_stopped(cfg, counters.stopped)
            )
            and cfg.train.eval == saved.train.eval
        ):
            if cfg != saved:
                save_run_config(cfg, path)
            return TrainResult(path, "finished", counters)
        require_extras(cfg)  # before config.yaml changes or a session starts
        if cfg != saved:
            save_run_config(cfg, path)
        trainer = _trainer(cfg, path, progress)
        if state is not None:
            # The rows logged after a finished run's last checkpoint (its timings and
            # final evaluation) are not work the new session redoes: they stay.
            trainer.load_state_dict(state, keep_metrics=finished)
            trainer.counters.resumes += 1
        else:
            trainer.restart_metrics()
        return _run_session(trainer)


def _run_session(trainer: Trainer) -> TrainResult:
    """Run the session (Ctrl-C stops it at the next batch); a run that completes also
    gets its evaluated actor as a policy folder, `RUN/policy/` (`export_run`): the small
    file that lets results/ and a new machine evaluate the run (noise, grids) without its
    checkpoint."""
    with sigint_stops(trainer.stop):
        result = trainer.run()
    if result.status == "complete":
        export_run(trainer.run_dir, trainer.run_dir / POLICY_DIR)
    return result
