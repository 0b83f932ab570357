"""Results as data: a finished run's small files, kept in the repository as `results/<run>/`.

A run folder (`runs/<name>/`) lives on the machine that trained it; its checkpoint and
replay are large and stay there. What the report and a later session need is small: the
resolved recipe, what the run ran on, its metrics, its final evaluation, its noise
evaluations and its evaluated actor (`policy/`, the shipped-policy format). `collect_run`
copies exactly those (`RESULT_FILES`, `RESULT_GLOBS`) into
`results/<name>/`, so the matrix of method §7 can be completed over several sessions on
different machines and every number of the report checked from the repository alone.

Rules:

- only a finished run is collected (it has `final_eval.json`), or an evaluation folder
  that holds noise evaluations (`robustness/*.json`, e.g. the guide's `runs/guide-insert`);
- the copy is atomic: the files are written into a temporary folder beside the target,
  which then replaces it by renames, so a crash leaves the old copy or the new one;
- `results/<name>/` that holds another run (its `IDENTITY_FILES` differ) is never replaced
  without `force`; the same run again only adds or refreshes its other files (noise
  evaluations made after the run was first collected), and keeps the files the run folder
  no longer has.

The ablation driver (`pegrl.experiments.ablations`) collects each run it finishes and appends
what it did to `results/driver-log.jsonl` (`append_log`); `pegrl results collect RUN...` collects
by hand.
"""

from __future__ import annotations

import filecmp
import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pegrl.errors import PegrlError
from pegrl.io import atomic_write_bytes, current_umask
from pegrl.runs.folder import CONFIG_FILE, FINAL_EVAL_FILE, METRICS_FILE, POLICY_DIR
from pegrl.runs.info import RUN_FILE

RESULTS_DIR = "results"
"""The repository's results folder, beside `runs/`."""
RESULT_FILES = (CONFIG_FILE, RUN_FILE, METRICS_FILE, FINAL_EVAL_FILE)
"""A run's files that are copied when present (never `checkpoint.pt`, replay or logger
folders)."""
RESULT_GLOBS = ("robustness/*.json", "robustness/*.csv", f"{POLICY_DIR}/*")
"""The noise evaluations (`pegrl eval RUN --noise ...`), their force traces, and the run's
evaluated actor as a policy folder (`RUN/policy/`, ~0.3 MB: `pegrl eval results/RUN/policy`
on any machine)."""
IDENTITY_FILES = (CONFIG_FILE, METRICS_FILE, FINAL_EVAL_FILE)
"""The files that say which run a copy is: two copies that differ in one of them hold two
different runs (the same recipe trained again gives other metrics)."""
DRIVER_LOG = "driver-log.jsonl"
"""The ablation driver's log in the results folder: one JSON object a line."""


@dataclass(frozen=True)
class Collected:
    """What `collect_run` did."""

    name: str
    path: Path
    """`results/<name>/`."""
    action: str
    """new | updated | unchanged."""
    files: tuple[str, ...]
    """The files copied (relative to the run folder)."""

    def describe(self) -> str:
        """One line for the command line."""
        if self.action == "unchanged":
            return f"{self.name}: {self.path} already holds this run (unchanged)"
        return f"{self.name}: {self.action} {self.path} ({len(self.files)} files)"


def result_files(run_dir: Path) -> list[str]:
    """The small files of `run_dir` that belong in results/, relative, sorted."""
    found = {f for f in RESULT_FILES if (run_dir / f).is_file()}
    for pattern in RESULT_GLOBS:
        found |= {str(p.relative_to(run_dir)) for p in run_dir.glob(pattern) if p.is_file()}
    return sorted(found)


def is_collectable(run_dir: Path) -> bool:
    """A finished run (final evaluation) or an evaluation folder (noise evaluations)."""
    return (run_dir / FINAL_EVAL_FILE).is_file() or any(run_dir.glob("robustness/*.json"))


def is_collected(results_dir: str | Path, name: str) -> bool:
    """Whether `results/<name>/` holds a finished run."""
    return (Path(results_dir) / name / FINAL_EVAL_FILE).is_file()


def _same_file(a: Path, b: Path) -> bool:
    return a.is_file() and b.is_file() and filecmp.cmp(a, b, shallow=False)


def _identity_differs(run_dir: Path, copy: Path) -> list[str]:
    """The identity files in which the copy and the run folder differ (one side missing a
    file counts only when the other has it)."""
    return [
        f
        for f in IDENTITY_FILES
        if ((run_dir / f).is_file() or (copy / f).is_file())
        and not _same_file(run_dir / f, copy / f)
    ]


def collect_run(
    run_dir: str | Path, results_dir: str | Path = RESULTS_DIR, *, force: bool = False
) -> Collected:
    """Copy the run's `result_files` into `results_dir/<run name>/` atomically (see the
    module docstring); a one-line `PegrlError` for an unfinished run or for a copy of
    another run without `force`."""
    run_dir, results_dir = Path(run_dir), Path(results_dir)
    if not run_dir.is_dir():
        raise PegrlError(f"{run_dir}: no such run folder")
    if not is_collectable(run_dir):
        raise PegrlError(
            f"{run_dir}: not finished (no {FINAL_EVAL_FILE} nor robustness/*.json); "
            "results/ keeps finished runs only"
        )
    name = run_dir.resolve().name
    target = results_dir / name
    files = result_files(run_dir)
    if target.is_dir():
        differ = _identity_differs(run_dir, target)
        if differ and not force:
            raise PegrlError(
                f"{target} holds another run ({', '.join(differ)} differ from {run_dir}); "
                "pass --force to replace it"
            )
        if not differ and all(_same_file(run_dir / f, target / f) for f in files):
            return Collected(name, target, "unchanged", ())
        action = "replaced" if differ else "updated"
    else:
        action = "new"
    results_dir.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=results_dir, prefix=f".{name}.", suffix=".tmp"))
    try:
        if action == "updated":  # the same run: keep what it has that the folder lost
            shutil.copytree(target, staging, dirs_exist_ok=True)
        for rel in files:
            atomic_write_bytes(staging / rel, (run_dir / rel).read_bytes())
        os.chmod(staging, 0o777 & ~current_umask())  # mkdtemp makes it 0700
        _swap(staging, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return Collected(name, target, action, tuple(files))


def _swap(staging: Path, target: Path) -> None:
    """Put `staging` in `target`'s place by renames (same folder, so each is atomic): the
    old copy is moved aside first and removed once the new one is in place."""
    if not target.exists():
        os.replace(staging, target)
        return
    aside = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.", suffix=".old"))
    os.rmdir(aside)
    os.replace(target, aside)
    os.replace(staging, target)
    shutil.rmtree(aside, ignore_errors=True)


def append_log(results_dir: str | Path, record: dict[str, Any]) -> None:
    """Append one JSON line to `results_dir/driver-log.jsonl` (created if missing); one
    `write` of a whole line in append mode, so records of concurrent writers do not mix."""
    path = Path(results_dir) / DRIVER_LOG
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as fh:
        fh.write(json.dumps(record, sort_keys=True) + "\n")


def read_log(results_dir: str | Path) -> list[dict[str, Any]]:
    """The records of `results_dir/driver-log.jsonl` (lines that are not JSON objects are
    skipped); [] without the log."""
    path = Path(results_dir) / DRIVER_LOG
    records: list[dict[str, Any]] = []
    if path.is_file():
        for raw in path.read_text().splitlines():
            try:
                rec = json.loads(raw)
            except ValueError:
                continue
            if isinstance(rec, dict):
                records.append(rec)
    return records
