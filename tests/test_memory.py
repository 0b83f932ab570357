"""Recurrent memory (`train.network.memory: gru`, pegrl.agents.memory): the actor that acts
one step at a time (TorchRL's GRUModule, its hidden state carried by the env's primer and
reset by InitTracker) computes exactly what the learner's slice unroll computes over the
same observations; the replay buffer samples whole slices of one trajectory; the learner
trains the acting actor's own weights; pretraining sees still slices; bad settings are
one-line errors; a recurrent policy evaluates and exports."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.transforms import InitTracker, TensorDictPrimer
from torchrl.envs.utils import check_env_specs

from pegrl.agents.loss import make_loss
from pegrl.agents.memory import RecurrentActor, SequenceActor, push_window, unroll, window_memory
from pegrl.agents.networks import learner_actor, make_actor, make_critic
from pegrl.agents.pretrain import still_slice
from pegrl.agents.updater import TD3Updater
from pegrl.collection.guided import GuidedExplorationPolicy
from pegrl.collection.replay import (
    TRAJ_KEY,
    make_replay_buffer,
    replay_keys,
    sample_learner_batch,
    trajectory_segments,
)
from pegrl.config import load_recipe, with_overrides
from pegrl.envs.chain import MEMORY_STATE_KEY, MEMORY_WINDOW_KEY
from pegrl.envs.factory import make_env
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import rollout_episode

TRAINED_GRU = Path(__file__).resolve().parents[1] / "results/robust/insert-memory-bc1-s1/policy"
"""A policy folder of recipes/insert-memory.yaml (anchor 1.0, seed 1), trained with the
carried state."""
GRU = {
    "train.network.memory": "gru",
    "train.network.memory_hidden": 8,
    "train.network.actor_hidden": [16],
    "train.network.critic_hidden": [16],
    "train.replay.slice_len": 6,
    "train.replay.burn_in": 2,
    "train.replay.batch_size": 24,
}


def _cfg(**extra):
    return with_overrides(load_recipe("recipes/smoke.yaml"), {**GRU, **extra})


def _env(cfg, seed: int = 3):
    return make_env("insert", recipe=cfg, seed=seed)


def test_the_env_carries_a_zero_hidden_state_and_is_init_at_reset() -> None:
    cfg = _cfg()
    env = _env(cfg)
    assert [type(t) for t in env.transform][-2:] == [InitTracker, TensorDictPrimer]
    td = env.reset()
    assert td[MEMORY_STATE_KEY].shape == torch.Size([1, 8])
    assert torch.equal(td[MEMORY_STATE_KEY], torch.zeros(1, 8))
    assert bool(td["is_init"])
    check_env_specs(env, seed=0)
    # no memory, no extra entries
    assert MEMORY_STATE_KEY not in make_env("insert", seed=0).reset()


def test_acting_step_by_step_equals_the_learners_unroll_over_the_episode() -> None:
    """The episode's actions, taken one step at a time with the hidden state in the env's
    TensorDict, are mu(o_1..o_t) of the slice unroll from a zero state over the same
    observations: acting and learning are one function. A second episode starts from zero
    again (is_init), so its actions do not depend on the first episode."""
    torch.manual_seed(0)
    cfg = _cfg()
    env = _env(cfg)
    actor = make_actor(cfg, 6, env.action_spec)
    assert isinstance(actor, RecurrentActor)
    seq = actor.sequence
    for episode_seed in (5, 6):
        td = rollout_episode(env, actor, episode_seed, 40)
        obs, actions = td["observation"], td["action"]
        assert len(obs) == 40
        memory = unroll(seq.gru, obs.unsqueeze(0))[0]
        expected = seq.head(torch.cat([obs, memory], -1))
        torch.testing.assert_close(actions, expected, rtol=1e-5, atol=1e-6)
        # the state the env carries into step t is the GRU's output after step t - 1
        torch.testing.assert_close(td[MEMORY_STATE_KEY][1:, 0], memory[:-1], rtol=1e-5, atol=1e-6)
        assert torch.equal(td[MEMORY_STATE_KEY][0], torch.zeros(1, 8))
    # memory matters: the same observations fed one at a time without the carried state
    # give other actions
    stateless = seq.head(torch.cat([obs, unroll(seq.gru, obs.unsqueeze(1))[:, 0]], -1))
    assert not torch.allclose(stateless[5:], actions[5:], atol=1e-4)


def test_acting_on_a_window_equals_the_unroll_over_the_last_k_observations() -> None:
    """`memory_window: 4`: the env carries the last 4 observations (flagged 1, zeros at
    reset), and each action is mu of the learner's slice unroll from a zero state over the
    episode's last min(t, 4) observations only: a state never older than the slices the
    learner trains on. A second episode starts from an empty window (is_init)."""
    torch.manual_seed(0)
    cfg = _cfg(**{"train.network.memory_window": 4})
    env = _env(cfg)
    td = env.reset()
    assert torch.equal(td[MEMORY_WINDOW_KEY], torch.zeros(4, 7))  # 6 inputs + the flag
    assert MEMORY_STATE_KEY not in td
    actor = make_actor(cfg, 6, env.action_spec)
    seq = actor.sequence
    for episode_seed in (5, 6):
        td = rollout_episode(env, actor, episode_seed, 20)
        obs, actions = td["observation"], td["action"]
        expected = torch.stack([
            seq.head(torch.cat([obs[t], unroll(seq.gru, obs[max(0, t - 3) : t + 1][None])[0, -1]]))
            for t in range(20)
        ])  # fmt: skip
        torch.testing.assert_close(actions, expected, rtol=1e-5, atol=1e-6)
        # the window the env carries into step t: observations t-4 .. t-1, flagged
        window = td[MEMORY_WINDOW_KEY]
        assert torch.equal(window[0], torch.zeros(4, 7))
        assert torch.equal(window[2, :2], torch.zeros(2, 7))
        assert torch.equal(window[2, 2:, :6], obs[:2]) and torch.equal(
            window[2, 2:, 6], torch.ones(2)
        )
        assert torch.equal(window[10, :, :6], obs[6:10])
    # the window matters: the carried state over the whole episode acts otherwise
    carried = seq.head(torch.cat([obs, unroll(seq.gru, obs[None])[0]], -1))
    torch.testing.assert_close(carried[:4], actions[:4], rtol=1e-5, atol=1e-6)
    assert not torch.allclose(carried[8:], actions[8:], atol=1e-4)


def test_window_memory_with_windows_of_different_lengths_in_one_batch() -> None:
    """A batch of windows with 0, 2 and 5 observed rows (of 5): each row's memory is the
    GRU's output over its own observed rows from zero (zero for the empty one), by the
    one-call path and by the masked loop the exported controller traces."""
    torch.manual_seed(1)
    gru = torch.nn.GRU(3, 4, batch_first=True)
    x = torch.randn(3, 5, 3)
    observed = torch.tensor([[0.0] * 5, [0, 0, 0, 1, 1], [1.0] * 5])
    window = torch.cat([x * observed[..., None], observed[..., None]], -1)
    expected = torch.stack(
        [torch.zeros(4), unroll(gru, x[1:2, 3:])[0, -1], unroll(gru, x[2:3])[0, -1]]
    )
    with torch.no_grad():
        torch.testing.assert_close(window_memory(gru, window), expected)
        torch.testing.assert_close(window_memory(gru, window, traceable=True), expected)
        # the one-call path of a batch with equal lengths gives the same as the loop
        same = window[1:2].expand(2, 5, 4)
        torch.testing.assert_close(window_memory(gru, same), window_memory(gru, same, True))
    # push_window drops the oldest row and appends the observation, flagged
    pushed = push_window(window, torch.full((3, 3), 7.0))
    assert torch.equal(pushed[:, :4], window[:, 1:])
    assert torch.equal(pushed[:, 4], torch.tensor([[7.0, 7, 7, 1]] * 3))


def test_a_trained_recurrent_policy_may_be_evaluated_on_a_window() -> None:
    """memory_window is how the GRU acts, not a weight: a policy trained with the carried
    state takes `train.network.memory_window=16` as an override (the actor rebuilt on the
    same weights), while any other network override is refused."""
    from pegrl.policies.sources import load_policy

    policy = load_policy(str(TRAINED_GRU), "insert")
    assert policy.module.window == 0
    windowed = policy.with_overrides(["train.network.memory_window=16"])
    assert windowed.module.window == 16 and windowed.cfg.train.network.memory_window == 16
    assert windowed.module.sequence.gru is policy.module.sequence.gru
    assert MEMORY_WINDOW_KEY in windowed.build_env(seed=0).reset()
    with pytest.raises(PegrlError, match="train.network.memory_window may be"):
        policy.with_overrides(["train.network.memory_hidden=16"])


def test_the_sequence_actor_drops_the_burn_in_and_the_critic_scores_the_last_steps() -> None:
    cfg = _cfg()
    env = _env(cfg)
    actor = learner_actor(make_actor(cfg, 6, env.action_spec))
    critic = make_critic(cfg, 6, 5)
    obs = torch.randn(4, 6, 6)  # 4 slices of slice_len 6
    action = actor(TensorDict(observation=obs, batch_size=[4]))["action"]
    assert action.shape == torch.Size([4, 4, 5])  # slice_len - burn_in = 4 steps
    # the burn-in steps change the memory, so they change the actions after them
    other = obs.clone()
    other[:, 0] += 1.0
    moved = actor(TensorDict(observation=other, batch_size=[4]))["action"]
    assert not torch.allclose(moved, action)
    q = critic(TensorDict(observation=obs, action=action, batch_size=[4]))["state_action_value"]
    assert q.shape == torch.Size([4, 4, 1])


def test_without_burn_in_a_slice_from_the_episode_start_trains_every_acted_step() -> None:
    """An episode's first steps are acted from a window that starts empty (the GRU state
    of 1, 2, ... observations). A slice that starts at the episode's first step has that
    context at every position: with `burn_in: 0` the learner's actor gives, at each of its
    slice_len positions, the action the acting actor took there; with `burn_in: 2` its
    outputs are those of steps 2 to 5 only, and steps 0 and 1 are in no loss."""
    torch.manual_seed(0)
    for burn_in in (0, 2):
        cfg = _cfg(**{"train.network.memory_window": 6, "train.replay.burn_in": burn_in})
        env = _env(cfg)
        actor = make_actor(cfg, 6, env.action_spec)
        td = rollout_episode(env, actor, 5, 10)
        first = TensorDict(observation=td["observation"][:6][None], batch_size=[1])
        learned = learner_actor(actor)(first)["action"][0]
        assert learned.shape == torch.Size([6 - burn_in, 5])
        torch.testing.assert_close(learned, td["action"][burn_in:6], rtol=1e-5, atol=1e-6)


def _collect(cfg, frames: int, seed: int = 0):
    """`frames` steps of guided exploration (epsilon 0.5) with a recurrent actor, as the
    training loop stores them."""
    from torchrl.collectors import Collector

    env = _env(cfg, seed)
    actor = make_actor(cfg, 6, env.action_spec)
    policy = GuidedExplorationPolicy(
        actor, GuidePolicy("insert", cfg), 0.5, 0.1, torch.Generator().manual_seed(seed)
    )
    collector = Collector(
        env,
        policy,
        frames_per_batch=frames,
        total_frames=frames,
        reset_at_each_iter=False,
        auto_register_policy_transforms=False,
    )
    batch = next(iter(collector))
    collector.shutdown()
    return actor, batch


def test_guided_steps_advance_the_memory_too() -> None:
    """Where the guide acts the actor still reads the observation: the carried state is the
    GRU's over every step, guided or not."""
    cfg = _cfg()
    actor, batch = _collect(cfg, 60)
    assert bool(batch["guided"].any()) and bool((~batch["guided"]).any())
    first = (
        int(torch.nonzero(batch["next", "done"].squeeze(-1))[0]) + 1
        if bool(batch["next", "done"].any())
        else len(batch)
    )
    obs = batch["observation"][:first]
    memory = unroll(actor.sequence.gru, obs.unsqueeze(0))[0]
    torch.testing.assert_close(
        batch["next", MEMORY_STATE_KEY][:first, 0], memory, rtol=1e-5, atol=1e-6
    )


def test_slices_are_consecutive_steps_of_one_trajectory() -> None:
    """Every sampled slice: one trajectory id, next_observation(t) = observation(t + 1),
    no episode end before its last step; the batch holds batch_size / slice_len slices and
    the trained part is the slice after the burn-in."""
    cfg = _cfg(**{"train.replay.capacity": 1000})
    _, batch = _collect(cfg, 300)
    assert TRAJ_KEY in replay_keys(cfg)
    rb = make_replay_buffer(cfg)
    rb.extend(batch.select(*replay_keys(cfg), strict=False).reshape(-1))
    data = rb.storage._storage
    for _ in range(5):
        b = sample_learner_batch(rb, burn_in=2)
        assert b.observation.shape == torch.Size([4, 6, 6])
        assert b.action.shape == torch.Size([4, 4, 5])
        assert b.reward.shape == b.terminated.shape == torch.Size([4, 4, 1])
        assert b.weight.shape == b.index.shape == torch.Size([4, 4])
        torch.testing.assert_close(b.next_observation[:, :-1], b.observation[:, 1:])
        starts = b.index[:, 0] - 2
        for s, idx in zip(starts.tolist(), b.index, strict=True):
            rows = torch.arange(s, s + 6)
            assert torch.equal(rows[2:], idx)
            traj = data.get(TRAJ_KEY)[rows]
            assert bool((traj == traj[0]).all())
            assert not bool(data.get(("next", "done"))[rows[:-1]].any())
        torch.testing.assert_close(b.acted_observation(), b.observation[:, 2:])


def test_trajectory_segments_start_at_each_worker_and_after_each_episode_end() -> None:
    """By hand: two workers of 4 steps, worker 0's episode ends at its step 2, worker 1's
    at its step 0; from id 10: w0 [10, 10, 10, 11], w1 [12, 13, 13, 13]."""
    done = torch.tensor([[0, 0, 1, 0], [1, 0, 0, 0]], dtype=torch.bool).unsqueeze(-1)
    ids = trajectory_segments(done, 10)
    assert ids.tolist() == [[10, 10, 10, 11], [12, 13, 13, 13]]
    # one worker: a [T, 1] batch
    assert trajectory_segments(done[0], 0).tolist() == [0, 0, 0, 1]


def test_an_update_trains_the_acting_actors_own_weights() -> None:
    """The TD3 update changes the RecurrentActor the collector copies from (the loss holds
    its weights, not a copy), and the priorities of the trained steps are written."""
    torch.manual_seed(0)
    cfg = _cfg(**{"train.loss.actor_warmup_updates": 0, "train.loss.policy_delay": 1})
    actor, batch = _collect(cfg, 300)
    critics = [make_critic(cfg, 6, 5) for _ in range(2)]
    env = _env(cfg)
    loss = make_loss(cfg, actor, critics, env.action_spec)
    updater = TD3Updater(cfg, loss, GuidePolicy("insert", cfg))
    rb = make_replay_buffer(cfg)
    rb.extend(batch.select(*replay_keys(cfg), strict=False).reshape(-1))
    before = {k: v.detach().clone() for k, v in actor.state_dict().items()}
    out = updater.update_from(rb)
    assert float(out["actor_updated"]) == 1.0
    after = actor.state_dict()
    assert any(not torch.equal(before[k], after[k]) for k in before if "gru" in k)
    assert any(not torch.equal(before[k], after[k]) for k in before if "gru" not in k)
    sampler = rb.sampler
    written = sampler._sum_tree[torch.arange(len(rb))]
    assert len(set(written.tolist())) > 1  # no longer all at the insertion maximum


def test_pretraining_shows_still_slices(tiny_recipe) -> None:
    cfg = _cfg()
    obs = torch.randn(3, 6)
    s = still_slice(cfg, obs)
    assert s.shape == torch.Size([3, 6, 6])
    assert torch.equal(s[:, 4], obs)
    actions = torch.randn(3, 2)
    a = still_slice(cfg, actions, 2)  # a critic's actions: the trained steps only
    assert a.shape == torch.Size([3, 2, 2]) and torch.equal(a[:, 1], actions)
    plain = tiny_recipe()
    assert still_slice(plain, obs) is obs


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"train.network.memory": "lstm"}, "train.network.memory"),
        ({"train.replay.burn_in": 6}, "burn_in (6) must be below train.replay.slice_len (6)"),
        ({"train.replay.batch_size": 25}, "must be a multiple of train.replay.slice_len"),
        ({"env.history": 3}, "choose one memory"),
        ({"train.compile": True}, "runs eager"),
        (
            {"train.network.memory_window": 7},
            "memory_window (7) must be 0 (the carried state) or 1 to train.replay.slice_len (6)",
        ),
        ({"train.network.memory_window": -1}, "memory_window (-1) must be 0"),
        (
            {"train.network.memory": "none", "train.network.memory_window": 4},
            "memory_window=4 needs train.network.memory: gru",
        ),
    ],  # fmt: skip
)
def test_bad_memory_settings_are_one_line_errors(overrides, message) -> None:
    with pytest.raises(PegrlError, match=message.replace("(", r"\(").replace(")", r"\)")) as err:
        _cfg(**overrides)
    assert "\n" not in str(err.value)


def test_a_recurrent_actor_is_not_a_sequence_view_of_another() -> None:
    """state_dict holds each weight once (the sequence view is not a second submodule) and a
    deep copy shares nothing with the original but keeps its own view consistent."""
    import copy

    cfg = _cfg()
    actor = make_actor(cfg, 6, _env(cfg).action_spec)
    names = list(actor.state_dict())
    assert not any(n.startswith("sequence") for n in names)
    twin = copy.deepcopy(actor)
    assert twin.sequence.gru is twin.module[0].gru
    assert twin.sequence.gru is not actor.sequence.gru
    assert isinstance(twin.sequence, SequenceActor)


SHORT = [f"{k}={v}" for k, v in GRU.items() if k != "train.network.actor_hidden"
         and k != "train.network.critic_hidden"] + [
    "train.collector.sync=true", "train.logger.backend=none", "train.eval.episodes=1",
]  # fmt: skip


@pytest.mark.slow
def test_sync_mode_same_seed_gives_identical_recurrent_runs(tmp_path, tiny_recipe) -> None:
    from pegrl.runs.folder import read_metrics
    from pegrl.train import train

    logs = []
    for name in ("a", "b"):
        cfg = tiny_recipe([*SHORT, "train.collector.total_frames=360",
                                                 f"name={name}"])  # fmt: skip
        assert train(cfg, tmp_path, progress=False).status == "complete"
        rows = read_metrics(tmp_path / name / "metrics.csv")
        logs.append([(r["step"], r["key"], repr(r["value"])) for r in rows
                     if not r["key"].startswith("time/")])  # fmt: skip
    losses = [r for r in logs[0] if r[1] in ("train/loss_qvalue", "train/loss_actor")]
    assert len(losses) >= 4
    assert logs[0] == logs[1]


@pytest.mark.slow
def test_a_recurrent_run_resumes_with_its_slices(tmp_path, tiny_recipe) -> None:
    """A finished recurrent run extended with more frames: the replay buffer (its slice
    sampler's priorities included) comes back from the checkpoint, the run trains on and
    its policy evaluates with the memory."""
    from pegrl.policies.formats import export_policy
    from pegrl.policies.sources import load_policy
    from pegrl.runs.folder import CHECKPOINT_FILE, load_checkpoint
    from pegrl.train import resume, train

    cfg = tiny_recipe([*SHORT, "train.collector.total_frames=300",
                                             "name=r"])  # fmt: skip
    first = train(cfg, tmp_path, progress=False)
    assert first.status == "complete"
    state = load_checkpoint(tmp_path / "r" / CHECKPOINT_FILE)
    assert state["replay"]["len"] == 300
    assert TRAJ_KEY in state["replay"]["data"].keys(True)
    second = resume(tmp_path / "r", progress=False, overrides=["train.collector.total_frames=480"])
    assert second.status == "complete"
    assert second.counters.frames == 480
    assert second.counters.updates > first.counters.updates
    replay = load_checkpoint(tmp_path / "r" / CHECKPOINT_FILE)["replay"]
    assert replay["len"] == 480
    # the ids count up through both sessions (the resumed one starts above the stored
    # ones) and a segment never runs past an episode's end
    ids, done = replay["data"][TRAJ_KEY], replay["data"]["next", "done"].squeeze(-1)
    assert bool((ids[1:] >= ids[:-1]).all())
    assert bool((ids[1:][done[:-1]] > ids[:-1][done[:-1]]).all())
    assert ids[300] > ids[299]  # the second session's first step starts a new segment
    policy = load_policy(str(tmp_path / "r"), "insert")
    assert isinstance(policy.module, RecurrentActor)
    # its controller takes the hidden state in and out (tests/test_export_formats.py)
    assert export_policy(tmp_path / "r", tmp_path / "onnx", "onnx").is_file()


def test_a_privileged_teacher_anchors_the_slices_with_each_steps_friction() -> None:
    """With `insert.guide.low_friction_below` the buffer keeps the scene's friction beside
    each step, the slice batch carries it for the acted steps, the guide acts by it in the
    collector (its action equals the law at that friction where it acted) and the
    learner's anchor re-evaluates the guide with it (an update fails without it)."""
    from pegrl.sim.guide import insert_guide_action

    cfg = _cfg(
        **{
            "insert.guide.law": "rim",
            "insert.guide.low_friction_below": 0.15,
            "insert.guide.low_friction_rim.entry_descent": -0.05,
            "sim.randomize.friction": [0.02, 0.45],
            "train.replay.capacity": 1000,
            "train.loss.actor_warmup_updates": 0,
            "train.loss.policy_delay": 1,
        }
    )
    assert "friction" in replay_keys(cfg)
    actor, batch = _collect(cfg, 300)
    assert len(set(batch["friction"].flatten().tolist())) > 1  # several episodes, drawn
    guided = batch["guided"].squeeze(-1)
    guide = GuidePolicy("insert", cfg)
    obs = guide.physical_observation(batch["observation"][guided])
    expected = insert_guide_action(
        obs, cfg.insert.guide, cfg.sim.control, batch["friction"][guided].double().numpy()
    )
    torch.testing.assert_close(
        batch["action"][guided], torch.as_tensor(expected, dtype=torch.float32)
    )
    rb = make_replay_buffer(cfg)
    rb.extend(batch.select(*replay_keys(cfg), strict=False).reshape(-1))
    data = rb.storage._storage
    b = sample_learner_batch(rb, burn_in=2)
    assert b.friction.shape == torch.Size([4, 4, 1])
    torch.testing.assert_close(b.friction, data.get("friction")[b.index])
    critics = [make_critic(cfg, 6, 5) for _ in range(2)]
    loss = make_loss(cfg, actor, critics, _env(cfg).action_spec)
    out = TD3Updater(cfg, loss, guide).update_from(rb)
    assert float(out["actor_updated"]) == 1.0 and "loss_actor_bc" in out
    # the same update without the scene entry in the buffer is refused by the guide
    bare = make_replay_buffer(cfg)
    bare.extend(batch.select(*replay_keys(cfg), strict=False).exclude("friction").reshape(-1))
    with pytest.raises(PegrlError, match="needs the scene's 'friction' entry"):
        TD3Updater(cfg, make_loss(cfg, actor, critics, _env(cfg).action_spec), guide).update_from(
            bare
        )
