"""Test-wide settings, before any test module imports dm_control."""

import os

os.environ.setdefault("WANDB_MODE", "offline")

# pegrl's __init__ selects headless EGL rendering and imports triton before dm_control can
# load EGL (the other order segfaults); importing it here covers every test module.
import pytest  # noqa: E402

import pegrl  # noqa: E402,F401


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
