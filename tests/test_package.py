"""pegrl as a stranger gets it: the data found through `pegrl.core.resources`, a wheel that
carries assets/recipes/models and runs from any directory, and the README's example."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

import pegrl.core.resources as resources

REPO = Path(__file__).resolve().parents[1]
WHEEL_DATA = (
    "pegrl/_data/assets/ur5.xml",
    "pegrl/_data/models/insert/actor.pt",
    "pegrl/_data/models/insert/policy.yaml",
    "pegrl/_data/models/search/actor.pt",
    "pegrl/_data/models/search/policy.yaml",
    "pegrl/_data/recipes/insert.yaml",
    "pegrl/_data/recipes/search.yaml",
    "pegrl/_data/recipes/smoke.yaml",
    "pegrl/_data/recipes/ablations/full.yaml",
    "pegrl/_data/recipes/sweeps/insert_td3.yaml",
)
NOT_COPIED = (".venv", ".git", "wandb", "build", "dist", "__pycache__", "*.egg-info")
"""Names left out wherever they are."""
TOP_LEVEL_NOT_COPIED = ("runs",)
"""Left out at the top level only (`pegrl/runs/` is a package)."""


def test_source_checkout_reads_the_top_level_folders(monkeypatch):
    monkeypatch.delenv(resources.MODELS_DIR_ENV, raising=False)
    assert resources.data_root() == REPO
    assert resources.asset_path("ur5.xml") == REPO / "assets" / "ur5.xml"
    assert resources.asset_path("ur5.xml").is_file()
    assert resources.recipes_dir() == REPO / "recipes"
    assert resources.models_dir() == REPO / "models"
    assert (resources.models_dir() / "insert" / "policy.yaml").is_file()


def test_models_dir_follows_the_environment(monkeypatch, tmp_path):
    from pegrl.policies.sources import models_dir

    monkeypatch.setenv(resources.MODELS_DIR_ENV, str(tmp_path))
    assert resources.models_dir() == tmp_path
    assert models_dir() == tmp_path


def test_package_data_wins_over_the_checkout(monkeypatch, tmp_path):
    # an installed wheel: the package folder holds _data/, which is what must be read
    package = tmp_path / "site-packages" / "pegrl"
    (package / "_data" / "assets").mkdir(parents=True)
    monkeypatch.setattr(resources.resources, "files", lambda name: package)
    monkeypatch.delenv(resources.MODELS_DIR_ENV, raising=False)
    assert resources.data_root() == package / "_data"
    assert resources.asset_path("ur5.xml") == package / "_data" / "assets" / "ur5.xml"
    assert resources.recipes_dir() == package / "_data" / "recipes"
    assert resources.models_dir() == package / "_data" / "models"


def test_a_relative_recipe_name_finds_the_wheels_copy(monkeypatch, tmp_path):
    """`recipes/smoke.yaml` from a folder without it: the installed package's copy."""
    package = tmp_path / "site-packages" / "pegrl"
    (package / "_data" / "recipes" / "grids").mkdir(parents=True)
    (package / "_data" / "recipes" / "smoke.yaml").write_text("name: smoke\n")
    (package / "_data" / "recipes" / "grids" / "nominal.yaml").write_text("episodes: 1\n")
    monkeypatch.setattr(resources.resources, "files", lambda name: package)
    monkeypatch.chdir(tmp_path)
    data = package / "_data" / "recipes"
    assert resources.locate("recipes/smoke.yaml") == data / "smoke.yaml"
    assert resources.locate("recipes/grids/nominal.yaml") == data / "grids" / "nominal.yaml"
    assert resources.locate("recipes/other.yaml") == Path("recipes/other.yaml")


def _readme_example() -> str:
    blocks = re.findall(r"^```python\n(.*?)^```", (REPO / "README.md").read_text(), re.M | re.S)
    assert len(blocks) == 1, "README.md must hold exactly one ```python block (the example)"
    return blocks[0]


def test_readme_example_runs(one_torch_thread, capsys):
    code = _readme_example()
    assert len(code.strip().splitlines()) <= 12
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    record = namespace["record"]
    # the shipped insert actor completes seed 0 (130-odd steps of its 450)
    assert record.success is True
    assert 100 <= record.steps <= 250
    assert record.peak_force_n < 50.0
    assert capsys.readouterr().out.startswith("success=True steps=")


def _copy_checkout(dest: Path) -> Path:
    """The working tree as a fresh clone would build it (no venv, runs or old builds)."""
    anywhere = shutil.ignore_patterns(*NOT_COPIED)

    def ignore(folder: str, names: list[str]) -> set[str]:
        top = {n for n in names if n in TOP_LEVEL_NOT_COPIED} if Path(folder) == REPO else set()
        return set(anywhere(folder, names)) | top

    shutil.copytree(REPO, dest, ignore=ignore)
    return dest


@pytest.mark.slow
def test_wheel_runs_assemble_from_an_empty_directory(tmp_path):
    source = _copy_checkout(tmp_path / "src")
    wheels = tmp_path / "wheels"
    pip = [sys.executable, "-m", "pip"]
    subprocess.run(
        [*pip, "wheel", str(source), "--no-deps", "--no-build-isolation", "-q", "-w", wheels],
        check=True,
        timeout=300,
    )
    (wheel,) = wheels.glob("pegrl-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert set(WHEEL_DATA) <= names
    assert not any(n.startswith(("assets/", "recipes/", "models/")) for n in names)

    # A clean venv holding only the wheel; its dependencies come from this test's venv
    # through a path in a .pth file (no second copy of torch). A plain path line does
    # not run the .pth files there, so the project's editable finder stays out.
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", venv], check=True)
    site = Path(sysconfig.get_path("purelib", vars={"base": str(venv), "platbase": str(venv)}))
    (site / "pegrl_deps.pth").write_text(sysconfig.get_path("purelib") + "\n")
    subprocess.run(
        [*pip, "--python", venv / "bin" / "python", "install", "--no-deps", "-q", wheel],
        check=True,
        timeout=300,
    )

    empty = tmp_path / "empty"
    empty.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PEGRL_MODELS_DIR")}
    where = subprocess.run(
        [venv / "bin" / "python", "-c", "import pegrl.core.resources as r; print(r.data_root())"],
        cwd=empty,
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    assert Path(where.stdout.strip()) == site / "pegrl" / "_data"

    cmd = ["assemble", "--search", "pretrained", "--insert", "pretrained"]
    proc = subprocess.run(
        [venv / "bin" / "pegrl", *cmd, "--episodes", "5", "--json"],
        cwd=empty,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["episodes"] == 5
    assert 0.0 <= out["success_rate"] <= 1.0
    assert out["success_rate"] == 1.0  # the shipped pair: 5 of 5 on seeds 0-4
    assert out["policies"]["insert"]["source"] == "pretrained"
    assert out["policies"]["search"]["kind"] == "model"
    assert 5 <= out["mean_total_steps"] <= 250

    # the README's recipe names from the same empty folder: the wheel's copies
    named = ["eval", "recipes/smoke.yaml", "--guide", "--episodes", "1", "--json"]
    proc = subprocess.run([venv / "bin" / "pegrl", *named], cwd=empty, env=env,
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["episodes"] == 1


def _fake_python(folder: Path, version: str) -> Path:
    """An interpreter stand-in that reports `version` and fails any `-c` check."""
    fake = folder / "python3"
    script = f'#!/bin/sh\n[ "$1" = --version ] && echo "Python {version}" && exit 0\nexit 1\n'
    fake.write_text(script)
    fake.chmod(0o755)
    return fake


def test_make_install_refuses_another_python(tmp_path):
    if shutil.which("make") is None:
        pytest.skip("no make")
    for name in ("Makefile", "pyproject.toml"):
        shutil.copy(REPO / name, tmp_path / name)
    fake = _fake_python(tmp_path, "3.12.1")
    proc = subprocess.run(
        ["make", f"PY={fake}", "install"], cwd=tmp_path, capture_output=True, text=True, timeout=60
    )
    assert proc.returncode != 0
    # make's own lines ("make: ***", or "make[1]: ***" when `make test` runs this test)
    ours = [line for line in proc.stderr.splitlines() if not re.match(r"make(\[\d+\])?:", line)]
    assert ours == [
        f"pegrl needs Python 3.11, but PY={fake} is Python 3.12.1; pass a 3.11 interpreter: "
        "make PY=python3.11 install"
    ]
    assert not (tmp_path / ".venv").exists()


def test_the_repository_points_to_nothing_outside_it():
    """A user's clone has no ../shared: no tracked file may send the reader there."""
    tracked = subprocess.run(
        ["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True
    ).stdout.split()
    outside = re.compile(r"\.\./shared|SPEC\.md|STACK\.md|SPEC §")
    hits = []
    for name in tracked:
        path = REPO / name
        if path.suffix not in {".py", ".md", ".yaml", ".toml", ".cfg", ".in", ".txt", ""}:
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, IsADirectoryError, FileNotFoundError):
            continue
        if name == "tests/test_package.py":
            continue  # this test names the patterns
        lines = enumerate(text.splitlines(), 1)
        hits += [f"{name}:{i}" for i, line in lines if outside.search(line)]
    assert hits == []
