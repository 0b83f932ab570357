"""Test-wide settings: headless MuJoCo rendering (STACK.md), set before dm_control loads."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("WANDB_MODE", "offline")
