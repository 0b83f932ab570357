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
