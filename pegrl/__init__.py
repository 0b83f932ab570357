"""pegrl: TD3 with an annealed guide controller for UR5 peg-in-hole (SPEC.md)."""

from __future__ import annotations

import os

# Headless rendering (STACK.md: glfw has no display here); must be set before dm_control
# is imported, which is why it lives in the package's __init__.
os.environ.setdefault("MUJOCO_GL", "egl")
if os.environ["MUJOCO_GL"].lower() == "egl":
    # Measured trap: once dm_control has loaded EGL, importing triton (torch._dynamo pulls
    # it in, e.g. through tensordict) segfaults. Imported first, it is harmless.
    import importlib.util

    if importlib.util.find_spec("triton") is not None:  # a CPU-only torch has none
        import triton  # noqa: F401

__all__ = ["make_env"]


def make_env(*args, **kwargs):
    """Build a TorchRL env for a phase; see `pegrl.envs.factory.make_env`."""
    from pegrl.envs.factory import make_env as _make_env

    return _make_env(*args, **kwargs)
