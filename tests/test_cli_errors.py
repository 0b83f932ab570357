"""Every bad input a user can type gets one line on stderr naming the value, exit status 2,
no traceback, and nothing written: the real command line (`python -m pegrl`), one process
per case."""

from __future__ import annotations

import ctypes.util
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SMOKE = str(ROOT / "recipes" / "smoke.yaml")


def _pegrl(args: list[str], env: dict[str, str] | None = None, cwd: Path | None = None):
    full = {**os.environ, "PEGRL_PROGRESS": "off", **(env or {})}
    for key, value in list(full.items()):
        if value is None:
            del full[key]
    return subprocess.run(
        [sys.executable, "-m", "pegrl", *args],
        capture_output=True, text=True, timeout=90, env=full, cwd=cwd or ROOT,
    )  # fmt: skip


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, str]:
    """Bad recipe files, a plain file (a folder below it cannot be created, even by root),
    an existing report, a folder of runs."""
    d = tmp_path_factory.mktemp("bad")
    (d / "self.yaml").write_text("base: self.yaml\nseed: 1\n")
    (d / "latin1.yaml").write_bytes("name: caf\xe9\n".encode("latin-1"))
    (d / "empty.yaml").write_text("")
    (d / "plain").write_text("a file, not a folder\n")
    (d / "report.md").write_text("# a report someone wrote\n")
    (d / "runs").mkdir()
    names = {"self": "self.yaml", "latin1": "latin1.yaml", "empty": "empty.yaml",
             "plain": "plain", "report": "report.md", "runs": "runs"}  # fmt: skip
    return {key: str(d / name) for key, name in names.items()}


GUIDE = ["eval", "guide", "--phase", "insert", "--episodes", "1"]
TRAIN = ["train", SMOKE]

# (argv with {file} placeholders, text the one line must contain, extra environment)
CASES = [
    # recipe files
    (["eval", "guide", "--phase", "insert", "--recipe", "{self}"], "loops back", None),
    (["eval", "guide", "--phase", "insert", "--recipe", "{latin1}"], "UTF-8", None),
    (["eval", "guide", "--phase", "insert", "--recipe", "{empty}"], "empty", None),
    (["train", "{empty}", "--runs-dir", "{runs}"], "empty.yaml", None),
    # values
    ([*TRAIN, "sim.physics.cone=foo", "--runs-dir", "{runs}"], "'foo'", None),
    ([*TRAIN, "sim.physics.integrator=foo", "--runs-dir", "{runs}"], "integrator", None),
    ([*GUIDE, "integrator=foo"], "'integrator'", None),
    ([*TRAIN, "train.loss.gamma=2", "--runs-dir", "{runs}"], "gamma", None),
    ([*TRAIN, "train.network.actor_hidden=[]", "--runs-dir", "{runs}"], "actor_hidden", None),
    ([*TRAIN, "sim.contact.solref=[0.02]", "--runs-dir", "{runs}"], "solref", None),
    ([*TRAIN, "sim.contact.friction=nan", "--runs-dir", "{runs}"], "friction", None),
    (
        [*TRAIN, "train.collector.total_frames=100", "--runs-dir", "{runs}"],
        "train.collector.init_random_frames (120)",
        None,
    ),
    # seeds
    ([*GUIDE, "--seed", "-1"], "-1", None),
    (["eval", "pretrained", "--phase", "insert", "--seed", "-1"], "-1", None),
    (["assemble", "--search", "guide", "--insert", "guide", "--seed", "-1"], "-1", None),
    (["render", "guide", "--out", "{runs}/a.mp4", "--seed", "-1"], "-1", None),
    # mistyped flags are not overrides
    ([*TRAIN, "--episode", "3"], "unrecognized arguments: --episode 3", None),
    ([*TRAIN, "--ouput", "x"], "unrecognized arguments: --ouput x", None),
    (["eval", "pretrained", "--phase", "insert", "--episode", "3"], "--episode", None),
    ([*GUIDE, "--epi", "2"], "unrecognized arguments: --epi", None),
    # output paths
    (["render", "guide", "--out", "/proc/x.mp4"], "/proc/x.mp4", None),
    (["render", "guide", "--out", "{runs}"], "is a folder", None),
    (["render", "guide", "--out", "{plain}/x.mp4"], "{plain}/x.mp4", None),
    (["render", "guide", "--out", "{runs}/x.avi"], ".mp4", None),
    (
        ["eval", "guide", "--phase", "insert", "--noise", "gaussian:ft:1", "--out", "{plain}/out"],
        "--out {plain}/out",
        None,
    ),  # fmt: skip
    ([*TRAIN, "--runs-dir", "{plain}/runs"], "{plain}/runs", None),
    (["report", "--runs-dir", "{runs}", "--out", "{plain}/r.md"], "--out {plain}/r.md", None),
    # an empty results folder: the matrix is missing, so an existing report is kept
    (
        ["report", "--results-dir", "{runs}", "--runs-dir", "{runs}", "--out", "{report}"],
        "--force",
        None,
    ),  # fmt: skip
    (["report", "--runs-dir", "{plain}/none", "--out", "{runs}/r.md"], "--runs-dir", None),
    # rendering backends that cannot work here
    (
        ["render", "guide", "--out", "{runs}/a.mp4"],
        "MUJOCO_GL=glfw",
        {"MUJOCO_GL": "glfw", "DISPLAY": None, "WAYLAND_DISPLAY": None},
    ),
    # sources and recipes
    (["eval", "pretrained"], "--phase", None),
    (["eval", "models/insert", "--recipe", SMOKE], "--recipe", None),
    (
        ["assemble", "--search", "pretrained", "--insert", "pretrained", "--recipe", SMOKE],
        "no policy here is 'guide'",
        None,
    ),  # fmt: skip
    (["eval", "models/insert", "train.network.actor_hidden=[8]"], "train.network", None),
]
if ctypes.util.find_library("OSMesa") is None:
    CASES.append(
        (
            ["render", "guide", "--out", "{runs}/a.mp4"],
            "MUJOCO_GL=osmesa",
            {"MUJOCO_GL": "osmesa"},
        )  # fmt: skip
    )


def _case_id(case: tuple) -> str:
    argv, _, env = case
    prefix = " ".join(f"{k}={v}" for k, v in (env or {}).items() if v is not None)
    return " ".join([prefix, *argv]).strip().replace(SMOKE, "smoke.yaml")


@pytest.mark.parametrize(("argv", "named", "env"), CASES, ids=[_case_id(c) for c in CASES])
def test_bad_input_is_one_line_naming_the_value(files, argv, named, env):
    args = [a.format(**files) for a in argv]
    before = sorted(Path(files["runs"]).rglob("*"))
    proc = _pegrl(args, env)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, (args, proc.stderr[-2000:])
    assert len(lines) == 1 and lines[0].startswith("pegrl"), (args, proc.stderr[-2000:])
    assert ": error: " in lines[0] and named.format(**files) in lines[0], (args, lines)
    assert proc.stdout == ""
    assert sorted(Path(files["runs"]).rglob("*")) == before  # nothing written
    assert Path(files["report"]).read_text() == "# a report someone wrote\n"


def test_report_replaces_an_existing_file_with_force(files, tmp_path):
    out = tmp_path / "report.md"
    out.write_text("old\n")
    empty = ["--results-dir", files["runs"], "--runs-dir", files["runs"]]
    proc = _pegrl(["report", *empty, "--out", str(out), "--force"])
    assert proc.returncode == 0, proc.stderr
    assert out.read_text() != "old\n" and out.read_text().startswith("#")


def test_dm_control_before_pegrl_is_explained_not_a_segfault(tmp_path):
    """With MUJOCO_GL=egl, importing triton after dm_control has loaded EGL kills the
    process (SIGSEGV, no message); pegrl now says what to do instead, or runs without
    triton when asked."""
    script = tmp_path / "user_script.py"
    if importlib.util.find_spec("triton") is None:
        pytest.skip("a torch without triton has no such trap")
    script.write_text(
        "from dm_control import mujoco  # noqa\nimport pegrl\n"
        "from pegrl.envs.factory import make_env  # torch._dynamo: triton\nprint('imported')\n"
    )
    env = {**os.environ, "MUJOCO_GL": "egl"}
    env.pop("PEGRL_BLOCK_TRITON", None)
    proc = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=90, env=env
    )
    assert proc.returncode == 1, (proc.returncode, proc.stderr[-2000:])  # not -11 (SIGSEGV)
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: pegrl: dm_control has loaded EGL"), last
    assert "import pegrl before dm_control" in last
    blocked = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=90,
        env={**env, "PEGRL_BLOCK_TRITON": "1"},
    )  # fmt: skip
    assert blocked.returncode == 0 and blocked.stdout.strip() == "imported", blocked.stderr
