"""Tracebacks turned into one line: a full disk in the checkpoint writer, `--help-config`
into a pipe closed early; and values that would exhaust the machine refused before work."""

from __future__ import annotations

import errno
import subprocess
import sys
from pathlib import Path

from pegrl.cli import main

ROOT = Path(__file__).resolve().parent.parent
SMOKE = str(ROOT / "recipes" / "smoke.yaml")


def test_full_disk_at_a_checkpoint_is_one_line(monkeypatch, capsys, tmp_path: Path) -> None:
    """The second checkpoint hits ENOSPC: one line saying the first is intact, exit 2."""
    import pegrl.train.loop as loop

    real, calls = loop.save_checkpoint, []

    def second_fails(path, state):
        calls.append(path)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(path, state)

    monkeypatch.setattr(loop, "save_checkpoint", second_fails)
    runs = tmp_path / "runs"
    argv = ["train", SMOKE, "train.collector.sync=true", "train.checkpoint_every=1",
            "train.logger.backend=none", "--runs-dir", str(runs)]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    ckpt = runs / "smoke" / "checkpoint.pt"
    assert err == (
        f"pegrl: error: {ckpt}: cannot write the checkpoint at 60 frames (No space left on "
        f"device); the previous checkpoint {ckpt} is intact: free space, then `pegrl train "
        f"--resume {runs / 'smoke'}` continues from it\n"
    )
    assert ckpt.is_file()


def test_first_checkpoint_on_a_full_disk_says_none_was_kept(tmp_path: Path) -> None:
    from pegrl.runs.folder import checkpoint_failure

    line = checkpoint_failure(tmp_path / "checkpoint.pt", 60, OSError(errno.ENOSPC, "No space"))
    assert line == (
        f"{tmp_path}/checkpoint.pt: cannot write the checkpoint at 60 frames (No space); no "
        "checkpoint was written before this one: free space and train again"
    )


def test_help_config_into_a_closed_pipe(tmp_path: Path) -> None:
    """`pegrl train --help-config | head`: the reader closes the pipe before pegrl writes
    (here at once), and pegrl stops quietly with 141 (128 + SIGPIPE), no BrokenPipeError."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "pegrl", "train", "--help-config"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path,
    )  # fmt: skip
    proc.stdout.close()  # type: ignore[union-attr]
    err = proc.stderr.read().decode()  # type: ignore[union-attr]
    assert (proc.wait(timeout=60), err) == (141, "")
