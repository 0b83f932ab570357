"""A generalist told its part (`insert.observe_part`): seven part channels appended after
the sensor ones, the part's own (each family member's, a held-out part's under --part),
constant over an episode, untouched by noise, tare and every mirror, never read by the
guide; pretraining draws real parts; the key is off by default and a told policy is told
the part it is evaluated on."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from pegrl.agents.pretrain import sample_states, state_ranges
from pegrl.agents.symmetry import MIRRORS, HalfTurn, observation_mirror_signs
from pegrl.config import load_recipe
from pegrl.config.parts import PART_CHANNELS, TRAINING_PARTS, get_part, part_channel_values
from pegrl.envs.chain import build_transforms
from pegrl.envs.factory import make_env
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.envs.transforms import SensorNoise, SensorTare
from pegrl.errors import PegrlError, PegrlWarning
from pegrl.sim.phases import INSERT, INSERT_YAW, get_phase

TOLD = "recipes/experiments/generalist-turn-tz-told.yaml"
ON = ["insert.observe_part=true"]
# shape_round, shape_square, shape_rectangle, shape_hexagon, size, short_side, clearance
RECTANGLE_24X12 = [0, 0, 1, 0, 0.024 / 0.04, 0.012 / 0.04, 25e-6 / 50e-6]  # 0.6, 0.3, 0.5
ROUND_25 = [1, 0, 0, 0, 0.025 / 0.04, 0.025 / 0.04, 25e-6 / 50e-6]  # 0.625, 0.625, 0.5
HEXAGON_18 = [0, 0, 0, 1, 0.018 / 0.04, 0.018 / 0.04, 20e-6 / 50e-6]  # held out: 0.45, 0.4


def _part(name: str, *extra: str):
    return load_recipe(None, [*get_part(name).overrides(), *extra])


def test_the_part_channels_are_computed_from_the_geometry() -> None:
    assert PART_CHANNELS == (
        "shape_round", "shape_square", "shape_rectangle", "shape_hexagon",
        "size", "short_side", "clearance",
    )  # fmt: skip
    # no name starts with a mirror rule's vector prefix (pegrl.agents.symmetry)
    assert not any(name[0] in "pFvTw" for name in PART_CHANNELS)
    rect = part_channel_values(_part("rectangle-24x12").sim.geometry)
    assert rect == pytest.approx(RECTANGLE_24X12) and rect[4:6] == pytest.approx((0.6, 0.3))
    assert part_channel_values(load_recipe(None).sim.geometry) == pytest.approx(ROUND_25)
    assert part_channel_values(_part("hexagon-18").sim.geometry) == pytest.approx(HEXAGON_18)


def test_the_key_is_off_by_default_and_every_phase_is_as_before() -> None:
    for recipe in (None, "recipes/insert.yaml", "recipes/paper/insert.yaml"):
        cfg = load_recipe(recipe)
        assert cfg.insert.observe_part is False and get_phase("insert", cfg) is INSERT
    yaw = load_recipe("recipes/experiments/generalist-turn-tz.yaml")
    assert get_phase("insert", yaw) is INSERT_YAW and INSERT_YAW.obs_dim == 7
    told = get_phase("insert", load_recipe(TOLD))
    assert told.observation_names == (*INSERT_YAW.observation_names, *PART_CHANNELS)
    assert told.action_names == INSERT_YAW.action_names and told.obs_dim == 14
    # without yaw control the part channels follow Ty; the default scale gains 1.0 each
    cfg = load_recipe(None, ON)
    assert get_phase("insert", cfg).observation_names[6:] == PART_CHANNELS
    assert cfg.insert.observation_scale == [*load_recipe(None).insert.observation_scale, *[1.0] * 7]


def test_a_scale_of_the_wrong_width_is_a_one_line_error() -> None:
    with pytest.raises(PegrlError) as err:
        load_recipe("recipes/experiments/generalist-turn-tz.yaml", ON)
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith("insert.observation_scale needs 14 values, got 7 (insert.observe_part")
    assert "shape_round, shape_square" in text and "1.0 each" in text
    with pytest.raises(PegrlError, match=r"needs 13 values, got 6 \(insert.observe_part"):
        load_recipe(None, [*ON, "insert.observation_scale=[1, 1, 1, 1, 1, 1]"])
    # the message without the key is as it was
    with pytest.raises(PegrlError, match=r"^insert.observation_scale needs 6 values, got 7$"):
        load_recipe(None, ["insert.observation_scale=[1, 1, 1, 1, 1, 1, 1]"])


def _episode(env, steps: int = 4) -> torch.Tensor:
    """The observations of a reset and `steps` guided steps of `env`."""
    guide = GuidePolicy.from_env(env)
    td = env.reset()
    out = [td["observation"].clone()]
    for _ in range(steps):
        td = env.step(guide(td))["next"]
        out.append(td["observation"].clone())
    return torch.stack(out)


def test_the_part_channels_are_constant_and_untouched_by_noise_and_tare() -> None:
    """rectangle-24x12 under sensor noise on every sensor group, a force and torque bias and
    the tare: its part channels are exactly its values at every step (float32), while the
    sensor channels move; the noise and the tare name the sensor channels only."""
    noisy = {
        "insert.observe_part": True,
        "insert.yaw_control": True,
        "env.position_noise.gaussian_std": 1e-4,
        "env.force_noise.gaussian_std": 0.5,
        "env.force_noise.bias": 2.0,
        "env.torque_noise.uniform_half_width": 0.05,
        "env.tare": True,
    }
    env = make_env("insert", None, part="rectangle-24x12", seed=3, **noisy)
    chain = list(env.transform.transforms)
    noise = next(t for t in chain if isinstance(t, SensorNoise))
    tare = next(t for t in chain if isinstance(t, SensorTare))
    assert noise.channels == INSERT_YAW.observation_names and "shape_round" not in tare.channels
    obs = _episode(env)
    env.close()
    expected = torch.tensor(RECTANGLE_24X12, dtype=torch.float32)  # scale 1.0 each
    assert obs.shape == (5, 14)
    assert torch.equal(obs[:, 7:], expected.expand(5, 7))
    assert obs[:, 1:7].std(0).min() > 0  # the sensor channels are noisy


def test_each_family_member_tells_its_own_part_and_a_held_out_part_is_told() -> None:
    env = make_env("insert", TOLD, seed=3)
    seen = {}
    for _ in range(8):
        obs = _episode(env, steps=2)
        name = env.base_env.composer_env.part_name
        seen[name] = obs[:, 7:]
        expected = part_channel_values(_part(name).sim.geometry)
        assert torch.equal(obs[:, 7:], torch.tensor(expected, dtype=torch.float32).expand(3, 7))
        if len(seen) >= 2:
            break
    env.close()
    assert len(seen) == 2  # two different parts, each told its own
    with pytest.warns(PegrlWarning, match="sim.randomize.clearance"):  # a part fixes it
        held = make_env("insert", TOLD, part="hexagon-18", seed=0)
    obs = _episode(held, steps=1)
    held.close()
    assert obs[:, 7:].numpy() == pytest.approx(np.tile(HEXAGON_18, (2, 1)))


@pytest.mark.parametrize("yaw", [False, True])
def test_the_guide_acts_the_same_with_and_without_part_channels(yaw: bool) -> None:
    """The turning rim law (turn_torque set) on states with and without the part channels
    appended: the same action. Without yaw control a width test would read shape_round
    (1 for round-25, > turn_torque = 0) as Tz and push lightly."""
    keys = ["insert.guide.law=rim", "insert.guide.rim.turn_torque=0.0", f"insert.yaw_control={yaw}"]
    plain, told = load_recipe(None, keys), load_recipe(None, [*keys, *ON])
    plain_spec, told_spec = get_phase("insert", plain), get_phase("insert", told)
    states = sample_states(plain, "insert", 4000, torch.Generator().manual_seed(5)).numpy()
    wide = np.concatenate([states, np.tile(ROUND_25, (len(states), 1))], axis=1)
    assert wide.shape[1] == told_spec.obs_dim == plain_spec.obs_dim + 7
    expected = plain_spec.guide_action(plain, states)
    np.testing.assert_array_equal(told_spec.guide_action(told, wide), expected)
    # the torch module on the scaled observation: the same (to float32)
    scale = np.asarray(told.insert.observation_scale)
    td = {"observation": torch.as_tensor(wide * scale, dtype=torch.float32)}
    out = GuidePolicy("insert", told)(TensorDict(td, [len(wide)]))
    np.testing.assert_allclose(out["action"].numpy(), expected, atol=1e-5)


def test_every_mirror_leaves_the_part_channels_alone() -> None:
    spec = get_phase("insert", load_recipe(TOLD))
    plain = observation_mirror_signs(INSERT_YAW.observation_names, 7)
    signs = observation_mirror_signs(spec.observation_names, 28)  # a history of 2 frames
    assert signs.shape == (len(MIRRORS), 28)
    for frame in (signs[:, :14], signs[:, 14:]):
        assert torch.equal(frame[:, :7], plain) and torch.equal(frame[:, 7:], torch.ones(4, 7))
    # the half turn of a batch: the sensor channels turned, the part channels unchanged
    turn = HalfTurn(spec.observation_names, spec.action_names, spec.obs_dim)
    x = torch.randn(3, 14)
    x[:, 7:] = torch.tensor(RECTANGLE_24X12)
    turned = turn.pair(x)[1]
    assert torch.equal(turned[:, 7:], x[:, 7:])
    assert torch.equal(turned[:, 1:3], -x[:, 1:3]) and torch.equal(turned[:, 0], x[:, 0])


def test_pretraining_draws_whole_rows_of_the_recipe_s_parts() -> None:
    cfg = load_recipe(TOLD)
    rows = np.array([part_channel_values(_part(n).sim.geometry) for n in TRAINING_PARTS])
    low, high = state_ranges(cfg, "insert")
    np.testing.assert_allclose(low[7:], rows.min(0))
    np.testing.assert_allclose(high[7:], rows.max(0))
    assert low[7:11].tolist() == [0.0] * 4 and high[7:11].tolist() == [1.0] * 4
    states = sample_states(cfg, "insert", 4000, torch.Generator().manual_seed(0)).numpy()
    match = (np.abs(states[:, None, 7:] - rows[None]) < 1e-12).all(-1)
    assert (match.sum(1) == 1).all()  # every state's part is one of the 8
    assert (match.sum(0) > 350).all()  # each drawn (500 expected)
    # one part: its own row, a range of one point; the sensor ranges as without the key
    one = load_recipe(None, [*get_part("rectangle-24x12").overrides(), *ON])
    low, high = state_ranges(one, "insert")
    assert low[6:] == pytest.approx(RECTANGLE_24X12) and high[6:] == pytest.approx(low[6:])
    plain = state_ranges(load_recipe(None, get_part("rectangle-24x12").overrides()), "insert")
    assert np.array_equal(low[:6], plain[0]) and np.array_equal(high[:6], plain[1])
    drawn = sample_states(one, "insert", 100, torch.Generator().manual_seed(1)).numpy()
    assert drawn[:, 6:] == pytest.approx(np.tile(RECTANGLE_24X12, (100, 1)))


def test_a_told_policy_is_told_the_part_it_is_evaluated_on() -> None:
    from pegrl.policies.formats import controller_policy, describe_controller
    from pegrl.policies.sources import LoadedPolicy, build_actor

    cfg = load_recipe(TOLD)
    policy = LoadedPolicy("insert", cfg, build_actor(cfg, "insert"), "run", "told")
    with pytest.warns(PegrlWarning, match="sim.randomize.clearance"):
        held = policy.with_overrides(get_part("hexagon-18").overrides())
    assert get_phase("insert", held.cfg).part == pytest.approx(HEXAGON_18)
    assert held.cfg.insert.observation_scale == cfg.insert.observation_scale
    env = held.build_env(seed=0)
    obs = env.reset()["observation"]
    env.close()
    assert obs[7:].numpy() == pytest.approx(HEXAGON_18)
    with pytest.raises(PegrlError, match="insert.observe_part cannot be overridden"):
        policy.with_overrides({"insert.observe_part": False, "insert.observation_scale": None})
    # the exported controller takes the 14 channels and says what the part ones hold
    meta = describe_controller(policy, "onnx", "x")
    assert meta["input"]["shape"] == ["batch", 14]
    assert meta["input"]["units"][6:] == ["N m", *["1"] * 7]
    assert meta["input"]["part"]["values"]["rectangle-24x12"] == pytest.approx(RECTANGLE_24X12)
    module = controller_policy(policy)
    action, _ = module(torch.zeros(2, 14), torch.zeros(2, *module.state_shape))
    assert action.shape == (2, 6)


def test_the_transforms_of_a_plain_recipe_are_unchanged() -> None:
    cfg = load_recipe(None, ["env.force_noise.gaussian_std=0.5"])
    noise = next(t for t in build_transforms(cfg, "insert") if isinstance(t, SensorNoise))
    assert noise.channels == INSERT.observation_names
