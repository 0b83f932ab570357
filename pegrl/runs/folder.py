"""Run directories, crash-safe checkpoints and the metrics file.

A run lives in `runs/<name>/`:

- `config.yaml`: the resolved recipe (atomic write; `--resume` reads it back unchanged);
- `run.yaml`: what each training session ran on (commit, dirty state, packages, CPU,
  threads, the recipe's hash; `pegrl.runs.info`, `pegrl runs diff A B`);
- `metrics.csv`: one row per scalar, appended and flushed (`step,updates,episodes,wall_time,
  key,value`); keys are namespaced `train/`, `reward/`, `eval/`, `time/`; `step` is the number of
  environment (training) steps collected, the x-axis of the paper's curves (method §7);
- `checkpoint.pt`: the latest checkpoint, written through `pegrl.io.atomic_write_bytes`
  (temp file, fsync, rename), so a SIGKILL at any moment leaves either the previous or the
  new checkpoint, never a torn one;
- `final_eval.json`: the final evaluation (`pegrl.evaluation.evaluate_policy` figures);
- `wandb/` or `csv/`: the logger backend's own files;
- `.lock`: held (`fcntl.flock`) by the one trainer working in the folder, with its PID in
  it (`RunLock`); the kernel drops the lock when that process dies, so a lock file left by
  a killed trainer does not block.

Files are written mode 0666 & ~umask (0644 under the usual umask; `pegrl.io`).
"""

from __future__ import annotations

import csv
import errno
import fcntl
import io
import math
import os
import subprocess
import threading
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pegrl.config import RecipeConfig, to_dict, with_overrides
from pegrl.errors import PegrlError
from pegrl.io import atomic_write_bytes

CONFIG_FILE = "config.yaml"
METRICS_FILE = "metrics.csv"
CHECKPOINT_FILE = "checkpoint.pt"
FINAL_EVAL_FILE = "final_eval.json"
POLICY_DIR = "policy"
"""A finished run's actor as a shipped policy folder (`actor.pt` + `policy.yaml`, the
format of `pegrl export`), written after the final evaluation: small enough for results/."""
LOCK_FILE = ".lock"
METRICS_HEADER = ["step", "updates", "episodes", "wall_time", "key", "value"]
CHECKPOINT_VERSION = 1


RESUME_MUTABLE = (
    "train.collector.total_frames",
    "train.guidance.converged_tests",
    "train.guidance.converged_min_frames",
    "train.eval.*",
    "train.logger.log_every",
    "train.checkpoint_every",
    "train.threads",
    "train.pretrain.threads",
)
"""The recipe keys `pegrl train --resume RUN key=value` may change: how long the run goes
on (total_frames, no fewer than the frames it has; the convergence stop), and what does
not change what was learned so far (the final evaluation, how often it logs and
checkpoints, threads). Any other key would make the checkpoint a state of another
experiment."""


def run_dir_of(runs_dir: str | Path, name: str) -> Path:
    """`runs_dir/name`, rejecting names that would escape the runs folder."""
    if not name or "/" in name or "\\" in name or name in (".", ".."):
        raise PegrlError(f"run name {name!r} must be a plain folder name")
    return Path(runs_dir) / name


def require_run_dir(path: str | Path) -> Path:
    """An existing run folder (with its config and checkpoint), or a one-line PegrlError."""
    path = Path(path)
    if not (path / CONFIG_FILE).is_file():
        raise PegrlError(f"{path}: not a pegrl run folder (no {CONFIG_FILE})")
    if not (path / CHECKPOINT_FILE).is_file():
        raise PegrlError(f"{path}: no {CHECKPOINT_FILE} to resume or evaluate from")
    return path


def save_checkpoint(path: Path, state: dict[str, Any]) -> int:
    """Serialise `state` with torch.save and write it atomically (SIGKILL-safe); returns
    the number of bytes written. A write that fails (a full disk above all) is a one-line
    `PegrlError` saying what is kept (`checkpoint_failure`), not a traceback."""
    # Imported here, not at the top: `pegrl report` and the ablation driver read run
    # folders through this module without needing torch.
    import torch

    buf = io.BytesIO()
    torch.save({"version": CHECKPOINT_VERSION, **state}, buf)
    data = buf.getvalue()
    try:
        atomic_write_bytes(path, data)
    except OSError as exc:
        frames = int(state.get("counters", {}).get("frames", 0))
        raise PegrlError(checkpoint_failure(path, frames, exc)) from None
    return len(data)


def checkpoint_failure(path: Path, frames: int, exc: OSError) -> str:
    """The one line of a checkpoint that could not be written (`exc`: a full disk, ENOSPC,
    above all): the write is atomic, so the previous checkpoint, if any, is intact."""
    why = exc.strerror or str(exc)
    if path.is_file():
        kept = f"the previous checkpoint {path} is intact: free space, then `pegrl train "
        kept += f"--resume {path.parent}` continues from it"
    else:
        kept = "no checkpoint was written before this one: free space and train again"
    return f"{path}: cannot write the checkpoint at {frames} frames ({why}); {kept}"


def load_checkpoint(path: Path) -> dict[str, Any]:
    """Load a checkpoint written by `save_checkpoint` (our own file, so not weights-only:
    it holds RNG states and replay data)."""
    import torch  # here, not at the top: see save_checkpoint

    try:
        state = torch.load(path, map_location="cpu", weights_only=False)
    except FileNotFoundError:
        raise PegrlError(f"checkpoint not found: {path}") from None
    except Exception as exc:  # a foreign or damaged file
        raise PegrlError(f"{path}: unreadable checkpoint ({type(exc).__name__})") from None
    if not isinstance(state, dict) or state.get("version") != CHECKPOINT_VERSION:
        raise PegrlError(f"{path}: not a pegrl checkpoint of version {CHECKPOINT_VERSION}")
    return state


# --------------------------------------------------------------------------------------
# The run folder's lock
# --------------------------------------------------------------------------------------


def _in_use(lock_path: Path) -> PegrlError:
    """The one-line error for a run folder another trainer holds, naming its PID."""
    try:
        pid = lock_path.read_text().strip() or "unknown"
    except OSError:
        pid = "unknown"
    return PegrlError(
        f"{lock_path.parent} is in use by another trainer (PID {pid}, holding {lock_path}); "
        "wait for it or stop it first"
    )


class RunLock:
    """The exclusive lock of a run folder (`<run_dir>/.lock`, `fcntl.flock`), held by one
    trainer for its whole session so that two trainers never write one folder (their
    metrics rows would interleave and each would overwrite the other's checkpoint).

    `acquire` raises a one-line PegrlError naming the holder's PID when another process
    holds it, and then has changed nothing in the folder (the file is opened, not
    truncated, and only the holder writes its PID). The lock file stays after `release`:
    removing it would let a waiting process lock a file no later one sees.
    """

    def __init__(self, run_dir: str | Path) -> None:
        self.run_dir = Path(run_dir)
        self.path = self.run_dir / LOCK_FILE
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        return self._fd is not None

    def acquire(self) -> RunLock:
        if self._fd is not None:
            return self
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise PegrlError(f"{self.path}: cannot open the run lock ({exc.strerror})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise PegrlError(f"{self.path}: cannot lock ({exc.strerror})") from None
            raise _in_use(self.path) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is None:
            return
        fd, self._fd = self._fd, None
        try:
            fcntl.flock(fd, fcntl.LOCK_UN)
        finally:
            os.close(fd)

    def __enter__(self) -> RunLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def check_unlocked(run_dir: str | Path) -> None:
    """Raise the `RunLock` error if a trainer holds `run_dir` now (a probe: it takes the
    lock and lets it go at once, and creates nothing where the folder has no lock file).
    The CLI calls it before its heavy imports; the trainer's own `RunLock` stays the
    guarantee."""
    lock = RunLock(run_dir)
    if lock.path.is_file():
        lock_fd = os.open(lock.path, os.O_RDONLY)
        try:
            fcntl.flock(lock_fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise _in_use(lock.path) from None
        finally:
            os.close(lock_fd)


def run_files(run_dir: str | Path) -> list[Path]:
    """What a run folder holds besides its lock file (empty for a missing folder)."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        return []
    return sorted(p for p in run_dir.iterdir() if p.name != LOCK_FILE)


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested mapping as {"a.b.c": leaf} (recipes, run records)."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, Mapping):
            out.update(flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def _mutable(key: str) -> bool:
    return any(key.startswith(m[:-1]) if m.endswith("*") else key == m for m in RESUME_MUTABLE)


def resume_config(
    cfg: RecipeConfig, overrides: Sequence[str] | Mapping[str, Any] | None, frames: int
) -> RecipeConfig:
    """`cfg` (a run's saved recipe) with the overrides of a resume, which may change only
    the `RESUME_MUTABLE` keys, and total_frames to no fewer than the `frames` the run
    holds; anything else is a one-line PegrlError listing the keys that may change."""
    new = with_overrides(cfg, overrides)
    old_flat, new_flat = flatten(to_dict(cfg)), flatten(to_dict(new))
    changed = [k for k in new_flat if new_flat[k] != old_flat.get(k)]
    fixed = [k for k in changed if not _mutable(k)]
    if fixed:
        raise PegrlError(
            f"--resume cannot change {', '.join(fixed)} (the checkpoint was learned with "
            f"it); keys that may change: {', '.join(RESUME_MUTABLE)}"
        )
    total = new.train.collector.total_frames
    if total < frames:
        raise PegrlError(
            f"train.collector.total_frames={total} is below the {frames} frames the run "
            "has already collected"
        )
    return new


# --------------------------------------------------------------------------------------
# Metrics
# --------------------------------------------------------------------------------------


def _repair_tail(path: Path) -> None:
    """Drop a partial last line (a SIGKILL during an append) so that the file stays CSV."""
    if not path.is_file() or path.stat().st_size == 0:
        return
    data = path.read_bytes()
    if data.endswith(b"\n"):
        return
    cut = data.rfind(b"\n") + 1
    with path.open("r+b") as fh:
        fh.truncate(cut)


class MetricsSink:
    """Writes every scalar to `metrics.csv` (appended, flushed per call) and to an optional
    TorchRL logger (wandb or csv backend). Thread-safe: the collector and learner threads
    both log (method §6 concurrency).

    `truncate_to` (a resume): the file's length when the checkpoint being resumed was
    written (`tell`); the rows logged after it belong to work the resumed session does
    again, so they are cut off rather than logged twice (a step column going 600 -> 540).
    0 empties the file (a restart from scratch)."""

    def __init__(
        self, path: Path, logger: Any | None = None, truncate_to: int | None = None
    ) -> None:
        if truncate_to is not None and path.is_file() and path.stat().st_size > truncate_to:
            with path.open("r+b") as fh:
                fh.truncate(truncate_to)
        _repair_tail(path)
        new = not path.is_file() or path.stat().st_size == 0
        self._fh = path.open("a", newline="")
        self._csv = csv.writer(self._fh)
        if new:
            self._csv.writerow(METRICS_HEADER)
            self._fh.flush()
        self.logger = logger
        self._lock = threading.Lock()
        self._t0 = time.time()
        self.wall_offset = 0.0
        """Wall time of earlier sessions of this run (resume), added to `wall_time`."""

    def log(self, metrics: dict[str, float], *, step: int, updates: int, episodes: int) -> None:
        """Log `metrics` (namespaced keys) at `step` environment steps."""
        wall = self.wall_offset + time.time() - self._t0
        with self._lock:
            for key, value in metrics.items():
                value = float(value)
                self._csv.writerow([step, updates, episodes, f"{wall:.3f}", key, repr(value)])
                if self.logger is not None and math.isfinite(value):
                    self.logger.log_scalar(key, value, step=step)
            self._fh.flush()

    @property
    def wall_time(self) -> float:
        return self.wall_offset + time.time() - self._t0

    def tell(self) -> int:
        """The file's length in bytes after the last complete row (for the checkpoint)."""
        with self._lock:
            self._fh.flush()
            return os.fstat(self._fh.fileno()).st_size

    def close(self) -> None:
        with self._lock:
            self._fh.close()


def read_metrics(path: str | Path) -> list[dict[str, Any]]:
    """Rows of a metrics.csv as dicts (value as float), for tests and plots."""
    with Path(path).open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    for row in rows:
        row["value"] = float(row["value"])
        for k in ("step", "updates", "episodes"):
            row[k] = int(row[k])
    return rows


def git_commit(repo: Path | None = None) -> str | None:
    """The HEAD commit of the code (with `-dirty` if the tracked files differ), or None."""
    repo = repo or Path(__file__).resolve().parents[2]
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True, timeout=10
        )
        if head.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "diff", "--quiet", "HEAD", "--"], cwd=repo, capture_output=True, timeout=10
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("-dirty" if dirty.returncode == 1 else "")
