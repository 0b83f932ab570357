"""The equivariant actor (`train.network.equivariant`, pegrl.agents.symmetry.HalfTurn):
pi(s) = (f(s) + M_a f(M_s s)) / 2 commutes with the half turn about the hole's axis in
every path (the learner's slice unroll, the env's acting window, the memoryless MLP), its
lateral action is exactly 0 where the observation is the same after the half turn (the
start of an insert episode, in the physics), and the acting path is the learner's."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from pegrl.agents.symmetry import HalfTurn, mirror_signs
from pegrl.config import load_recipe
from pegrl.envs.chain import MEMORY_WINDOW_KEY
from pegrl.errors import PegrlError
from pegrl.policies.sources import build_actor
from pegrl.sim.phases import get_phase

RECIPE = "recipes/insert.yaml"
PHASE = get_phase("insert")
TURN_OBS = mirror_signs(PHASE.observation_names)[3]  # the half turn: x and y both mirrored
TURN_ACT = mirror_signs(PHASE.action_names)[3]


def _actor(equivariant: bool, overrides: tuple[str, ...] = ()):
    cfg = load_recipe(RECIPE, overrides=[f"train.network.equivariant={equivariant}", *overrides])
    torch.manual_seed(0)
    return build_actor(cfg, "insert"), cfg


def test_the_half_turn_signs() -> None:
    """pz, Fx, Fy, Fz, Tx, Ty -> +, -, -, +, -, -; vx, vy, vz, wx, wy -> -, -, +, -, -."""
    assert TURN_OBS.tolist() == [1, -1, -1, 1, -1, -1]
    assert TURN_ACT.tolist() == [-1, -1, 1, -1, -1]
    turn = HalfTurn(PHASE.observation_names, PHASE.action_names, 6)
    x = torch.arange(12.0).reshape(2, 6)
    assert torch.equal(turn.pair(x)[1], x * TURN_OBS)
    window = torch.ones(3, 7)
    assert turn.pair(window, flagged=True)[1, 0].tolist() == [1, -1, -1, 1, -1, -1, 1]


@pytest.mark.parametrize("equivariant", [True, False])
def test_the_learner_s_actor_commutes_with_the_half_turn(equivariant: bool) -> None:
    """On 64 random slices of 16 steps: pi(M_s o_1..o_t) = M_a pi(o_1..o_t) to float
    precision with the switch on; off, the same network breaks it (a test that can fail)."""
    actor, _ = _actor(equivariant)
    g = torch.Generator().manual_seed(4)
    obs = torch.randn(64, 16, 6, generator=g)
    with torch.no_grad():
        a, turned = actor.sequence(obs), actor.sequence(obs * TURN_OBS)
    gap = (turned - a * TURN_ACT).abs().max().item()
    if equivariant:
        assert gap < 1e-6
    else:
        assert gap > 1e-3


def _acting(actor, observations: torch.Tensor, window: int) -> torch.Tensor:
    """The env's acting path over observations [T, B, D], one step at a time, the window
    carried in the TensorDict (is_init on the first step): actions [T, B, A]."""
    t_steps, batch, dim = observations.shape
    state = torch.zeros(batch, window, dim + 1)
    out = []
    with torch.no_grad():
        for t in range(t_steps):
            td = TensorDict(
                {
                    "observation": observations[t],
                    MEMORY_WINDOW_KEY: state,
                    "is_init": torch.full((batch, 1), t == 0),
                },
                batch_size=[batch],
            )
            td = actor(td)
            out.append(td["action"])
            state = td["next", MEMORY_WINDOW_KEY]
    return torch.stack(out)


def test_acting_is_the_learner_s_actor_and_stays_equivariant() -> None:
    """The acting window over steps 0..t gives the learner's unroll of the same steps
    (the slice's outputs after its 8-step burn-in), and a turned episode acts turned."""
    actor, cfg = _actor(True)
    assert cfg.train.network.memory_window == 16 and cfg.train.replay.burn_in == 8
    g = torch.Generator().manual_seed(5)
    obs = torch.randn(16, 5, 6, generator=g)  # [T, B, D]
    acted = _acting(actor, obs, 16)
    with torch.no_grad():
        learned = actor.sequence(obs.transpose(0, 1))  # [B, 16 - 8, A]
    torch.testing.assert_close(acted[8:].transpose(0, 1), learned, rtol=0, atol=1e-5)
    turned = _acting(actor, obs * TURN_OBS, 16)
    torch.testing.assert_close(turned, acted * TURN_ACT, rtol=0, atol=1e-6)


def test_the_memoryless_actor_commutes_too() -> None:
    actor, _ = _actor(True, ("train.network.memory=none", "train.network.memory_window=0"))
    obs = torch.randn(32, 6, generator=torch.Generator().manual_seed(6))
    with torch.no_grad():
        a = actor(TensorDict(observation=obs, batch_size=[32]))["action"]
        b = actor(TensorDict(observation=obs * TURN_OBS, batch_size=[32]))["action"]
    torch.testing.assert_close(b, a * TURN_ACT, rtol=0, atol=1e-6)


@pytest.mark.parametrize("equivariant", [True, False])
def test_no_lateral_command_before_the_first_contact(equivariant: bool) -> None:
    """In the physics: an insert episode's first observation (the sensor tared, the peg
    in free space above the chamfer) is the same after the half turn, so the equivariant
    actor's first vx, vy, wx, wy are 0 (to float precision) whatever its weights; the plain
    actor with the same weights commands a lateral motion there."""
    actor, cfg = _actor(equivariant)
    from pegrl.envs.factory import make_env

    env = make_env("insert", recipe=cfg, seed=7)
    td = env.reset()
    first = td["observation"]
    assert torch.equal(first * TURN_OBS, first)  # no lateral component at the start
    with torch.no_grad():
        action = actor(td)["action"]
    lateral = action[[0, 1, 3, 4]].abs().max().item()
    assert action[2].item() != 0
    if equivariant:
        assert lateral < 1e-6
    else:
        assert lateral > 1e-3


def test_a_carried_gru_state_is_refused() -> None:
    with pytest.raises(PegrlError, match="train.network.equivariant=true with train.network"):
        load_recipe(RECIPE, overrides=["train.network.equivariant=true",
                                       "train.network.memory_window=0"])  # fmt: skip
