"""`pegrl seeds`: a recipe on several seeds, its results folder and the spread table."""

from __future__ import annotations

import json
import math
import shutil

import pytest

from pegrl.cli import main
from pegrl.experiments.seeds import RESULT_FILES, SeedRow, spread
from pegrl.runs.folder import POLICY_DIR

SMOKE = [
    "train.collector.sync=true",
    "train.collector.total_frames=240",
    "train.pretrain.steps=10",
    "train.eval.episodes=3",
    "train.selection.every_frames=120",
    "train.selection.episodes=2",
]


def _row(seed: int, rate: float, steps: float | None, last_rate: float | None = None):
    summary = {"success_rate": rate, "episodes": 10, "mean_steps": steps, "peak_force_n": 9.0}
    last = None if last_rate is None else {**summary, "success_rate": last_rate}
    return SeedRow(f"r-s{seed}", seed, 100, 64, 10, summary, last, None, None)


def test_spread_by_hand():
    rows = [_row(0, 1.0, 100.0, 0.0), _row(1, 0.9, 120.0), _row(2, 0.2, 200.0, 0.2)]
    s = spread(rows)
    kept = s["kept"]
    # mean 0.7; s.d. sqrt((0.3^2 + 0.2^2 + 0.5^2) / 2) = sqrt(0.19)
    assert kept["success_mean"] == pytest.approx(0.7)
    assert kept["success_sd"] == pytest.approx(math.sqrt(0.19))
    assert (kept["success_min"], kept["success_max"], kept["seeds_at_95"]) == (0.2, 1.0, 1)
    assert kept["steps_mean"] == pytest.approx(140.0)
    # the last actors: 0.0, 0.9 (no selection: the kept one is the last), 0.2
    assert s["last"]["success_mean"] == pytest.approx(1.1 / 3)
    assert s["last"]["seeds_at_95"] == 0


@pytest.mark.slow
def test_seeds_trains_collects_tabulates_and_skips_finished_runs(tmp_path, capsys):
    runs, out = tmp_path / "runs", tmp_path / "results"
    argv = ["seeds", "recipes/smoke.yaml", "--seeds", "0", "1", "--runs-dir", str(runs),
            "--out", str(out), *SMOKE]  # fmt: skip
    assert main(argv) == 0
    for seed in (0, 1):
        folder = out / f"smoke-s{seed}"
        assert sorted(p.name for p in folder.iterdir()) == sorted([*RESULT_FILES, POLICY_DIR])
        assert sorted(p.name for p in (folder / POLICY_DIR).iterdir()) == [
            "actor.pt",
            "policy.yaml",
        ]
        assert (runs / f"smoke-s{seed}" / "checkpoint.pt").is_file()  # stays in runs/
    data = json.loads((out / "seeds.json").read_text())
    finals = [json.loads((out / f"smoke-s{s}" / "final_eval.json").read_text()) for s in (0, 1)]
    rates = [f["success_rate"] for f in finals]
    assert data["spread"]["kept"]["success_mean"] == pytest.approx(sum(rates) / 2)
    assert all(f["selection"]["frames"] in (120, 240) for f in finals)
    guide = json.loads((out / "guide.json").read_text())
    assert (guide["seed"], guide["episodes"]) == (10_000, 3)  # the runs' evaluation seeds
    table = (out / "seeds.md").read_text()
    assert table.count("\n| 0 | 240 |") == 1 and "| guide |" in table
    assert (out / "seeds.png").stat().st_size > 1000
    capsys.readouterr()
    assert main(argv) == 0  # finished runs are skipped, not retrained
    printed = capsys.readouterr().out
    assert "skip     smoke-s0" in printed and "skip     smoke-s1" in printed
    shutil.rmtree(runs)  # a new machine: only the results folder
    (out / "seeds.md").unlink()
    assert main([*argv, "--table-only"]) == 0
    assert (out / "seeds.md").read_text() == table


def test_seeds_refuses_a_driver_key_in_one_line(tmp_path, capsys):
    assert main(["seeds", "recipes/smoke.yaml", "--out", str(tmp_path), "seed=3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'seed=3' is set by the driver" in err[0]
