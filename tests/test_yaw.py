"""Yaw for non-round parts (`insert.start_yaw_deg`, `insert.yaw_control`,
`insert.guide.yaw_gain`; docs/parts.md): the start yaw draw, the arm's yaw hold at the
start yaw, the sixth action wz and seventh channel Tz, the guide's yaw compliance, and
the round recipe's phase left as it was."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pegrl.agents.symmetry import MIRRORS, mirror_signs
from pegrl.config import load_recipe
from pegrl.config.parts import get_part
from pegrl.errors import PegrlError, PegrlWarning
from pegrl.sim.phases import INSERT, INSERT_YAW, get_phase
from pegrl.sim.tasks import make_composer_env

YAW = ["insert.yaw_control=true"]


def _cfg(*extra: str):
    return load_recipe(None, [*get_part("square-20").overrides(), *extra])


def _env(cfg, seed: int = 0):
    env = make_composer_env(cfg, "insert", seed)
    env.reset()
    return env


def test_the_round_recipe_keeps_five_actions_and_six_channels() -> None:
    cfg = load_recipe("recipes/insert.yaml", [])
    assert get_phase("insert", cfg) is INSERT
    assert INSERT.action_names == ("vx", "vy", "vz", "wx", "wy")
    assert INSERT.observation_names == ("pz", "Fx", "Fy", "Fz", "Tx", "Ty")
    spec = get_phase("insert", _cfg(*YAW))
    assert spec is INSERT_YAW
    assert spec.action_names[-1] == "wz" and spec.observation_names[-1] == "Tz"
    assert (spec.action_dim, spec.obs_dim) == (6, 7)
    # the arm's yaw hold is an inner loop only where the agent does not command wz
    assert any(loop.startswith("wz = -5 x (yaw - its start)") for loop in INSERT.inner_loops(cfg))
    assert not any(loop.startswith("wz") for loop in spec.inner_loops(_cfg(*YAW)))
    # Tz's network scale follows the torques' (T / 2 N m)
    assert _cfg(*YAW).insert.observation_scale[4:] == [0.5, 0.5, 0.5]
    with pytest.raises(PegrlError, match="observation_scale needs 7 values"):
        load_recipe(None, [*YAW, "insert.observation_scale=[1, 1, 1, 1, 1, 1]"])


def test_the_start_yaw_is_drawn_after_the_rest_and_only_when_asked() -> None:
    # The same seed: an episode's start position and tilt are the same with or without
    # the yaw draw (it comes after them), the yaw is uniform within +-10 deg, 0 without.
    plain_cfg, turned_cfg = _cfg(), _cfg("insert.start_yaw_deg=10")
    yaws = []
    for seed in range(8):
        a = make_composer_env(plain_cfg, "insert", seed).reset().observation
        b = make_composer_env(turned_cfg, "insert", seed).reset().observation
        # (the arm's IK solves to 1e-16 m either way)
        np.testing.assert_allclose(a["position"], b["position"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(a["orientation"][:2], b["orientation"][:2], rtol=0, atol=1e-9)
        assert abs(a["orientation"][2]) < 1e-9
        yaws.append(float(b["orientation"][2]))
    assert all(abs(y) <= math.radians(10) for y in yaws) and len(set(yaws)) == 8
    assert min(yaws) < 0 < max(yaws)


def test_without_yaw_control_the_arm_holds_the_yaw_it_started_with() -> None:
    # Placed 0.1 rad (5.7 deg) off the hole's faces in free space, zero actions for 40
    # steps: the yaw stays where it started (the hold at 0 would turn it back).
    env = _env(_cfg("insert.start_yaw_deg=10"), seed=1)
    task, physics = env.task, env.physics
    task.place_peg(physics, np.array([0.0, 0.0, 0.029]), 0.0, 0.0, 0.1)
    for _ in range(40):
        ts = env.step(np.zeros(5))
    assert float(ts.observation["orientation"][2]) == pytest.approx(0.1, abs=1e-4)


def test_the_seventh_channel_is_the_torque_about_the_axis() -> None:
    # (wz's rate: tests/test_sim.py, test_free_space_angular_velocity_tracking)
    env = _env(_cfg(*YAW), seed=3)
    ts = env.step(np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.5]))
    assert ts.observation["observation"].shape == (7,)
    assert ts.observation["observation"][6] == pytest.approx(ts.observation["torque"][2])


def test_the_guide_complies_with_tz_by_yaw_gain() -> None:
    cfg = _cfg(*YAW, "insert.guide.yaw_gain=5")
    spec = get_phase("insert", cfg)
    obs = np.array([[0.02, 0.0, 0.0, 5.0, 0.0, 0.0, 0.01], [0.02, 0.0, 0.0, 5.0, 0.0, 0.0, -0.1]])
    action = spec.guide_action(cfg, obs)
    plain = get_phase("insert", _cfg()).guide_action(_cfg(), obs[:, :6])
    np.testing.assert_array_equal(action[:, :5], plain)  # the rest is the law's
    # wz = 5 x 0.01 = 0.05 rad/s = 0.25 of the 0.2 rad/s scale; 5 x -0.1 saturates at -1
    np.testing.assert_allclose(action[:, 5], [0.25, -1.0], rtol=1e-12)


def test_the_reward_and_the_pretraining_box_take_tz_with_yaw() -> None:
    cfg = _cfg(*YAW)
    spec = get_phase("insert", cfg)
    low, high = spec.state_ranges(cfg)
    assert len(low) == 7 and high[6] == cfg.insert.reward.torque_max == -low[6]
    obs = np.array([[0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]])
    flat = np.array([[0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    # a torque of 1 N m about z costs reward with yaw (|T| over the three components)
    assert spec.observation_reward(cfg, obs)[0] < spec.observation_reward(cfg, flat)[0]


def test_a_half_turn_keeps_tz_and_wz_and_a_mirror_flips_them() -> None:
    signs = mirror_signs(("Tz", "wz"))
    turn, mirror_x = MIRRORS.index(("x", "y")), MIRRORS.index(("x",))
    assert signs[turn].tolist() == [1.0, 1.0]
    assert signs[mirror_x].tolist() == [-1.0, -1.0]


def test_an_env_and_an_actor_of_a_yaw_recipe_have_its_sizes() -> None:
    from pegrl.envs.factory import make_env
    from pegrl.policies.sources import build_actor

    with pytest.warns(PegrlWarning, match="sim.randomize.clearance"):  # the part's own
        cfg = load_recipe("recipes/insert.yaml", [*get_part("hexagon-14").overrides(), *YAW])
    env = make_env("insert", cfg, seed=0)
    td = env.reset()
    assert env.action_spec.shape[-1] == 6
    assert td["observation"].shape[-1] == 7 * cfg.env.history
    actor = build_actor(cfg, "insert")
    td = actor(td)
    assert td["action"].shape[-1] == 6
    env.close()


def test_a_bad_start_yaw_is_a_one_line_error() -> None:
    with pytest.raises(PegrlError, match="insert.start_yaw_deg"):
        load_recipe(None, ["insert.start_yaw_deg=-1"])


def test_the_search_starts_with_the_yaw_and_holds_it_to_the_hand_over() -> None:
    # The search phase draws the same start yaw range (after its own start) and the arm
    # holds it: 30 zero-action steps later the yaw is where it started.
    env = make_composer_env(_cfg("insert.start_yaw_deg=10"), "search", 4)
    ts = env.reset()
    start = float(ts.observation["orientation"][2])
    assert 0 < abs(start) <= math.radians(10)
    for _ in range(10):
        ts = env.step(np.zeros(3))
    assert float(ts.observation["orientation"][2]) == pytest.approx(start, abs=1e-4)


def test_an_assembly_hands_over_to_a_yaw_insert_policy(tmp_path) -> None:
    # The shared two-phase env is in its search phase (6 observed values) when the insert
    # view is built: the view still says the insert phase's 7, and the hand-over's first
    # step takes the 6 actions and observes Tz.
    from pegrl.evaluation.assembly import Assembly, load_pair
    from pegrl.evaluation.episodes import rollout_episode

    recipe = tmp_path / "square.yaml"
    recipe.write_text(  # square-20 on the defaults
        "sim:\n  geometry:\n    shape: square\n    peg_diameter: 0.01996\n"
        "    hole_diameter: 0.02\n    chamfer_top_diameter: 0.035\n"
        "insert:\n  start_yaw_deg: 5.0\n  yaw_control: true\n"
    )
    search, insert = load_pair("guide", "guide", recipe=str(recipe))
    with Assembly(search, insert, seed=0) as asm:
        assert asm.insert_env.observation_spec["observation"].shape == (7,)
        for seed in range(4):
            asm.seed(seed)
            td_s = rollout_episode(asm.search_env, search.module, None, asm.cfg.search.max_steps)
            if bool(td_s["next", "success"][-1]):
                td0 = asm.insert_env.reset()  # the hand-over
                assert td0["observation"].shape == (7,)
                td1 = asm.insert_env.step(insert.module(td0))
                assert td1["action"].shape == (6,) and td1["next", "observation"].shape == (7,)
                return
    pytest.fail("the guide found the chamfer in none of 4 searches")
