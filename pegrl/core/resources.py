"""Where pegrl's data lives: the UR5 model, the recipes and the shipped policies.

The repository keeps them in top-level folders, `assets/`, `recipes/` and `models/`. A
wheel (`pip install .`) carries copies of the three as package data under `pegrl/_data/`
(setup.py copies them at build time, so the repository holds each file once). These
functions find them through `importlib.resources` either way: the wheel's `pegrl/_data/`
when it is there, else the source checkout the package was imported from (a clone, an
editable install). `$PEGRL_MODELS_DIR` replaces the shipped policies' folder. `locate`
maps a relative path the user names (`recipes/smoke.yaml`) to the packaged copy when the
working directory has no such file.

pegrl needs them as files on disk (MuJoCo parses the UR5 XML from a path, recipes name
their `base:` relative to their own file), so an installation must not be zipped.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from pegrl.errors import PegrlError

DATA_DIR = "_data"
"""The package-data folder of a wheel, inside the `pegrl` package."""
DATA_FOLDERS = ("assets", "recipes", "models")
"""The repository's top-level folders a wheel carries under `pegrl/_data/`."""
SHIPPED_INSERT_RECIPE = "recipes/insert.yaml"
"""The recipe of the shipped insert policy (`models/insert`): what `make train-insert` (the
Makefile's INSERT_RECIPE), `make seeds` and `pegrl seeds` train; tests hold them equal."""

MODELS_DIR_ENV = "PEGRL_MODELS_DIR"
"""Environment variable naming another shipped-policies folder."""


def data_root() -> Path:
    """The folder that holds `assets/`, `recipes/` and `models/`: the wheel's
    `pegrl/_data/`, else the source checkout (the parent of the `pegrl` package)."""
    package = resources.files("pegrl")
    if not isinstance(package, Path):  # e.g. a zipped installation
        raise PegrlError(f"pegrl's data must be files on disk; the package is at {package}")
    packaged = package / DATA_DIR
    if packaged.is_dir():
        return packaged
    return package.parent


def asset_path(name: str) -> Path:
    """The path of `assets/<name>` (e.g. `ur5.xml`); whether it exists is the caller's
    check (it names what is missing)."""
    return data_root() / "assets" / name


def recipes_dir() -> Path:
    """The recipes folder (`recipes/`: insert.yaml, search.yaml, smoke.yaml, paper/, ablations/,
    sweeps/)."""
    return data_root() / "recipes"


def models_dir() -> Path:
    """The shipped policies' folder: `$PEGRL_MODELS_DIR` if set, else `models/`."""
    env = os.environ.get(MODELS_DIR_ENV)
    if env:
        return Path(env)
    return data_root() / "models"


def locate(path: str | Path) -> Path:
    """A path the user named, found: as given when it exists (relative to the working
    directory) or is absolute; else, for a relative path inside one of `DATA_FOLDERS`
    (`recipes/smoke.yaml`, `recipes/grids/nominal.yaml`, `models/insert`), the packaged copy
    when there is one, so that an installed pegrl takes the recipes it ships by the names
    the README gives from any directory; else `path` unchanged (its absence is the caller's
    one-line error)."""
    given = Path(path)
    if given.is_absolute() or given.exists():
        return given
    parts = given.parts
    if len(parts) < 2 or parts[0] not in DATA_FOLDERS:
        return given
    packaged = data_root().joinpath(*parts)
    return packaged if packaged.exists() else given
