"""Keeping the best tested actor (`train.selection`, pegrl.train.selection)."""

from __future__ import annotations

import json
import math

import pytest
import torch
from test_fingerprint import FINGERPRINT, OVERRIDES, RECIPE, _outside, _rows

from pegrl.config import SelectionConfig, load_recipe
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import EpisodeRecord
from pegrl.policies.sources import load_run_dir
from pegrl.runs.folder import CHECKPOINT_FILE, FINAL_EVAL_FILE, load_checkpoint
from pegrl.train import train
from pegrl.train.selection import ActorSelection, SelectionScore


def _record(success: bool, steps: int, abort: str = "NONE") -> EpisodeRecord:
    return EpisodeRecord(
        seed=0, success=success, steps=steps, reward_sum=0.1 * steps, peak_force_n=10.0,
        mean_abs_force_n=5.0, abort_reason=0 if abort == "NONE" else 1, abort_name=abort,
        truncated=not success and abort == "NONE",
    )  # fmt: skip


def test_score_ranks_successes_then_aborts_and_not_steps():
    three_slow = SelectionScore.of(0, 0, [_record(True, 300)] * 3 + [_record(False, 450)])
    three_fast = SelectionScore.of(0, 0, [_record(True, 100)] * 3 + [_record(False, 450)])
    three_fast_abort = SelectionScore.of(
        0, 0, [_record(True, 100)] * 3 + [_record(False, 40, "FORCE")]
    )
    two = SelectionScore.of(0, 0, [_record(True, 50)] * 2 + [_record(False, 450)] * 2)
    assert (three_slow.successes, three_slow.mean_steps) == (3, 300.0)
    assert three_fast.mean_steps == 100.0 and three_fast_abort.aborts == 1
    assert two.key() < three_fast_abort.key() < three_slow.key() == three_fast.key()
    none = SelectionScore.of(0, 0, [_record(False, 450)])
    assert none.mean_steps == math.inf and none.key() < two.key()


def test_selection_keeps_the_best_and_the_later_of_a_tie():
    sel = ActorSelection(SelectionConfig(every_frames=100, episodes=2))
    net = torch.nn.Linear(2, 1)
    assert not sel.due(99) and sel.due(100)

    def test(weight: float, frames: int, records: list[EpisodeRecord]) -> dict[str, float]:
        with torch.no_grad():
            net.weight.fill_(weight)
        return sel.consider(net, frames, 10 * frames, records)

    m = test(1.0, 100, [_record(True, 200), _record(False, 450)])
    assert m["eval/select_kept"] == 1.0 and m["eval/select_best_frames"] == 100
    assert not sel.due(199) and sel.due(200)
    m = test(2.0, 200, [_record(True, 150), _record(True, 150)])  # better
    assert m["eval/select_kept"] == 1.0
    m = test(3.0, 300, [_record(True, 400), _record(True, 400)])  # a tie, slower: kept
    assert m["eval/select_kept"] == 1.0 and m["eval/select_best_frames"] == 300
    m = test(4.0, 400, [_record(True, 100), _record(False, 450)])  # worse
    assert m["eval/select_kept"] == 0.0 and m["eval/select_best_frames"] == 300
    assert torch.equal(sel.best_actor["weight"], torch.full((1, 2), 3.0))
    assert (sel.best.updates, sel.last_updates) == (3000, 4000)
    restored = ActorSelection(sel.cfg)
    restored.load_state_dict(sel.state_dict())
    assert restored.best == sel.best and (restored.last_frames, restored.last_updates) == (
        400,
        4000,
    )
    assert not ActorSelection(SelectionConfig()).due(10**9)  # every_frames 0 = off


def test_bad_selection_keys_fail_at_load():
    with pytest.raises(PegrlError, match="train.selection.every_frames"):
        load_recipe(RECIPE, ["train.selection.every_frames=-1"])
    with pytest.raises(PegrlError, match="train.selection.episodes"):
        load_recipe(RECIPE, ["train.selection.episodes=0"])


@pytest.mark.slow
def test_selection_changes_no_learning_and_the_run_keeps_the_best(tmp_path):
    """The fingerprint run with a selection test every 120 frames (3 tests and the final
    one): every learning figure equals the committed fingerprint's (the selection feeds
    nothing back), the final evaluation reports the selected actor with the last one
    beside it, and the run folder's policy is the selected actor."""
    overrides = [*OVERRIDES, "train.selection.every_frames=120", "train.selection.episodes=2"]
    run = train(load_recipe(RECIPE, overrides), tmp_path, progress=False).run_dir
    rows = _rows(run)
    select_steps = sorted({s for s, k, _ in rows if k == "eval/select_successes"})
    assert select_steps == [120, 240, 300]  # every 120 frames and the last actor at 300
    committed = json.loads(FINGERPRINT.read_text())["rows"]

    def learning(rows):
        return [r for r in rows if not r[1].startswith(("eval/select_", "eval/final_"))]

    assert not _outside(learning(committed), learning(rows))
    final = json.loads((run / FINAL_EVAL_FILE).read_text())
    state = load_checkpoint(run / CHECKPOINT_FILE)
    best = state["selection"]["best"]
    assert final["selection"]["frames"] == best["frames"] in select_steps
    assert final["selection"]["successes"] == best["successes"]
    fingerprint_final = {k: v for s, k, v in committed if k == "eval/final_success_rate"}
    assert final["last"]["success_rate"] == pytest.approx(
        fingerprint_final["eval/final_success_rate"]
    )
    policy = load_run_dir(run)
    assert policy.meta["actor"] == f"best tested at {best['frames']} frames"
    loaded = policy.module.state_dict()
    for key, value in state["selection"]["best_actor"].items():
        assert torch.equal(loaded[key], value), key
