"""Replay buffer factory (method §6: FIFO capacity 1,000,000, batch 1024, TorchRL's
prioritised replay by default, uniform as an option) and its checkpoint state."""

from __future__ import annotations

from typing import Any, NamedTuple

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import (
    LazyTensorStorage,
    ReplayBuffer,
    TensorDictPrioritizedReplayBuffer,
    TensorDictReplayBuffer,
)
from torchrl.data.replay_buffers import (
    PrioritizedSampler,
    PrioritizedSliceSampler,
    RandomSampler,
    SliceSampler,
)

from pegrl.config import RecipeConfig
from pegrl.core.seeding import replay_seed
from pegrl.envs.privileged import PRIVILEGED_KEY
from pegrl.sim.phases import FRICTION_KEY, get_phase

__all__ = [
    "PRIORITY_KEY",
    "REPLAY_KEYS",
    "TRAJ_KEY",
    "LearnerBatch",
    "load_replay_state",
    "make_replay_buffer",
    "next_segment",
    "random_transitions",
    "replay_keys",
    "replay_state",
    "sample_learner_batch",
    "trajectory_segments",
    "write_priorities",
]

REPLAY_KEYS = (
    "observation",
    "action",
    "guided",
    ("next", "observation"),
    ("next", "reward"),
    ("next", "done"),
    ("next", "terminated"),
    ("next", "truncated"),
    ("next", "success"),
)
"""What the replay buffer keeps of each step: the TD3 loss's inputs plus `guided` and
`success` for analysis (the raw force/torque/reward-term channels stay out of the buffer
and out of the checkpoints; the reward terms are logged as `reward/<name>` instead)."""

TRAJ_KEY = ("collector", "traj_ids")
"""The trajectory id of each stored step: what the slice sampler of a recurrent learner
(`train.network.memory`) cuts trajectories by. The training loop writes its own ids there
(`trajectory_segments`), whatever the collector wrote."""


def trajectory_segments(done: torch.Tensor, first: int) -> torch.Tensor:
    """Ids for a collector batch's steps, shaped like `done` without its last dim: a new id
    at every worker's first step of the batch and after every step that ends an episode,
    counting up from `first`.

    Why not the collector's own `traj_ids`: each worker's steps are contiguous in the
    buffer (the batch is stored worker by worker), but the next worker's follow them, and
    Ray workers count their trajectories each on its own, so two workers' trajectories
    can meet in storage under one id; a resumed run's collector counts from 0 again. A
    slice then could run from one trajectory into another. These ids cannot: an episode
    that spans two batches becomes two segments (a slice never crosses a batch's end),
    and `first` is above every id already stored."""
    d = done.reshape(-1, done.shape[-2]) if done.dim() > 2 else done.reshape(1, -1)
    starts = torch.ones_like(d, dtype=torch.long)
    starts[:, 1:] = d[:, :-1].long()
    ids = first - 1 + starts.reshape(-1).cumsum(0)
    return ids.reshape(done.shape[:-1])


def next_segment(rb: ReplayBuffer) -> int:
    """The first free trajectory id of `rb`: one above the largest stored (0 when empty)."""
    n = len(rb)
    if not n:
        return 0
    return int(rb.storage._storage.get(TRAJ_KEY)[:n].max()) + 1


def replay_keys(cfg: RecipeConfig) -> tuple:
    """What the run's buffer keeps of each step: `REPLAY_KEYS`, plus `TRAJ_KEY` when the
    learner samples trajectory slices (`train.network.memory` other than none), plus the
    scene entries the phase's guide reads (`Phase.guide_scene_keys`: the learner
    re-evaluates the guide on replayed steps for the TD3+BC anchor), plus the privileged
    state before and after each step for asymmetric critics
    (`train.network.critic_privileged`)."""
    privileged = (PRIVILEGED_KEY, ("next", PRIVILEGED_KEY))
    return (
        REPLAY_KEYS
        + ((TRAJ_KEY,) if cfg.train.network.recurrent else ())
        + get_phase(cfg.phase, cfg).guide_scene_keys(cfg)
        + (privileged if cfg.train.network.critic_privileged else ())
    )


PRIORITY_KEY = "td_error"
"""Where TD3Updater writes |delta| and where the prioritised buffer reads priorities."""


def make_replay_buffer(
    cfg: RecipeConfig,
    generator: torch.Generator | None = None,
    device: torch.device | str = "cpu",
) -> ReplayBuffer:
    """The run's replay buffer (method §6).

    - storage: `LazyTensorStorage(cfg.train.replay.capacity, device=device)` (the learner's
      device: sampled batches are there already), written round-robin, so once full the
      oldest transition is overwritten first (FIFO);
    - with `train.network.memory` (a recurrent learner): slices of `replay.slice_len`
      consecutive steps of one trajectory (`TRAJ_KEY`), TorchRL's `PrioritizedSliceSampler`
      (slice starts drawn by priority, Schaul et al. on the start transition) or
      `SliceSampler` (uniform), whole slices only (`strict_length`); `sample()` then gives
      `batch_size / slice_len` slices, flattened;
    - `cfg.train.replay.prioritized`: `TensorDictPrioritizedReplayBuffer(alpha, beta,
      priority_key="td_error")` (Schaul et al. proportional PER with TorchRL's sum tree;
      samples carry `index` and `priority_weight`, which TD3Loss uses as importance
      weights; call `update_tensordict_priority(batch)` after `TD3Updater.update`, or,
      on the learner's hot path, `sample_learner_batch` and `write_priorities`);
      otherwise `TensorDictReplayBuffer` with uniform sampling with replacement;
    - `sample()` returns `cfg.train.replay.batch_size` transitions;
    - sampling draws from `generator`, by default a fresh one seeded with
      `pegrl.core.seeding.replay_seed(cfg.seed)` (so two buffers built from one recipe
      sample alike).
    """
    rc = cfg.train.replay
    if generator is None:
        generator = torch.Generator().manual_seed(replay_seed(cfg.seed))
    storage = LazyTensorStorage(rc.capacity, device=device)
    if cfg.train.network.recurrent:
        slices = {"slice_len": rc.slice_len, "traj_key": TRAJ_KEY, "strict_length": True}
        # cache_values: the trajectory bounds are found once per extend, not per sample
        sampler = (
            PrioritizedSliceSampler(
                max_capacity=rc.capacity,
                alpha=rc.alpha,
                beta=rc.beta,
                **slices,
                cache_values=True,
            )
            if rc.prioritized
            else SliceSampler(**slices, cache_values=True)
        )
        return TensorDictReplayBuffer(
            storage=storage,
            sampler=sampler,
            priority_key=PRIORITY_KEY,
            batch_size=rc.batch_size,
            generator=generator,
        )
    if rc.prioritized:
        return TensorDictPrioritizedReplayBuffer(
            alpha=rc.alpha,
            beta=rc.beta,
            priority_key=PRIORITY_KEY,
            storage=storage,
            batch_size=rc.batch_size,
            generator=generator,
        )
    return TensorDictReplayBuffer(
        storage=storage,
        sampler=RandomSampler(),
        priority_key=PRIORITY_KEY,
        batch_size=rc.batch_size,
        generator=generator,
    )


class LearnerBatch(NamedTuple):
    """What one TD3 update reads of a sampled batch, as plain tensors (`PegrlTD3Loss`'s
    tensor path): B transitions on the storage's device."""

    observation: torch.Tensor
    """[B, obs_dim]"""
    action: torch.Tensor
    """[B, act_dim]"""
    next_observation: torch.Tensor
    """[B, obs_dim]"""
    reward: torch.Tensor
    """[B, 1]"""
    terminated: torch.Tensor
    """[B, 1] bool: no bootstrap (method §8: a truncation bootstraps)"""
    weight: torch.Tensor | None = None
    """[B] importance weights of the prioritised buffer, None for a uniform one"""
    index: torch.Tensor | None = None
    """[B] storage indices, where `write_priorities` puts the new priorities"""
    friction: torch.Tensor | None = None
    """[B, 1] (a slice batch: [B, T, 1], the acted steps) the scene's friction at each
    acted step, for a privileged guide; None when the buffer does not keep it"""
    privileged: torch.Tensor | None = None
    """[B, P] (a slice batch: [B, L, P], like `observation`) the privileged state the
    asymmetric critics read beside the observation; None when the buffer does not keep it"""
    next_privileged: torch.Tensor | None = None
    """[B, P] (or [B, L, P]) likewise after the step"""

    def acted_observation(self) -> torch.Tensor:
        """The observations the batch's actions were taken in: `observation` itself, or for
        a slice batch (observation [B, L, D], action [B, T, A], T = L - burn_in) its last
        T steps."""
        if self.observation.dim() == self.action.dim() == 3:
            return self.observation[:, -self.action.shape[1] :]
        return self.observation

    @classmethod
    def from_tensordict(cls, batch: TensorDictBase) -> LearnerBatch:
        """The entries of a TensorDict in TorchRL's layout (what `ReplayBuffer.sample` returns:
        `("next", ...)`, `priority_weight` and `index` when prioritised; `terminated`
        defaults to `done`, as TorchRL's value estimators read it)."""
        nxt = batch.get("next")
        return cls(
            observation=batch.get("observation"),
            action=batch.get("action"),
            next_observation=nxt.get("observation"),
            reward=nxt.get("reward"),
            terminated=nxt.get("terminated", default=nxt.get("done")),
            weight=batch.get("priority_weight", None),
            index=batch.get("index", None),
            friction=batch.get(FRICTION_KEY, None),
            privileged=batch.get(PRIVILEGED_KEY, None),
            next_privileged=nxt.get(PRIVILEGED_KEY, None),
        )


def sample_learner_batch(
    rb: ReplayBuffer, batch_size: int | None = None, burn_in: int = 0
) -> LearnerBatch:
    """The same draw as `rb.sample()` (TorchRL's sampler: the prioritised sum tree and its
    importance weights, or uniform; the buffer's generator), without building the sampled
    TensorDict: the indices index the storage's tensors of the `LearnerBatch` fields only.

    Why not `rb.sample()`: it gathers all nine `REPLAY_KEYS` into a new nested TensorDict
    and writes `index` and `priority_weight` into it: 0.5 ms at batch 256, against 0.16 ms
    this way, 0.06-0.1 ms of which is the draw (docs/results.md, "Learner speed").

    A slice sampler's draw (a recurrent learner) becomes a slice batch (`_slice_batch`),
    its first `burn_in` steps only in the observations."""
    batch_size = rb.batch_size if batch_size is None else batch_size
    index, info = rb.sampler.sample(rb.storage, batch_size)
    if isinstance(index, tuple):  # a slice sampler's, one tensor per storage dim (one here)
        (index,) = index
    # LazyTensorStorage keeps its rows in one preallocated TensorDict; the indices are < len
    data = rb.storage._storage
    nxt = data.get("next")
    device = data.device
    index = index.to(device) if device is not None else index
    weight = info.get("priority_weight")
    if isinstance(rb.sampler, SliceSampler):
        return _slice_batch(data, index, weight, rb.sampler.slice_len, burn_in)

    def rows(tensor: torch.Tensor) -> torch.Tensor:
        return tensor.index_select(0, index)  # a third of `tensor[index]`'s time

    friction = data.get(FRICTION_KEY, None)
    privileged, next_privileged = data.get(PRIVILEGED_KEY, None), nxt.get(PRIVILEGED_KEY, None)

    return LearnerBatch(
        observation=rows(data.get("observation")),
        action=rows(data.get("action")),
        next_observation=rows(nxt.get("observation")),
        reward=rows(nxt.get("reward")),
        terminated=rows(nxt.get("terminated")),
        weight=None if weight is None else torch.as_tensor(weight, device=device),
        index=index,
        friction=None if friction is None else rows(friction),
        privileged=None if privileged is None else rows(privileged),
        next_privileged=None if next_privileged is None else rows(next_privileged),
    )


def _slice_batch(
    data: TensorDictBase,
    index: torch.Tensor,
    weight: Any,
    slice_len: int,
    burn_in: int,
) -> LearnerBatch:
    """A slice sampler's draw (`index`: whole slices of `slice_len` consecutive rows, one
    after another) as a `LearnerBatch` of B = len(index) / slice_len slices: observation
    and next_observation [B, L, D] (the GRUs' inputs, burn-in included), and for the
    L - `burn_in` steps the losses use: action, reward, terminated [B, T, ...], the
    importance weights [B, T] and the storage indices [B, T] their priorities go to."""
    index = index.reshape(-1, slice_len)
    nxt = data.get("next")
    trained = index[:, burn_in:]

    def rows(tensor: torch.Tensor, at: torch.Tensor) -> torch.Tensor:
        return tensor.index_select(0, at.reshape(-1)).reshape(*at.shape, *tensor.shape[1:])

    friction = data.get(FRICTION_KEY, None)
    privileged, next_privileged = data.get(PRIVILEGED_KEY, None), nxt.get(PRIVILEGED_KEY, None)
    w = None
    if weight is not None:
        w = torch.as_tensor(weight, device=index.device).reshape(index.shape)[:, burn_in:]
    return LearnerBatch(
        observation=rows(data.get("observation"), index),
        action=rows(data.get("action"), trained),
        next_observation=rows(nxt.get("observation"), index),
        reward=rows(nxt.get("reward"), trained),
        terminated=rows(nxt.get("terminated"), trained),
        weight=w,
        index=trained,
        friction=None if friction is None else rows(friction, trained),
        privileged=None if privileged is None else rows(privileged, index),
        next_privileged=None if next_privileged is None else rows(next_privileged, index),
    )


def write_priorities(rb: ReplayBuffer, index: torch.Tensor, priority: torch.Tensor) -> None:
    """`rb.update_priority(index, priority)` for a prioritised buffer (TorchRL's sum/min tree
    update, the same as `update_tensordict_priority` on a batch carrying `index` and the
    [B] priorities); nothing for a uniform one."""
    if isinstance(rb.sampler, PrioritizedSampler):  # PrioritizedSliceSampler is one
        rb.update_priority(index.reshape(-1), priority.reshape(-1))


def replay_state(rb: ReplayBuffer) -> dict[str, Any]:
    """The buffer's contents and state for a checkpoint: the filled rows (`len`, `data`),
    the writer's FIFO cursor, the sampler's state (the prioritised sum/min trees) and the
    sampling generator's state.

    Built from TorchRL's public `ReplayBuffer.state_dict()`, except for the storage: its
    `_storage` entry is the whole allocated `LazyTensorStorage`, 1e6 rows at the default
    capacity whatever is filled (measured: a 1e6-capacity buffer holding 3000 transitions
    gives a 91 MB state dict, of which 81 MB storage, against 9.8 MB this way). So only the
    rows written so far are kept (`read_all_in_order`, in storage order) and the checkpoint
    grows with the data, a few hundred bytes per transition.
    """
    n = len(rb)
    state = rb.state_dict()
    rng = state["_rng"]
    return {
        "len": n,
        "data": rb.read_all_in_order(n).clone() if n else None,
        "writer": state["_writer"],
        "sampler": state["_sampler"],
        "rng": None if rng is None else rng[0],
    }


def load_replay_state(rb: ReplayBuffer, state: dict[str, Any]) -> None:
    """Refill a fresh `rb` (from `make_replay_buffer`) from `replay_state` output: the rows
    go back to the same storage indices, then the writer cursor, the sampler priorities and
    the sampling generator are restored."""
    if state.get("rng") is not None:
        generator = torch.Generator()
        generator.set_state(state["rng"])
        rb.set_rng(generator)
    if not state["len"]:
        return
    rb.extend(state["data"])
    rb.writer.load_state_dict(state["writer"])
    rb.sampler.load_state_dict(state["sampler"])


def random_transitions(
    n: int, obs_dim: int, act_dim: int, generator: torch.Generator, done_fraction: float = 0.01
) -> TensorDict:
    """`n` transitions with the `REPLAY_KEYS` layout: uniform values in [-1, 1], a fraction
    `done_fraction` of them terminal (for benchmarks and tests: a learner's speed does not
    depend on the values)."""

    def u(*shape: int) -> torch.Tensor:
        return torch.rand(*shape, generator=generator) * 2 - 1

    done = torch.rand(n, 1, generator=generator) < done_fraction
    return TensorDict(
        {
            "observation": u(n, obs_dim),
            "action": u(n, act_dim),
            "guided": torch.zeros(n, 1, dtype=torch.bool),
            "next": {
                "observation": u(n, obs_dim),
                "reward": u(n, 1),
                "done": done,
                "terminated": done.clone(),
                "truncated": torch.zeros(n, 1, dtype=torch.bool),
                "success": torch.zeros(n, 1, dtype=torch.bool),
            },
        },
        batch_size=[n],
    )
