"""Recipe overrides on learned policies (`LoadedPolicy.with_overrides`) in every evaluation
command: the scene follows the overrides, the network and its observation scaling stay the
ones the policy was trained with, and an override that would change them is one line."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pegrl.cli import main
from pegrl.envs.transforms import ObservationScale, SensorNoise
from pegrl.errors import PegrlError
from pegrl.policies.sources import load_policy

TRAINED_PZ_SCALE = 1 / 0.0285
"""The shipped insert actor's pz scale: 1 / goal_depth of the paper's scene (method §3)."""


def test_scene_follows_the_overrides_and_the_inputs_stay_trained():
    shipped = load_policy("pretrained", "insert")
    moved = shipped.with_overrides(
        ["sim.contact.friction=0.2", "env.force_noise.bias=1.0", "sim.geometry.goal_depth=0.03"]
    )
    assert moved.module is shipped.module  # the same weights
    env = moved.build_env(seed=0)
    try:
        model = env.base_env.composer_env.physics.model
        # friction 0.2 on the peg and hole geoms (the arm's 8 keep MuJoCo's default 1)
        assert sorted(set(model.geom_friction[:, 0].round(6))) == [0.2, 1.0]
        noise, scale = (t for t in env.transform if isinstance(t, (SensorNoise, ObservationScale)))
    finally:
        env.close()
    # a 1 N bias on Fx, Fy, Fz only (pz, Tx, Ty untouched)
    assert noise.bias.tolist() == [0.0, 1.0, 1.0, 1.0, 0.0, 0.0]
    # the goal moved 1.5 mm deeper (the scene: insertion starts at 30 mm) ...
    assert moved.cfg.insert.start_z == 0.03
    # ... but the actor still sees pz in the strokes it was trained on
    assert scale.scales[0].item() == pytest.approx(TRAINED_PZ_SCALE, rel=1e-6)
    assert moved.cfg.insert.observation_scale == shipped.cfg.insert.observation_scale


@pytest.mark.parametrize(
    ("override", "named"),
    [
        ("train.network.actor_hidden=[8]", "train.network"),
        ("phase=search", "phase cannot be overridden"),
        ("insert.observation_scale=[1,1,1,1,1,1]", "insert.observation_scale cannot"),
        ("env.transforms=[sensor_noise]", "env.transforms cannot"),  # no `scale`: raw inputs
    ],
)
def test_overrides_that_change_the_inputs_are_refused(override, named):
    with pytest.raises(PegrlError, match=named) as info:
        load_policy("pretrained", "insert").with_overrides([override])
    assert "\n" not in str(info.value)


def test_scene_overrides_that_keep_the_inputs_are_accepted():
    shipped = load_policy("pretrained", "insert")
    # reordering the chain, or scaling the other phase's channels, leaves this actor's
    # inputs as they were
    cfg = shipped.with_overrides(["env.transforms=[sensor_noise, scale]"]).cfg
    assert cfg.env.transforms == ["sensor_noise", "scale"]
    other = shipped.with_overrides(["search.observation_scale=[1,1,1,1,1,1]"]).cfg
    assert other.insert.observation_scale == shipped.cfg.insert.observation_scale


@pytest.mark.parametrize(
    "argv",
    [
        ["eval", "models/insert", "insert.observation_scale=[1,1,1,1,1,1]"],
        ["assemble", "--search", "guide", "--insert", "pretrained",
         "insert.observation_scale=[1,1,1,1,1,1]"],
        ["render", "pretrained", "--out", "{tmp}/x.mp4", "env.transforms=[sensor_noise]"],
    ],
)  # fmt: skip
def test_every_command_refuses_them_on_one_line(argv, tmp_path, capsys):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("pegrl: error: ") and err.count("\n") == 0
    assert "cannot be overridden for a learned policy" in err


def test_render_applies_overrides_to_a_learned_policy():
    from pegrl.evaluation.video import render_episode

    frames: list[np.ndarray] = []
    out = render_episode("pretrained", "insert", frames.append, seed=0, width=64, height=48,
                         overrides=["insert.max_steps=3"])  # fmt: skip
    assert out["steps"] == 3 and out["truncated"] and out["failure"] == "truncated"


def test_guide_command_applies_overrides(capsys):
    argv = ["eval", "guide", "--phase", "insert", "--episodes", "2", "--json", "insert.max_steps=4"]
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["truncated"] == 2 and summary["mean_episode_steps"] == 4


def test_eval_guide_plays_the_chain_noise_and_tare(capsys):
    """The guide runs through the recipe's TorchRL chain: a torque bias reaches its input
    (the same starts, other figures), and the tare takes it out again."""
    base = ["eval", "guide", "--phase", "insert", "--episodes", "1", "--seed", "0", "--json"]
    figures = {}
    for name, extra in (
        ("plain", []),
        ("biased", ["env.torque_noise.bias=0.05"]),
        ("tared", ["env.torque_noise.bias=0.05", "env.tare=true"]),
    ):
        assert main([*base, *extra]) == 0
        figures[name] = json.loads(capsys.readouterr().out)["mean_reward_per_step"]
    assert figures["biased"] != figures["plain"]
    assert figures["tared"] != figures["biased"]
