"""`pegrl.core.progress`: a bar on a terminal, a log line every few seconds otherwise."""

from __future__ import annotations

import io

import pytest

from pegrl.core.progress import Progress, progress_mode


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_mode_follows_the_stream_and_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("PEGRL_PROGRESS", raising=False)
    assert progress_mode(io.StringIO()) == "log"
    assert progress_mode(_Tty()) == "bar"
    assert progress_mode(_Tty(), enabled=False) == "off"
    monkeypatch.setenv("PEGRL_PROGRESS", "log")
    assert progress_mode(_Tty()) == "log"


def test_log_mode_writes_a_line_every_interval_and_at_the_end(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("PEGRL_PROGRESS", raising=False)
    monkeypatch.delenv("PEGRL_PROGRESS_EVERY", raising=False)
    clock = iter([0.0, 10.0, 31.0, 40.0, 70.0, 71.0])
    monkeypatch.setattr("pegrl.core.progress.time.monotonic", lambda: next(clock))
    out = io.StringIO()
    with Progress(total=900, desc="train", unit="frame", every=30.0, stream=out) as p:
        p.update(450, epsilon=0.5)  # t = 10: no line yet
        p.update(450, epsilon=0.25)  # t = 31: a line
        p.update(0)  # t = 40: no line
        p.update(0, updates_per_s=24.0)  # t = 70: a line
    lines = out.getvalue().splitlines()
    # the t = 70 line already shows the end: close adds no copy of it
    assert lines == [
        "train: 900/900 frame, 31 s, epsilon 0.25",
        "train: 900/900 frame, 70 s, epsilon 0.25, updates_per_s 24",
    ]
    clock = iter([0.0, 31.0, 35.0, 36.0])
    out = io.StringIO()
    with Progress(total=900, desc="train", unit="frame", every=30.0, stream=out) as p:
        p.update(450)  # t = 31: a line
        p.update(450)  # t = 35: no line yet
    # the end (t = 36) is shown once, by close
    assert out.getvalue().splitlines() == [
        "train: 450/900 frame, 31 s",
        "train: 900/900 frame, 36 s",
    ]


def test_off_writes_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("PEGRL_PROGRESS", raising=False)
    out = io.StringIO()
    with Progress(total=3, desc="eval", stream=out, enabled=False) as p:
        p.update(3)
    assert out.getvalue() == ""
