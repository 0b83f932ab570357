"""A fresh clone never rewrites what it commits: the Makefile's file targets take the
install stamp as an order-only prerequisite, `pegrl report` leaves a report that would
differ only in its build date and machine alone, and `make robustness` without run folders
says so in one line."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
COMMITTED = (
    "results/guide-insert/robustness/guide.json",
    "results/main-insert/robustness/actor.json",
)
"""The file targets of `make guide-eval` and `make main-robustness`, committed."""

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="needs GNU make")


def _fresh_clone(tmp_path: Path, *, installed: bool = True) -> Path:
    """The Makefile, pyproject.toml and the committed results in a folder, with the install
    stamp (when `installed`) written after them, as `make install` on a fresh clone does."""
    clone = tmp_path / "clone"
    earlier = time.time() - 60  # every checked-out file older than the stamp
    for name in ("Makefile", "pyproject.toml", *COMMITTED):
        (clone / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(REPO / name, clone / name)
        os.utime(clone / name, (earlier, earlier))
    if installed:
        (clone / ".venv").mkdir()
        (clone / ".venv" / ".installed").touch()
    return clone


def _plan(clone: Path, *targets: str, **variables: str) -> list[str]:
    """The commands `make -n TARGETS` plans, one per line (not make's own messages)."""
    args = [f"{k}={v}" for k, v in variables.items()]
    out = subprocess.run(
        ["make", "-n", "--no-print-directory", *targets, *args],
        cwd=clone, capture_output=True, text=True, check=True, env=_own_make(),
    ).stdout  # fmt: skip
    return [line for line in out.splitlines() if line.strip() and not line.startswith("make:")]


def _own_make() -> dict[str, str]:
    """The environment without a calling make's flags (`make test` runs these tests: its
    MAKEFLAGS and MAKELEVEL would reach the make under test)."""
    drop = ("MAKEFLAGS", "MAKELEVEL", "MFLAGS", "MAKEOVERRIDES")
    return {k: v for k, v in os.environ.items() if k not in drop}


def test_fresh_clone_plans_no_rerun_of_committed_results(tmp_path: Path) -> None:
    plan = _plan(_fresh_clone(tmp_path), "guide-eval", "main-robustness")
    assert plan == [], plan


def test_report_is_the_only_command_make_report_plans(tmp_path: Path) -> None:
    plan = _plan(_fresh_clone(tmp_path), "guide-eval", "main-robustness", "report")
    assert plan == [".venv/bin/pegrl report "]


def test_missing_venv_is_still_made_first(tmp_path: Path) -> None:
    plan = _plan(_fresh_clone(tmp_path, installed=False), "guide-eval")
    assert plan[-1] == "touch .venv/.installed"
    assert any("pip install -q -e '.[dev]'" in line for line in plan)
    assert not any("pegrl eval" in line for line in plan)  # the JSON is there


def test_guide_eval_episodes_are_a_variable(tmp_path: Path) -> None:
    clone = _fresh_clone(tmp_path)
    (clone / COMMITTED[0]).unlink()
    assert "--episodes 100 " in _plan(clone, "guide-eval")[0]
    assert "--episodes 5 " in _plan(clone, "guide-eval", GUIDE_EPISODES="5")[0]


def test_robustness_without_run_folders_is_one_line(tmp_path: Path) -> None:
    clone = _fresh_clone(tmp_path)
    for n in range(2):  # results/ copies make an unexpanded glob name several files
        (clone / "results" / f"abl-full-s{n}").mkdir(parents=True)
    done = subprocess.run(["make", "--no-print-directory", "robustness"], cwd=clone,
                          capture_output=True, text=True, env=_own_make())  # fmt: skip
    assert done.returncode == 0
    assert done.stderr == ""
    assert done.stdout == (
        "robustness: no runs/abl-full-s* folder here, nothing to evaluate (it needs the "
        "machine that trained them: make ablations)\n"
    )


def test_report_on_committed_results_leaves_the_file_alone(tmp_path: Path) -> None:
    """`pegrl report` on the committed results (about 7 s): the report would differ only in
    its date and machine lines, so the file keeps its bytes and its modification time."""
    for name in ("results", "recipes"):  # a checkout without runs/ (the report names both)
        (tmp_path / name).symlink_to(REPO / name)
    out = tmp_path / "docs" / "report.md"
    out.parent.mkdir()
    for name in ("report.md", "report-notes.md"):
        shutil.copy(REPO / "docs" / name, out.parent / name)
    shutil.copytree(REPO / "docs" / "figures", out.parent / "figures")
    before = out.stat().st_mtime_ns
    done = subprocess.run([sys.executable, "-m", "pegrl", "report"], cwd=tmp_path,
                          capture_output=True, text=True)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(
        "pegrl: kept (the same but its build date and machine) docs/report.md (22 claims"
    )
    assert out.read_bytes() == (REPO / "docs" / "report.md").read_bytes()
    assert out.stat().st_mtime_ns == before
    for png in sorted((REPO / "docs" / "figures").glob("*.png")):
        assert (out.parent / "figures" / png.name).read_bytes() == png.read_bytes(), png.name


def test_every_file_target_takes_the_stamp_order_only() -> None:
    """A rule whose target is a path (results/...) lists `$(STAMP)` after `|` only."""
    rules = re.findall(r"^([\w./-]+/[\w./-]+):([^=\n]*)$", (REPO / "Makefile").read_text(), re.M)
    assert {target for target, _ in rules} == set(COMMITTED)
    for target, prerequisites in rules:
        normal, _, order_only = prerequisites.partition("|")
        assert "$(STAMP)" not in normal and "$(STAMP)" in order_only, target
