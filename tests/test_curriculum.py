"""The scene curriculum (`train.curriculum`, pegrl.sim.curriculum): its bin probabilities by
hand from the recorded failures, seeded draws that follow them, the collector env drawing
from it, and a run that records every finished episode and checkpoints the counts."""

from __future__ import annotations

import contextlib

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from pegrl.config import load_recipe
from pegrl.envs.factory import make_env
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import composer_env_of
from pegrl.runs.folder import CHECKPOINT_FILE, load_checkpoint
from pegrl.sim.curriculum import SceneCurriculum
from pegrl.train import train
from pegrl.train.batch_metrics import record_finished_episodes

FRICTION = ["sim.randomize.friction=[0.0, 0.4]", "train.curriculum.bins=4"]


def _curriculum(*extra: str) -> SceneCurriculum:
    return SceneCurriculum(load_recipe(None, [*FRICTION, *extra]))


def test_bin_probabilities_by_hand():
    """Bins of 0.1 over [0, 0.4]; one success at 0.05 (bin 0), three failures at 0.35 and
    one at 0.4 (the range's end: the last bin). r = (f + 1) / (n + 2) = 1/3, 1/2, 1/2, 5/6;
    p = 0.5 / 4 + 0.5 r / sum(r)."""
    cur = _curriculum()
    assert cur.ranges == {"friction": (0.0, 0.4)}  # the only ranged field
    assert [cur.bin_of("friction", v) for v in (0.0, 0.0999, 0.1, 0.4, 0.7)] == [0, 0, 1, 3, 3]
    cur.record({"friction": 0.05}, success=True)
    for value in (0.35, 0.35, 0.35, 0.4):
        cur.record({"friction": value, "not_ranged": 1.0}, success=False)
    r = np.array([1 / 3, 1 / 2, 1 / 2, 5 / 6])
    want = 0.125 + 0.5 * r / r.sum()
    np.testing.assert_allclose(cur.probabilities("friction"), want, rtol=1e-12)
    assert want.sum() == pytest.approx(1.0)
    # an unseen curriculum is uniform
    np.testing.assert_allclose(_curriculum().probabilities("friction"), [0.25] * 4)


def test_seeded_draws_follow_the_probabilities():
    """20,000 draws: each bin's share within 4 standard errors of p_k, every value inside
    its range, and the same seed gives the same draws."""
    cur = _curriculum("train.curriculum.mix=0.2")
    for _ in range(6):
        cur.record({"friction": 0.31}, success=False)
    p = cur.probabilities("friction")
    rs = np.random.RandomState(7)
    draws = np.array([cur.draw("friction", rs) for _ in range(20_000)])
    assert draws.min() >= 0.0 and draws.max() <= 0.4
    share = np.bincount([cur.bin_of("friction", d) for d in draws], minlength=4) / len(draws)
    sigma = np.sqrt(p * (1 - p) / len(draws))
    assert np.all(np.abs(share - p) < 4 * sigma), (share, p)
    # r = (1/2, 1/2, 1/2, 7/8): the failing bin 0.05 + 0.8 * 0.875 / 2.375, the others less
    assert p[3] == pytest.approx(0.05 + 0.8 * 0.875 / 2.375) and p[3] > 1.5 * p[0]
    again = np.random.RandomState(7)
    assert [cur.draw("friction", again) for _ in range(5)] == draws[:5].tolist()


def test_finished_episodes_of_a_batch_are_recorded():
    """A [6] batch with episodes ending at steps 2 (failed, friction 0.35) and 5 (success,
    friction 0.05); the bias field records its magnitude (|(3, 4, 0)| = 5 -> the last
    bin of [0, 5])."""
    cur = SceneCurriculum(load_recipe(None, [*FRICTION, "sim.randomize.force_bias=[0.0, 5.0]"]))
    done = torch.tensor([0, 0, 1, 0, 0, 1], dtype=torch.bool).reshape(6, 1)
    friction = torch.tensor([0.35] * 3 + [0.05] * 3).reshape(6, 1)
    bias = torch.tensor([[3.0, 4.0, 0.0]] * 3 + [[0.0, 0.5, 0.0]] * 3)
    batch = TensorDict(
        {
            "next": {
                "done": done,
                "success": torch.tensor([0, 0, 0, 0, 0, 1], dtype=torch.bool).reshape(6, 1),
                "randomized": {"friction": friction, "force_bias": bias},
            }
        },
        [6],
    )
    record_finished_episodes(cur, batch)
    assert cur.episodes["friction"].tolist() == [1, 0, 0, 1]
    assert cur.failures["friction"].tolist() == [0, 0, 0, 1]
    assert cur.episodes["force_bias"].tolist() == [1, 0, 0, 1]
    assert cur.failures["force_bias"].tolist() == [0, 0, 0, 1]


def test_the_env_draws_its_scenes_from_the_curriculum():
    """With mix 0 and 1,000 successes in each of bins 0-2, p_3 = 0.5 / (0.5 + 3/1002) >
    0.99: a real env's reset frictions all fall in [0.3, 0.4]; without it, uniform."""
    cfg = load_recipe(None, [*FRICTION, "train.curriculum.mix=0.0"])
    cur = SceneCurriculum(cfg)
    for value in (0.05, 0.15, 0.25):
        for _ in range(1000):
            cur.record({"friction": value}, success=True)
    assert cur.probabilities("friction")[3] > 0.99
    with contextlib.closing(make_env("insert", recipe=cfg, seed=11)) as env:
        composer_env_of(env).task.use_curriculum(cur)
        drawn = [float(env.reset()["randomized", "friction"]) for _ in range(8)]
        composer_env_of(env).task.use_curriculum(None)
        plain = [float(env.reset()["randomized", "friction"]) for _ in range(40)]
    assert all(0.3 <= f <= 0.4 for f in drawn), drawn
    assert min(plain) < 0.3


@pytest.mark.parametrize(
    ("overrides", "fragment"),
    [
        ([*FRICTION, "train.collector.workers=2"], "needs train.collector.workers=1"),
        ([*FRICTION, "train.curriculum.mix=1.5"], "train.curriculum.mix must be in [0, 1]"),
        (["train.curriculum.bins=-1"], "train.curriculum.bins must be >= 0"),
    ],
)
def test_bad_curriculum_settings_are_one_line(overrides, fragment):
    """One line each; a curriculum with no ranged field to weigh is not an error (a policy
    trained with one is evaluated on fixed scenes: nothing is drawn)."""
    assert load_recipe(None, ["train.curriculum.bins=4"]).train.curriculum.bins == 4
    with pytest.raises(PegrlError, match=fragment.replace("[", r"\[")) as info:
        load_recipe(None, overrides)
    assert "\n" not in str(info.value)


@pytest.mark.slow
def test_a_run_records_every_finished_episode_and_checkpoints_the_counts(tmp_path, tiny_recipe):
    cfg = tiny_recipe(
        ["sim.randomize.friction=[0.02, 0.3]", "train.curriculum.bins=3",
         "train.collector.sync=true"]
    )  # fmt: skip
    run = train(cfg, tmp_path, progress=False)
    state = load_checkpoint(run.run_dir / CHECKPOINT_FILE)
    counts = state["curriculum"]
    assert sum(counts["episodes"]["friction"]) == run.counters.episodes > 0
    assert 0 <= sum(counts["failures"]["friction"]) <= run.counters.episodes
