"""pegrl.evaluation.robustness: noise-spec parsing, settings, and a short guide robustness eval."""

from __future__ import annotations

import json

import pytest

from pegrl.cli import main
from pegrl.config import load_recipe
from pegrl.errors import PegrlError
from pegrl.evaluation.robustness import (
    TRACE_HEADER,
    build_settings,
    parse_noise_setting,
    parse_noise_spec,
    parse_noise_sweep,
    read_trace,
    setting_recipe,
)
from pegrl.sim.phases import AbortReason

SMOKE = "recipes/smoke.yaml"


@pytest.mark.parametrize(
    ("text", "keys", "level"),
    [
        ("gaussian:force:1", ["env.force_noise.gaussian_std"], 1.0),
        ("bias:torque:-0.05", ["env.torque_noise.bias"], -0.05),  # a bias may be negative
        ("uniform:control:0.1", ["env.action_noise.uniform_half_width"], 0.1),
        ("bias:ft:-0.5", ["env.force_noise.bias", "env.torque_noise.bias"], -0.5),  # both
        ("bias:control:2e-2", ["env.action_noise.bias"], 0.02),
        (" gaussian : control : 0 ", ["env.action_noise.gaussian_std"], 0.0),
    ],
)
def test_parse_good_specs(text, keys, level):
    spec = parse_noise_spec(text)
    assert list(spec.keys) == keys
    assert spec.level == pytest.approx(level)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("gaussian", "must look like KIND:TARGET:LEVEL"),
        ("gaussian:ft", "must look like KIND:TARGET:LEVEL"),
        ("gaussian:ft:1:2", "must look like KIND:TARGET:LEVEL"),
        ("gauss:ft:1", "unknown kind 'gauss'"),
        ("gaussian:wrench:1", "unknown target 'wrench'"),
        ("gaussian:ft:abc", "level 'abc' is not a number"),
        ("gaussian:ft:nan", "must be finite"),
        ("uniform:control:-0.1", "uniform level must be >= 0"),
    ],
)
def test_parse_bad_specs_name_the_spec(text, fragment):
    with pytest.raises(PegrlError) as info:
        parse_noise_spec(text)
    msg = str(info.value)
    assert fragment in msg and repr(text) in msg and "\n" not in msg


def test_settings_sweep_and_dedup():
    assert [s.level for s in parse_noise_sweep("gaussian:ft:0,1,2,5")[0].specs] == [0.0]
    assert [s.specs[0].level for s in parse_noise_sweep("gaussian:ft:0,1,2,5")] == [0, 1, 2, 5]
    with pytest.raises(PegrlError, match="not a number"):
        parse_noise_sweep("gaussian:ft:1,,2")
    combo = parse_noise_setting("gaussian:ft:1+bias:control:0.1")
    assert combo.label == "gaussian-ft-1+bias-control-0.1"
    assert combo.overrides() == {
        "env.force_noise.gaussian_std": 1.0,
        "env.torque_noise.gaussian_std": 1.0,
        "env.action_noise.bias": 0.1,
    }
    with pytest.raises(PegrlError, match="sets env.force_noise.gaussian_std twice"):
        parse_noise_setting("gaussian:force:1+gaussian:force:2")
    with pytest.raises(PegrlError, match=r"sets env.torque_noise.bias twice"):
        parse_noise_setting("bias:ft:1+bias:torque:0.05")  # ft is force and torque
    apart = parse_noise_setting("bias:force:1+bias:torque:0.05")
    assert apart.overrides() == {"env.force_noise.bias": 1.0, "env.torque_noise.bias": 0.05}
    labels = [
        s.label for s in build_settings(["gaussian:ft:1"], ["gaussian:ft:0,1,2", "bias:ft:0.5"])
    ]
    # none first, the sweep's 0 is none and its 1 the --noise setting: both dropped
    assert labels == ["none", "gaussian-ft-1", "gaussian-ft-2", "bias-ft-0.5"]


def test_setting_recipe_zeroes_then_sets(tiny_recipe):
    cfg = load_recipe(
        SMOKE,
        [
            "env.force_noise.bias=3.0",
            "env.torque_noise.bias=0.1",
            "env.action_noise.gaussian_std=0.2",
        ],
    )
    out = setting_recipe(cfg, parse_noise_setting("uniform:force:0.5"))
    assert out.env.force_noise.uniform_half_width == 0.5
    assert out.env.torque_noise.uniform_half_width == 0.0  # force only
    assert out.env.force_noise.bias == out.env.torque_noise.bias == 0.0
    assert out.env.action_noise.gaussian_std == 0.0
    assert cfg.env.force_noise.bias == 3.0  # the input is not modified
    no_action = tiny_recipe(["env.transforms=[scale]"])
    with pytest.raises(PegrlError, match="needs 'action_noise' in env.transforms"):
        setting_recipe(no_action, parse_noise_setting("gaussian:control:0.1"))


def test_cli_bad_spec_is_one_line(capsys):
    assert main(["eval", SMOKE, "--guide", "--noise", "gaussian:torques:1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "gaussian:torques:1" in err and "unknown target" in err
    assert main(["eval", SMOKE, "--noise", "gaussian:ft:1"]) == 2  # a recipe needs --guide
    assert "needs --guide" in capsys.readouterr().err


def test_guide_robustness_eval_writes_traces(tmp_path, capsys):
    out = tmp_path / "guide"
    argv = [
        "eval", SMOKE, "--guide", "--episodes", "2", "--set", "insert.max_steps=15",
        "--noise", "gaussian:ft:2", "--noise-sweep", "uniform:control:0,0.2",
        "--out", str(out), "--json",
    ]  # fmt: skip
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    folder = out / "robustness"
    assert result["policy"] == "guide" and (folder / "guide.json").is_file()
    labels = [s["setting"] for s in result["settings"]]
    assert labels == ["none", "gaussian-ft-2", "uniform-control-0.2"]
    traces = {}
    for s in result["settings"]:
        assert s["episodes"] == 2 and s["max_steps"] == 15
        for key in ("success_rate", "mean_steps", "peak_force_n", "rms_force_n", "truncated"):
            assert key in s
        # abort counts keyed by AbortReason name, like every summary
        assert set(s["aborts"]) <= {r.name for r in AbortReason if r}
        assert s["peak_force_n"] >= s["rms_force_n"] >= 0
        # every episode's peak, the setting's peak their largest (the report's interval)
        assert len(s["episode_peak_force_n"]) == 2
        assert max(s["episode_peak_force_n"]) == s["peak_force_n"]
        path = folder / s["trace"]
        assert path.read_text().splitlines()[0] == ",".join(TRACE_HEADER)
        t = read_trace(path)
        assert 1 <= len(t["step"]) <= 15
        assert t["time_s"][0] == pytest.approx(0.005)  # insert control period
        traces[s["setting"]] = t
    assert result["settings"][1]["noise"][0]["keys"] == [
        "env.force_noise.gaussian_std",
        "env.torque_noise.gaussian_std",
    ]
    # F/T noise changes what the guide sees, hence the true contact forces
    assert list(traces["none"]["fz_n"]) != list(traces["gaussian-ft-2"]["fz_n"])
    # a second call merges by setting into the same JSON
    argv2 = [
        "eval", SMOKE, "--guide", "--episodes", "1", "--set", "insert.max_steps=5",
        "--noise", "bias:ft:1", "--out", str(out), "--json",
    ]  # fmt: skip
    assert main(argv2) == 0
    merged = json.loads((folder / "guide.json").read_text())
    assert [s["setting"] for s in merged["settings"]] == [*labels, "bias-ft-1"]
    assert merged["settings"][0]["episodes"] == 1  # none: replaced by the newer result


def _guide_noise(out, episodes: int, *noise: str, resume: bool = False) -> list[str]:
    """argv of a short guide robustness evaluation of the smoke recipe into `out`."""
    argv = ["eval", SMOKE, "--guide", "--episodes", str(episodes), "--set",
            "insert.max_steps=5", "--noise", *noise, "--out", str(out), "--json"]  # fmt: skip
    return [*argv, "--resume"] if resume else argv


def test_resume_skips_the_settings_done_on_the_same_seeds_and_episodes(tmp_path, capsys):
    folder = tmp_path / "robustness"
    assert main(_guide_noise(tmp_path, 1, "bias:ft:1")) == 0
    capsys.readouterr()
    first = json.loads((folder / "guide.json").read_text())["settings"]
    stamps = {p.name: p.stat().st_mtime_ns for p in folder.glob("*.csv")}
    assert sorted(stamps) == ["guide-bias-ft-1.csv", "guide-none.csv"]

    assert main(_guide_noise(tmp_path, 1, "bias:ft:1", "gaussian:ft:2", resume=True)) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["resumed"] == ["none", "bias-ft-1"]
    assert [s["setting"] for s in result["settings"]] == ["none", "bias-ft-1", "gaussian-ft-2"]
    assert result["settings"][:2] == first  # kept as they were, not evaluated again
    assert {p.name: p.stat().st_mtime_ns for p in folder.glob("guide-[bn]*.csv")} == stamps

    # other episodes: evaluated again, even with --resume
    assert main(_guide_noise(tmp_path, 2, "bias:ft:1", resume=True)) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["resumed"] == []
    assert [s["episodes"] for s in result["settings"]] == [2, 2, 1]  # gaussian-ft-2 kept


def test_an_interrupted_noise_evaluation_keeps_the_settings_it_finished(
    tmp_path, capsys, monkeypatch
):
    import pegrl.evaluation.robustness as robustness

    real = robustness.evaluate_setting

    def interrupted(cfg, setting, **kw):
        if setting.label == "gaussian-ft-2":
            raise KeyboardInterrupt
        return real(cfg, setting, **kw)

    monkeypatch.setattr(robustness, "evaluate_setting", interrupted)
    assert main(_guide_noise(tmp_path, 1, "bias:ft:1", "gaussian:ft:2")) == 130  # Ctrl-C
    kept = json.loads((tmp_path / "robustness" / "guide.json").read_text())["settings"]
    assert [s["setting"] for s in kept] == ["none", "bias-ft-1"]
    monkeypatch.setattr(robustness, "evaluate_setting", real)
    capsys.readouterr()
    assert main(_guide_noise(tmp_path, 1, "bias:ft:1", "gaussian:ft:2", resume=True)) == 0
    assert json.loads(capsys.readouterr().out)["resumed"] == ["none", "bias-ft-1"]


def test_resume_without_a_grid_or_noise_is_refused(capsys):
    assert main(["eval", SMOKE, "--guide", "--episodes", "1", "--resume"]) == 2
    assert "--resume goes with --noise" in capsys.readouterr().err


def test_a_noise_setting_runs_under_the_recipe_eval_threads_and_restores_the_caller_s(
    thread_probe,
    tiny_recipe,
):
    """A noise setting acts under `train.eval.threads` wherever it runs, and leaves the
    caller's thread count as it was (`pegrl eval --noise` with one job runs it in-process)."""
    from pegrl.envs.guide_policy import GuidePolicy
    from pegrl.evaluation.robustness import evaluate_setting

    cfg = tiny_recipe(["insert.max_steps=3", "train.eval.threads=1"])
    policy = thread_probe.wrap(GuidePolicy("insert", cfg))
    figures, _ = evaluate_setting(cfg, parse_noise_setting("bias:force:1"), policy, 1, 5)
    assert figures["episodes"] == 1
    thread_probe.assert_acted_under(1)
