"""`pegrl bench learner`: updates per second of pegrl's TD3 learner against a plain PyTorch
TD3 update, in the same process, on the same machine, interleaved.

The reference ("plain") is the floor of eager PyTorch for this update: a hand-written TD3
step with twin critics, target networks, target policy smoothing (sigma 0.2, clip 0.5), an
MSE critic loss, the actor stepped every `policy_delay`-th update, and Polyak averaging
with `torch._foreach_lerp_`; no tensordicts, no replay buffer. pegrl's figures are

- `update`: `TD3Updater.step` on a batch already sampled (`PegrlTD3Loss`'s tensor path of
  TorchRL's `TD3Loss`, the normalised target of eq. 13, the TD3+BC anchor when the recipe
  has it);
- `train_step`: what the training loop does per update (`TD3Updater.update_from`): sample
  from TorchRL's prioritised buffer, update, write the priorities back.

Both sides use the recipe's networks (widths, twin critics, policy delay) and batch size.
With a recurrent recipe (`train.network.memory: gru`) both learn from trajectory slices
of `slice_len` steps, `burn_in` of them only warming the GRUs up: the plain reference then
has a GRU before each MLP (the actor's and each critic's own, as pegrl.agents.memory),
the same update on [slices, steps, ...] tensors; the batch is rows (slices x slice_len),
and the buffer's trajectory ids end at each random done (`trajectory_segments`, as in
training), so that no slice crosses an episode's end.
They run in blocks of `block` updates, alternating, so that a change in the machine's
load hits all of them alike; the ratio to plain is the figure to read (a benchmark: never
a timed test).
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass
from typing import Any

import torch
from torch import nn
from torchrl.data import Bounded

from pegrl.agents.networks import make_actor, make_critic
from pegrl.collection.replay import (
    TRAJ_KEY,
    make_replay_buffer,
    random_transitions,
    sample_learner_batch,
    trajectory_segments,
)
from pegrl.config import RecipeConfig, with_overrides
from pegrl.core.threads import torch_threads
from pegrl.sim.phases import get_phase
from pegrl.train.factories import make_updater

CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}
"""`wall`: elapsed seconds (what a quiet machine gives); `cpu`: this process's CPU seconds,
all threads (steadier when other processes load the machine: time spent descheduled counts
in no implementation's total)."""
_clock = time.perf_counter


def _mlp(sizes: list[int], out_tanh: bool = False) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        layers.append(nn.Linear(a, b))
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    if out_tanh:
        layers.append(nn.Tanh())
    return nn.Sequential(*layers)


class _PlainCritic(nn.Module):
    """Q(o, a): one MLP on cat(o, a)."""

    def __init__(self, mlp: nn.Module) -> None:
        super().__init__()
        self.mlp = mlp

    def forward(self, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
        return self.mlp(torch.cat([obs, act], -1))


class _PlainSequence(nn.Module):
    """A GRU over a slice's observations [B, L, D] from a zero state, then an MLP on
    cat(o_t, h_t[, a_t]) for the slice's last T steps: T = L - burn_in for the actor
    (no action), T = the action's length for a critic."""

    def __init__(self, obs_dim: int, hidden: int, mlp: nn.Module, burn_in: int) -> None:
        super().__init__()
        self.gru = nn.GRU(obs_dim, hidden, batch_first=True)
        self.mlp = mlp
        self.burn_in = burn_in

    def forward(self, obs: torch.Tensor, act: torch.Tensor | None = None) -> torch.Tensor:
        memory, _ = self.gru(obs)
        t = obs.shape[1] - self.burn_in if act is None else act.shape[1]
        x = [obs[:, -t:], memory[:, -t:]] + ([] if act is None else [act])
        return self.mlp(torch.cat(x, -1))


class PlainTD3:
    """A minimal eager PyTorch TD3 update (the reference of `bench_learner`); with a
    recurrent recipe on slices (`_PlainSequence` actor and critics)."""

    def __init__(self, cfg: RecipeConfig, obs_dim: int, act_dim: int) -> None:
        net, lc = cfg.train.network, cfg.train.loss
        memory = net.memory_hidden if net.recurrent else 0
        actor = _mlp([obs_dim + memory, *net.actor_hidden, act_dim], out_tanh=True)
        critics = [_mlp([obs_dim + memory + act_dim, *net.critic_hidden, 1]) for _ in range(2)]
        if net.recurrent:
            burn_in = cfg.train.replay.burn_in
            self.actor: nn.Module = _PlainSequence(obs_dim, memory, actor, burn_in)
            self.critics = nn.ModuleList(
                [_PlainSequence(obs_dim, memory, c, burn_in) for c in critics]
            )
        else:
            self.actor = actor
            self.critics = nn.ModuleList([_PlainCritic(c) for c in critics])
        self.actor_target = copy.deepcopy(self.actor)
        self.critics_target = copy.deepcopy(self.critics)
        self.actor_optim = torch.optim.Adam(self.actor.parameters(), lr=lc.actor_lr)
        self.critic_optim = torch.optim.Adam(self.critics.parameters(), lr=lc.critic_lr)
        self.gamma, self.tau = lc.gamma, lc.tau
        self.noise, self.clip = lc.policy_noise, lc.noise_clip
        self.delay = lc.policy_delay
        self.n = 0
        self._online = [*self.actor.parameters(), *self.critics.parameters()]
        self._target = [*self.actor_target.parameters(), *self.critics_target.parameters()]

    def update(self, b: dict[str, torch.Tensor]) -> None:
        obs, act, rew, nxt, term = b["obs"], b["act"], b["rew"], b["next_obs"], b["term"]
        with torch.no_grad():
            noise = (torch.randn_like(act) * self.noise).clamp(-self.clip, self.clip)
            a2 = (self.actor_target(nxt) + noise).clamp(-1.0, 1.0)
            q2 = torch.min(self.critics_target[0](nxt, a2), self.critics_target[1](nxt, a2))
            y = rew + (1.0 - term) * self.gamma * q2
        loss_q = sum(nn.functional.mse_loss(c(obs, act), y) for c in self.critics)
        self.critic_optim.zero_grad(set_to_none=True)
        loss_q.backward()
        self.critic_optim.step()
        self.n += 1
        if self.n % self.delay == 0:
            pi = self.actor(obs)
            loss_a = -self.critics[0](obs, pi).mean()
            self.actor_optim.zero_grad(set_to_none=True)
            loss_a.backward()
            self.actor_optim.step()
            with torch.no_grad():
                torch._foreach_lerp_(self._target, self._online, self.tau)


@dataclass
class LearnerFigures:
    """Updates per second of each implementation at one (batch, threads) setting."""

    batch_size: int
    threads: int
    updates_per_s: dict[str, float]

    def ratio(self, name: str) -> float:
        return self.updates_per_s[name] / self.updates_per_s["plain"]


def bench_learner_setting(
    cfg: RecipeConfig,
    batch_size: int,
    threads: int,
    updates: int = 200,
    block: int = 20,
    rows: int = 20_000,
    seed: int = 0,
    clock: str = "wall",
) -> LearnerFigures:
    """Updates/s of plain, pegrl `update` and pegrl `train_step` at one setting."""
    global _clock
    _clock = CLOCKS[clock]
    with torch_threads(threads):
        return _bench_setting(cfg, batch_size, threads, updates, block, rows, seed)


def _bench_setting(
    cfg: RecipeConfig, batch_size: int, threads: int, updates: int, block: int, rows: int,
    seed: int,
) -> LearnerFigures:  # fmt: skip
    torch.manual_seed(seed)
    cfg = with_overrides(cfg, {"train.replay.batch_size": batch_size})
    spec_phase = get_phase(cfg.phase, cfg)
    obs_dim, act_dim = spec_phase.obs_dim, spec_phase.action_dim
    spec = Bounded(low=-torch.ones(act_dim), high=torch.ones(act_dim), shape=(act_dim,))
    actor = make_actor(cfg, obs_dim, spec)
    critics = nn.ModuleList([make_critic(cfg, obs_dim, act_dim) for _ in range(2)])
    updater = make_updater(cfg, actor, critics, spec)
    updater.actor_warmup_updates = 0  # time the actor step from the first update
    rb = make_replay_buffer(cfg)
    gen = torch.Generator().manual_seed(seed)
    data = random_transitions(rows, obs_dim, act_dim, gen)
    recurrent = cfg.train.network.recurrent
    if recurrent:  # trajectory ids cut at every done, as the training loop writes them
        data.set(TRAJ_KEY, trajectory_segments(data.get(("next", "done")), 0))
    rb.extend(data)
    plain = PlainTD3(cfg, obs_dim, act_dim)

    def plain_batch() -> dict[str, torch.Tensor]:
        if recurrent:  # slices drawn as pegrl draws them (outside the timed section)
            b = sample_learner_batch(rb, burn_in=updater.burn_in)
            return {
                "obs": b.observation,
                "act": b.action,
                "rew": b.reward,
                "next_obs": b.next_observation,
                "term": b.terminated.float(),
            }
        idx = torch.randint(rows, (batch_size,), generator=gen)
        data = rb.storage[idx]
        return {
            "obs": data["observation"],
            "act": data["action"],
            "rew": data["next", "reward"],
            "next_obs": data["next", "observation"],
            "term": data["next", "terminated"].float(),
        }

    def run_plain(n: int) -> float:
        batches = [plain_batch() for _ in range(n)]
        t0 = _clock()
        for b in batches:
            plain.update(b)
        return _clock() - t0

    def run_update(n: int) -> float:
        batches = [sample_learner_batch(rb, burn_in=updater.burn_in) for _ in range(n)]
        t0 = _clock()
        for b in batches:
            updater.step(b)
        return _clock() - t0

    def run_train_step(n: int) -> float:
        t0 = _clock()
        for _ in range(n):
            updater.update_from(rb)
        return _clock() - t0

    impls = {"plain": run_plain, "update": run_update, "train_step": run_train_step}
    for fn in impls.values():  # warm-up: allocator, first Adam steps
        fn(4)
    seconds = dict.fromkeys(impls, 0.0)
    done = 0
    while done < updates:
        n = min(block, updates - done)
        for name, fn in impls.items():
            seconds[name] += fn(n)
        done += n
    return LearnerFigures(batch_size, threads, {k: updates / v for k, v in seconds.items()})


def bench_learner(
    cfg: RecipeConfig,
    batch_sizes: tuple[int, ...] | None = None,
    threads: tuple[int, ...] = (2, 1),
    updates: int = 200,
    clock: str = "wall",
) -> dict[str, Any]:
    """Every (threads, batch) setting; a JSON-ready dict. `batch_sizes` (rows) default to
    1024 and 256; for a recurrent recipe its own batch and 256 in whole slices (256 rounded
    down to a multiple of `slice_len`)."""
    if batch_sizes is None:
        batch_sizes = (1024, 256)
        if cfg.train.network.recurrent:
            slice_len = cfg.train.replay.slice_len
            batch_sizes = (cfg.train.replay.batch_size, 256 - 256 % slice_len)
    settings = []
    for t in threads:
        for b in batch_sizes:
            fig = bench_learner_setting(cfg, b, t, updates, clock=clock)
            settings.append(
                {
                    "batch_size": b,
                    "threads": t,
                    "updates_per_s": fig.updates_per_s,
                    "update_vs_plain": fig.ratio("update"),
                    "train_step_vs_plain": fig.ratio("train_step"),
                }
            )
    return {
        "updates": updates,
        "recipe": cfg.name,
        "clock": clock,
        "memory": cfg.train.network.memory,
        "settings": settings,
    }
