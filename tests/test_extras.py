"""With an optional package missing (hidden here with `sys.modules[name] = None`, which
makes `import name` fail as if it were not installed), each optional feature ends in one line
naming the `pip install 'pegrl[EXTRA]'` that fixes it, with no folder or file left behind."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from pegrl.cli import main

ROOT = Path(__file__).resolve().parent.parent
SMOKE = str(ROOT / "recipes" / "smoke.yaml")


def _hide(monkeypatch: pytest.MonkeyPatch, *names: str) -> None:
    for name in names:
        monkeypatch.setitem(sys.modules, name, None)


def _one_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    return err.rstrip("\n")


def test_missing_lists_only_the_hidden_package(monkeypatch: pytest.MonkeyPatch) -> None:
    from pegrl.core.extras import missing

    _hide(monkeypatch, "onnx")
    assert missing("onnx", "json", "no_such_package_pegrl") == ["onnx", "no_such_package_pegrl"]


def test_onnx_export_without_onnx(monkeypatch, capsys, tmp_path: Path) -> None:
    _hide(monkeypatch, "onnx")
    out = tmp_path / "onnx"
    argv = ["export", "pretrained", "--phase", "insert", "--format", "onnx", "--out", str(out)]
    assert main(argv) == 2
    assert _one_line(capsys) == (
        "pegrl: error: pegrl export --format onnx needs the onnx package: "
        "pip install 'pegrl[export]'"
    )
    assert not out.exists()


def test_onnx_export_library_checks_before_the_folder(monkeypatch, tmp_path: Path) -> None:
    from pegrl.errors import PegrlError
    from pegrl.policies.formats import export_policy

    _hide(monkeypatch, "onnx")
    with pytest.raises(PegrlError, match=r"pip install 'pegrl\[export\]'"):
        export_policy("pretrained", tmp_path / "out", "onnx", phase="insert")
    assert not (tmp_path / "out").exists()


def test_bench_inference_without_onnxruntime(monkeypatch, capsys) -> None:
    _hide(monkeypatch, "onnxruntime")
    assert main(["bench", "inference", "--steps", "5"]) == 2
    assert _one_line(capsys) == (
        "pegrl: error: pegrl bench inference needs the onnxruntime package: "
        "pip install 'pegrl[export]'"
    )


def test_import_gym_without_gymnasium_names_the_extra() -> None:
    code = "import sys; sys.modules['gymnasium'] = None; import pegrl.gym"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)  # fmt: skip
    assert done.returncode == 1
    assert done.stderr.splitlines()[-1] == (
        "ModuleNotFoundError: pegrl.gym needs the gymnasium package: pip install 'pegrl[gym]'"
    )


@pytest.mark.parametrize(
    ("override", "package", "extra"),
    [
        ("train.logger.backend=tensorboard", "tensorboard", "tensorboard"),
        ("train.collector.backend=ray", "ray", "ray"),
    ],
)
def test_train_without_the_backend_package_leaves_no_run_folder(
    monkeypatch, capsys, tmp_path: Path, override: str, package: str, extra: str
) -> None:
    _hide(monkeypatch, package)
    runs = tmp_path / "runs"
    argv = ["train", SMOKE, override, "train.collector.workers=1", "--runs-dir", str(runs)]
    assert main(argv) == 2
    assert _one_line(capsys) == (
        f"pegrl: error: {override} needs the {package} package: pip install 'pegrl[{extra}]'"
    )
    assert not runs.exists()


def test_library_train_and_resume_check_before_writing(monkeypatch, tmp_path, tiny_recipe):
    """`pegrl.train.train` (what `pegrl seeds` and `pegrl ablations` call) refuses before the
    folder exists; `resume` of a run on that backend before its config.yaml changes."""
    from pegrl.errors import PegrlError
    from pegrl.runs.info import save_run_config
    from pegrl.train import resume, train

    _hide(monkeypatch, "tensorboard")
    cfg = tiny_recipe(["train.logger.backend=tensorboard", "name=tb"])
    with pytest.raises(PegrlError, match="needs the tensorboard package"):
        train(cfg, tmp_path / "runs")
    assert not (tmp_path / "runs").exists()
    run_dir = tmp_path / "old" / "tb"
    run_dir.mkdir(parents=True)
    save_run_config(cfg, run_dir)
    before = (run_dir / "config.yaml").read_bytes()
    with pytest.raises(PegrlError, match=r"pip install 'pegrl\[tensorboard\]'"):
        resume(run_dir, overrides=["train.collector.total_frames=2400"])
    assert (run_dir / "config.yaml").read_bytes() == before
    assert sorted(p.name for p in run_dir.iterdir()) == [".lock", "config.yaml"]  # its lock


def test_extras_match_pyproject_and_readme() -> None:
    """Every optional package's extra exists in pyproject.toml and lists it; the README's
    table of extras names exactly pyproject's (less `dev`)."""
    import re
    import tomllib

    from pegrl.core.extras import EXTRAS

    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"
    ]
    for module, extra in EXTRAS.items():
        names = [re.split(r"[=<>\[ ]", req)[0].replace("-", "_") for req in declared[extra]]
        assert module in names, (module, extra)
    readme = (ROOT / "README.md").read_text()
    listed = re.findall(r"^\| `(\w+)` \| ", readme, re.M)
    assert (
        sorted(listed) == sorted(set(declared) - {"dev"}) == ["export", "gym", "ray", "tensorboard"]
    )


@pytest.mark.parametrize(
    "argv",
    [
        ["eval", "guide", "--phase", "insert", "--episodes", "2", "--noise", "gaussian:force:1"],
        ["grid", "run", "guide", "recipes/grids/nominal.yaml", "--phase", "insert"],
    ],
)
def test_ray_dispatch_without_ray_leaves_no_folder(monkeypatch, capsys, tmp_path, argv) -> None:
    _hide(monkeypatch, "ray")
    out = tmp_path / "out"
    assert main([*argv, "--ray", "local", "--out", str(out)]) == 2
    assert (
        _one_line(capsys) == "pegrl: error: --ray needs the ray package: pip install 'pegrl[ray]'"
    )
    assert not out.exists()
