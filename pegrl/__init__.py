"""pegrl: TD3 with an annealed guide controller for UR5 peg-in-hole (docs/method.md)."""

from __future__ import annotations

import os
import sys

# Headless rendering (glfw needs a display); must be set before dm_control is imported,
# which is why it lives in the package's __init__.
os.environ.setdefault("MUJOCO_GL", "egl")


def _egl_loaded_by_dm_control() -> bool:
    """dm_control's renderer module is loaded and picked EGL (MUJOCO_GL at its import)."""
    render = sys.modules.get("dm_control._render")
    return render is not None and str(getattr(render, "BACKEND", "")).lower() == "egl"


def _import_triton_first() -> None:
    """Measured trap: once dm_control has loaded EGL (`dm_control.mujoco` does at import
    with MUJOCO_GL=egl), importing triton (torch._dynamo pulls it in, e.g. through
    tensordict) segfaults, with no message. Imported before, it is harmless, so pegrl
    imports it here. When dm_control came first and loaded EGL already, it is too late: an
    ImportError says what to do instead of a segfault later; PEGRL_BLOCK_TRITON=1 runs
    without triton (torch then treats it as absent: torch.compile on a GPU is unavailable).
    """
    import importlib.util

    if "triton" in sys.modules or importlib.util.find_spec("triton") is None:
        return  # imported already, or a CPU-only torch without it
    if _egl_loaded_by_dm_control():
        if os.environ.get("PEGRL_BLOCK_TRITON") == "1":
            sys.modules["triton"] = None  # type: ignore[assignment]  # `import triton` fails
            return
        raise ImportError(
            "pegrl: dm_control has loaded EGL before pegrl was imported, and importing "
            "triton (torch does) would now segfault: import pegrl before dm_control (or set "
            "PEGRL_BLOCK_TRITON=1 to run without triton)"
        )
    import triton  # noqa: F401


if os.environ["MUJOCO_GL"].lower() == "egl":
    _import_triton_first()
