"""A family of parts (`sim.parts`, `pegrl.sim.family`): every reset draws the part from the
one seeded stream the parts share (the first draw after a seed is
`RandomState(seed).randint(n)`), each part is the catalogue's own model at its own
clearance, the same seed gives the same parts and scenes, the draw is uniform, episode
records and summaries name their part, `--part` plays one part of a family recipe, and
bad families are one-line errors."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import torch

from pegrl.config import load_recipe, to_dict
from pegrl.config.parts import TRAINING_PARTS, get_part
from pegrl.envs.factory import make_env
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.errors import PegrlError, PegrlWarning
from pegrl.evaluation.episodes import EpisodeRecord, evaluate_policy, summarize
from pegrl.runs.folder import flatten
from pegrl.sim.family import PartFamilyEnvironment
from pegrl.sim.tasks import make_composer_env

PAIR = ["square-20", "hexagon-14"]
YAW = ["insert.start_yaw_deg=10", "insert.yaw_control=true"]


def _family(parts: list[str], *extra: str, base: str | None = None):
    return load_recipe(base, [f"sim.parts=[{','.join(parts)}]", *extra])


def _changed_keys(cfg, base) -> set[str]:
    """The dotted recipe keys whose value in `cfg` is not `base`'s."""
    flat, base_flat = flatten(to_dict(cfg)), flatten(to_dict(base))
    return {k for k, v in flat.items() if base_flat[k] != v}


def _hole_geoms(env) -> np.ndarray:
    """Sizes and positions of the hole block's geoms, as compiled."""
    model = env.physics.model
    ids = [i for i in range(model.ngeom) if "hole" in (model.id2name(i, "geom") or "")]
    return np.concatenate([model.geom_size[ids].ravel(), model.geom_pos[ids].ravel()])


def test_each_member_is_the_catalogue_part_at_its_own_clearance() -> None:
    cfg = _family(PAIR, base="recipes/insert.yaml")  # the shipped recipe draws clearances
    family = make_composer_env(cfg, "insert", 0)
    assert isinstance(family, PartFamilyEnvironment)
    assert family.part_names == tuple(PAIR)
    for name, member in zip(PAIR, family.members, strict=True):
        assert member.random_state is family.random_state
        part = get_part(name)
        member_cfg = member.task.cfg
        assert member_cfg.sim.parts is None and member_cfg.sim.randomize.clearance is None
        assert member_cfg.sim.geometry.radial_clearance == pytest.approx(part.clearance)
        alone = make_composer_env(
            load_recipe(None, [*part.overrides(), "sim.randomize.clearance=null"]), "insert", 0
        )
        np.testing.assert_array_equal(_hole_geoms(member), _hole_geoms(alone))


def test_the_first_part_is_the_seeds_first_draw_and_a_seed_repeats_the_sequence() -> None:
    cfg = _family(list(TRAINING_PARTS), *YAW)
    env = make_env("insert", cfg, seed=0)
    family = env.base_env.composer_env
    n = len(TRAINING_PARTS)
    for seed in (3, 11, 700000):
        env.set_seed(seed)
        env.reset()
        assert family.part_index == np.random.RandomState(seed).randint(n)

    def sequence(seed: int) -> tuple[list[str], torch.Tensor]:
        env.set_seed(seed)
        names, obs = [], []
        for _ in range(6):
            obs.append(env.reset()["orientation"])
            names.append(family.part_name)
        return names, torch.stack(obs)

    a, b, c = sequence(5), sequence(5), sequence(6)
    assert a[0] == b[0] and torch.equal(a[1], b[1])
    assert (a[0], a[1].tolist()) != (c[0], c[1].tolist())
    env.close()


def test_the_part_draw_is_uniform() -> None:
    # 240 resets of a two-part family: each part ~ Binomial(240, 1/2), sd 7.7; 120 +- 40 is
    # more than 5 sd (a false failure about once in 10 million seeds)
    family = make_composer_env(_family(PAIR), "insert", 1)
    counts = [0, 0]
    for _ in range(240):
        family.reset()
        counts[family.part_index] += 1
    assert abs(counts[0] - 120) <= 40, counts
    family.close()


def test_episode_records_and_summaries_name_their_part() -> None:
    cfg = _family(PAIR, *YAW, "insert.max_steps=5")
    env = make_env("insert", cfg, seed=0)
    out = evaluate_policy(
        cfg, GuidePolicy.from_env(env), episodes=4, seed=0, env=env, with_episodes=True,
        progress=False,
    )  # fmt: skip
    drawn = [PAIR[np.random.RandomState(s).randint(2)] for s in range(4)]
    assert [e["part"] for e in out["per_episode"]] == drawn
    assert {k: v["episodes"] for k, v in out["parts"].items()} == {
        name: drawn.count(name) for name in set(drawn)
    }
    assert out["scene"]["parts"] == PAIR and out["scene"]["clearance"] == "per part"
    env.close()


def test_per_part_counts_by_hand() -> None:
    def record(part: str, success: bool) -> EpisodeRecord:
        return EpisodeRecord(0, success, 10, 0.0, 1.0, 1.0, 0, "NONE", False, part=part)

    out = summarize([record("a", True), record("a", False), record("b", True)])
    assert out["parts"] == {
        "a": {"episodes": 2, "successes": 1, "success_rate": 0.5},
        "b": {"episodes": 1, "successes": 1, "success_rate": 1.0},
    }
    assert "parts" not in summarize([EpisodeRecord(0, True, 10, 0.0, 1.0, 1.0, 0, "NONE", False)])


def test_a_part_override_plays_that_part_alone_on_a_family_recipe() -> None:
    with pytest.warns(PegrlWarning, match="sim.randomize.clearance"):  # the part's own
        cfg = load_recipe("recipes/experiments/generalist.yaml", get_part("hexagon-18").overrides())
    assert cfg.sim.parts is None and cfg.sim.geometry.shape == "hexagon"
    assert not isinstance(make_composer_env(cfg, "insert", 0), PartFamilyEnvironment)


@pytest.mark.parametrize(
    ("overrides", "named"),
    [
        (["sim.parts=[]"], "sim.parts is an empty list"),
        (["sim.parts=[round-25,round-26]"], "unknown part 'round-26'"),
        (["sim.parts=[round-25,round-25]"], "names a part twice"),
        (["sim.parts=[round-25]", "train.network.critic_privileged=true"], "critic_privileged"),
    ],
)
def test_a_bad_family_is_a_one_line_error(overrides: list[str], named: str) -> None:
    with pytest.raises(PegrlError, match=named):
        load_recipe(None, overrides)


def test_pegrl_train_refuses_held_out_parts() -> None:
    for extra in (["--part", "square-32"], ["sim.parts=[round-25,hexagon-18]"]):
        cmd = [sys.executable, "-m", "pegrl", "train", "recipes/insert.yaml", *extra]
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        assert res.returncode == 2, res.stderr
        last = res.stderr.strip().splitlines()[-1]
        assert "held-out part(s)" in last and ("square-32" in last or "hexagon-18" in last)


def test_the_generalist_recipes_train_on_the_training_parts() -> None:
    from pegrl.config.parts import refuse_held_out

    names = ("generalist", "generalist-q", "generalist-turn", "generalist-turn-tz")
    variants = ("generalist-turn-tz-told", "generalist-turn-tz100", "generalist-turn-ft",
                "generalist-turn-ft-pc", "generalist-turn-ft-pc0",
                "generalist-turn-ft-pc-hold", "generalist-turn-ft-pc-wall",
                "generalist-turn-ft-pc-a05", "generalist-turn-ft-pc-a45",
                "generalist-turn-ft-pc-a135", "generalist-turn-ft-pc-72k")  # fmt: skip
    for name in (*names, *variants, "generalist-turn-tz-anchor"):
        cfg = load_recipe(f"recipes/experiments/{name}.yaml")
        assert cfg.sim.parts == list(TRAINING_PARTS) and len(TRAINING_PARTS) == 8
        assert cfg.insert.yaw_control and cfg.insert.start_yaw_deg == 10.0
        refuse_held_out(cfg)  # no error: none is held out
    assert load_recipe("recipes/experiments/generalist-q.yaml").train.loss.guide_bc_filter == "q"
    # the turning teacher (docs/turning.md, "A turning push"), and Tz seen at 20 per N m
    turn = load_recipe("recipes/experiments/generalist-turn-tz.yaml")
    rim = turn.insert.guide.rim
    assert (turn.insert.guide.yaw_gain, rim.turn_torque, rim.turn_descent, rim.lateral_speed) == (
        40.0,
        0.0,
        -0.003,
        0.05,
    )
    # every channel but Tz at the generalist's own (geometry-derived) scale
    plain = load_recipe("recipes/experiments/generalist.yaml").insert.observation_scale
    assert turn.insert.observation_scale == pytest.approx([*plain[:6], 20.0])
    # told its part: generalist-turn-tz's scene and scales, the 7 part channels at 1.0
    told = load_recipe("recipes/experiments/generalist-turn-tz-told.yaml")
    assert told.insert.observe_part and not turn.insert.observe_part
    assert told.insert.observation_scale == [*turn.insert.observation_scale, *[1.0] * 7]
    differ = _changed_keys(told, turn)
    assert differ == {"name", "insert.observe_part", "insert.observation_scale"}
    # the rectangles' variants (docs/turning.md, "The rectangles' slow turn"): generalist-
    # turn-tz's scene and teacher with other sensor scales, or a three times stronger anchor
    ft = [plain[0], 0.1, 0.1, 0.1, 20.0, 20.0, 20.0]
    for name, scale in (("generalist-turn-tz100", [*plain[:6], 100.0]), ("generalist-turn-ft", ft)):
        cfg = load_recipe(f"recipes/experiments/{name}.yaml")
        assert cfg.insert.observation_scale == pytest.approx(scale)
        differ = _changed_keys(cfg, turn)
        assert differ == {"name", "insert.observation_scale"}
    # the part curriculum (docs/turning.md, "A part curriculum"): generalist-turn-ft with it
    ft_cfg = load_recipe("recipes/experiments/generalist-turn-ft.yaml")
    pc = load_recipe("recipes/experiments/generalist-turn-ft-pc.yaml")
    differ = _changed_keys(pc, ft_cfg)
    assert differ == {"name", "train.curriculum.parts"} and pc.train.curriculum.mix == 0.5
    pc0 = load_recipe("recipes/experiments/generalist-turn-ft-pc0.yaml")
    differ = _changed_keys(pc0, pc)
    assert differ == {"name", "train.curriculum.mix"} and pc0.train.curriculum.mix == 0.0
    hold = load_recipe("recipes/experiments/generalist-turn-ft-pc-hold.yaml")
    differ = _changed_keys(hold, pc)
    assert differ == {"name", "insert.guide.rim.lateral_hold_tz"}
    assert hold.insert.guide.rim.lateral_hold_tz == 0.01
    # the travel wall (docs/rectangles.md, "A travel limit"): start_lateral + travel = the limit
    wall = load_recipe("recipes/experiments/generalist-turn-ft-pc-wall.yaml")
    differ = _changed_keys(wall, pc)
    assert differ == {"name", "insert.lateral_travel"} and pc.insert.lateral_travel is None
    assert wall.insert.start_lateral + wall.insert.lateral_travel == wall.insert.limit_lateral
    # the anchor's weight (docs/rectangles.md, "The anchor's weight"): alpha / 3, x 3 and x 9
    weights = (("a05", 0.05), ("a45", 0.45), ("a135", 1.35))
    for name, alpha in ((f"generalist-turn-ft-pc-{w}", a) for w, a in weights):
        cfg = load_recipe(f"recipes/experiments/{name}.yaml")
        differ = _changed_keys(cfg, pc)
        assert differ == {"name", "train.loss.guide_bc_alpha"}
        assert cfg.train.loss.guide_bc_alpha == alpha
    # the longer budget (docs/rectangles.md, "A longer budget"): twice the frames, no stop
    long = load_recipe("recipes/experiments/generalist-turn-ft-pc-72k.yaml")
    differ = _changed_keys(long, pc)
    assert differ == {"name", "train.collector.total_frames", "train.guidance.converged_tests"}
    assert (long.train.collector.total_frames, pc.train.collector.total_frames) == (72000, 36000)
    assert (long.train.guidance.converged_tests, pc.train.guidance.converged_tests) == (0, 2)
    anchor = load_recipe("recipes/experiments/generalist-turn-tz-anchor.yaml")
    assert (anchor.train.loss.guide_bc_alpha, turn.train.loss.guide_bc_alpha) == (0.05, 0.15)
