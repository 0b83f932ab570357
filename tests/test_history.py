"""Observation history (`env.history`, TorchRL's `CatFrames` at the end of the chain): the
stacked observation is N x channels wide, oldest frame first; at reset every slot holds
the reset observation; each step's stack is exactly the memoryless observations of the
last N steps (against the same env without history, same seed, same actions); the guide
acts on the current frame alone; the networks, pretraining and a short training run take
the stack; a learned policy keeps its history and is not exported with one."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.transforms import CatFrames
from torchrl.envs.utils import check_env_specs

from pegrl.agents.pretrain import network_observation
from pegrl.config import load_recipe
from pegrl.envs.chain import current_frame
from pegrl.envs.factory import make_env
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.envs.transforms import ObservationScale
from pegrl.errors import PegrlError
from pegrl.policies.sources import build_actor, load_policy

C = 6  # insert channels: pz, Fx, Fy, Fz, Tx, Ty
DOWN = torch.tensor([0.0, 0.0, -0.4, 0.0, 0.0])  # straight down onto the chamfer


def _observations(env, steps: int, action: torch.Tensor = DOWN) -> torch.Tensor:
    """The reset observation and the next `steps` observations under `action`
    (stopping at the end of the episode), stacked (steps + 1, width)."""
    td = env.reset()
    out = [td["observation"].clone()]
    for _ in range(steps):
        td = env.step(td.set("action", action.clone()))["next"]
        out.append(td["observation"].clone())
        if td["done"]:
            break
    return torch.stack(out)


def test_the_chain_ends_with_catframes_and_the_spec_is_n_frames_wide() -> None:
    env = make_env("insert", seed=0, **{"env.history": 3})
    kinds = [type(t) for t in env.transform]
    assert kinds == [ObservationScale, CatFrames]  # after the scale
    assert env.observation_spec["observation"].shape == torch.Size([3 * C])
    assert env.reset()["observation"].shape == torch.Size([3 * C])
    check_env_specs(env, seed=0)
    # history 1 is today's chain, unchanged
    assert [type(t) for t in make_env("insert", seed=0).transform] == [ObservationScale]


def test_the_stack_is_the_last_n_memoryless_observations() -> None:
    """Stack t = [m(t-2), m(t-1), m(t)] with m the memoryless observation of the same seed,
    and m(t-k) = m(0) before the episode's start (CatFrames' default "same" padding: the
    reset fills every slot with the first frame)."""
    n, steps = 3, 80
    stacked = _observations(make_env("insert", seed=21, **{"env.history": n}), steps)
    plain = _observations(make_env("insert", seed=21), steps)
    assert len(stacked) == len(plain) == steps + 1
    assert torch.equal(stacked[0], plain[0].repeat(n))  # reset: the first frame, N times
    for t in range(len(plain)):
        want = torch.cat([plain[max(t - k, 0)] for k in range(n - 1, -1, -1)])
        assert torch.equal(stacked[t], want), t
        assert torch.equal(current_frame(stacked[t], C), plain[t])  # the last block
    assert float(plain[:, 3].abs().max()) > 0.1  # Fz scaled: the episode reached contact


def test_a_new_episode_refills_the_stack_with_its_first_frame() -> None:
    env = make_env("insert", seed=3, **{"env.history": 4})
    _observations(env, 10)
    first = env.reset()["observation"]
    assert torch.equal(first, current_frame(first, C).repeat(4))


def test_the_guide_acts_on_the_current_frame_alone() -> None:
    """Guide episodes with history 1 and 3 on the same seed: identical actions step by
    step (the stack's older frames do not reach the guide law)."""
    actions = {}
    for n in (1, 3):
        env = make_env("insert", seed=5, **{"env.history": n})
        guide = GuidePolicy.from_env(env)
        td = env.rollout(150, guide, break_when_any_done=True)
        actions[n] = td["action"]
        assert td["observation"].shape[-1] == n * C
    assert actions[1].shape[0] > 20
    assert torch.equal(actions[1], actions[3])
    # ... and not an artefact of a constant action
    assert float((actions[1] - actions[1][0]).abs().max()) > 1e-3


def test_networks_and_pretraining_take_the_stack() -> None:
    """The actor is sized N x channels (by the env's spec in training, by the recipe when a
    policy is loaded); pretraining shows it the drawn state repeated N times (the still
    history of a reset), so its guide labels are the current frame's."""
    cfg = load_recipe(None, ["env.history=3", "train.network.actor_hidden=[8]"])
    actor = build_actor(cfg, "insert")
    first = next(m for m in actor.modules() if isinstance(m, torch.nn.Linear))
    assert first.in_features == 3 * C
    s = torch.tensor([[0.0285, 50.0, -25.0, 10.0, 2.0, -1.0]], dtype=torch.float64)
    one = network_observation(load_recipe(), "insert", s)
    assert torch.equal(network_observation(cfg, "insert", s), one.repeat(1, 3))
    guide = GuidePolicy("insert", cfg)
    stacked = guide(TensorDict({"observation": one.repeat(1, 3)}, [1]))["action"]
    single = GuidePolicy("insert")(TensorDict({"observation": one}, [1]))["action"]
    assert torch.equal(stacked, single)


@pytest.mark.parametrize("bad", ["0", "-1", "17"])
def test_history_out_of_range_is_one_line(bad: str) -> None:
    with pytest.raises(PegrlError, match=r"^env\.history must be an integer in \[1, 16\]"):
        load_recipe(None, [f"env.history={bad}"])


@pytest.mark.slow
def test_a_300_frame_run_with_history_3_trains_loads_and_refuses_export(
    tmp_path, tiny_recipe
) -> None:
    from pegrl.policies.formats import controller_policy
    from pegrl.runs.folder import CHECKPOINT_FILE, load_checkpoint
    from pegrl.train import Trainer, train

    overrides = [
        "name=hist",
        "env.history=3",
        "train.loss.guide_bc_schedule=epsilon",
        "train.collector.sync=true",
        "train.collector.total_frames=300",
        "train.pretrain.steps=20",
        "train.logger.backend=none",
        "train.eval.episodes=2",
        "train.device=cpu",
    ]
    result = train(tiny_recipe(overrides), tmp_path, progress=False)
    assert result.status == "complete"
    assert result.counters.frames == 300 and result.counters.updates > 0
    policy = load_policy(result.run_dir, phase="insert")
    assert policy.cfg.env.history == 3
    env = policy.build_env(seed=1)
    td = env.reset()
    assert policy.module(td)["action"].shape == torch.Size([5])
    with pytest.raises(PegrlError, match="env.history cannot be overridden"):
        policy.with_overrides(["env.history=1"])
    with pytest.raises(PegrlError, match="env.history=3 cannot be exported"):
        controller_policy(policy)
    # The anchor's weight follows the annealer's epsilon through a checkpoint: a resumed
    # session whose annealer halved epsilon anchors at 1/2 (guide_bc_schedule=epsilon).
    state = load_checkpoint(result.run_dir / CHECKPOINT_FILE)
    eps0 = policy.cfg.train.guidance.epsilon
    state["annealer"]["epsilon"] = eps0 / 2
    trainer = Trainer(policy.cfg, result.run_dir, progress=False)
    assert trainer.state.updater is None  # built by load_state_dict
    trainer.load_state_dict(state)
    assert float(trainer.state.updater.anchor_scale) == 0.5
    assert float(trainer.explore.epsilon) == eps0 / 2
    trainer.test_env.close()
