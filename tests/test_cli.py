"""Bad input to `pegrl guide`: one line on stderr naming the problem, exit 2, no traceback."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def _pegrl(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pegrl.cli", *args], capture_output=True, text=True, timeout=300
    )


@pytest.mark.parametrize(
    ("args", "named"),
    [
        (["guide", "--phase", "drill", "--episodes", "1"], "drill"),
        (["guide", "--phase", "insert", "--episodes", "0"], "--episodes"),
        (["guide", "--phase", "insert", "sim.geometry.peg_diameter=0.025"], "peg_diameter"),
        (["guide", "--phase", "insert", "sim.geometry.hole_diameter=0.0249"], "hole_diameter"),
        (["guide", "--phase", "insert", "sim.geometry.hole_depth=-0.036"], "hole_depth"),
        (["guide", "--phase", "insert", "sim.geometry.chamfer_depth=0"], "chamfer_depth"),
        (["guide", "--phase", "insert", "sim.geometry.hole_size=1"], "sim.geometry.hole_size"),
        # the hand-over box must lie inside the chamfer ((40 - 24.95) / 2 = 7.525 mm)
        (["guide", "--phase", "search", "search.handover_lateral=0.008"], "handover_lateral"),
        (["guide", "--phase", "insert", "train.loss.guide_bc_descent_weight=-1"], "descent"),
        (["guide", "--phase", "insert", "--recipe", "no/such.yaml"], "no/such.yaml"),
    ],
)
def test_bad_input_is_one_line(args, named):
    proc = _pegrl(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert named in lines[0]
    assert "Traceback" not in proc.stderr


def test_guide_json_has_the_issue_fields():
    proc = _pegrl("guide", "--phase", "search", "--episodes", "2", "--seed", "3", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    for key in (
        "success_rate",
        "episodes",
        "mean_steps",
        "p95_steps",
        "peak_force_n",
        "mean_abs_fz_n",
        "max_penetration_mm",
        "aborts",
        "env_steps_per_s",
    ):
        assert key in out
    assert out["episodes"] == 2
