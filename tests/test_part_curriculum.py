"""The part curriculum (`train.curriculum.parts`, pegrl.sim.curriculum and
pegrl.sim.family): the parts' draw probabilities by hand from the recorded failures, a
family that draws its parts from them and records each finished episode itself, the
counts through a checkpoint's state, a run that records every finished episode, and bad
settings as one-line errors."""

from __future__ import annotations

import numpy as np
import pytest

from pegrl.config import load_recipe
from pegrl.errors import PegrlError
from pegrl.runs.folder import CHECKPOINT_FILE, load_checkpoint
from pegrl.sim.curriculum import SceneCurriculum
from pegrl.sim.tasks import make_composer_env
from pegrl.train import train

TRIO = ["round-15", "square-20", "hexagon-14"]
ON = [f"sim.parts=[{','.join(TRIO)}]", "insert.start_yaw_deg=10", "insert.yaw_control=true",
      "train.curriculum.parts=true"]  # fmt: skip


def _curriculum(*extra: str) -> SceneCurriculum:
    return SceneCurriculum(load_recipe(None, [*ON, *extra]))


def test_part_probabilities_by_hand() -> None:
    """round-15: 3 successes; square-20: 1 failure; hexagon-14 unseen. r = (f + 1) / (n + 2)
    = 1/5, 2/3, 1/2; p = 0.5 / 3 + 0.5 r / sum(r). The scene fields stay uniform (bins 0:
    no range weighed)."""
    cur = _curriculum()
    assert cur.parts == tuple(TRIO) and cur.ranges == {}
    np.testing.assert_allclose(cur.part_probabilities(), [1 / 3] * 3)  # nothing seen yet
    for _ in range(3):
        cur.record_part(0, success=True)
    cur.record_part(1, success=False)
    r = np.array([1 / 5, 2 / 3, 1 / 2])
    np.testing.assert_allclose(cur.part_probabilities(), 1 / 6 + 0.5 * r / r.sum(), rtol=1e-12)
    assert cur.part_episodes.tolist() == [3, 1, 0] and cur.part_failures.tolist() == [0, 1, 0]


def test_seeded_part_draws_follow_the_probabilities() -> None:
    """30,000 draws: each part's share within 4 standard errors of p_k; a seed repeats them."""
    cur = _curriculum("train.curriculum.mix=0.1")
    for _ in range(5):
        cur.record_part(2, success=False)
    cur.record_part(0, success=True)
    p = cur.part_probabilities()
    draws = [cur.draw_part(np.random.RandomState(3)) for _ in range(3)]
    assert len(set(draws)) == 1  # the same seed, the same draw
    rs = np.random.RandomState(7)
    share = np.bincount([cur.draw_part(rs) for _ in range(30_000)], minlength=3) / 30_000
    assert np.all(np.abs(share - p) < 4 * np.sqrt(p * (1 - p) / 30_000)), (share, p)


def test_the_family_draws_its_parts_from_the_curriculum_and_records_their_episodes() -> None:
    """mix 0 and 1,000 successes on round-15 and square-20: p(hexagon-14) = 0.5 / (0.5 +
    2/1002) > 0.99, so every reset plays it; each episode ended by the step limit is
    recorded as one failure of its part. Without the curriculum the parts come back."""
    cfg = load_recipe(None, [*ON, "train.curriculum.mix=0.0", "insert.max_steps=3"])
    cur = SceneCurriculum(cfg)
    for k in (0, 1):
        for _ in range(1000):
            cur.record_part(k, success=True)
    family = make_composer_env(cfg, "insert", 5)
    family.use_curriculum(cur)
    played = []
    for _ in range(4):
        timestep = family.reset()
        played.append(family.part_name)
        while not timestep.last():
            timestep = family.step(np.zeros(family.action_spec().shape))
    assert played == ["hexagon-14"] * 4
    assert cur.part_episodes.tolist() == [1000, 1000, 4] and cur.part_failures.tolist() == [0, 0, 4]
    family.use_curriculum(None)
    uniform = set()
    for _ in range(30):
        family.reset()
        uniform.add(family.part_name)
    assert uniform == set(TRIO)
    pair = load_recipe(None, [*ON, "sim.parts=[round-15,square-20]"])
    with pytest.raises(PegrlError, match="not the family's"):
        family.use_curriculum(SceneCurriculum(pair))
    family.close()


def test_the_counts_survive_a_state_round_trip() -> None:
    cur = _curriculum()
    cur.record_part(1, success=False)
    cur.record_part(2, success=True)
    back = _curriculum()
    back.load_state_dict(cur.state_dict())
    assert back.part_episodes.tolist() == [0, 1, 1] and back.part_failures.tolist() == [0, 1, 0]
    assert cur.state_dict()["parts"]["square-20"] == [1.0, 1.0]


def test_bad_part_curriculum_settings_are_one_line() -> None:
    with pytest.raises(PegrlError, match="parts needs train.collector.workers=1") as info:
        load_recipe(None, [*ON, "train.collector.workers=2"])
    assert "\n" not in str(info.value)


def test_a_policy_trained_with_it_plays_one_part() -> None:
    """A grid condition or `--part` plays one part of the family recipe (`sim.parts`
    null): nothing to weigh, not an error, and the env is the part alone."""
    for one in (["train.curriculum.parts=true"], [*ON, "sim.parts=null"],
                [*ON, "sim.parts=[square-20]"]):  # fmt: skip
        assert SceneCurriculum(load_recipe(None, one)).parts == ()
    cfg = load_recipe(None, [*ON, "sim.parts=null", "train.collector.workers=2"])
    assert cfg.train.curriculum.parts  # kept as trained, weighing nothing


@pytest.mark.slow
def test_a_run_records_every_finished_episode_by_part(tmp_path, tiny_recipe) -> None:
    cfg = tiny_recipe([*ON, "train.collector.sync=true"])
    run = train(cfg, tmp_path, progress=False)
    parts = load_checkpoint(run.run_dir / CHECKPOINT_FILE)["curriculum"]["parts"]
    assert set(parts) == set(TRIO)
    assert sum(e for e, _ in parts.values()) == run.counters.episodes > 0
    assert all(0 <= f <= e for e, f in parts.values())
