"""The asymmetric actor-critic (`train.network.critic_privileged`, pegrl.envs.privileged): the
privileged vector is the true scene state scaled by hand, the critics read it and the
actor, the exported controller and the guide never do."""

from __future__ import annotations

import contextlib
import math

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import step_mdp

from pegrl.agents.loss import make_loss
from pegrl.agents.networks import make_actor, make_critic
from pegrl.collection.replay import LearnerBatch, replay_keys
from pegrl.config import load_recipe
from pegrl.envs.factory import make_env
from pegrl.envs.privileged import PRIVILEGED_DIM, PRIVILEGED_KEY
from pegrl.policies.export import export_run
from pegrl.policies.sources import load_model_dir
from pegrl.train import train
from pegrl.train.factories import make_agent

ON = "train.network.critic_privileged=true"


def test_privileged_vector_is_the_true_state_scaled_by_hand():
    """At reset and after a step: position / 2 mm, roll and pitch / 4 deg, the true force /
    50 N, friction / 0.5 and the clearance / 0.1 mm (the drawn one when randomised, else
    the geometry's)."""
    for extra, clearance in (([], None), (["sim.randomize.clearance=null"], 2.5e-5)):
        cfg = load_recipe("recipes/insert.yaml", [ON, *extra])
        with contextlib.closing(make_env("insert", recipe=cfg, seed=3)) as env:
            td = env.reset()
            steps = [td.clone()]
            for _ in range(10):
                td = step_mdp(env.step(td.set("action", torch.full((5,), -0.5))))
            steps.append(td)
            for s in steps:
                got = s[PRIVILEGED_KEY]
                assert got.shape == (PRIVILEGED_DIM,) == (10,)
                c = s["randomized", "clearance"] if clearance is None else torch.tensor([2.5e-5])
                want = torch.cat([
                    s["position"] / 2e-3, s["orientation"][:2] / math.radians(4.0),
                    s["force"] / 50.0, s["friction"] / 0.5, c / 1e-4,
                ])  # fmt: skip
                torch.testing.assert_close(got, want, rtol=1e-6, atol=1e-7)
            assert steps[1]["position"][2] < steps[0]["position"][2]  # it moved: a real step
    off = load_recipe("recipes/insert.yaml")
    with contextlib.closing(make_env("insert", recipe=off, seed=3)) as env:
        assert PRIVILEGED_KEY not in env.reset()
    assert PRIVILEGED_KEY not in replay_keys(off)
    assert {PRIVILEGED_KEY, ("next", PRIVILEGED_KEY)} <= set(replay_keys(load_recipe(None, [ON])))


@pytest.mark.filterwarnings("ignore:No target network updater")
def test_critics_read_the_privileged_state_and_the_actor_does_not():
    """Sized from the env: the critics take obs + 10 inputs, the actor obs; and in the loss
    a hand-built critic Q = 3 * privileged[0] gives exactly that for both twins, on the
    current step and (the targets) on the next one."""
    cfg = load_recipe(None, [ON, "train.network.critic_hidden=[4]"])
    with contextlib.closing(make_env("insert", recipe=cfg, seed=0)) as env:
        actor, critics = make_agent(cfg, env)
    assert PRIVILEGED_KEY not in actor.in_keys
    assert [c.module[0].in_features for c in critics] == [6 + 10 + 5] * 2
    loss = make_loss(cfg, actor, list(critics), env.action_spec)
    for params in (loss.qvalue_network_params, loss.target_qvalue_network_params):
        for key in params.keys(True, True):
            params.get(key).data.zero_()
        params.get(("module", "0", "weight")).data[:, 0, 6] = 1.0  # relu(priv0)
        params.get(("module", "0", "weight")).data[:, 1, 6] = -1.0  # relu(-priv0)
        params.get(("module", "2", "weight")).data[:, 0, :2] = torch.tensor([3.0, -3.0])
    g = torch.Generator().manual_seed(0)
    batch = LearnerBatch(
        observation=torch.randn(4, 6, generator=g),
        action=torch.rand(4, 5, generator=g) * 2 - 1,
        next_observation=torch.randn(4, 6, generator=g),
        reward=torch.zeros(4, 1),
        terminated=torch.zeros(4, 1, dtype=torch.bool),
        privileged=torch.randn(4, 10, generator=g),
        next_privileged=torch.randn(4, 10, generator=g),
    )
    _, meta = loss.value_loss_tensors(batch)
    torch.testing.assert_close(meta["pred_value"], 3 * batch.privileged[:, 0].expand(2, 4))
    torch.testing.assert_close(meta["next_state_value"], 3 * batch.next_privileged[:, 0])
    _, actor_meta = loss.actor_loss_tensors(batch.observation, None, batch.privileged)
    torch.testing.assert_close(actor_meta["state_action_value_actor"], 3 * batch.privileged[:, 0])
    q1 = loss.q1_tensors(batch.observation, batch.action, batch.privileged)
    torch.testing.assert_close(q1, 3 * batch.privileged[:, 0])


@pytest.mark.slow
def test_a_privileged_run_exports_a_controller_that_reads_the_observation_alone(
    tmp_path, tiny_recipe
):
    """A tiny run with asymmetric critics trains, and its exported actor acts on an env
    observation with the privileged entry removed exactly as with it (it never reads it)."""
    cfg = tiny_recipe([ON, "train.collector.sync=true"])
    run = train(cfg, tmp_path / "runs", progress=False)
    loaded = load_model_dir(export_run(run.run_dir, tmp_path / "model"))
    assert loaded.cfg.train.network.critic_privileged
    with contextlib.closing(loaded.build_env(seed=5)) as env:
        td = env.reset()
    assert PRIVILEGED_KEY in td
    with torch.no_grad():
        full = loaded.module(td.clone())["action"]
        td.set(PRIVILEGED_KEY, torch.full((PRIVILEGED_DIM,), 1e3))
        poisoned = loaded.module(td.clone())["action"]
        stripped = loaded.module(td.exclude(PRIVILEGED_KEY))["action"]
    torch.testing.assert_close(full, poisoned, rtol=0, atol=0)
    torch.testing.assert_close(full, stripped, rtol=0, atol=0)


def test_make_critic_width_is_what_make_agent_passes():
    """`make_critic(cfg, obs + 10, act)` is the asymmetric critic: a plain one on the same
    width reads the same inputs (the width is the only difference)."""
    cfg = load_recipe(None, [ON])
    critic = make_critic(cfg, 6 + PRIVILEGED_DIM, 5)
    x = TensorDict(observation=torch.zeros(2, 16), action=torch.zeros(2, 5), batch_size=[2])
    assert critic(x)["state_action_value"].shape == (2, 1)
    assert make_actor(cfg, 6, make_env("insert", recipe=cfg, seed=0).action_spec).in_keys == [
        "observation"
    ]
