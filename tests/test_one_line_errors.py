"""Tracebacks turned into one line: a full disk in the checkpoint writer, `--help-config`
into a pipe closed early; and values that would exhaust the machine refused before work."""

from __future__ import annotations

import errno
import subprocess
import sys
from pathlib import Path

import pytest

from pegrl.cli import main

ROOT = Path(__file__).resolve().parent.parent
SMOKE = str(ROOT / "recipes" / "smoke.yaml")


def test_full_disk_at_a_checkpoint_is_one_line(monkeypatch, capsys, tmp_path: Path) -> None:
    """The second checkpoint hits ENOSPC: one line saying the first is intact, exit 2."""
    import pegrl.runs.folder as folder

    real, calls = folder.atomic_write_bytes, []

    def second_fails(path, data):
        calls.append(path)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(path, data)

    monkeypatch.setattr(folder, "atomic_write_bytes", second_fails)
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


@pytest.mark.parametrize(
    ("argv", "line"),
    [
        (["render", "guide", "--width", "8000", "--height", "8000"],
         "pegrl: error: video size 8000x8000 is over the limit of 3840 pixels a side and "
         "8,294,400 pixels a frame (3840x2160)"),
        (["render", "guide", "--width", "3840", "--height", "3840"],
         "pegrl: error: video size 3840x3840 is over the limit of 3840 pixels a side and "
         "8,294,400 pixels a frame (3840x2160)"),
        (["render", "guide", "--width", "641"],
         "pegrl: error: video size must be even and >= 16 pixels, got 641x480"),
        (["render", "guide", "--fps", "1000"], "pegrl: error: fps must be in [1, 240], got 1000"),
        (["eval", "guide", "--phase", "insert", "--episodes", "1000000"],
         "pegrl eval: error: argument --episodes: must be <= 100,000, got 1,000,000"),
        (["assemble", "--episodes", "100001"],
         "pegrl assemble: error: argument --episodes: must be <= 100,000, got 100,001"),
        (["bench", "inference", "--steps", "100000000"],
         "pegrl bench: error: argument --steps: must be <= 1,000,000, got 100,000,000"),
    ],
)  # fmt: skip
def test_values_that_would_exhaust_the_machine(argv, line, capsys, tmp_path: Path) -> None:
    out = tmp_path / "v.mp4"
    assert _status([*argv, "--out", str(out)] if argv[0] == "render" else argv) == 2
    assert capsys.readouterr().err == line + "\n"
    assert not out.exists()


def _status(argv: list[str]) -> int | str | None:
    """`pegrl ARGV`'s exit status, argparse's own exit included."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def test_any_full_disk_write_is_one_line(monkeypatch, capsys) -> None:
    """A write the disk refuses anywhere else (metrics, results, a report): one line."""
    import pegrl.commands.plot as plot

    def full(args):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(plot, "run", full)
    assert main(["plot", "runs/x"]) == 2
    assert capsys.readouterr().err == (
        "pegrl: error: the disk is full (No space left on device): free space and run the "
        "command again (a training run continues from its last checkpoint, which a full disk "
        "leaves intact, with `pegrl train --resume RUN`)\n"
    )
