"""The behaviour fingerprint: a short synchronous smoke run (pretraining, 300 frames of
guided collection, 90 TD3 updates, one annealing test, the final evaluation) whose every
logged learning figure (the pretraining losses, each batch's reward terms and episode
figures, each logged chunk's losses, q_mean and targets, the test, the final evaluation)
is compared with the values committed in `tests/fingerprint/smoke-sync.json`. A change that
moves learning (a loss, a reward, a schedule, a seed derivation) fails here, in review.

The tolerance is relative, `RTOL`, chosen by measurement (docs/results.md, "The behaviour
fingerprint"): 1 and 2 torch threads per stage gave bit-identical figures; MKL, ATen,
OpenBLAS and NumPy forced onto other instruction sets (as on another CPU) moved no figure
of the first 300 frames by more than 3.1e-6; one-line loss changes move the first logged
critic loss by 3.7e-2 to 8.1e-2. The run stops at 300 frames because longer ones meet a
discrete event (at 360 or 540 frames, depending on the instruction set), after which
rounding differences grow to percents. Known limit: `MKL_CBWR=COMPATIBLE` (MKL's
reproducibility mode) moves the first episode's figures by 1.3e-4 and fails it.

After an intended change of behaviour, regenerate the committed values and commit them
with the change:

    PEGRL_UPDATE_FINGERPRINT=1 .venv/bin/pytest -q tests/test_fingerprint.py

The second test checks, on the same run, that a resumed session appends its own record to
run.yaml and that `pegrl runs diff` finds the extended run identical up to where both go.
"""

from __future__ import annotations

import json
import math
import os
import shutil
from pathlib import Path

import pytest

from pegrl.config import load_recipe
from pegrl.runs.folder import METRICS_FILE, read_metrics
from pegrl.runs.info import diff_runs, read_sessions
from pegrl.train import resume, train

RECIPE = "recipes/smoke.yaml"
OVERRIDES = [
    "name=fingerprint",
    "train.collector.sync=true",
    "train.collector.total_frames=300",
    "train.pretrain.steps=20",
    "train.threads=1",
    "train.pretrain.threads=1",
    "train.eval.threads=1",
    "train.device=cpu",  # the committed values are a CPU learner's (auto takes a GPU)
]
FINGERPRINT = Path(__file__).parent / "fingerprint" / "smoke-sync.json"
RTOL = 1e-4
"""About 30x the largest difference measured across thread counts and MKL / ATen / NumPy
instruction sets (3.1e-6), and 370x below the smallest a one-line loss change made."""
ATOL = 1e-12
"""For values that are zero in one run (a rate of 0, an actor not yet updated)."""
UPDATE = os.environ.get("PEGRL_UPDATE_FINGERPRINT") == "1"


def _rows(run_dir: Path) -> list[list]:
    """(step, key, value) of every learning figure, in file order; time/ rows measure the
    machine and stay out; NaN (no completion yet) as None, as JSON has no NaN."""
    return [
        [r["step"], r["key"], None if math.isnan(r["value"]) else r["value"]]
        for r in read_metrics(run_dir / METRICS_FILE)
        if not r["key"].startswith("time/")
    ]


@pytest.fixture(scope="module")
def fingerprint_run(tmp_path_factory):
    runs = tmp_path_factory.mktemp("fingerprint")
    result = train(load_recipe(RECIPE, OVERRIDES), runs, progress=False)
    assert result.status == "complete"
    return result.run_dir


def _outside(committed: list[list], now: list[list]) -> list[str]:
    """One line per committed row that the run no longer reproduces within RTOL."""
    got = {(s, k): v for s, k, v in now}
    bad = []
    for step, key, want in committed:
        if (step, key) not in got:
            bad.append(f"step {step}, {key}: committed {want!r}, now no row")
            continue
        value = got[(step, key)]
        if want is None or value is None:
            if want is not value:
                bad.append(f"step {step}, {key}: committed {want!r}, now {value!r}")
        elif abs(value - want) > ATOL + RTOL * abs(want):
            rel = abs(value - want) / max(abs(want), abs(value))
            bad.append(
                f"step {step}, {key}: committed {want!r}, now {value!r} "
                f"(relative {rel:.2g} > {RTOL:g})"
            )
    extra = {(s, k) for s, k, _ in now} - {(s, k) for s, k, _ in committed}
    bad += [f"step {s}, {k}: not in the committed fingerprint" for s, k in sorted(extra)]
    return bad


@pytest.mark.slow
def test_learning_matches_the_committed_fingerprint(fingerprint_run):
    now = _rows(fingerprint_run)
    if UPDATE:
        FINGERPRINT.parent.mkdir(exist_ok=True)
        head = {"recipe": RECIPE, "overrides": OVERRIDES, "rtol": RTOL}
        # one row per line, so that a review's diff shows the rows that moved
        rows = ",\n".join(json.dumps(row) for row in now)
        FINGERPRINT.write_text(json.dumps(head)[:-1] + ', "rows": [\n' + rows + "\n]}\n")
    data = json.loads(FINGERPRINT.read_text())
    assert (data["recipe"], data["overrides"]) == (RECIPE, OVERRIDES), (
        "the fingerprint run's recipe changed: regenerate with PEGRL_UPDATE_FINGERPRINT=1"
    )
    assert len(data["rows"]) >= 100  # losses, reward terms, tests and the final evaluation
    bad = _outside(data["rows"], now)
    assert not bad, (
        f"learning moved: {len(bad)} of {len(data['rows'])} fingerprint rows outside rtol "
        f"{RTOL:g}; first: {bad[0]}; if the change is intended, regenerate "
        f"{FINGERPRINT.name} with PEGRL_UPDATE_FINGERPRINT=1 and commit it"
    )


@pytest.mark.slow
def test_resume_appends_its_session_and_diff_sees_the_same_run(fingerprint_run, tmp_path):
    copy = tmp_path / "fingerprint-copy"
    shutil.copytree(fingerprint_run, copy, ignore=shutil.ignore_patterns(".lock"))
    result = resume(copy, progress=False, overrides=["train.collector.total_frames=360"])
    assert result.status == "complete"
    sessions = read_sessions(copy)
    assert [s["frames"] for s in sessions] == [0, 300]
    assert sessions[0]["recipe_sha256"] != sessions[1]["recipe_sha256"]  # total_frames
    d = diff_runs(fingerprint_run, copy)
    assert [k for k, _, _ in d.recipe] == ["train.collector.total_frames"]
    assert d.sessions == (1, 2)
    assert d.last_steps == (300, 360)
    assert d.divergence is None
    assert d.rows_compared == len(_rows(fingerprint_run))
