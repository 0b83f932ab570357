"""The TD3 learner step (method §6): the optimisers, the delayed actor update, the soft target
update and the TD3+BC guide anchor, around the loss of `pegrl.agents.loss`.

    updater = TD3Updater(cfg, loss, guide)                # a guide adds the TD3+BC anchor
    figures = updater.update_from(replay)                 # sample, step, write priorities

or, on a TensorDict batch from `replay.sample()`:

    metrics = updater.update(batch)                       # writes batch["td_error"]
    replay.update_tensordict_priority(batch)

The collector does not act with the learner's actor: `pegrl.train` gives the collector its
own copy and copies the learner's weights into it after each batch (so the collector
thread never reads weights while they are written).
"""

from __future__ import annotations

import copy
from typing import Any

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import CudaGraphModule
from torchrl.objectives import SoftUpdate, TD3Loss

from pegrl.agents.symmetry import MirrorDraw
from pegrl.collection.replay import LearnerBatch, sample_learner_batch, write_priorities
from pegrl.config import RecipeConfig
from pegrl.core.seeding import derive_seed
from pegrl.envs.chain import stacked_dim
from pegrl.sim.phases import FRICTION_KEY, get_phase


def _soft_update_pairs(loss: TD3Loss) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
    """(target tensors, online tensors) that `SoftUpdate` averages: the trained ones (the
    buffers, e.g. the actor's output scale, are the same in both and stay out)."""
    targets, sources = [], []
    for name in ("actor_network_params", "qvalue_network_params"):
        online, target = getattr(loss, name), getattr(loss, f"target_{name}")
        for key, source in online.items(True, True):
            if source.requires_grad:
                targets.append(target.get(key))
                sources.append(source)
    return targets, sources


def guide_anchor_scale(cfg: RecipeConfig, epsilon: float) -> float:
    """The TD3+BC anchor's weight at guide probability `epsilon` under
    `train.loss.guide_bc_schedule`: constant 1, or epsilon / `train.guidance.epsilon`
    (the anchor loosens as the annealing test halves epsilon)."""
    if cfg.train.loss.guide_bc_schedule == "epsilon":
        return float(epsilon) / float(cfg.train.guidance.epsilon)
    return 1.0


def descent_anchor_weights(
    weights: torch.Tensor,
    pi: torch.Tensor,
    guide: torch.Tensor,
    axis: int,
    slower_weight: float,
) -> torch.Tensor:
    """Per-transition TD3+BC anchor weights [B, A] with a one-sided descent weight:
    `weights` on every axis, except on the descent axis where the actor descends slower than
    the guide (pi_vz > guide_vz; descending is negative), which weighs `slower_weight`.

    Why one-sided (docs/journal/, "Why the robust recipe collapsed"): the loose descent
    weight is there so that the critic may make the descent faster than the guide's; the
    other side lets Q slopes at the critic's noise level turn the descent into a stop or a
    withdrawal, which tanh then saturates at vz = +1, where no gradient reaches the actor."""
    slower = (pi[..., axis] > guide[..., axis]).detach()
    out = weights.expand_as(pi).clone()
    out[..., axis] = torch.where(slower, slower_weight, weights[axis])
    return out


class TD3Updater:
    """One TD3 learner step per `step` / `update` / `update_from` call (method §6):

    - critic step: Adam on both critics, loss `TD3Loss.value_loss` (its tensor path
      `PegrlTD3Loss.value_loss_tensors`; priority weighted when the batch carries the
      prioritised buffer's importance weights);
    - every `policy_delay`-th call: actor step (Adam, `PegrlTD3Loss.actor_loss_tensors`)
      followed by the soft target update of `SoftUpdate(loss, tau)` on actor and critic
      targets (eq. 16).

    The batch's new priorities are `td_error` (shape [B]: max over the two critics of
    |Q_j(s, a) - y|, the proportional priority of Schaul et al.): `step` returns them,
    `update` writes them into its TensorDict batch for
    `replay.update_tensordict_priority(batch)`, `update_from` writes them to the buffer.
    """

    def __init__(self, cfg: RecipeConfig, loss: TD3Loss, guide: Any | None = None) -> None:
        """`guide`: a module writing the guide's `action` from `observation`. Given, the actor
        loss gets the TD3+BC anchor (`_guide_bc_loss`); None, it is TD3's alone. The caller
        decides (`pegrl.train.make_updater` passes one when `train.loss.guide_bc`).

        `train.cuda_graph` (a learner on cuda): the critic step and the actor step are each
        captured in a CUDA graph (TensorDict's `CudaGraphModule`, with capturable Adam), and
        replayed on every later batch of the same shape; what stays in Python (the update
        counter, the delayed actor, the guide's numpy law, the target update) runs outside
        the graphs. `train.compile`: the two losses through `torch.compile`."""
        lc = cfg.train.loss
        self.guide = guide
        self.bc_alpha = float(lc.guide_bc_alpha)
        self.q_filter = lc.guide_bc_filter == "q"
        """The anchor acts only where Q1(s, guide) > Q1(s, pi) (`_guide_bc_loss`)."""
        spec = get_phase(cfg.phase, cfg)
        self.loss = loss
        # on the learner's device (`train.device`), where the loss's networks are
        self.bc_weights = torch.ones(spec.action_dim, device=loss.min_action.device)
        self.bc_weights[spec.descent_axis] = lc.guide_bc_descent_weight
        self.descent_axis = int(spec.descent_axis)
        self.bc_slower_weight = lc.guide_bc_slower_weight
        """vz's anchor weight where pi descends slower than the guide (None: both sides
        weigh `guide_bc_descent_weight`; `descent_anchor_weights`)."""
        self.anchor_scale = torch.ones((), device=loss.min_action.device)
        """The TD3+BC anchor's weight (`set_anchor_scale`); a tensor, so that a captured
        CUDA graph reads its current value."""
        self.mirror: MirrorDraw | None = None
        """`train.replay.mirror`: each sampled slice seen in a mirror drawn for it."""
        if cfg.train.replay.mirror:
            self.mirror = MirrorDraw(
                spec.observation_names,
                spec.action_names,
                stacked_dim(cfg, cfg.phase),
                derive_seed(cfg.seed, "mirror"),
            )
        self.burn_in = int(cfg.train.replay.burn_in) if cfg.train.network.recurrent else 0
        """Steps of each sampled slice that only warm the GRUs up (a recurrent learner)."""
        self.policy_delay = int(lc.policy_delay)
        self.actor_warmup_updates = int(lc.actor_warmup_updates)
        self.actor_params = list(loss.actor_network_params.values(True, True))
        self.critic_params = list(loss.qvalue_network_params.values(True, True))
        graphs = bool(cfg.train.cuda_graph)
        # fused: one kernel for all parameters instead of a loop of small ops per tensor;
        # capturable: its step counters live on the GPU, as a CUDA graph needs
        self.actor_optim = torch.optim.Adam(
            self.actor_params, lr=lc.actor_lr, fused=True, capturable=graphs
        )
        self.critic_optim = torch.optim.Adam(
            self.critic_params, lr=lc.critic_lr, fused=True, capturable=graphs
        )
        self.target_updater = SoftUpdate(loss, tau=lc.tau)
        """TorchRL's soft update; it made the targets copies of the networks. Its `step`
        walks the parameter TensorDicts on every call (0.3 ms an actor step against 0.1 ms
        for the arithmetic), so `_soft_update` does its step on the same tensors."""
        self._targets, self._sources = _soft_update_pairs(loss)
        self._soft_weight = 1.0 - self.target_updater.eps
        self.num_updates = 0
        """Critic steps done so far (the actor steps on every policy_delay-th)."""
        self._flags = torch.tensor([0.0, 1.0], device=loss.min_action.device).unbind(0)
        """actor_updated's two values, made once (a figure, not a new tensor per step)."""
        if cfg.train.compile:
            # the losses' forward and backward graphs; zero_grad, backward and the fused
            # Adam step break torch.compile's graphs, so they stay eager
            loss.compile_tensor_losses()
        self._critic_step: Any = self._critic_step_eager
        self._actor_step: Any = self._actor_step_eager
        if graphs:
            # tensor functions (no in_keys): their arguments and outputs are pytrees of tensors
            self._critic_step = CudaGraphModule(self._critic_step_eager)
            self._actor_step = CudaGraphModule(self._actor_step_eager)

    def _critic_step_eager(self, batch: LearnerBatch) -> dict[str, torch.Tensor]:
        """Adam on both critics (`PegrlTD3Loss.value_loss_tensors`); tensors only (CUDA-graph
        safe). Returns the step's figures and `td_error` [B] = |delta|, worst of the two
        critics (the loss gives delta^2)."""
        loss_q, meta = self.loss.value_loss_tensors(batch)
        self.critic_optim.zero_grad(set_to_none=True)
        loss_q.backward()
        self.critic_optim.step()
        return {
            "loss_qvalue": loss_q.detach(),
            "q_mean": meta["pred_value"].mean(),
            "target_mean": meta["target_value"].mean(),
            "td_error": meta["td_error"].detach().sqrt().max(0)[0],
        }

    def _actor_step_eager(
        self,
        observation: torch.Tensor,
        weight: torch.Tensor | None,
        guide_action: torch.Tensor,
        privileged: torch.Tensor | None = None,
    ) -> dict[str, torch.Tensor]:
        """Adam on the actor (`PegrlTD3Loss.actor_loss_tensors`, with the TD3+BC anchor on
        `guide_action` when a guide is given; unused otherwise). `privileged`: the
        asymmetric critics' extra input (the actor never reads it)."""
        loss_a, meta_a = self.loss.actor_loss_tensors(observation, weight, privileged)
        out = {}
        if self.guide is not None:
            q_pi = meta_a["state_action_value_actor"]
            keep = None
            if self.q_filter:
                q_guide = self.loss.q1_tensors(observation, guide_action, privileged)
                keep = (q_guide > q_pi).to(q_pi.dtype)
                out["anchor_kept"] = keep.mean()
            loss_a, out["loss_actor_bc"] = self._guide_bc_loss(
                loss_a, q_pi, meta_a["action"], guide_action, keep
            )
        self.actor_optim.zero_grad(set_to_none=True)
        loss_a.backward()
        self.actor_optim.step()
        out["loss_actor"] = loss_a.detach()
        return out

    def step(self, batch: LearnerBatch) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """One critic step, and on every `policy_delay`-th call the actor step and the soft
        target update, on a batch of tensors. Returns the batch's new priorities (`td_error`
        [B], |delta|) and the step's figures as 0-d tensors, read by nobody here (no
        device sync on the hot path): loss_qvalue, q_mean, target_mean, td_error_mean,
        actor_updated (0/1) and, on actor steps, loss_actor (and loss_actor_bc, and
        anchor_kept: the Q-filter's share of anchored samples)."""
        critic = self._critic_step(batch)
        td_error = critic.pop("td_error")
        self.num_updates += 1
        critic["td_error_mean"] = td_error.mean()
        critic["actor_updated"] = self._flags[0]
        if self.num_updates % self.policy_delay == 0:
            if self.num_updates > self.actor_warmup_updates:
                guide_action = batch.observation  # a placeholder of the same device
                if self.guide is not None:
                    # the guide is a numpy law: evaluated here, outside any CUDA graph,
                    # on the observations the batch's actions were taken in
                    acted = batch.acted_observation()
                    flat = acted.reshape(-1, acted.shape[-1])
                    obs = TensorDict(observation=flat, batch_size=flat.shape[:1])
                    if batch.friction is not None:  # a privileged guide's scene entry
                        obs[FRICTION_KEY] = batch.friction.reshape(-1, 1)
                    with torch.no_grad():
                        guide_action = self.guide(obs)["action"].reshape(batch.action.shape)
                critic.update(
                    self._actor_step(
                        batch.observation, batch.weight, guide_action, batch.privileged
                    )
                )
                critic["actor_updated"] = self._flags[1]
            self._soft_update()
        return td_error, critic

    @torch.no_grad()
    def _soft_update(self) -> None:
        """`SoftUpdate.step` (eq. 16): target <- target + (1 - eps) (online - target), eps =
        1 - tau, for every trained tensor (the actor's and the twin critics'), as one op."""
        torch._foreach_lerp_(self._targets, self._sources, self._soft_weight)

    def update(self, batch: TensorDictBase) -> dict[str, float]:
        """`step` on a TensorDict batch in TorchRL's layout (`ReplayBuffer.sample`): writes
        `td_error` into it (for `replay.update_tensordict_priority(batch)`) and returns the
        figures as floats."""
        td_error, out = self.step(LearnerBatch.from_tensordict(batch))
        batch.set(self.loss.tensor_keys.priority, td_error)
        return {k: float(v) for k, v in out.items()}

    def update_from(self, replay: Any) -> dict[str, torch.Tensor]:
        """The learner's step as the training loop runs it: `step` on a batch drawn from
        `replay` (`sample_learner_batch`), then the batch's new priorities written back
        (`write_priorities`: prioritised buffers; a uniform one has nothing to write).
        Returns `step`'s figures, 0-d tensors."""
        batch = sample_learner_batch(replay, burn_in=self.burn_in)
        if self.mirror is not None:
            batch = self.mirror.apply(batch)  # priorities go back to the same indices
        td_error, out = self.step(batch)
        write_priorities(replay, batch.index, td_error)
        return out

    def set_anchor_scale(self, scale: float) -> None:
        """Weigh the TD3+BC anchor by `scale` >= 0 from the next actor step on (the
        training loop sets `guide_anchor_scale(cfg, epsilon)` wherever it sets epsilon)."""
        if not scale >= 0:
            raise ValueError(f"the anchor scale must be >= 0, got {scale}")
        self.anchor_scale.fill_(float(scale))

    def _guide_bc_loss(
        self,
        loss_q: torch.Tensor,
        q: torch.Tensor,
        pi: torch.Tensor,
        guide: torch.Tensor,
        sample_weight: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """TD3+BC: lambda * (-Q) + c * mean_b [v_b sum_i w_i (pi_i(s_b) - guide_i(s_b))^2],
        with lambda = alpha / mean|Q(s, pi(s))|, w_vz = `guide_bc_descent_weight` (or
        `guide_bc_slower_weight` where pi descends slower than the guide,
        `descent_anchor_weights`), others 1, c the anchor scale (`set_anchor_scale`, 1
        unless scheduled) and v an optional per-sample weight [B] (None: 1 for every
        sample; with `train.loss.guide_bc_filter=q`, v = 1[Q1(s, guide) > Q1(s, pi)], the
        Q-filter of Nair et al. 2018, and the mean stays over all B samples, so a filtered
        sample's anchor is zero rather than renormalised). `loss_q` is TD3's actor loss
        -mean(w Q), `q` = Q1(s, pi(s)) [B], `pi` the actor's actions and `guide` the
        guide's [B, act_dim]. Returns the loss and the
        weighted anchor term c * mean(...)."""
        lam = self.bc_alpha / q.abs().mean().clamp_min(1e-6)
        weights = self.bc_weights
        if self.bc_slower_weight is not None:
            weights = descent_anchor_weights(
                weights, pi, guide, self.descent_axis, float(self.bc_slower_weight)
            )
        per_sample = (weights * (pi - guide) ** 2).sum(-1)
        if sample_weight is not None:
            per_sample = sample_weight * per_sample
        bc = self.anchor_scale * per_sample.mean()
        return lam * loss_q + bc, bc.detach()

    def state_dict(self) -> dict[str, Any]:
        """Networks and target networks (the loss's state), both optimisers, the counter."""
        return {
            "loss": self.loss.state_dict(),
            "actor_optim": self.actor_optim.state_dict(),
            "critic_optim": self.critic_optim.state_dict(),
            "num_updates": self.num_updates,
            **({"mirror": self.mirror.state_dict()} if self.mirror is not None else {}),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what `state_dict` saved (in place: the actor module stays shared).

        The optimiser states are deep-copied first: torch's `Optimizer.load_state_dict`
        keeps the given moment tensors, so loading another live updater's state would
        otherwise make both share (and double-step) them."""
        self.loss.load_state_dict(state["loss"])
        self.actor_optim.load_state_dict(copy.deepcopy(state["actor_optim"]))
        self.critic_optim.load_state_dict(copy.deepcopy(state["critic_optim"]))
        self.num_updates = int(state["num_updates"])
        if self.mirror is not None and "mirror" in state:
            self.mirror.load_state_dict(state["mirror"])
