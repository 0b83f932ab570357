"""Test-wide settings, before any test module imports dm_control."""

import os

os.environ.setdefault("WANDB_MODE", "offline")

# pegrl's __init__ selects headless EGL rendering and imports triton before dm_control can
# load EGL (the other order segfaults); importing it here covers every test module.
import pegrl  # noqa: E402,F401
