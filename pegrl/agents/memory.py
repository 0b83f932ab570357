"""Recurrent memory for the TD3 agent (`train.network.memory: gru`): a GRU actor and GRU
critics that read the observation history, trained on trajectory slices.

Why: the insert observation `[pz, F, T]` has no angles, and a tilted peg that wedges in
the bore's first millimetre gives a wrench that no longer says which way it leans
(docs/journal/, "What is out of reach for an observation-only scripted controller").
The contact torques before the wedge locked do; a memory can keep them.

The layout is TorchRL's for recurrent policies:

- **Acting** (collector, tests, evaluation): the actor is a `RecurrentActor`, a
  `TensorDictSequential` of TorchRL's `GRUModule` (reads `observation`, the hidden state
  `memory_state` and `is_init`; writes `memory` and `("next", "memory_state")`) and the
  head (an MLP on `cat(observation, memory)` with the bounded tanh). The env carries the
  hidden state from step to step: `pegrl.envs.chain.memory_transforms` appends a
  `TensorDictPrimer` for `memory_state` (zeros at reset) and an `InitTracker` (`is_init`
  on the first step).
- **Acting on the trained horizon** (`train.network.memory_window: K`): instead of the
  carried state, the env carries the episode's last K observations (`memory_window`,
  [..., K, obs + 1], each row flagged 1 once observed, zeros at reset) and at every step
  the GRU re-reads them from a zero state (`WindowedGRU`, `window_memory`): the state the
  head sees is one of the ages the learner trains on, never one carried for hundreds of
  steps (docs/journal/, "Acting on the trained horizon").
- **Learning**: the replay buffer samples slices of `train.replay.slice_len` consecutive
  steps of one trajectory (TorchRL's `SliceSampler` / `PrioritizedSliceSampler` on the
  trajectory ids the training loop stores, `pegrl.collection.replay.trajectory_segments`).
  The networks are unrolled over each slice from a zero state; the first
  `train.replay.burn_in` steps only warm the state up and the loss sees the rest (R2D2's
  burn-in, Kapturowski et al. 2019). `SequenceActor` and `SequenceCritic` are those
  unrolls: `[B, L, obs]` in, `[B, L - burn_in, ...]` out, so TorchRL's TD3 loss
  (`PegrlTD3Loss`) runs on them unchanged, its reductions over `[B, L - burn_in]`
  instead of `[B]`.
- Actor and critics have separate GRUs (Ni et al. 2022, "Recurrent model-free RL can be a
  strong baseline for many POMDPs": a shared encoder destabilises TD3), each trained by
  its own loss; the target networks are copies of each, GRU included.

`SequenceActor` and the `RecurrentActor` that acts with it share one `nn.GRU` and one head:
an update of the learner's actor is the acting actor's update.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase, TensorDictSequential
from torch import nn
from torchrl.modules import MLP, GRUModule

from pegrl.agents.layers import CatThen
from pegrl.agents.symmetry import HalfTurn
from pegrl.envs.chain import MEMORY_KEY, MEMORY_STATE_KEY, MEMORY_WINDOW_KEY

__all__ = [
    "RecurrentActor",
    "SequenceActor",
    "SequenceCritic",
    "TurnedWindowActor",
    "WindowedGRU",
    "push_window",
    "reset_window",
    "turned_window_step",
    "unroll",
    "window_memory",
    "window_step",
]


class SequenceActor(nn.Module):
    """mu(o_1..o_t): a GRU over the observations, then an MLP head on
    `cat(o_t, h_t)` with the bounded tanh of the memoryless actor.

    forward(observation [..., L, obs_dim]) -> action [..., L - burn_in, act_dim]: the GRU
    starts from zero at the slice's first step; the first `burn_in` outputs are dropped.
    """

    def __init__(
        self, gru: nn.GRU, head: nn.Module, burn_in: int, turn: HalfTurn | None = None
    ) -> None:
        super().__init__()
        self.gru = gru
        self.head = head
        self.burn_in = int(burn_in)
        self.turn = turn
        """`train.network.equivariant`: the actor averaged over the half turn about the
        hole's axis (`pegrl.agents.symmetry.HalfTurn`); None: the plain actor."""

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        if self.turn is None:
            return self._act(observation)
        return self.turn.combine(self._act(self.turn.pair(observation)))

    def _act(self, observation: torch.Tensor) -> torch.Tensor:
        memory = unroll(self.gru, observation)
        k = self.burn_in
        return self.head(torch.cat([observation[..., k:, :], memory[..., k:, :]], -1))


class SequenceCritic(nn.Module):
    """Q(o_1..o_t, a_t): a GRU over the observations, then an MLP on `cat(o_t, h_t, a_t)`.

    forward(observation [..., L, obs_dim], action [..., T, act_dim]) -> [..., T, 1], T <= L:
    the action of each of the slice's last T steps (T = L - burn_in in training)."""

    def __init__(self, obs_dim: int, action_dim: int, hidden: int, mlp: list[int]) -> None:
        super().__init__()
        self.gru = nn.GRU(obs_dim, hidden, batch_first=True)
        self.mlp = MLP(
            in_features=obs_dim + hidden + action_dim,
            out_features=1,
            num_cells=mlp,
            activation_class=nn.ReLU,
        )

    def forward(self, observation: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        memory = unroll(self.gru, observation)
        t = action.shape[-2]
        return self.mlp(torch.cat([observation[..., -t:, :], memory[..., -t:, :], action], -1))


def unroll(gru: nn.GRU, observation: torch.Tensor) -> torch.Tensor:
    """The GRU's outputs over `observation` [..., L, D] from a zero state: [..., L, hidden]
    (leading dims flattened for the batch-first GRU and restored)."""
    lead = observation.shape[:-2]
    flat = observation.reshape(-1, *observation.shape[-2:])
    out, _ = gru(flat)
    return out.reshape(*lead, *out.shape[-2:])


def window_memory(gru: nn.GRU, window: torch.Tensor, traceable: bool = False) -> torch.Tensor:
    """The GRU's output after reading `window` [..., K, D + 1] from a zero state:
    [..., hidden]. Each row is an observation (D) and a flag (1: observed in this
    episode, 0: a row before the episode's first step). The unobserved rows come first
    (the window fills from its end) and the state stays zero across them, so a window
    with c observed rows gives `unroll(gru, its last c observations)[..., -1, :]`.

    Where every window of the batch has the same number of observed rows (one env, or
    envs in step) that is one GRU call; otherwise, or with `traceable` (the exported
    controller, whose graph must not branch on the data), a masked step-by-step loop."""
    x, observed = window[..., :-1], window[..., -1]
    lead, (k, d) = window.shape[:-2], x.shape[-2:]
    x, observed = x.reshape(-1, k, d), observed.reshape(-1, k)
    if not traceable and x.shape[0]:
        counts = observed.sum(-1)
        if bool((counts == counts[0]).all()):
            rows = int(counts[0])
            if rows == 0:
                return x.new_zeros(*lead, gru.hidden_size)
            out, _ = gru(x[:, k - rows :])
            return out[:, -1].reshape(*lead, gru.hidden_size)
    h = x.new_zeros(1, x.shape[0], gru.hidden_size)
    for i in range(k):
        _, stepped = gru(x[:, i : i + 1], h)
        h = torch.where(observed[:, i].reshape(1, -1, 1) > 0, stepped, h)
    return h[0].reshape(*lead, gru.hidden_size)


def push_window(window: torch.Tensor, observation: torch.Tensor) -> torch.Tensor:
    """`window` [..., K, D + 1] with its oldest row dropped and `observation` [..., D]
    appended as an observed row (flag 1)."""
    row = torch.cat([observation, observation.new_ones(*observation.shape[:-1], 1)], -1)
    return torch.cat([window[..., 1:, :], row.unsqueeze(-2)], -2)


def reset_window(window: torch.Tensor, is_init: torch.Tensor) -> torch.Tensor:
    """`window` [..., K, D + 1] emptied (all zeros) where `is_init` [..., 1]: an episode's
    first step starts from no observed rows."""
    return torch.where(is_init.unsqueeze(-1), torch.zeros_like(window), window)


def window_step(
    gru: nn.GRU, window: torch.Tensor, observation: torch.Tensor, traceable: bool = False
) -> tuple[torch.Tensor, torch.Tensor]:
    """One acting step on a window: `observation` [..., D] pushed into `window`
    [..., K, D + 1] (`push_window`), the GRU re-run over it from zero (`window_memory`).
    Returns (memory [..., hidden], the next window). The env's acting module
    (`WindowedGRU`) and the exported controller both step this way."""
    window = push_window(window, observation)
    return window_memory(gru, window, traceable), window


def turned_window_step(
    gru: nn.GRU,
    head: nn.Module,
    turn: HalfTurn,
    window: torch.Tensor,
    observation: torch.Tensor,
    traceable: bool = False,
) -> tuple[torch.Tensor, torch.Tensor]:
    """One acting step of the equivariant windowed actor: `observation` pushed into
    `window` (which keeps the observations as seen), the GRU and the head run on the
    window and on its half turn in one batch, the two actions averaged (`HalfTurn`).
    Returns (action, the next window). The env's acting module and the exported
    controller both step this way."""
    window = push_window(window, observation)
    memory = window_memory(gru, turn.pair(window, flagged=True), traceable)
    action = turn.combine(head(torch.cat([turn.pair(observation), memory], -1)))
    return action, window


class TurnedWindowActor(TensorDictModuleBase):
    """The acting step of an equivariant windowed actor (`train.network.equivariant` with
    `memory_window: K`), in the env's TensorDict: reads `observation`, `MEMORY_WINDOW_KEY`
    and `is_init`; writes `action` and `("next", MEMORY_WINDOW_KEY)` (`turned_window_step`).
    Its `gru` and `head` are the learner's `SequenceActor`'s."""

    def __init__(self, sequence: SequenceActor) -> None:
        super().__init__()
        if sequence.turn is None:
            raise ValueError("TurnedWindowActor needs a SequenceActor with a half turn")
        self.gru, self.head, self.turn = sequence.gru, sequence.head, sequence.turn
        self.in_keys = ["observation", MEMORY_WINDOW_KEY, "is_init"]
        self.out_keys = ["action", ("next", MEMORY_WINDOW_KEY)]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        observation, window, is_init = (tensordict.get(k) for k in self.in_keys)
        window = reset_window(window, is_init)
        action, window = turned_window_step(self.gru, self.head, self.turn, window, observation)
        tensordict.set("action", action)
        tensordict.set(("next", MEMORY_WINDOW_KEY), window)
        return tensordict


class WindowedGRU(TensorDictModuleBase):
    """One acting step of `train.network.memory_window: K`, in the env's TensorDict:
    reads `observation` [..., D], `MEMORY_WINDOW_KEY` [..., K, D + 1] and `is_init`;
    writes `MEMORY_KEY` (the GRU's output) and `("next", MEMORY_WINDOW_KEY)`. The window is
    emptied at an episode's first step (is_init), the observation pushed in, and the GRU
    re-reads the window from zero (`window_memory`). Its GRU is the module's `gru`, as in
    TorchRL's GRUModule, so both acting modes have the same state_dict."""

    def __init__(self, gru: nn.GRU) -> None:
        super().__init__()
        self.gru = gru
        self.in_keys = ["observation", MEMORY_WINDOW_KEY, "is_init"]
        self.out_keys = [MEMORY_KEY, ("next", MEMORY_WINDOW_KEY)]

    def step(
        self, observation: torch.Tensor, window: torch.Tensor, is_init: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """(memory, next window) of one step (is_init [..., 1])."""
        return window_step(self.gru, reset_window(window, is_init), observation)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        memory, window = self.step(*(tensordict.get(k) for k in self.in_keys))
        tensordict.set(MEMORY_KEY, memory)
        tensordict.set(("next", MEMORY_WINDOW_KEY), window)
        return tensordict


class RecurrentActor(TensorDictSequential):
    """The acting actor of `train.network.memory: gru`: the GRU step then the head.
    `window` 0: TorchRL's `GRUModule` (one step at a time, the hidden state read from and
    written to the env's TensorDict); K >= 1: `WindowedGRU` over the last K observations
    (the env's `memory_window`). `sequence` is the learner's view of the same weights
    (`SequenceActor`)."""

    def __init__(self, sequence: SequenceActor, window: int = 0) -> None:
        modules: list[TensorDictModuleBase]
        if sequence.turn is not None:
            # the equivariant actor: GRU and head in one step, on the window and its turn
            if not window:
                raise ValueError("an equivariant recurrent actor acts on a window (memory_window)")
            modules = [TurnedWindowActor(sequence)]
        else:
            if window:
                gru: TensorDictModuleBase = WindowedGRU(sequence.gru)
            else:
                gru = GRUModule(
                    gru=sequence.gru,
                    in_keys=["observation", MEMORY_STATE_KEY, "is_init"],
                    out_keys=[MEMORY_KEY, ("next", MEMORY_STATE_KEY)],
                )
            head = TensorDictModule(
                CatThen(sequence.head), in_keys=["observation", MEMORY_KEY], out_keys=["action"]
            )
            modules = [gru, head]
        super().__init__(*modules)
        self.window = int(window)
        # not a submodule: its GRU and head are the two modules above (no second copy of
        # the weights in state_dict); deepcopy keeps the sharing through its memo
        self.__dict__["sequence"] = sequence
