"""pegrl: TD3 with an annealed guide controller for UR5 peg-in-hole (SPEC.md)."""

from __future__ import annotations

__all__ = ["make_env"]


def make_env(*args, **kwargs):
    """Build a TorchRL env for a phase; see `pegrl.envs.factory.make_env`."""
    from pegrl.envs.factory import make_env as _make_env

    return _make_env(*args, **kwargs)
