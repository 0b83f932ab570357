"""The trainer's thread counts fitted to the free cores (`pegrl.train.threads`): lowered to
what the machine has free and said in one line, refused above its cores, untouched where
they fit (the default 1), all from a machine state set by hand."""

from __future__ import annotations

import pytest

from pegrl.cli import main
from pegrl.config import load_recipe
from pegrl.core import threads as core_threads
from pegrl.errors import PegrlError
from pegrl.train import threads


def _machine(monkeypatch, cores: int, load: float) -> None:
    monkeypatch.setattr(core_threads.os, "sched_getaffinity", lambda pid: set(range(cores)))
    monkeypatch.setattr(core_threads.os, "getloadavg", lambda: (load, load, load))


@pytest.mark.parametrize(
    ("cores", "load", "free"),
    [(2, 0.0, 2), (2, 0.4, 2), (2, 1.4, 1), (2, 3.0, 1), (8, 2.6, 5), (1, 0.0, 1)],
)
def test_free_cores_by_hand(monkeypatch, cores, load, free) -> None:
    _machine(monkeypatch, cores, load)
    assert core_threads.free_cores() == (cores, load, free)


def test_the_default_single_thread_is_never_touched(monkeypatch) -> None:
    _machine(monkeypatch, 2, 5.0)  # a busy machine
    cfg = load_recipe("recipes/insert.yaml")
    assert threads.fit_threads(cfg) == (cfg, None)


def test_threads_above_the_free_cores_are_lowered_and_said(monkeypatch) -> None:
    _machine(monkeypatch, 2, 1.2)  # one core busy elsewhere: 1 free
    cfg = load_recipe("recipes/insert.yaml", ["train.threads=2", "train.eval.threads=2"])
    fitted, note = threads.fit_threads(cfg)
    assert (fitted.train.threads, fitted.train.eval.threads, fitted.train.pretrain.threads) == (
        1, 1, 1,
    )  # fmt: skip
    assert note == (
        "threads: train.threads 2 -> 1, train.eval.threads 2 -> 1 (2 cores, load 1.2: 1 free, "
        "one for the collector; more threads than free cores spin and slow every update)"
    )
    assert cfg.train.threads == 2  # the recipe keeps what it asked for


def test_the_learner_leaves_a_core_to_the_background_collector(monkeypatch) -> None:
    _machine(monkeypatch, 4, 0.0)  # idle: 4 free, the collector thread takes one
    cfg = load_recipe("recipes/insert.yaml", ["train.threads=4", "train.pretrain.threads=4"])
    fitted, _ = threads.fit_threads(cfg)
    assert (fitted.train.threads, fitted.train.pretrain.threads) == (3, 4)
    sync = load_recipe("recipes/insert.yaml", ["train.threads=4", "train.collector.sync=true"])
    assert threads.fit_threads(sync) == (sync, None)  # the collector shares the thread


def test_more_threads_than_cores_is_one_line_and_no_folder(monkeypatch, tmp_path, capsys) -> None:
    _machine(monkeypatch, 2, 0.0)
    with pytest.raises(PegrlError, match=r"^train.threads=3: this machine has 2 cores"):
        threads.fit_threads(load_recipe("recipes/insert.yaml", ["train.threads=3"]))
    code = main(["train", "recipes/smoke.yaml", "--runs-dir", str(tmp_path), "train.threads=3"])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err == "pegrl: error: train.threads=3: this machine has 2 cores; use at most 2"
    assert list(tmp_path.iterdir()) == []
