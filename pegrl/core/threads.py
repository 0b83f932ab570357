"""torch's intra-op thread count for one stage of work, restored afterwards.

Each training stage (pretraining, learning, evaluation) runs at the count its recipe key
sets (`train.pretrain.threads`, `train.threads`, `train.eval.threads`; the defaults come
from `pegrl bench threads`, docs/results.md).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator

import torch


@contextlib.contextmanager
def torch_threads(n: int) -> Iterator[None]:
    """torch's intra-op thread count set to `n` inside, restored on the way out."""
    before = torch.get_num_threads()
    if n != before:
        torch.set_num_threads(n)
    try:
        yield
    finally:
        if torch.get_num_threads() != before:
            torch.set_num_threads(before)


def machine_cores() -> int:
    """The cores this process may run on (its CPU affinity; `os.cpu_count()` elsewhere)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def free_cores() -> tuple[int, float, int]:
    """(cores, load, free): this machine's cores, its 1-minute load average (the runnable
    processes of everyone, this one's few seconds of start-up included) and the cores left
    for torch's threads, `cores - round(load)`, at least 1."""
    cores = machine_cores()
    try:
        load = os.getloadavg()[0]
    except OSError:  # no load average on this platform: assume an idle machine
        load = 0.0
    return cores, load, max(1, cores - round(load))
