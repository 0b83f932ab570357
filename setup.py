"""Build hook: the wheel carries the repository's `assets/`, `recipes/` and `models/`.

The project's metadata is in pyproject.toml; this file only adds one build step. The three
folders stay at the repository's top level (where users and recipes expect them) and are
copied into the built package as `pegrl/_data/<folder>/`, where `pegrl.core.resources` finds
them in an installed wheel. An editable install (`pip install -e .`, what `make install`
does) copies nothing: `pegrl.core.resources` then reads the folders of the checkout itself.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
DATA_FOLDERS = ("assets", "recipes", "models")  # pegrl.core.resources.DATA_FOLDERS
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", ".*")


class BuildPyWithData(build_py):
    """`build_py`, then `assets/`, `recipes/`, `models/` copied to `pegrl/_data/`."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        target = Path(self.build_lib) / "pegrl" / "_data"
        for name in DATA_FOLDERS:
            source = ROOT / name
            if not source.is_dir():
                raise SystemExit(f"pegrl build: {source} is missing (the wheel needs it)")
            dest = target / name
            if dest.exists():  # a stale copy from an earlier build in the same tree
                shutil.rmtree(dest)
            shutil.copytree(source, dest, ignore=IGNORE)


setup(cmdclass={"build_py": BuildPyWithData})
