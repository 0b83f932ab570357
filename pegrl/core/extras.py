"""The optional extras (pyproject.toml's `[project.optional-dependencies]`), checked before
a feature that needs one writes or computes anything.

`pip install .` installs the core dependencies only; ONNX export and its benchmark, the
gymnasium ids, the TensorBoard logger and the Ray backends each need an extra. `require`
looks the package up without importing it (`importlib.util.find_spec`: milliseconds, where
importing ray takes seconds) and raises a one-line `PegrlError` naming the `pip install`
that fixes it.
"""

from __future__ import annotations

import importlib.util

from pegrl.errors import PegrlError

EXTRAS: dict[str, str] = {
    "onnx": "export",
    "onnxruntime": "export",
    "gymnasium": "gym",
    "stable_baselines3": "gym",
    "tensorboard": "tensorboard",
    "ray": "ray",
}
"""Each optional package (its import name) and the pegrl extra that installs it."""


def install_hint(module: str) -> str:
    """`pip install 'pegrl[EXTRA]'` for an optional package."""
    return f"pip install 'pegrl[{EXTRAS[module]}]'"


def missing(*modules: str) -> list[str]:
    """The packages of `modules` that cannot be imported here (not installed, or hidden
    with `sys.modules[name] = None`)."""
    out = []
    for name in modules:
        try:
            found = importlib.util.find_spec(name) is not None
        except (ImportError, ValueError):  # a broken or spec-less module counts as absent
            found = False
        if not found:
            out.append(name)
    return out


def require(what: str, *modules: str) -> None:
    """Raise a one-line `PegrlError` when a package `what` needs is not installed, e.g.
    "pegrl export --format onnx needs the onnx package: pip install 'pegrl[export]'"."""
    absent = missing(*modules)
    if absent:
        names = " and ".join(absent)
        noun = "package" if len(absent) == 1 else "packages"
        raise PegrlError(f"{what} needs the {names} {noun}: {install_hint(absent[0])}")
