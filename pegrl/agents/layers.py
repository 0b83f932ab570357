"""Small layers the memoryless (pegrl.agents.networks) and the recurrent (pegrl.agents.memory)
networks share: TensorDictModule passes each in_key as its own argument, and TorchRL's MLP
takes several inputs only through its own concatenation, so a net after other modules
(a GRU, a tanh) needs these wrappers."""

from __future__ import annotations

import torch
from torch import nn

__all__ = ["CatThen", "ThenTanh"]


class CatThen(nn.Module):
    """Concatenate the inputs along the last dim, then apply `net`."""

    def __init__(self, net: nn.Module) -> None:
        super().__init__()
        self.net = net

    def forward(self, *inputs: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat(inputs, -1))


class ThenTanh(nn.Module):
    """tanh of a multi-input network's output (`network.critic_tanh` on a critic that
    takes its inputs apart, as the sequence critic does)."""

    def __init__(self, net: nn.Module) -> None:
        super().__init__()
        self.net = net

    def forward(self, *inputs: torch.Tensor) -> torch.Tensor:
        return torch.tanh(self.net(*inputs))
