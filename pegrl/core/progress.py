"""Progress of long work: a tqdm bar on a terminal, a log line every few seconds otherwise.

A 25-minute `make train-insert | tee log` must not be silent, and a log file must not fill
with progress-bar redraws: `Progress` draws a bar when its stream is a terminal and
otherwise writes one plain line every `every` seconds (and one at the end) with the figures
that matter (`update(n, **figures)`).

    with Progress(total=36_000, desc="train", unit="frame") as bar:
        bar.update(450, updates_per_s=24.1, epsilon=0.5)

`PEGRL_PROGRESS=bar|log|off` forces a mode; `PEGRL_PROGRESS_EVERY` sets the seconds
between log lines (default 30).
"""

from __future__ import annotations

import os
import sys
import time
from typing import IO, Any

from tqdm import tqdm

MODES = ("bar", "log", "off")
DEFAULT_EVERY_S = 30.0


def _format(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def progress_mode(stream: IO[str], enabled: bool | None = None) -> str:
    """`bar` on a terminal, `log` otherwise; `off` when `enabled` is False. The
    environment's `PEGRL_PROGRESS` wins over both."""
    forced = os.environ.get("PEGRL_PROGRESS", "").strip().lower()
    if forced in MODES:
        return forced
    if enabled is False:
        return "off"
    isatty = getattr(stream, "isatty", None)
    return "bar" if isatty is not None and isatty() else "log"


class Progress:
    """A progress display over `total` units of work (None: unknown total)."""

    def __init__(
        self,
        total: float | None,
        desc: str,
        unit: str = "it",
        *,
        initial: float = 0,
        every: float | None = None,
        stream: IO[str] | None = None,
        enabled: bool | None = None,
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.mode = progress_mode(self.stream, enabled)
        self.total, self.desc, self.unit = total, desc, unit
        self.n = initial
        self.figures: dict[str, Any] = {}
        env_every = os.environ.get("PEGRL_PROGRESS_EVERY")
        self.every = float(env_every) if env_every else (every or DEFAULT_EVERY_S)
        self._t0 = time.monotonic()
        self._last_line = self._t0
        self._unwritten = True
        """Work or figures changed since the last log line (close writes one then only)."""
        self._bar = None
        if self.mode == "bar":
            self._bar = tqdm(
                total=total, initial=initial, desc=desc, unit=unit, file=self.stream,
                dynamic_ncols=True,
            )  # fmt: skip

    def update(self, n: float = 1, **figures: Any) -> None:
        """Advance by `n` units; `figures` (name=value) replace the shown figures."""
        self.n += n
        self.figures.update(figures)
        self._unwritten = True
        if self._bar is not None:
            self._bar.update(n)
            if figures:
                shown = {k: _format(v) for k, v in self.figures.items()}
                self._bar.set_postfix(shown, refresh=False)
        elif self.mode == "log":
            now = time.monotonic()
            if now - self._last_line >= self.every:
                self._last_line = now
                self._write_line(now)

    def line(self, now: float | None = None) -> str:
        """The log line: where the work is, the time it has taken, and the figures."""
        elapsed = (time.monotonic() if now is None else now) - self._t0
        done = f"{_format(self.n)}/{_format(self.total)}" if self.total else _format(self.n)
        parts = [f"{self.desc}: {done} {self.unit}", f"{elapsed:.0f} s"]
        parts += [f"{k} {_format(v)}" for k, v in self.figures.items()]
        return ", ".join(parts)

    def _write_line(self, now: float | None = None) -> None:
        self.stream.write(self.line(now) + "\n")
        self.stream.flush()
        self._unwritten = False

    def close(self) -> None:
        """End the display (a log-mode display writes its last line, unless the line it
        wrote last already shows where the work ended)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        elif self.mode == "log":
            if self._unwritten:
                self._write_line()
            self.mode = "off"

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
