"""Test-wide settings, before any test module imports dm_control."""

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

os.environ.setdefault("WANDB_MODE", "offline")

# pegrl's __init__ selects headless EGL rendering and imports triton before dm_control can
# load EGL (the other order segfaults); importing it here covers every test module.
import pytest  # noqa: E402

import pegrl  # noqa: E402,F401

SMOKE_RECIPE = Path(__file__).resolve().parents[1] / "recipes" / "smoke.yaml"
"""The tiny end-to-end recipe every training test starts from."""


def _tiny_recipe(overrides: Sequence[str] = (), **keys: Any):
    """recipes/smoke.yaml with `overrides` ("key=value", as `load_recipe` takes them) and
    `keys` (`train__collector__sync=True`, as `with_overrides` reads a mapping)."""
    from pegrl.config import load_recipe, with_overrides

    cfg = load_recipe(SMOKE_RECIPE, list(overrides))
    return with_overrides(cfg, keys) if keys else cfg


@pytest.fixture(scope="session")
def tiny_recipe():
    """`tiny_recipe(overrides=(), **keys)`: the smoke recipe, overridden (`_tiny_recipe`)."""
    return _tiny_recipe


@pytest.fixture
def one_torch_thread():
    """Tiny networks: one intra-op thread is faster, and far faster on a busy 2-core box."""
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray instance of two CPUs for a module's Ray tests (the collectors, `--ray
    auto` and `Placement(ray=...)` join it); the tests skip without the ray package."""
    ray = pytest.importorskip("ray", reason="needs the ray package (pegrl[ray])")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


class ThreadProbe:
    """A caller at `CALLER` torch threads and policies that record the count they act under."""

    CALLER = 2

    def __init__(self) -> None:
        self.seen: set[int] = set()

    def wrap(self, module):
        """`module` as a policy that records the thread count of every call."""
        import torch

        def recording(td):
            self.seen.add(torch.get_num_threads())
            return module(td)

        return recording

    def assert_acted_under(self, n: int) -> None:
        """Every recorded call ran at `n` threads and the caller's count is back."""
        import torch

        assert self.seen == {n}
        assert torch.get_num_threads() == self.CALLER


@pytest.fixture
def thread_probe():
    """A `ThreadProbe`, the caller's thread count set for the test and restored after it."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(ThreadProbe.CALLER)
    yield ThreadProbe()
    torch.set_num_threads(before)
