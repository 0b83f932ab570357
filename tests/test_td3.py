"""TD3 building blocks (method §6): networks, the eq. 13 target inside TorchRL's TD3Loss,
the updater's delayed actor / soft target update, priorities and checkpoints."""

from __future__ import annotations

import io
import math

import pytest
import torch
from tensordict import TensorDict
from torch import nn
from torchrl.data import Bounded
from torchrl.objectives import TD3Loss
from torchrl.objectives.value import TD0Estimator

from pegrl.agents.loss import NormalizedTD0Estimator, make_loss
from pegrl.agents.networks import make_actor, make_critic
from pegrl.agents.updater import TD3Updater, descent_anchor_weights, guide_anchor_scale
from pegrl.collection.replay import LearnerBatch
from pegrl.config import RecipeConfig, load_recipe

SMALL = ["train.network.actor_hidden=[16,16]", "train.network.critic_hidden=[16,16]"]
OBS, ACT = 6, 5
GAMMA = 0.99


pytestmark = [
    pytest.mark.filterwarnings("ignore:No target network updater"),
    pytest.mark.usefixtures("one_torch_thread"),
]


def _cfg(*extra: str) -> RecipeConfig:
    return load_recipe(
        None,
        [
            *SMALL,
            f"train.loss.gamma={GAMMA}",
            f"train.loss.normalized_gamma={GAMMA}",
            "train.loss.guide_bc=false",
            *extra,
        ],
    )


def _spec() -> Bounded:
    return Bounded(-1.0, 1.0, shape=(ACT,))


def _build(cfg: RecipeConfig) -> tuple[nn.Module, TD3Loss]:
    torch.manual_seed(0)
    actor = make_actor(cfg, OBS, _spec())
    loss = make_loss(cfg, actor, make_critic(cfg, OBS, ACT), _spec())
    return actor, loss


def _set_constant(params: TensorDict, values: list[float]) -> None:
    """Make critic j output the constant values[j]: zero weights, last bias = value."""
    params.apply(lambda x: x.data.zero_())
    last_bias = [k for k in params.keys(True, True) if k[-1] == "bias"][-1]
    params.get(last_bias).data.copy_(torch.tensor(values).view(2, 1))


def _batch(reward: list[float], terminated: list[bool], truncated: list[bool]) -> TensorDict:
    n = len(reward)
    term = torch.tensor(terminated).view(n, 1)
    trunc = torch.tensor(truncated).view(n, 1)
    g = torch.Generator().manual_seed(1)
    return TensorDict(
        {
            "observation": torch.randn(n, OBS, generator=g),
            "action": torch.rand(n, ACT, generator=g) * 2 - 1,
            "next": {
                "observation": torch.randn(n, OBS, generator=g),
                "reward": torch.tensor(reward).view(n, 1),
                "done": term | trunc,
                "terminated": term,
                "truncated": trunc,
            },
        },
        [n],
    )


# Three transitions: plain, terminated (abort / success), truncated at the step limit.
REWARD = [0.2, -1.0, -0.4]
TERMINATED = [False, True, False]
TRUNCATED = [False, False, True]
Q_TARGETS = [0.5, 0.3]  # target critics' constant outputs: min_j Q'_j = 0.3


def test_actor_and_critic_shapes_and_bounds() -> None:
    cfg = _cfg()
    actor = make_actor(cfg, OBS, _spec())
    critic = make_critic(cfg, OBS, ACT)
    assert actor.in_keys == ["observation"] and actor.out_keys == ["action"]
    assert critic.in_keys == ["observation", "action"]
    assert critic.out_keys == ["state_action_value"]
    td = TensorDict({"observation": 1e3 * torch.randn(64, OBS)}, [64])
    actor(td)
    assert td["action"].shape == (64, ACT)
    assert td["action"].abs().max() <= 1.0
    critic(td)
    assert td["state_action_value"].shape == (64, 1)
    widths = [m.out_features for m in actor.module.modules() if isinstance(m, nn.Linear)]
    assert widths == [16, 16, ACT]


def test_critic_tanh_only_with_normalised_return() -> None:
    big = TensorDict({"observation": torch.ones(4, OBS), "action": torch.ones(4, ACT)}, [4])
    squashed = make_critic(_cfg("train.network.critic_tanh=true"), OBS, ACT)
    plain = make_critic(
        _cfg("train.network.critic_tanh=true", "train.loss.normalized_return=false"), OBS, ACT
    )
    for critic in (squashed, plain):
        last = [m for m in critic.module.modules() if isinstance(m, nn.Linear)][-1]
        nn.init.constant_(last.bias, 50.0)
    assert squashed(big.clone())["state_action_value"].max() <= 1.0
    assert plain(big.clone())["state_action_value"].min() > 40.0  # ablation not clipped
    # The squashed critic still goes through TD3Loss's vmapped twin critics.
    cfg = _cfg("train.network.critic_tanh=true")
    loss = make_loss(cfg, make_actor(cfg, OBS, _spec()), make_critic(cfg, OBS, ACT), _spec())
    _, meta = loss.value_loss(_batch(REWARD, TERMINATED, TRUNCATED))
    assert meta["pred_value"].shape == (2, 3) and meta["pred_value"].abs().max() < 1.0


def test_normalised_estimator_is_the_one_the_loss_uses() -> None:
    _, loss = _build(_cfg())
    assert isinstance(loss.value_estimator, NormalizedTD0Estimator)
    assert loss.value_estimator.tensor_keys.value == "state_action_value"
    assert loss.value_estimator.tensor_keys.terminated == "terminated"
    assert float(loss.value_estimator.gamma) == pytest.approx(GAMMA)
    _, plain = _build(_cfg("train.loss.normalized_return=false"))
    assert type(plain.value_estimator) is TD0Estimator


@pytest.mark.parametrize("normalized", [True, False])
def test_loss_target_matches_eq13_by_hand(normalized: bool) -> None:
    cfg = _cfg(f"train.loss.normalized_return={str(normalized).lower()}")
    _, loss = _build(cfg)
    _set_constant(loss.target_qvalue_network_params, Q_TARGETS)
    batch = _batch(REWARD, TERMINATED, TRUNCATED)
    _, meta = loss.value_loss(batch)
    q_next = 0.3  # min(0.5, 0.3)
    if normalized:
        # eq. 13: y = (r + (1 - term) g Q') / (1 + (1 - term) g)
        expected = [
            (0.2 + 0.99 * 0.3) / 1.99,  # 0.249748...
            -1.0,  # terminated: y = r
            (-0.4 + 0.99 * 0.3) / 1.99,  # truncated, not terminated: bootstraps
        ]
    else:
        expected = [0.2 + 0.99 * q_next, -1.0, -0.4 + 0.99 * q_next]
    assert meta["target_value"].tolist() == pytest.approx(expected, abs=1e-6)
    assert meta["next_state_value"].tolist() == pytest.approx([q_next] * 3, abs=1e-6)
    # The full forward pass (what TorchRL's own loops call) gives the same target.
    out = loss(_batch(REWARD, TERMINATED, TRUNCATED))
    assert out["target_value"].tolist() == pytest.approx(expected, abs=1e-6)


def test_normalised_estimator_alone_on_hand_batch() -> None:
    est = NormalizedTD0Estimator(gamma=0.9, value_network=None)
    est.set_keys(value="state_action_value")
    td = TensorDict(
        {
            "next": {
                "reward": torch.tensor([[0.5], [0.5], [-0.2]]),
                "done": torch.tensor([[False], [True], [True]]),
                "terminated": torch.tensor([[False], [True], [False]]),
                "state_action_value": torch.tensor([[-0.6], [0.9], [0.8]]),
            }
        },
        [3],
    )
    y = est.value_estimate(td).view(-1).tolist()
    assert y == pytest.approx([(0.5 - 0.54) / 1.9, 0.5, (-0.2 + 0.72) / 1.9], abs=1e-7)


def _bc_only(*extra: str):
    """(cfg, loss, guide) whose actor loss is the TD3+BC anchor alone (alpha = 0), with an
    actor step on every update from the first."""
    from pegrl.envs.guide_policy import GuidePolicy

    cfg = _cfg(
        "train.loss.guide_bc=true",
        "train.loss.guide_bc_alpha=0.0",
        "train.loss.actor_warmup_updates=0",
        "train.loss.policy_delay=1",
        *extra,
    )
    _, loss = _build(cfg)
    return cfg, loss, GuidePolicy("insert", cfg)


def test_guide_bc_pulls_the_actor_onto_the_guide() -> None:
    """TD3+BC anchor: with alpha = 0 the actor loss is |pi(s) - guide(s)|^2 alone, so the
    actor fits the real insert guide's actions on the batch's observations."""

    cfg, loss, guide = _bc_only("train.loss.actor_lr=0.003")
    updater = TD3Updater(cfg, loss, guide)
    batch = _batch(REWARD, TERMINATED, TRUNCATED)
    torch.manual_seed(1)
    batch["observation"] = torch.randn(3, OBS) * 0.5
    first = updater.update(batch.clone())["loss_actor_bc"]
    for _ in range(800):
        last = updater.update(batch.clone())["loss_actor_bc"]
    want = guide(batch.select("observation").clone())["action"]
    got = loss.actor_network(batch.select("observation").clone())["action"]
    assert last < 0.01 * first
    torch.testing.assert_close(got, want, atol=0.05, rtol=0)  # actions span [-1, 1]
    # Without a guide there is no anchor: the actor loss is TD3's alone.
    assert "loss_actor_bc" not in TD3Updater(cfg, loss).update(batch.clone())


@pytest.mark.parametrize("guide_bc", [True, False])
def test_make_updater_owns_the_guide_bc_switch(guide_bc: bool) -> None:
    """`train.loss.guide_bc` is read once, by the factory: it gives the updater a guide (the
    TD3+BC anchor) or none."""
    from pegrl.envs.guide_policy import GuidePolicy
    from pegrl.train.factories import make_updater

    cfg = _cfg(f"train.loss.guide_bc={str(guide_bc).lower()}")
    torch.manual_seed(0)
    actor = make_actor(cfg, OBS, _spec())
    critics = nn.ModuleList([make_critic(cfg, OBS, ACT) for _ in range(2)])
    updater = make_updater(cfg, actor, critics, _spec())
    assert isinstance(updater.guide, GuidePolicy) if guide_bc else updater.guide is None


def test_guide_bc_descent_weight_scales_the_vz_axis() -> None:
    """The anchor is sum_i w_i (pi_i - guide_i)^2, batch mean, with w = 1 except on vz:
    recomputed by hand from the actor's and the guide's actions before the actor step."""

    cfg, loss, guide = _bc_only("train.loss.guide_bc_descent_weight=0.25")
    batch = _batch(REWARD, TERMINATED, TRUNCATED)
    obs = batch.select("observation").clone()
    with torch.no_grad():
        d2 = (loss.actor_network(obs.clone())["action"] - guide(obs.clone())["action"]) ** 2
    weights = [1.0, 1.0, 0.25, 1.0, 1.0]  # [vx, vy, vz, wx, wy]
    want = sum(w * d2[:, i].mean().item() for i, w in enumerate(weights))
    got = TD3Updater(cfg, loss, guide).update(batch.clone())["loss_actor_bc"]
    assert got == pytest.approx(want, rel=1e-5)


def test_guide_bc_anchor_by_hand_with_a_per_sample_weight() -> None:
    """The anchor on hand-made actions: c * mean_b v_b sum_i w_i (pi_i - guide_i)^2 with
    w_vz = 0.25, v = (1, 0, 2) (a per-sample weight, e.g. a filter) or v = 1 (None), and
    the total lambda * loss_q + anchor with lambda = alpha / mean|Q|."""
    cfg, loss, guide = _bc_only(
        "train.loss.guide_bc_descent_weight=0.25", "train.loss.guide_bc_alpha=2.5"
    )
    updater = TD3Updater(cfg, loss, guide)
    pi = torch.zeros(3, ACT)
    target = torch.tensor([[1.0, 0, 2, 0, 0], [0, 3, 0, 0, 0], [0, 0, 0, 1, 1]])
    d2 = [1.0 + 0.25 * 4, 9.0, 2.0]  # sum_i w_i (pi_i - guide_i)^2 per sample
    q = torch.tensor([0.5, -1.0, 1.5])  # mean |Q| = 1: lambda = 2.5
    loss_q = torch.tensor(-0.3)
    total, bc = updater._guide_bc_loss(loss_q, q, pi, target)
    assert float(bc) == pytest.approx(sum(d2) / 3)
    assert float(total) == pytest.approx(2.5 * -0.3 + sum(d2) / 3)
    _, weighted = updater._guide_bc_loss(loss_q, q, pi, target, torch.tensor([1.0, 0.0, 2.0]))
    assert float(weighted) == pytest.approx((d2[0] + 2 * d2[2]) / 3)


def _critic_q_equals_vx(loss: TD3Loss) -> None:
    """Both critics by hand: Q(s, a) = relu(a_vx) - relu(-a_vx) = a_vx, whatever s (first
    layer: hidden units 0 and 1 read +a_vx and -a_vx; second: identity on them; output:
    h0 - h1)."""
    params = loss.qvalue_network_params
    for key in params.keys(True, True):
        params.get(key).data.zero_()
    first, second, out = (params.get(("module", i, "weight")).data for i in ("0", "2", "4"))
    first[:, 0, OBS] = 1.0
    first[:, 1, OBS] = -1.0
    second[:, 0, 0] = second[:, 1, 1] = 1.0
    out[:, 0, 0], out[:, 0, 1] = 1.0, -1.0


def test_q_filter_anchors_exactly_where_the_critic_prefers_the_teacher() -> None:
    """`guide_bc_filter: q` (Nair et al. 2018): with a hand-built critic Q(s, a) = a_vx and
    an actor whose vx is 0.2 everywhere (zero weights, bias atanh(0.2)), the anchor acts on
    the samples whose teacher vx is above 0.2 and on no other: the anchor term is
    mean_b 1[g_vx > 0.2] sum_i (pi_i - g_i)^2, by hand, and anchor_kept the share kept.
    Without the filter the same step anchors every sample."""
    got = {}
    for kind in ("q", "none"):
        cfg, loss, guide = _bc_only(f"train.loss.guide_bc_filter={kind}")
        _critic_q_equals_vx(loss)
        params = loss.actor_network_params
        layers = [k for k in params.keys(True, True) if k[-1] in ("weight", "bias")]
        for k in layers:
            params.get(k).data.zero_()
        params.get(layers[-1]).data[0] = math.atanh(0.2)
        observation = torch.zeros(4, OBS)
        teacher = torch.tensor(
            [[0.5, 0, 0, 0, 0], [-0.1, 0.3, 0, 0, 0], [0.15, 0, 1, 0, 0], [0.9, 0, 0, 0, 0.4]]
        )
        with torch.no_grad():
            q_teacher = loss.q1_tensors(observation, teacher)
        assert q_teacher.tolist() == pytest.approx([0.5, -0.1, 0.15, 0.9], abs=1e-6)
        updater = TD3Updater(cfg, loss, guide)
        got[kind] = updater._actor_step_eager(observation, None, teacher)
    pi = torch.tensor([0.2, 0, 0, 0, 0])
    d2 = ((pi - teacher) ** 2).sum(-1).tolist()  # [0.09, 0.18, 1.0025, 0.65]
    # kept: rows 0 and 3 (teacher vx 0.5, 0.9 > 0.2); not rows 1 and 2 (-0.1, 0.15)
    assert float(got["q"]["loss_actor_bc"]) == pytest.approx((d2[0] + d2[3]) / 4, rel=1e-5)
    assert float(got["q"]["anchor_kept"]) == 0.5
    assert float(got["none"]["loss_actor_bc"]) == pytest.approx(sum(d2) / 4, rel=1e-5)
    assert "anchor_kept" not in got["none"]


def test_descent_anchor_weights_are_one_sided_on_vz() -> None:
    """vz (axis 2) weighs the slower weight only where pi_vz > guide_vz (slower descent,
    stop or withdrawal); equal or faster keeps the axis's own weight; other axes unchanged."""
    weights = torch.tensor([1.0, 1.0, 0.02, 1.0, 1.0])
    pi = torch.tensor([[0.0, 0.0, -0.9, 0.0, 0.0], [0.0, 0.0, 0.3, 0.0, 0.0],
                       [0.0, 0.0, -0.6, 0.0, 0.0]])  # fmt: skip
    guide = torch.full((3, 5), -0.6)
    got = descent_anchor_weights(weights, pi, guide, 2, 1.0)
    want = torch.tensor([[1.0, 1.0, 0.02, 1.0, 1.0], [1.0, 1.0, 1.0, 1.0, 1.0],
                         [1.0, 1.0, 0.02, 1.0, 1.0]])  # fmt: skip
    torch.testing.assert_close(got, want, atol=0, rtol=0)
    assert weights.tolist() == pytest.approx([1.0, 1.0, 0.02, 1.0, 1.0])  # not modified


def test_guide_bc_slower_weight_by_hand() -> None:
    """The one-sided anchor on hand-made actions (guide vz = -0.6 on every row): vz weighs
    0.25 where pi descends faster (row 0: pi_vz = -1) and 1.0 where slower (row 1: +0.4,
    a withdrawal) or equal (row 2: -0.6, no vz term)."""
    cfg, loss, guide = _bc_only(
        "train.loss.guide_bc_descent_weight=0.25", "train.loss.guide_bc_slower_weight=1.0"
    )
    updater = TD3Updater(cfg, loss, guide)
    target = torch.tensor([[0.0, 0, -0.6, 0, 0], [0, 0, -0.6, 0, 0], [0, 0, -0.6, 1, 0]])
    pi = torch.tensor([[0.0, 0, -1.0, 0, 0], [0, 0, 0.4, 0, 0], [0, 0, -0.6, 0, 0]])
    d2 = [0.25 * 0.4**2, 1.0 * 1.0**2, 1.0]  # sum_i w_i (pi_i - guide_i)^2 per sample
    _, bc = updater._guide_bc_loss(torch.tensor(0.0), torch.ones(3), pi, target)
    assert float(bc) == pytest.approx(sum(d2) / 3)


def test_guide_bc_slower_weight_anchors_the_slower_side() -> None:
    """`guide_bc_slower_weight`: the anchor is sum_i w_i (pi_i - guide_i)^2, batch mean,
    with w_vz = 0.25 on rows where the actor descends faster than the guide and 1.0 where
    slower, recomputed by hand from the actions before the actor step. The actor outputs
    vz = -0.6 everywhere (zero weights, bias atanh(-0.6)) and the guide's vz = b2 + kz5 Fz
    varies with the batch's random Fz, so both sides occur."""
    cfg, loss, guide = _bc_only(
        "train.loss.guide_bc_descent_weight=0.25", "train.loss.guide_bc_slower_weight=1.0"
    )
    params = loss.actor_network_params
    layers = [k for k in params.keys(True, True) if k[-1] in ("weight", "bias")]
    for k in layers:  # not the BoundedTanh's loc and scale
        params.get(k).data.zero_()
    params.get(layers[-1]).data[2] = math.atanh(-0.6)
    batch = _batch([0.0] * 64, [False] * 64, [False] * 64)
    obs = batch.select("observation").clone()
    with torch.no_grad():
        pi = loss.actor_network(obs.clone())["action"]
        g = guide(obs.clone())["action"]
    torch.testing.assert_close(pi[:, 2], torch.full((64,), -0.6))
    slower = pi[:, 2] > g[:, 2]
    assert 0 < int(slower.sum()) < 64
    d2 = (pi - g) ** 2
    w_vz = torch.where(slower, 1.0, 0.25)
    want = (d2[:, [0, 1, 3, 4]].sum(-1) + w_vz * d2[:, 2]).mean().item()
    got = TD3Updater(cfg, loss, guide).update(batch.clone())["loss_actor_bc"]
    assert got == pytest.approx(want, rel=1e-5)
    # the same batch with the loose weight both ways (the default None) is smaller
    both = (d2[:, [0, 1, 3, 4]].sum(-1) + 0.25 * d2[:, 2]).mean().item()
    assert both < want


def test_epsilon_schedule_halves_the_anchor_with_epsilon() -> None:
    """`guide_bc_schedule: epsilon`: once the annealer halves epsilon (3 passed tests), the
    anchor's weight is epsilon / epsilon0 = 1/2, and the anchor term of the actor loss on
    the same batch and the same weights is exactly half the constant schedule's, which is
    sum_i (pi_i - guide_i)^2 by hand. With alpha = 0 the actor loss is the anchor alone."""
    from pegrl.collection.annealing import EpsilonAnnealer

    batch = _batch(REWARD, TERMINATED, TRUNCATED)
    terms = {}
    for schedule in ("constant", "epsilon"):
        cfg, loss, guide = _bc_only(f"train.loss.guide_bc_schedule={schedule}")
        annealer = EpsilonAnnealer(cfg)
        for _ in range(cfg.train.guidance.passes_to_halve):
            annealer.record_test(cfg.train.guidance.test_episodes)
        assert annealer.epsilon == cfg.train.guidance.epsilon / 2
        updater = TD3Updater(cfg, loss, guide)
        updater.set_anchor_scale(guide_anchor_scale(cfg, annealer.epsilon))
        obs = batch.select("observation").clone()
        with torch.no_grad():
            d2 = (loss.actor_network(obs.clone())["action"] - guide(obs.clone())["action"]) ** 2
        out = updater.update(batch.clone())
        assert out["loss_actor"] == out["loss_actor_bc"]  # alpha = 0: the anchor alone
        terms[schedule] = (out["loss_actor_bc"], d2.sum(-1).mean().item())
    (constant, by_hand), (halved, by_hand_again) = terms["constant"], terms["epsilon"]
    assert by_hand == by_hand_again  # same weights (seed 0), same batch
    assert constant == pytest.approx(by_hand, rel=1e-6)
    assert halved == 0.5 * constant


def test_anchor_scale_by_schedule() -> None:
    """constant: 1 at any epsilon; epsilon: epsilon / train.guidance.epsilon."""
    constant = _cfg("train.guidance.epsilon=0.4")
    scheduled = _cfg("train.guidance.epsilon=0.4", "train.loss.guide_bc_schedule=epsilon")
    assert [guide_anchor_scale(constant, e) for e in (0.4, 0.1, 0.0)] == [1.0, 1.0, 1.0]
    assert [guide_anchor_scale(scheduled, e) for e in (0.4, 0.1, 0.0)] == [1.0, 0.25, 0.0]


def test_default_normalised_target_has_the_plain_horizon() -> None:
    """With the default g = 99 of eq. 13, y = (r + 99 Q') / 100 = 0.01 r + 0.99 Q' for a
    non-terminal step (effective discount 0.99) and y = r at a terminal one."""
    cfg = load_recipe(None, [])
    assert cfg.train.loss.normalized_gamma == 99.0
    est = NormalizedTD0Estimator(gamma=cfg.train.loss.normalized_gamma, value_network=None)
    est.set_keys(value="state_action_value")
    td = TensorDict(
        {
            "next": {
                "reward": torch.tensor([[-0.3], [-1.0], [0.9]]),
                "done": torch.tensor([[False], [True], [True]]),
                "terminated": torch.tensor([[False], [True], [False]]),  # last: truncated
                "state_action_value": torch.tensor([[0.5], [0.2], [-0.4]]),
            }
        },
        [3],
    )
    y = est.value_estimate(td).view(-1).tolist()
    assert y == pytest.approx([0.01 * -0.3 + 0.99 * 0.5, -1.0, 0.01 * 0.9 - 0.99 * 0.4], abs=1e-6)


def test_updater_writes_abs_td_error_by_hand() -> None:
    cfg = _cfg()
    _, loss = _build(cfg)
    updater = TD3Updater(cfg, loss)  # SoftUpdate's init copies online -> target: set after
    _set_constant(loss.target_qvalue_network_params, Q_TARGETS)
    _set_constant(loss.qvalue_network_params, [0.1, -0.2])
    batch = _batch(REWARD, TERMINATED, TRUNCATED)
    updater.update(batch)
    # td_error = max_j |Q_j - y| with Q = (0.1, -0.2), computed before the critic step.
    y = [(0.2 + 0.99 * 0.3) / 1.99, -1.0, (-0.4 + 0.99 * 0.3) / 1.99]
    expected = [max(abs(0.1 - t), abs(-0.2 - t)) for t in y]  # [0.4497, 1.1, 0.4507]
    assert batch["td_error"].shape == (3,)
    assert batch["td_error"].tolist() == pytest.approx(expected, abs=1e-6)


def test_updater_delayed_actor_and_soft_update() -> None:
    cfg = _cfg(
        "train.loss.policy_delay=2", "train.loss.tau=0.25", "train.loss.actor_warmup_updates=0"
    )
    actor, loss = _build(cfg)
    updater = TD3Updater(cfg, loss)
    obs = TensorDict({"observation": torch.randn(3, OBS)}, [3])
    a0 = actor(obs.clone())["action"]
    actor0 = loss.actor_network_params.clone()
    target_actor0 = loss.target_actor_network_params.clone()
    target_critic0 = loss.target_qvalue_network_params.clone()
    critic0 = loss.qvalue_network_params.clone()

    m1 = updater.update(_batch(REWARD, TERMINATED, TRUNCATED))
    assert m1["actor_updated"] == 0.0 and "loss_actor" not in m1
    assert (loss.actor_network_params == actor0).all()  # first call: no actor step
    assert (loss.target_actor_network_params == target_actor0).all()
    assert (loss.target_qvalue_network_params == target_critic0).all()
    assert not (loss.qvalue_network_params == critic0).all()  # the critic did step

    m2 = updater.update(_batch(REWARD, TERMINATED, TRUNCATED))
    assert m2["actor_updated"] == 1.0 and math.isfinite(m2["loss_actor"])
    assert updater.num_updates == 2
    assert not torch.allclose(actor(obs.clone())["action"], a0)  # shared with the loss
    # Soft update (eq. 16): target <- (1 - tau) target + tau online, tau = 0.25.
    for key, online in loss.actor_network_params.items(True, True):
        want = 0.75 * target_actor0.get(key) + 0.25 * online
        torch.testing.assert_close(loss.target_actor_network_params.get(key), want)
    for key, online in loss.qvalue_network_params.items(True, True):
        want = 0.75 * target_critic0.get(key) + 0.25 * online
        torch.testing.assert_close(loss.target_qvalue_network_params.get(key), want)


def test_actor_waits_for_the_warmup_updates() -> None:
    """No actor step during the first `actor_warmup_updates` critic updates, then one on
    every `policy_delay`-th; the critic targets keep their soft updates throughout."""
    cfg = _cfg("train.loss.policy_delay=2", "train.loss.actor_warmup_updates=4")
    _, loss = _build(cfg)
    updater = TD3Updater(cfg, loss)
    actor0 = loss.actor_network_params.clone()
    target_critic0 = loss.target_qvalue_network_params.clone()
    batch = _batch(REWARD, TERMINATED, TRUNCATED)
    flags = [updater.update(batch.clone())["actor_updated"] for _ in range(4)]
    assert flags == [0.0, 0.0, 0.0, 0.0]
    assert (loss.actor_network_params == actor0).all()
    assert not (loss.target_qvalue_network_params == target_critic0).all()
    flags = [updater.update(batch.clone())["actor_updated"] for _ in range(4)]
    assert flags == [0.0, 1.0, 0.0, 1.0]  # updates 6 and 8
    assert not (loss.actor_network_params == actor0).all()


def test_critic_converges_to_terminal_reward() -> None:
    cfg = _cfg("train.loss.critic_lr=0.01")
    _, loss = _build(cfg)
    updater = TD3Updater(cfg, loss)
    batch = _batch([0.5] * 8, [True] * 8, [False] * 8)
    for _ in range(200):
        metrics = updater.update(batch.clone())
    assert metrics["target_mean"] == pytest.approx(0.5, abs=1e-6)
    assert metrics["q_mean"] == pytest.approx(0.5, abs=0.02)


def test_updater_state_dict_round_trip() -> None:
    cfg = _cfg("train.loss.actor_warmup_updates=0")
    _, loss_a = _build(cfg)
    ua = TD3Updater(cfg, loss_a)
    for _ in range(3):
        ua.update(_batch(REWARD, TERMINATED, TRUNCATED))
    torch.manual_seed(7)
    actor_b = make_actor(cfg, OBS, _spec())
    ub = TD3Updater(cfg, make_loss(cfg, actor_b, make_critic(cfg, OBS, ACT), _spec()))
    buffer = io.BytesIO()  # through a checkpoint file, as pegrl.train does
    torch.save(ua.state_dict(), buffer)
    buffer.seek(0)
    ub.load_state_dict(torch.load(buffer, weights_only=True))
    assert ub.num_updates == 3
    for key, value in ua.loss.state_dict().items():
        torch.testing.assert_close(ub.loss.state_dict()[key], value)
    # Same optimiser moments and counter: the next update (same noise) is identical.
    torch.manual_seed(3)
    ma = ua.update(_batch(REWARD, TERMINATED, TRUNCATED))
    torch.manual_seed(3)
    mb = ub.update(_batch(REWARD, TERMINATED, TRUNCATED))
    assert ma == mb and ma["actor_updated"] == 1.0
    obs = TensorDict({"observation": torch.randn(4, OBS)}, [4])
    torch.testing.assert_close(actor_b(obs.clone())["action"], ua.loss.actor_network(obs)["action"])


@pytest.mark.parametrize("weighted", [False, True])
def test_actor_loss_equals_torchrls_with_one_critic_evaluated(weighted: bool) -> None:
    """PegrlTD3Loss.actor_loss is TorchRL's TD3Loss.actor_loss (-mean(w Q1(s, pi(s)))) and
    the same actor gradient, with Q2 left out, and hands back pi(s)."""
    cfg = _cfg()
    actor, ours = _build(cfg)
    torch.manual_seed(0)
    ref_actor = make_actor(cfg, OBS, _spec())
    ref_actor.load_state_dict(actor.state_dict())
    critics = [make_critic(cfg, OBS, ACT) for _ in range(2)]
    for c, params in zip(critics, ours.qvalue_network_params.unbind(0), strict=True):
        TensorDict.from_module(c).data.copy_(params.data)  # our loss's critic weights
    ref = TD3Loss(ref_actor, critics, action_spec=_spec())
    batch = _batch(REWARD, TERMINATED, TRUNCATED)
    if weighted:
        batch["priority_weight"] = torch.tensor([0.5, 1.0, 2.0])
    loss, meta = ours.actor_loss(batch.clone())
    ref_loss, ref_meta = ref.actor_loss(batch.clone())
    assert float(loss.detach()) == pytest.approx(float(ref_loss.detach()), rel=1e-6)
    torch.testing.assert_close(
        meta["state_action_value_actor"], ref_meta["state_action_value_actor"][0]
    )
    torch.testing.assert_close(meta["action"], actor(batch.select("observation"))["action"])
    loss.backward()
    ref_loss.backward()
    for a, b in zip(actor.parameters(), ref_actor.parameters(), strict=True):
        torch.testing.assert_close(a.grad, b.grad, rtol=1e-5, atol=1e-7)


@pytest.mark.parametrize(
    "extra",
    [
        [],  # eq. 13, linear critics
        ["train.loss.normalized_return=false"],  # TorchRL's TD(0) target
        ["train.network.critic_tanh=true"],  # the squashed critics (CatThen)
        ["train.loss.loss_function=l2"],
    ],
)
@pytest.mark.parametrize("weighted", [False, True])
def test_value_loss_tensors_equal_torchrls(extra: list[str], weighted: bool) -> None:
    """PegrlTD3Loss.value_loss_tensors is TorchRL's TD3Loss.value_loss to the bit: on one
    batch (plain, terminated and truncated rows), the same parameters and the smoothing
    noise drawn from one seed, the same loss, target (eq. 13 or TD(0)), twin-min next
    value, predictions, delta^2 and gradients of both critics. Another seed moves the
    next value (the noise is drawn and used); the target critics are set apart from the
    online ones and from each other, and each is the min on some rows."""
    cfg = _cfg(*extra)
    _, loss = _build(cfg)
    g = torch.Generator().manual_seed(4)
    loss.target_qvalue_network_params.apply(
        lambda x: x.data.add_(0.3 * torch.randn(x.shape, generator=g))
    )
    batch = _batch([0.2, -1.0, -0.4, 0.7, 0.1], [False, True, False, False, False],
                   [False, False, True, False, False])  # fmt: skip
    if weighted:
        batch["priority_weight"] = torch.tensor([0.5, 1.0, 2.0, 0.25, 1.5])
    critic = list(loss.qvalue_network_params.values(True, True))

    torch.manual_seed(11)
    ref_loss, ref = TD3Loss.value_loss(loss, batch.clone())
    ref_grads = torch.autograd.grad(ref_loss, critic)
    torch.manual_seed(11)
    ours_loss, ours = loss.value_loss_tensors(LearnerBatch.from_tensordict(batch))
    grads = torch.autograd.grad(ours_loss, critic)

    assert torch.equal(ours_loss, ref_loss)
    assert ours.keys() == ref.keys()
    for key in ref:  # td_error, next_state_value, pred_value, target_value
        assert torch.equal(ours[key], ref[key]), key
    assert all(torch.equal(a, b) for a, b in zip(grads, ref_grads, strict=True))
    next_q = ref["next_state_value"]
    assert ours["pred_value"].shape == (2, 5) and next_q.shape == (5,)
    assert ours["target_value"][1] == -1.0  # terminated: y = r
    # the twin min, by TorchRL's modules: each target critic on (s', a' + the same noise)
    torch.manual_seed(11)
    noise = (torch.randn(5, ACT) * loss.policy_noise).clamp(-loss.noise_clip, loss.noise_clip)
    nxt = batch["next"].select("observation").clone()
    with loss.target_actor_network_params.to_module(loss.actor_network):
        nxt["action"] = (loss.actor_network(nxt)["action"] + noise).clamp(-1.0, 1.0)
    q = []
    for params in loss.target_qvalue_network_params.unbind(0):
        with params.to_module(loss.qvalue_network):
            q.append(loss.qvalue_network(nxt.clone())["state_action_value"].squeeze(-1))
    torch.testing.assert_close(next_q, torch.minimum(*q), rtol=0, atol=1e-6)
    assert (q[0] < q[1]).any() and (q[1] < q[0]).any()  # either critic is the min somewhere
    torch.manual_seed(12)
    _, other = loss.value_loss_tensors(LearnerBatch.from_tensordict(batch))
    assert not torch.equal(other["next_state_value"], next_q)


def test_functional_calls_leave_the_networks_their_own_tensors() -> None:
    """The target and detached parameters go into the networks for a call only: after the
    losses, the actor module (shared with the collector's weight hand-off) holds its own
    parameters again, and its output is the online actor's."""
    cfg = _cfg()
    actor, loss = _build(cfg)
    loss.target_actor_network_params.apply(lambda x: x.data.add_(0.5))
    own = [id(t) for t in (*actor.parameters(), *actor.buffers())]
    obs = TensorDict({"observation": torch.randn(3, OBS)}, [3])
    before = actor(obs.clone())["action"]
    batch = LearnerBatch.from_tensordict(_batch(REWARD, TERMINATED, TRUNCATED))
    loss.value_loss_tensors(batch)
    loss.actor_loss_tensors(batch.observation)
    assert [id(t) for t in (*actor.parameters(), *actor.buffers())] == own
    assert torch.equal(actor(obs.clone())["action"], before)


@pytest.mark.slow
def test_compiled_update_follows_the_eager_one() -> None:
    """`train.compile`: the torch.compile'd critic and actor steps compute the eager
    update's numbers up to rounding (no smoothing noise here: Inductor draws its own):
    four updates (two actor steps with the anchor) from the same weights give the same
    figures and weights to 1e-5."""
    extra = ["train.loss.policy_noise=0", "train.loss.actor_warmup_updates=0"]
    runs = []
    torch._dynamo.utils.counters.clear()
    for compiled in (False, True):
        cfg, loss, guide = _bc_only(*extra, f"train.compile={str(compiled).lower()}")
        updater = TD3Updater(cfg, loss, guide)
        batch = LearnerBatch.from_tensordict(_batch(REWARD, TERMINATED, TRUNCATED))
        figures = [updater.step(batch)[1] for _ in range(4)]
        runs.append((figures, loss.state_dict()))
    (eager, eager_state), (compiled, compiled_state) = runs
    assert torch._dynamo.utils.counters["stats"]["unique_graphs"] >= 2  # both steps compiled
    assert [f.keys() for f in eager] == [f.keys() for f in compiled]
    assert eager[0]["loss_qvalue"] > 0 and eager[-1]["actor_updated"] == 1.0
    for a, b in zip(eager, compiled, strict=True):
        for key in a:
            torch.testing.assert_close(b[key], a[key], rtol=1e-5, atol=1e-6)
    for key, value in eager_state.items():
        torch.testing.assert_close(compiled_state[key], value, rtol=1e-5, atol=1e-6)


def test_plain_reference_update_is_td3() -> None:
    """The benchmark's plain PyTorch reference does TD3's work: with tau = 1 and a critic
    step on a terminal batch, the critics move towards the reward; the actor and the
    targets move only on every policy_delay-th update."""
    from pegrl.bench.learner import PlainTD3

    cfg = _cfg("train.loss.tau=1.0", "train.loss.policy_delay=2")
    plain = PlainTD3(cfg, OBS, ACT)
    g = torch.Generator().manual_seed(0)
    batch = {
        "obs": torch.randn(64, OBS, generator=g),
        "act": torch.rand(64, ACT, generator=g) * 2 - 1,
        "rew": torch.full((64, 1), 0.5),
        "next_obs": torch.randn(64, OBS, generator=g),
        "term": torch.ones(64, 1),
    }
    actor0 = [p.clone() for p in plain.actor.parameters()]
    plain.update(batch)  # critic only
    assert all(torch.equal(a, b) for a, b in zip(actor0, plain.actor.parameters(), strict=True))
    obs, act = batch["obs"], batch["act"]
    err0 = float((plain.critics[0](obs, act) - 0.5).abs().mean().detach())
    for _ in range(199):  # 200 updates in all: the last one steps the actor and targets
        plain.update(batch)
    assert float((plain.critics[0](obs, act) - 0.5).abs().mean().detach()) < 0.5 * err0
    # tau = 1: the targets equal the online networks after an actor step
    for a, b in zip(plain.critics.parameters(), plain.critics_target.parameters(), strict=True):
        torch.testing.assert_close(a, b)


def test_bench_learner_reports_every_setting() -> None:
    from pegrl.bench.learner import bench_learner

    out = bench_learner(_cfg(), batch_sizes=(32,), threads=(1,), updates=4)
    (s,) = out["settings"]
    assert (s["batch_size"], s["threads"]) == (32, 1)
    assert set(s["updates_per_s"]) == {"plain", "update", "train_step"}
    assert all(v > 0 for v in s["updates_per_s"].values())
    assert s["update_vs_plain"] == pytest.approx(
        s["updates_per_s"]["update"] / s["updates_per_s"]["plain"]
    )


def test_plain_recurrent_reference_learns_on_slices() -> None:
    """With a recurrent recipe the plain reference runs TD3 on slices: its actor reads
    [B, L, D] and acts on the last L - burn_in steps, each critic scores those steps; on
    a terminal batch with reward 0.5 the critics move towards 0.5 (no bootstrap)."""
    from test_memory import GRU  # slices of 6 steps, 2 of burn-in, 8 GRU units

    from pegrl.bench.learner import PlainTD3

    cfg = _cfg("train.loss.tau=1.0", *(f"{k}={v}" for k, v in GRU.items()))
    plain = PlainTD3(cfg, OBS, ACT)
    g = torch.Generator().manual_seed(0)
    b, length, trained = 16, 6, 4
    batch = {
        "obs": torch.randn(b, length, OBS, generator=g),
        "act": torch.rand(b, trained, ACT, generator=g) * 2 - 1,
        "rew": torch.full((b, trained, 1), 0.5),
        "next_obs": torch.randn(b, length, OBS, generator=g),
        "term": torch.ones(b, trained, 1),
    }
    assert plain.actor(batch["obs"]).shape == (b, trained, ACT)
    err0 = float((plain.critics[0](batch["obs"], batch["act"]) - 0.5).abs().mean().detach())
    for _ in range(200):
        plain.update(batch)
    q = plain.critics[0](batch["obs"], batch["act"])
    assert q.shape == (b, trained, 1)
    assert float((q - 0.5).abs().mean().detach()) < 0.5 * err0


def test_bench_learner_times_a_recurrent_recipe_on_its_own_batch() -> None:
    """A recurrent recipe is timed on slices, by default at its own batch (24 rows = 4
    slices of 6) and 256 in whole slices (252 = 42 x 6); the JSON names the memory."""
    from test_memory import GRU

    from pegrl.bench.learner import bench_learner

    cfg = _cfg(*(f"{k}={v}" for k, v in GRU.items()))
    out = bench_learner(cfg, threads=(1,), updates=4)
    assert out["memory"] == "gru"
    assert [s["batch_size"] for s in out["settings"]] == [24, 252]
    for s in out["settings"]:
        assert all(v > 0 for v in s["updates_per_s"].values())
