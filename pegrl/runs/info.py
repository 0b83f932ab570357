"""What a run ran on, and where two runs differ (`pegrl runs diff A B`).

Each training session of a run (the fresh start and every `--resume`) appends one record to
`run.yaml` beside `config.yaml`: the recipe's hash, the commit and the dirty state of the
code, the package versions, the CPU and the thread counts in effect. A run trained on two
machines therefore shows both. `config.yaml` stays a plain recipe, which every reader
(`--resume`, `pegrl eval`, `pegrl render`, the report, `pegrl train runs/<name>/config.yaml`)
loads as it is; its first line names `run.yaml` and the recipe's hash.

Why the record: the same seed gives different training on two machines when the code, a
package, the CPU's floating-point paths (MKL and ATen pick kernels per CPU) or a thread count
differ, and after the fact only what the run wrote down can tell which. `diff_runs` puts
two runs side by side: recipe keys, environment keys, and the first (step, key) of
metrics.csv at which their learning parts.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import platform
import subprocess
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml

from pegrl.config import RecipeConfig, to_dict
from pegrl.errors import PegrlError
from pegrl.io import atomic_write_text
from pegrl.runs.folder import CONFIG_FILE, METRICS_FILE, flatten, git_commit

RUN_FILE = "run.yaml"
PACKAGES = ("pegrl", "torch", "torchrl", "tensordict", "mujoco", "dm-control", "numpy")
"""The distributions whose versions a session records (python's own is recorded too)."""
VOLATILE_KEYS = ("started",)
"""Session keys that differ between any two sessions and say nothing about the outcome."""
MACHINE_METRICS = ("time/",)
"""metrics.csv namespaces that measure the machine (wall times, speeds), not the learning:
left out of the divergence walk."""


# --------------------------------------------------------------------------------------
# What a session records
# --------------------------------------------------------------------------------------


def recipe_hash(cfg: RecipeConfig) -> str:
    """sha256 of the resolved recipe as canonical JSON (sorted keys), without its `name`:
    the name is a label, so one recipe trained under two names has one hash."""
    data = to_dict(cfg)
    data.pop("name", None)
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _git(repo: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=repo, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def dirty_state(repo: Path | None = None) -> dict[str, Any] | None:
    """The tracked files that differ from HEAD and the sha256 of `git diff HEAD` (two trees
    dirty in the same files but differently have different hashes); None outside a git
    checkout (an installed wheel)."""
    repo = repo or Path(__file__).resolve().parents[2]
    names = _git(repo, "diff", "--name-only", "HEAD", "--")
    if names is None:
        return None
    files = sorted(n for n in names.splitlines() if n)
    diff = _git(repo, "diff", "HEAD", "--") if files else ""
    return {
        "files": files,
        "diff_sha256": hashlib.sha256((diff or "").encode()).hexdigest() if files else None,
    }


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo), else what `platform` says."""
    try:
        for line in Path("/proc/cpuinfo").read_text(errors="replace").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def package_versions() -> dict[str, str | None]:
    """Installed versions of `PACKAGES` (None for one not installed) and python's."""
    out: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    out["python"] = platform.python_version()
    return out


def environment(cfg: RecipeConfig) -> dict[str, Any]:
    """What this process runs on: the session record without its start time and frames."""
    # Here, not at the top: `pegrl runs diff` reads run folders through this module
    # without loading torch.
    import torch

    try:
        affinity = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        affinity = os.cpu_count()
    env_threads = {
        k: os.environ[k]
        for k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "ATEN_CPU_CAPABILITY",
                  "MKL_ENABLE_INSTRUCTIONS", "MKL_CBWR")
        if k in os.environ
    }  # fmt: skip
    return {
        "recipe_sha256": recipe_hash(cfg),
        "commit": git_commit(),
        "dirty": dirty_state(),
        "packages": package_versions(),
        "platform": platform.platform(),
        "cpu": {
            "model": cpu_model(),
            "cores": os.cpu_count(),
            "usable": affinity,
            # the vector kernels ATen dispatches to on this CPU (AVX2, AVX512, ...)
            "capability": torch.backends.cpu.get_cpu_capability(),
        },
        "threads": {
            "torch_intra_op": torch.get_num_threads(),
            "torch_inter_op": torch.get_num_interop_threads(),
            "train": cfg.train.threads,
            "pretrain": cfg.train.pretrain.threads,
            "eval": cfg.train.eval.threads,
            "env": env_threads,
        },
    }


def save_run_config(cfg: RecipeConfig, run_dir: str | Path) -> None:
    """Write `config.yaml` (the resolved recipe, atomic) with a first comment line naming
    the recipe's hash and `run.yaml`; the comment leaves it a recipe any reader loads."""
    header = (
        f"# pegrl run recipe (sha256 {recipe_hash(cfg)} without the name); what each "
        f"training session ran on: {RUN_FILE}\n"
    )
    body = yaml.safe_dump(to_dict(cfg), sort_keys=False)
    atomic_write_text(Path(run_dir) / CONFIG_FILE, header + body)


def read_sessions(run_dir: str | Path) -> list[dict[str, Any]]:
    """The session records of a run (empty for a run made before they were kept)."""
    path = Path(run_dir) / RUN_FILE
    if not path.is_file():
        return []
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (yaml.YAMLError, UnicodeDecodeError):
        raise PegrlError(f"{path}: not a pegrl run record (unreadable YAML)") from None
    sessions = data.get("sessions") if isinstance(data, dict) else None
    if not isinstance(sessions, list):
        raise PegrlError(f"{path}: not a pegrl run record (no sessions list)")
    return sessions


def record_session(run_dir: str | Path, cfg: RecipeConfig, frames: int) -> dict[str, Any]:
    """Append this session's record (`environment` with its UTC start time and the frames
    the run had when it started) to `run_dir/run.yaml` (rewritten atomically); returns it."""
    run_dir = Path(run_dir)
    record = {
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "frames": int(frames),
        **environment(cfg),
    }
    sessions = [*read_sessions(run_dir), record]
    text = (
        "# What each training session of this run ran on (pegrl.runs.info); the recipe is "
        f"{CONFIG_FILE}.\n" + yaml.safe_dump({"sessions": sessions}, sort_keys=False)
    )
    atomic_write_text(run_dir / RUN_FILE, text)
    return record


# --------------------------------------------------------------------------------------
# Two runs side by side
# --------------------------------------------------------------------------------------


@dataclass
class Divergence:
    """The first metrics row at which two runs part (a value None: that run has no row)."""

    step: int
    key: str
    a: float | None
    b: float | None

    @property
    def relative(self) -> float | None:
        """|a - b| / max(|a|, |b|), or None where a row is missing or a value is NaN."""
        if self.a is None or self.b is None or math.isnan(self.a) or math.isnan(self.b):
            return None
        scale = max(abs(self.a), abs(self.b))
        return 0.0 if scale == 0 else abs(self.a - self.b) / scale


@dataclass
class RunsDiff:
    """What `diff_runs` found; each difference is `(dotted key, value in A, value in B)`."""

    a: Path
    b: Path
    recipe: list[tuple[str, Any, Any]] = field(default_factory=list)
    environment: list[tuple[str, Any, Any]] = field(default_factory=list)
    sessions: tuple[int, int] = (0, 0)
    rows_compared: int = 0
    """metrics rows (step, key) equal in both runs before the divergence (or in all)."""
    last_steps: tuple[int | None, int | None] = (None, None)
    divergence: Divergence | None = None
    rtol: float = 0.0

    def to_json(self) -> dict[str, Any]:
        div = self.divergence
        return {
            "a": str(self.a),
            "b": str(self.b),
            "recipe": [{"key": k, "a": x, "b": y} for k, x, y in self.recipe],
            "environment": [{"key": k, "a": x, "b": y} for k, x, y in self.environment],
            "sessions": list(self.sessions),
            "metrics": {
                "rtol": self.rtol,
                "rows_compared": self.rows_compared,
                "last_steps": list(self.last_steps),
                "divergence": None
                if div is None
                else {
                    "step": div.step,
                    "key": div.key,
                    "a": div.a,
                    "b": div.b,
                    "relative": div.relative,
                },
            },  # fmt: skip
        }


def _side_by_side(a: Mapping[str, Any], b: Mapping[str, Any]) -> list[tuple[str, Any, Any]]:
    fa, fb = flatten(a), flatten(b)
    keys = list(fa) + [k for k in fb if k not in fa]
    return [(k, fa.get(k), fb.get(k)) for k in keys if fa.get(k) != fb.get(k)]


def _require_run(path: str | Path) -> Path:
    path = Path(path)
    if not path.is_dir():
        raise PegrlError(f"{path}: no such run folder")
    if not (path / CONFIG_FILE).is_file():
        raise PegrlError(f"{path}: not a pegrl run folder (no {CONFIG_FILE})")
    return path


def _recipe_tree(path: Path) -> dict[str, Any]:
    try:
        data = yaml.safe_load((path / CONFIG_FILE).read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError):
        raise PegrlError(f"{path / CONFIG_FILE}: unreadable YAML") from None
    return data if isinstance(data, dict) else {}


def _metric_rows(path: Path) -> dict[tuple[int, str, int], float]:
    """metrics.csv as {(step, key, occurrence): value}, without the machine's namespaces;
    `occurrence` counts a key logged twice at one step (a resume's repeated row)."""
    file = path / METRICS_FILE
    if not file.is_file():
        return {}
    rows: dict[tuple[int, str, int], float] = {}
    seen: dict[tuple[int, str], int] = {}
    with file.open(newline="") as fh:
        for row in csv.DictReader(fh):
            key = row.get("key") or ""
            if key.startswith(MACHINE_METRICS):
                continue
            try:
                step, value = int(row["step"]), float(row["value"])
            except (KeyError, TypeError, ValueError):
                continue  # a torn last line
            n = seen.get((step, key), 0)
            seen[(step, key)] = n + 1
            rows[(step, key, n)] = value
    return rows


def _same(x: float, y: float, rtol: float) -> bool:
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    return x == y or abs(x - y) <= rtol * max(abs(x), abs(y))


def first_divergence(
    a: Mapping[tuple[int, str, int], float],
    b: Mapping[tuple[int, str, int], float],
    rtol: float = 0.0,
) -> tuple[int, Divergence | None]:
    """Walk the rows of both runs in (step, key) order up to the last step both reached;
    returns how many rows agreed before the first that differs beyond `rtol` (or exists in
    one run only), and that row (None: all agreed)."""
    if not a or not b:
        return 0, None
    last = min(max(k[0] for k in a), max(k[0] for k in b))
    keys = sorted(k for k in set(a) | set(b) if k[0] <= last)
    compared = 0
    for k in keys:
        x, y = a.get(k), b.get(k)
        if x is None or y is None or not _same(x, y, rtol):
            return compared, Divergence(k[0], k[1], x, y)
        compared += 1
    return compared, None


def diff_runs(a: str | Path, b: str | Path, rtol: float = 0.0) -> RunsDiff:
    """Where runs `a` and `b` differ: their recipes (dotted keys), their recorded
    environments (session by session, start times left out; a session one run has and the
    other has not is one entry, `sessionN`, with the frames it started from) and their
    metrics (the first divergence beyond `rtol`, relative; 0 is exact)."""
    if rtol < 0 or not math.isfinite(rtol):
        raise PegrlError(f"--rtol {rtol} must be a finite number >= 0")
    pa, pb = _require_run(a), _require_run(b)
    out = RunsDiff(pa, pb, rtol=rtol)
    out.recipe = _side_by_side(_recipe_tree(pa), _recipe_tree(pb))
    sa, sb = read_sessions(pa), read_sessions(pb)
    out.sessions = (len(sa), len(sb))
    for i in range(max(len(sa), len(sb))):
        prefix = f"session{i + 1}." if max(len(sa), len(sb)) > 1 else ""
        if i >= min(len(sa), len(sb)):  # one line for a session the other run did not have
            extra = (sa if i < len(sa) else sb)[i]
            held = f"from {extra.get('frames', '?')} frames"
            pair = ("none", held) if i >= len(sa) else (held, "none")
            out.environment.append((prefix[:-1], *pair))
            continue
        ea = {k: v for k, v in sa[i].items() if k not in VOLATILE_KEYS}
        eb = {k: v for k, v in sb[i].items() if k not in VOLATILE_KEYS}
        out.environment += [(prefix + k, x, y) for k, x, y in _side_by_side(ea, eb)]
    ma, mb = _metric_rows(pa), _metric_rows(pb)
    out.last_steps = (
        max((k[0] for k in ma), default=None),
        max((k[0] for k in mb), default=None),
    )
    out.rows_compared, out.divergence = first_divergence(ma, mb, rtol)
    return out
