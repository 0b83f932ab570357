"""Atomic file writes: a crash never leaves a half-written checkpoint or result.

The temp file of a write is `mkstemp`'s, which creates it mode 0600; the written file gets
the mode an ordinary `open(path, "w")` would give it, 0666 less the process umask (0644
under the usual umask 022), so that results a run writes are readable by the others who
read ordinary files of that folder.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from pathlib import Path
from typing import Any

from pegrl.errors import PegrlError


def current_umask() -> int:
    """The process umask, read without changing it where Linux tells it (/proc), else by
    setting and restoring it."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def file_mode() -> int:
    """The mode of a newly created ordinary file: 0666 & ~umask."""
    return 0o666 & ~current_umask()


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write `data` to a temp file in the same folder, fsync, then rename over `path`
    (mode `file_mode()`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            os.fchmod(fh.fileno(), file_mode())
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def replace_text(path: Path, text: str, volatile: re.Pattern[str] | None = None) -> bool:
    """Write `text` to `path` atomically unless `path` already holds it, or holds it but for
    what `volatile` matches (a build date, the machine that built it): a rebuild that changes
    nothing else leaves a committed file untouched. True when the file was written."""
    path = Path(path)
    try:
        old = path.read_text()
    except (OSError, UnicodeDecodeError):
        old = None
    if old is not None:
        if old == text:
            return False
        if volatile is not None and volatile.sub("", old) == volatile.sub("", text):
            return False
    atomic_write_text(path, text)
    return True


def atomic_write_json(path: Path, obj: Any) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=True) + "\n")


# --------------------------------------------------------------------------------------
# Output paths: checked before any work, so a bad output path is one line, not a
# traceback at the end of an evaluation or a video.
# --------------------------------------------------------------------------------------


def _probe(folder: Path, flag: str, value: Any) -> None:
    """Create and remove a file in `folder` (the one check that also holds for root and
    for read-only file systems)."""
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".pegrl-probe-")
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise PegrlError(f"{flag} {value}: cannot write in {folder} ({exc.strerror})") from None


def writable_dir(path: str | Path, flag: str, value: Any = None) -> Path:
    """`path` as a folder pegrl can write in: created if missing; a one-line `PegrlError`
    naming `flag` and its value (default: `path`) when it is a file or cannot be created or
    written."""
    folder = Path(path)
    value = path if value is None else value
    if folder.exists() and not folder.is_dir():
        raise PegrlError(f"{flag} {value}: {folder} exists and is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PegrlError(f"{flag} {value}: cannot create {folder} ({exc.strerror})") from None
    _probe(folder, flag, value)
    return folder


def writable_file(
    path: str | Path, flag: str, *, force: bool | None = None, suffix: str | None = None
) -> Path:
    """`path` as a file pegrl can write: not a folder, with the `suffix` given, in a folder
    that can be created and written; `force=False` refuses an existing file (the user's
    result is never replaced without `--force`). One-line `PegrlError`s naming the value."""
    out = Path(path)
    if out.is_dir():
        raise PegrlError(f"{flag} {path}: is a folder, expected a file")
    if suffix is not None and out.suffix.lower() != suffix:
        raise PegrlError(f"{flag} {path}: expected a {suffix} file name")
    if force is False and out.exists():
        raise PegrlError(f"{flag} {path}: exists; pass --force to replace it")
    writable_dir(out.parent, flag, path)
    return out


ABSOLUTE_PATH = re.compile(r"(?<![\w.:/~>\]}*-])/(?:[\w.+-]+/)+[\w.+-]*")
"""An absolute POSIX path in running text (`/work/x/runs/a`), not a URL's `//host/...`, a
unit (`N/m`) or a relative path (`runs/a`)."""


def portable_path(path: str | Path) -> str:
    """How a results file records `path`: relative to the working directory (the project,
    where every command runs) when it lies inside it, else its last two parts after
    `.../` (`/tmp/tmp.x/runs/a` -> `.../runs/a`), so that no committed result names the
    machine that wrote it. A relative path is kept as it is."""
    p = Path(path)
    if not p.is_absolute():
        return str(path)
    cwd = Path.cwd()
    for named, root in ((Path(os.path.abspath(p)), cwd), (p.resolve(), cwd.resolve())):
        if named.is_relative_to(root):  # as named first (a link), then as resolved
            return str(named.relative_to(root))
    return ".../" + "/".join(p.parts[-2:])


def portable_text(text: str) -> str:
    """`text` (a command line, a label) with every absolute path in it `portable_path`'d."""
    return ABSOLUTE_PATH.sub(lambda m: portable_path(m.group(0)), text)
