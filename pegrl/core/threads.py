"""torch's intra-op thread count for one stage of work, restored afterwards.

Each training stage (pretraining, learning, evaluation) runs at the count its recipe key
sets (`train.pretrain.threads`, `train.threads`, `train.eval.threads`; the defaults come
from `pegrl bench threads`, docs/results.md).
"""

from __future__ import annotations

import contextlib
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
