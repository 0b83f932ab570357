"""Which MUJOCO_GL backend can render on this machine, told before dm_control loads.

dm_control picks its OpenGL backend from MUJOCO_GL when it is first imported; on a missing
backend it prints warnings or fails at the first frame with a traceback. This module asks
the environment only (it imports neither dm_control nor MuJoCo), so the command line can
refuse in one line before the heavy imports, and `pegrl.evaluation.video` applies the same rule.
"""

from __future__ import annotations

import ctypes.util
import os
from collections.abc import Mapping

from pegrl.errors import PegrlError

GL_BACKENDS = ("egl", "osmesa", "glfw")
"""The MUJOCO_GL values dm_control knows (egl: headless, the default here)."""


def gl_backend_problem(environ: Mapping[str, str] | None = None) -> str | None:
    """Why the MUJOCO_GL backend cannot render here (None: it may): glfw needs a display,
    osmesa the OSMesa library."""
    env = os.environ if environ is None else environ
    backend = env.get("MUJOCO_GL", "egl")
    name = backend.lower()
    if name not in GL_BACKENDS:
        return f"MUJOCO_GL={backend} is not a rendering backend ({', '.join(GL_BACKENDS)})"
    if name == "glfw" and not (env.get("DISPLAY") or env.get("WAYLAND_DISPLAY")):
        return f"MUJOCO_GL={backend} needs a display and there is none (no DISPLAY)"
    if name == "osmesa" and ctypes.util.find_library("OSMesa") is None:
        return f"MUJOCO_GL={backend} needs the OSMesa library, which is not installed"
    return None


def check_gl_backend() -> None:
    """A one-line `PegrlError` naming MUJOCO_GL's value when it cannot render here."""
    problem = gl_backend_problem()
    if problem is not None:
        raise PegrlError(f"{problem}: render headless with MUJOCO_GL=egl")
