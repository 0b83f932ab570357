"""No committed result or doc names the machine that wrote it: every file under results/ and
docs/ (and the README) is free of absolute paths, and the writers record paths relative to
the project (`pegrl.io.portable_path`, `portable_text`)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from pegrl.io import ABSOLUTE_PATH, portable_path, portable_text

REPO = Path(__file__).resolve().parents[1]
BINARY = {".png", ".pt", ".onnx", ".mp4", ".gif", ".npz", ".pdf", ".jpg"}


def _text_files() -> list[Path]:
    files = [REPO / "README.md"]
    for folder in ("results", "docs"):
        files += [p for p in (REPO / folder).rglob("*") if p.is_file() and p.suffix not in BINARY]
    return files


def test_no_committed_result_or_doc_holds_an_absolute_path() -> None:
    found = []
    for path in _text_files():
        text = path.read_text(errors="replace")
        for match in ABSOLUTE_PATH.finditer(text):
            line = text.count("\n", 0, match.start()) + 1
            found.append(f"{path.relative_to(REPO)}:{line}: {match.group(0)}")
    assert found == []


@pytest.mark.parametrize(
    ("text", "paths"),
    [
        ("--runs-dir /work/wt/runs/seeds --out results/seeds", ["/work/wt/runs/seeds"]),
        ('"source": "/tmp/tmp.x/runs/a"', ["/tmp/tmp.x/runs/a"]),
        ("(`/usr/bin/time -v`)", ["/usr/bin/time"]),
        ("https://docs.wandb.ai/guides/sweeps N/m runs/a 1 / 2 ./x/y ~/z/w <name>/a/b", []),
    ],
)
def test_the_detector_finds_absolute_paths_only(text: str, paths: list[str]) -> None:
    assert [m.group(0) for m in ABSOLUTE_PATH.finditer(text)] == paths


def test_paths_are_recorded_relative_to_the_project(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    inside = tmp_path / "runs" / "a"
    assert portable_path(inside) == "runs/a"
    assert portable_path("runs/a") == "runs/a"  # relative: as given
    assert portable_path("pretrained") == "pretrained"
    outside = Path(os.sep, "elsewhere", "machine", "runs", "b")
    assert portable_path(outside) == ".../runs/b"
    command = f"pegrl seeds recipes/insert.yaml --runs-dir {inside} --out results/seeds x=1"
    assert portable_text(command) == (
        "pegrl seeds recipes/insert.yaml --runs-dir runs/a --out results/seeds x=1"
    )


@pytest.mark.slow
def test_a_grid_file_records_its_source_relative(tmp_path, monkeypatch) -> None:
    from pegrl.cli import main

    monkeypatch.chdir(tmp_path)
    grid = tmp_path / "g.yaml"
    grid.write_text(
        "episodes: 1\nseed: 700000\nconditions:\n  - name: nominal\n    overrides: {}\n"
    )
    policy = tmp_path / "models" / "insert"
    policy.parent.mkdir()
    policy.symlink_to(REPO / "models" / "insert")
    out = tmp_path / "results" / "grids" / "x"
    assert main(["grid", "run", str(policy), str(grid), "--out", str(out)]) == 0
    data = json.loads((out / "grid.json").read_text())
    assert data["source"] == "models/insert"
    assert not ABSOLUTE_PATH.search((out / "grid.md").read_text())


def test_an_evaluation_json_records_its_source_relative(tmp_path, monkeypatch, capsys) -> None:
    # `pegrl eval /abs/path/models/insert --json`, run from the folder that holds it,
    # records "models/insert" (and a source outside it as `.../<last two parts>`)
    from pegrl.cli import main

    monkeypatch.chdir(tmp_path)
    policy = tmp_path / "models" / "insert"
    policy.parent.mkdir()
    policy.symlink_to(REPO / "models" / "insert")
    assert main(["eval", str(policy), "--episodes", "1", "--seed", "700000", "--json"]) == 0
    data = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert data["run"] == "models/insert"
