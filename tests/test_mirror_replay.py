"""The mirrored replay (`train.replay.mirror`, pegrl.agents.symmetry): the sign rules are
those of polar and axial vectors (checked against T = r x F of mirrored vectors), the
insert task's reward and its teacher are unchanged by every mirror (so a mirrored
transition is another transition of the same task), and the learner's batch is flipped
slice by slice, reproducibly from the recipe's seed."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pegrl.agents.symmetry import MIRRORS, MirrorDraw, mirror_sign, mirror_signs
from pegrl.collection.replay import LearnerBatch
from pegrl.config import load_recipe
from pegrl.errors import PegrlError
from pegrl.sim.phases import get_phase
from pegrl.train.factories import make_agent, make_tagged_env, make_updater

RECIPE = "recipes/insert.yaml"


def _reflect(v: np.ndarray, flipped: tuple[str, ...]) -> np.ndarray:
    """The mirror image of polar vectors v [..., 3]: each flipped axis negated."""
    out = v.copy()
    for axis in flipped:
        out[..., "xyz".index(axis)] *= -1
    return out


def test_the_sign_rules_by_hand() -> None:
    assert [mirror_sign(n, ("y",)) for n in ("px", "py", "pz", "Fy", "Tx", "Ty", "vy", "wx")] == [
        1, -1, 1, -1, -1, 1, -1, -1,
    ]  # fmt: skip
    assert [mirror_sign(n, ("x",)) for n in ("Fx", "Tx", "Ty", "Tz", "wy")] == [-1, 1, -1, -1, -1]
    # the half turn about z: every lateral component flips, z stays, for both kinds
    assert [mirror_sign(n, ("x", "y")) for n in ("Fx", "Fy", "Fz", "Tx", "Ty", "Tz")] == [
        -1, -1, 1, -1, -1, 1,
    ]  # fmt: skip
    with pytest.raises(ValueError, match="no mirror rule for the component 'yaw'"):
        mirror_sign("yaw", ("x",))


@pytest.mark.parametrize("flipped", MIRRORS)
def test_torque_signs_are_those_of_r_cross_f_in_the_mirror(flipped) -> None:
    """A wrench seen in a mirror is the wrench of the mirrored lever and force: T' = r' x F'.
    The sign rule on (F, T) must give exactly that."""
    rng = np.random.default_rng(3)
    r, f = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    torque = np.cross(r, f)
    mirrored = np.cross(_reflect(r, flipped), _reflect(f, flipped))
    names = ("Fx", "Fy", "Fz", "Tx", "Ty", "Tz")
    signs = np.array([mirror_sign(n, flipped) for n in names])
    wrench = np.concatenate([f, torque], -1) * signs
    np.testing.assert_allclose(wrench, np.concatenate([_reflect(f, flipped), mirrored], -1))


def test_the_insert_reward_and_teacher_do_not_see_the_mirror() -> None:
    """On 2,000 random insert observations: the reward of a mirrored observation is the
    reward, and the rim law's action on it is the mirrored action (its x and y gains are
    the same), to the last bit."""
    cfg = load_recipe(RECIPE)
    phase = get_phase("insert")
    rng = np.random.default_rng(0)
    n = 2000
    obs = np.column_stack(
        [
            rng.uniform(-0.002, 0.03, n),
            rng.normal(0, 5, (n, 2)),
            rng.uniform(-5, 40, n),
            rng.normal(0, 0.3, (n, 2)),
        ]
    )
    obs_signs = mirror_signs(phase.observation_names).numpy()
    action_signs = mirror_signs(phase.action_names).numpy()
    action, reward = phase.guide_action(cfg, obs), phase.observation_reward(cfg, obs)
    assert np.abs(action[:, :2]).max() > 0.1  # the law does act laterally on these
    for g in range(len(MIRRORS)):
        np.testing.assert_array_equal(phase.observation_reward(cfg, obs * obs_signs[g]), reward)
        np.testing.assert_array_equal(
            phase.guide_action(cfg, obs * obs_signs[g]), action * action_signs[g]
        )


def _slice_batch(b: int = 400, length: int = 16, burn_in: int = 8) -> LearnerBatch:
    g = torch.Generator().manual_seed(1)
    return LearnerBatch(
        observation=torch.randn(b, length, 6, generator=g),
        action=torch.randn(b, length - burn_in, 5, generator=g),
        next_observation=torch.randn(b, length, 6, generator=g),
        reward=torch.randn(b, length - burn_in, 1, generator=g),
        terminated=torch.zeros(b, length - burn_in, 1, dtype=torch.bool),
        weight=torch.rand(b, generator=g),
        index=torch.arange(b),
    )


def test_a_batch_is_flipped_slice_by_slice() -> None:
    phase = get_phase("insert")
    draw = MirrorDraw(phase.observation_names, phase.action_names, 6, seed=5)
    batch = _slice_batch()
    out = draw.apply(batch)
    obs_ratio = out.observation / batch.observation
    # one sign row per slice, the same at every step of it, and the same for next_obs
    assert torch.equal(obs_ratio, obs_ratio[:, :1].expand_as(obs_ratio))
    assert torch.equal(out.next_observation / batch.next_observation, obs_ratio)
    rows = obs_ratio[:, 0]
    table = mirror_signs(phase.observation_names)
    drawn = (rows.unsqueeze(1) == table.unsqueeze(0)).all(-1).float().argmax(-1)
    assert torch.equal(rows, table[drawn])
    # the action's flip is the same mirror's: (vx, vy, vz, wx, wy)
    assert torch.equal(out.action / batch.action, mirror_signs(phase.action_names)[drawn]
                       .unsqueeze(1).expand_as(batch.action))  # fmt: skip
    # pz and Fz never flip; each of the four mirrors drawn about a quarter of 400 times
    assert bool((rows[:, [0, 3]] == 1).all())
    counts = torch.bincount(drawn, minlength=4)
    assert counts.sum() == 400 and bool((counts > 60).all()), counts
    for key in ("reward", "terminated", "weight", "index"):
        assert torch.equal(getattr(out, key), getattr(batch, key))
    # the same seed draws the same mirrors; the state resumes the stream
    again = MirrorDraw(phase.observation_names, phase.action_names, 6, seed=5)
    assert torch.equal(again.apply(batch).observation, out.observation)
    state = draw.state_dict()
    nxt = draw.apply(batch).observation
    again.load_state_dict(state)
    assert torch.equal(again.apply(batch).observation, nxt)


def test_privileged_inputs_are_refused() -> None:
    phase = get_phase("insert")
    draw = MirrorDraw(phase.observation_names, phase.action_names, 6, seed=0)
    batch = _slice_batch()._replace(privileged=torch.zeros(400, 16, 3))
    with pytest.raises(ValueError, match="cannot carry privileged"):
        draw.apply(batch)
    with pytest.raises(PegrlError, match="train.replay.mirror=true and train.network.critic_priv"):
        load_recipe(
            RECIPE,
            overrides=["train.replay.mirror=true", "train.network.critic_privileged=true"],
        )


def test_the_updater_mirrors_and_checkpoints_its_draws() -> None:
    """Built from the shipped recipe with the switch on: the updater holds a draw seeded
    from the recipe's seed, and its state_dict carries the draw's generator."""
    cfg = load_recipe(RECIPE, overrides=["train.replay.mirror=true"])
    env = make_tagged_env(cfg, "test")
    actor, critics = make_agent(cfg, env)
    updater = make_updater(cfg, actor, critics, env.action_spec)
    assert updater.mirror is not None and updater.mirror.obs_signs.shape == (4, 6)
    state = updater.state_dict()
    assert torch.equal(state["mirror"]["generator"], updater.mirror.generator.get_state())
    off = make_updater(load_recipe(RECIPE), actor, critics, env.action_spec)
    assert off.mirror is None and "mirror" not in off.state_dict()
