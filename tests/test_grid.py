"""Evaluation grids (`pegrl grid run SRC FILE`): the file and every condition are checked
before any episode runs, a bad one is one line naming it, the policy and the guide play the
same seeds as `pegrl eval`, and a rerun resumes."""

from __future__ import annotations

import dataclasses
import itertools
import json
from pathlib import Path

import pytest

import pegrl.evaluation.grid as grid_module
from pegrl.cli import main
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import evaluate_policy, wilson_interval, wilson_lower_bound
from pegrl.evaluation.grid import GRID_SEED, condition_policies, load_grid
from pegrl.policies.sources import GUIDE, load_policy

SHIPPED_GRID = "recipes/grids/robustness.yaml"
TINY = """\
episodes: 2
seed: 31
conditions:
  - name: nominal
    overrides: []
  - name: friction-0.2
    overrides: {sim.contact.friction: 0.2}
"""
SHORT = "insert.max_steps=12"  # a few steps per episode: the test is about plumbing
FRICTION = ["sim.contact.friction=0.2"]


def _write(tmp_path: Path, text: str, name: str = "grid.yaml") -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_wilson_interval_hand_computed():
    # 8 of 10, z = 1.96: centre 0.8 + 0.19207 = 0.99207, half 1.96 sqrt(0.016 + 0.0096037)
    # = 0.31362, divided by 1 + 0.38415: (0.49016, 0.94332)
    low, high = wilson_interval(8, 10)
    assert (low, high) == (pytest.approx(0.49016, abs=1e-4), pytest.approx(0.94332, abs=1e-4))
    assert low == wilson_lower_bound(8, 10)
    # 0 of 10: (0, z^2 / (n + z^2)) = (0, 3.8415 / 13.8415); 10 of 10: (n / (n + z^2), 1)
    assert wilson_interval(0, 10) == (0.0, pytest.approx(0.27753, abs=1e-4))
    assert wilson_interval(10, 10) == (pytest.approx(0.72247, abs=1e-4), 1.0)
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_shipped_grid_holds_the_issue_conditions():
    grid = load_grid(SHIPPED_GRID)
    assert (grid.episodes, grid.seed) == (100, GRID_SEED)
    nominal = load_grid("recipes/grids/nominal.yaml")  # the nominal bar's 200 episodes
    assert (nominal.episodes, nominal.seed, nominal.conditions[0].name) == (
        200,
        GRID_SEED,
        "nominal",
    )
    policies = dict(condition_policies(grid, load_policy("pretrained", "insert")))
    by_name = {c.name: p.cfg for c, p in policies.items()}
    assert len(by_name) >= 14 and by_name["nominal"].sim.contact.friction == 0.05
    assert [by_name[f"friction-{f}"].sim.contact.friction for f in (0.1, 0.2, 0.3)] == [
        0.1,
        0.2,
        0.3,
    ]
    assert by_name["force-bias+1N"].env.force_noise.bias == 1.0
    assert by_name["force-bias+1N"].env.torque_noise.bias == 0.0  # forces alone
    assert by_name["torque-bias-0.05Nm"].env.torque_noise.bias == -0.05
    assert by_name["torque-bias-0.05Nm"].env.force_noise.bias == 0.0
    assert by_name["tilt-3deg"].insert.start_tilt_deg == 3.0
    assert by_name["lateral-1.5mm"].insert.start_lateral == 0.0015
    # radial clearance = (hole - peg) / 2, in mm
    for name, mm in (("clearance-0.0125mm", 0.0125), ("clearance-0.1mm", 0.1)):
        assert by_name[name].sim.geometry.radial_clearance * 1e3 == pytest.approx(mm, abs=1e-9)
    nominal = by_name["nominal"].sim.holder
    for name, factor in (("holder-x0.5", 0.5), ("holder-x2", 2.0)):
        holder = by_name[name].sim.holder
        assert holder.lateral_stiffness == factor * nominal.lateral_stiffness
        assert holder.angular_stiffness == factor * nominal.angular_stiffness


def test_hard_grid_fixes_each_scene_at_the_training_box_corners():
    """recipes/grids/hard.yaml: the recipe's randomisation off under every condition (the
    file's `overrides`), the 16 corners of recipes/insert.yaml's training box at exactly
    their values, and the levels outside it; on the screening seeds 700000+."""
    grid = load_grid("recipes/grids/hard.yaml")
    assert (grid.episodes, grid.seed, len(grid.conditions)) == (20, 700_000, 26)
    shipped = load_policy("guide", "insert", recipe="recipes/insert.yaml")
    box = shipped.cfg.sim.randomize
    by_name = {c.name: p.cfg for c, p in condition_policies(grid, shipped)}
    nominal = by_name["nominal"].sim.randomize
    assert all(getattr(nominal, f.name) is None for f in dataclasses.fields(nominal))
    corners = set()
    for cfg in by_name.values():
        r = cfg.sim.randomize
        if r.clearance is not None and r.start_tilt_deg is not None and r.start_lateral is not None:
            assert r.friction is None and r.peg_mass is None and r.force_bias is None
            corners.add(
                (cfg.sim.contact.friction, *r.clearance, *r.start_tilt_deg, *r.start_lateral)
            )
    ends = [box.friction, box.clearance, box.start_tilt_deg, box.start_lateral]
    assert corners == set(itertools.product(*ends))  # 2^4 = 16, each a single value
    assert by_name["friction-0.5"].sim.contact.friction == 0.5
    assert by_name["clearance-5um"].sim.randomize.clearance == [5e-6]
    assert by_name["rigid-holder"].sim.holder.compliant is False
    assert by_name["tilt-4deg"].insert.start_tilt_deg == 4.0


def test_grid_overrides_go_under_every_condition(tmp_path):
    """A grid file's `overrides` apply under each condition's own (a condition may set the
    same key again); a bad one is one line naming the file."""
    text = "overrides: [sim.contact.friction=0.3, insert.max_steps=12]\n" + TINY.replace(
        "episodes: 2\n", ""
    )
    grid = load_grid(_write(tmp_path, text))
    by_name = {c.name: p.cfg for c, p in condition_policies(grid, load_policy("guide", "insert"))}
    assert by_name["nominal"].sim.contact.friction == 0.3
    assert by_name["friction-0.2"].sim.contact.friction == 0.2
    assert by_name["nominal"].insert.max_steps == by_name["friction-0.2"].insert.max_steps == 12
    for bad, fragment in (("[x]", "override 'x' must look"), ("3", "must be a list")):
        path = _write(tmp_path, f"overrides: {bad}\n" + TINY, "bad.yaml")
        with pytest.raises(PegrlError, match=fragment) as info:
            load_grid(path)
        assert str(info.value).startswith(f"{path}: overrides")
    path = _write(tmp_path, "overrides: [sim.contact.frction=1]\n" + TINY, "typo.yaml")
    with pytest.raises(PegrlError, match=f"^{path}: overrides: .*frction"):
        condition_policies(load_grid(path), load_policy("guide", "insert"))


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("conditions: [\n", "not valid YAML"),
        ("- nominal\n", "a grid file is a mapping"),
        ("episodes: 3\n", "conditions must be a non-empty list"),
        ("conditions: []\n", "conditions must be a non-empty list"),
        ("conditions: [{name: a}]\nrepeats: 3\n", "unknown key 'repeats'"),
        ("conditions: [{name: a}]\nepisodes: 0\n", "episodes must be an integer >= 1"),
        ("conditions: [{name: a}]\nepisodes: true\n", "episodes must be an integer"),
        ("conditions: [{name: a}]\nseed: -1\n", "seed must be an integer in [0, 2147483648)"),
        ("conditions: [{name: a}]\nseed: 2147483647\nepisodes: 2\n", "pass 2**31"),
        ("conditions: [nominal]\n", "condition 1: a condition is a mapping"),
        ("conditions: [{overrides: []}]\n", "condition 1: needs a name"),
        ("conditions: [{name: a}, {name: a}]\n", "condition 'a': the name is used twice"),
        ("conditions: [{name: a, override: []}]\n", "condition 'a': unknown key 'override'"),
        ("conditions: [{name: a, overrides: 3}]\n", "condition 'a': overrides must be a list"),
        ("conditions: [{name: a, overrides: [x]}]\n", "condition 'a': override 'x' must look"),
    ],
)
def test_bad_grid_file_is_one_line_naming_the_problem(tmp_path, text, fragment):
    path = _write(tmp_path, text)
    with pytest.raises(PegrlError) as info:
        load_grid(path)
    msg = str(info.value)
    assert fragment in msg and path in msg and "\n" not in msg


@pytest.mark.parametrize(
    ("overrides", "fragments"),
    [
        ("[sim.contact.frction=0.2]", ("unknown key", "sim.contact.frction")),
        ("[sim.contact.friction=-0.2]", ("sim.contact.friction must be",)),
        ("[sim.geometry.hole_diameter=0.0249]", ("sim.geometry.peg_diameter",)),
        ("{insert.observation_scale: [1, 1, 1, 1, 1, 1]}", ("insert.observation_scale cannot",)),
        ("{env.transforms: [scale], env.force_noise.bias: 1.0}", ("needs 'sensor_noise'",)),
    ],
)
def test_bad_condition_names_the_file_condition_and_key(tmp_path, overrides, fragments):
    text = f"conditions:\n  - name: nominal\n  - name: bad-one\n    overrides: {overrides}\n"
    grid = load_grid(_write(tmp_path, text))
    with pytest.raises(PegrlError) as info:
        condition_policies(grid, load_policy("pretrained", "insert"))
    msg = str(info.value)
    assert msg.startswith(f"{grid.path}: condition 'bad-one': ") and "\n" not in msg
    assert all(f in msg for f in fragments), msg


def test_cli_checks_every_condition_before_running_any(tmp_path, capsys, monkeypatch):
    played = []
    monkeypatch.setattr(grid_module, "play_cell", lambda *a, **k: played.append(a))
    path = _write(tmp_path, TINY + "  - name: typo\n    overrides: [sim.holder.stifness=1]\n")
    out = tmp_path / "out"
    assert main(["grid", "run", "models/insert", path, "--out", str(out)]) == 2
    *warned, err = capsys.readouterr().err.strip().splitlines()
    # the shipped policy randomises friction: condition friction-0.2 fixes it, and says so
    assert warned == [
        "pegrl: warning: sim.contact.friction=0.2 fixes a quantity the recipe randomises: "
        "sim.randomize.friction (drawn from [0.02, 0.45]) is off for this run"
    ]
    assert err.startswith(f"pegrl: error: {path}: condition 'typo': ")
    assert "sim.holder.stifness" in err
    assert played == [] and not out.exists()  # nothing ran, nothing was written


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        ([], "pegrl grid run needs --out DIR"),
        (["--out", "{out}", "--resume", "--force"], "--resume continues"),
    ],
)
def test_cli_grid_option_errors(tmp_path, capsys, extra, fragment):
    path = _write(tmp_path, TINY)
    extra = [e.replace("{out}", str(tmp_path / "out")) for e in extra]
    assert main(["grid", "run", "models/insert", path, *extra]) == 2
    # beside the warning of condition friction-0.2 (it fixes a randomised friction)
    err = [x for x in capsys.readouterr().err.splitlines() if not x.startswith("pegrl: warning")]
    assert len(err) == 1 and fragment in err[0]
    assert main(["eval", "models/insert", "--resume"]) == 2
    assert "--resume goes with --noise" in capsys.readouterr().err


def test_the_old_grid_command_lines_say_where_grids_went(tmp_path, capsys):
    path = _write(tmp_path, TINY)
    out = str(tmp_path / "out")
    assert main(["eval", "models/insert", "--grid", path, "--out", out]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        f"pegrl: error: grids are their own command now: pegrl grid run models/insert {path} "
        "--out DIR"
    )
    assert main(["results", "grids", f"x={out}", "--out", out]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "pegrl grid merge LABEL=DIR ... --out DIR" in err
    assert not Path(out).exists()


def test_grid_plays_the_policy_and_the_guide_on_eval_seeds_and_resumes(
    tmp_path, capsys, monkeypatch
):
    path = _write(tmp_path, TINY)
    out = tmp_path / "out"
    argv = ["grid", "run", "models/insert", path, "--out", str(out), SHORT]
    assert main(argv) == 0
    result = json.loads((out / "grid.json").read_text())
    assert [c["name"] for c in result["conditions"]] == ["nominal", "friction-0.2"]
    assert (result["episodes"], result["seed"], result["controllers"]) == (
        2,
        31,
        ["policy", "guide"],
    )
    # the command line's override is in the file and in the table's head
    assert result["command_overrides"] == [SHORT]
    assert f"overrides: `{SHORT}`" in (out / "grid.md").read_text()
    # each cell is `pegrl eval` (and `pegrl eval --guide`) of the condition's recipe on
    # seeds 31, 32: the same figures, computed the one way
    shipped = load_policy("models/insert", "insert")
    for condition, overrides in (("nominal", [SHORT]), ("friction-0.2", [SHORT, *FRICTION])):
        moved = shipped.with_overrides(overrides)
        guide = load_policy(GUIDE, "insert", recipe=moved.recipe).module
        cells = next(c for c in result["conditions"] if c["name"] == condition)["results"]
        for controller, module in (("policy", moved.module), ("guide", guide)):
            expected = evaluate_policy(moved.recipe, module, 2, 31, progress=False)
            got = cells[controller]
            for key in ("success_rate", "wilson_low", "peak_force_n", "mean_abs_force_n",
                        "mean_episode_steps", "truncated", "aborts"):  # fmt: skip
                assert got[key] == expected[key], (condition, controller, key)
            low, high = wilson_interval(round(got["success_rate"] * 2), 2)
            assert (got["wilson_low"], got["wilson_high"]) == (low, high)
            assert got["peak_force_mean_n"] <= got["peak_force_n"]
    table = (out / "grid.md").read_text().splitlines()
    assert sum(line.startswith("| nominal |") for line in table) == 2
    assert sum(line.startswith("| friction-0.2 |") for line in table) == 2
    assert (out / "grid.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    capsys.readouterr()

    # a second run neither overwrites nor runs without --resume / --force
    assert main(argv) == 2
    assert "holds grid.json, grid.md, grid.png; pass --resume" in capsys.readouterr().err
    # --resume with a third condition plays only that one (its two cells)
    played = []
    real = grid_module.play_cell

    def spy(cell, *args, **kwargs):
        played.append((cell.policy.cfg.sim.contact.friction, cell.controller))
        return real(cell, *args, **kwargs)

    monkeypatch.setattr(grid_module, "play_cell", spy)
    _write(tmp_path, TINY + "  - name: friction-0.1\n    overrides: [sim.contact.friction=0.1]\n")
    assert main([*argv, "--resume"]) == 0
    assert played == [(0.1, "policy"), (0.1, "guide")]
    resumed = json.loads((out / "grid.json").read_text())
    assert [c["name"] for c in resumed["conditions"]] == ["nominal", "friction-0.2", "friction-0.1"]
    assert resumed["conditions"][:2] == result["conditions"]
    # resuming with other episodes is refused; --force starts again
    assert main([*argv, "--resume", "--episodes", "3"]) == 2
    assert "has episodes 2, this run 3" in capsys.readouterr().err
    # and with other command-line overrides
    assert main([*argv, "--resume", "sim.contact.friction=0.1"]) == 2
    assert "has command_overrides ['insert.max_steps=12'], this run" in capsys.readouterr().err
    assert main([*argv, "--force", "--episodes", "1"]) == 0
    assert json.loads((out / "grid.json").read_text())["episodes"] == 1


def test_grid_of_the_guide_alone(tmp_path):
    # SRC guide: one column, the guide on the recipe given (here the defaults)
    path = _write(tmp_path, "episodes: 1\nconditions: [{name: nominal}]\n")
    out = tmp_path / "guide"
    argv = ["grid", "run", "guide", path, "--phase", "insert", "--out", str(out), SHORT]
    assert main(argv) == 0
    result = json.loads((out / "grid.json").read_text())
    assert result["controllers"] == ["guide"] and result["seed"] == GRID_SEED
    assert set(result["conditions"][0]["results"]) == {"guide"}


def test_grid_of_one_column_plays_it_alone_on_the_same_seeds(tmp_path, capsys, monkeypatch):
    # --controllers policy: the policy column only, the same figures as that column of the
    # full grid (each cell is decided by its seeds), and resuming it as a full grid refused
    path = _write(tmp_path, "episodes: 2\nseed: 31\nconditions: [{name: nominal}]\n")
    played = []
    real = grid_module.play_cell

    def spy(cell, *args, **kwargs):
        played.append(cell.controller)
        return real(cell, *args, **kwargs)

    monkeypatch.setattr(grid_module, "play_cell", spy)
    full, alone = tmp_path / "full", tmp_path / "alone"
    base = ["grid", "run", "models/insert", path, SHORT]
    assert main([*base, "--out", str(full)]) == 0
    # overrides may follow the option (it takes one comma-separated argument)
    assert main(["grid", "run", "models/insert", path, "--out", str(alone),
                 "--controllers", "policy", SHORT]) == 0  # fmt: skip
    assert played == ["policy", "guide", "policy"]
    one = json.loads((alone / "grid.json").read_text())
    both = json.loads((full / "grid.json").read_text())
    assert one["controllers"] == ["policy"]
    assert one["conditions"][0]["results"] == {"policy": both["conditions"][0]["results"]["policy"]}
    assert (
        sum(line.startswith("| nominal |") for line in (alone / "grid.md").read_text().splitlines())
        == 1
    )
    capsys.readouterr()
    assert main([*base, "--out", str(alone), "--resume"]) == 2
    assert "has controllers ['policy'], this run ['policy', 'guide']" in capsys.readouterr().err
    # the guide has no policy column
    argv = ["grid", "run", "guide", path, "--phase", "insert", "--out", str(tmp_path / "g")]
    assert main([*argv, "--controllers", "policy"]) == 2
    assert "--controllers: 'policy' is not a controller of this grid" in capsys.readouterr().err
    assert main([*argv, "--controllers", ","]) == 2
    assert "--controllers: name at least one of guide" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # --controllers is an option of `pegrl grid run` alone
        main(["eval", "models/insert", "--controllers", "policy"])
    assert "unrecognized arguments: --controllers" in capsys.readouterr().err


def _figures(rate: float, steps: float, peak: float) -> dict:
    """One cell's figures as `grid_summary` writes them (what the table and map read)."""
    low, high = wilson_interval(round(rate * 4), 4)
    return {"success_rate": rate, "wilson_low": low, "wilson_high": high,
            "mean_steps": steps, "peak_force_n": peak, "peak_force_mean_n": peak / 2,
            "aborts": {}, "truncated": 0}  # fmt: skip


def _grid_result(source: str, controllers: list[str], cells: dict, seed: int = 31) -> dict:
    return {
        "grid": "g.yaml", "source": source, "phase": "insert", "episodes": 4, "seed": seed,
        "controllers": controllers,
        "conditions": [
            {"name": name, "overrides": over, "results": dict(zip(controllers, figs, strict=True))}
            for name, (over, figs) in cells.items()
        ],
    }  # fmt: skip


def test_grids_side_by_side_label_columns_on_the_shared_conditions(tmp_path, capsys):
    fr = ["sim.contact.friction=0.3"]
    ref = _grid_result("ref", ["policy", "guide"], {
        "nominal": ([], [_figures(1.0, 150, 30), _figures(1.0, 210, 28)]),
        "friction-0.3": (fr, [_figures(0.75, 190, 50), _figures(1.0, 250, 40)]),
        "tilt": (["insert.start_tilt_deg=3.0"], [_figures(1.0, 155, 33), _figures(1.0, 219, 30)]),
    })  # fmt: skip
    abl = _grid_result("abl", ["policy"], {
        "friction-0.3": (fr, [_figures(0.25, 200, 55)]),
        "nominal": ([], [_figures(1.0, 148, 31)]),
    })  # fmt: skip
    abl["command_overrides"] = ["sim.randomize.friction=null"]  # ref: a file without the key
    for name, result in (("ref", ref), ("abl", abl)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "grid.json").write_text(json.dumps(result))
    out = tmp_path / "both"
    argv = ["grid", "merge", f"full={tmp_path / 'ref'}", f"no-friction={tmp_path / 'abl'}"]
    assert main([*argv, "--out", str(out)]) == 0
    merged = json.loads((out / "grid.json").read_text())
    # the shared conditions in the first grid's order; columns label + controller
    assert [c["name"] for c in merged["conditions"]] == ["nominal", "friction-0.3"]
    assert merged["controllers"] == ["full policy", "full guide", "no-friction"]
    row = merged["conditions"][1]["results"]
    assert [row[k]["success_rate"] for k in merged["controllers"]] == [0.75, 1.0, 0.25]
    # each column's source with the command line's overrides it ran under
    assert merged["sources"] == {"full": "ref", "no-friction": "abl sim.randomize.friction=null"}
    table = (out / "grid.md").read_text()
    # 1 of 4 successes: Wilson 95 % [4.6, 69.9] % (z = 1.96, by hand)
    assert "| friction-0.3 | no-friction | 25.0 % [4.6, 69.9] | 200 | 27.5 / 55.0 |" in table
    assert (out / "grid.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    capsys.readouterr()
    # other seeds, other overrides under one name, a missing file: one line each
    (tmp_path / "abl" / "grid.json").write_text(json.dumps({**abl, "seed": 32}))
    assert main([*argv, "--out", str(out)]) == 2
    assert "grid 'no-friction' has seed 32, grid 'full' 31" in capsys.readouterr().err
    abl["conditions"][0]["overrides"] = ["sim.contact.friction=0.2"]
    (tmp_path / "abl" / "grid.json").write_text(json.dumps(abl))
    assert main([*argv, "--out", str(out)]) == 2
    assert "condition 'friction-0.3' ran other overrides" in capsys.readouterr().err
    assert main(["grid", "merge", f"x={tmp_path / 'none'}", "--out", str(out)]) == 2
    assert f"{tmp_path / 'none' / 'grid.json'} not found" in capsys.readouterr().err
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "grid.json").write_text("{not json")
    assert main(["grid", "merge", f"x={tmp_path / 'bad'}", "--out", str(out)]) == 2
    assert "is not a grid result" in capsys.readouterr().err
    (tmp_path / "bad" / "grid.json").write_text("{}")  # JSON, but no conditions
    assert main(["grid", "merge", f"x={tmp_path / 'bad'}", "--out", str(out)]) == 2
    assert "is not a grid result" in capsys.readouterr().err
    # a label may hold "=": the last one splits label from folder
    assert main(["grid", "merge", f"bc=0.15={tmp_path / 'ref'}", "--out", str(out)]) == 0
    assert json.loads((out / "grid.json").read_text())["controllers"][0].startswith("bc=0.15")
    # LABEL=DIR:guide picks that column alone
    argv = ["grid", "merge", f"rim={tmp_path / 'ref'}:guide", f"full={tmp_path / 'ref'}:policy"]
    assert main([*argv, "--out", str(out)]) == 0
    merged = json.loads((out / "grid.json").read_text())
    assert merged["controllers"] == ["rim", "full"] and len(merged["conditions"]) == 3
    assert merged["conditions"][1]["results"]["rim"]["success_rate"] == 1.0
    # a merge replaces a merge, never a grid that episodes produced
    assert main([*argv, "--out", str(tmp_path / "ref")]) == 2
    assert "is an evaluated grid, not a merge" in capsys.readouterr().err
    assert json.loads((tmp_path / "ref" / "grid.json").read_text()) == ref
    assert main(["grid", "merge", "nolabel", "--out", str(out)]) == 2
    assert "'nolabel' is not LABEL=DIR" in capsys.readouterr().err
    # LABEL=DIR:bound picks the feasibility bound's column, where the grid has one
    assert main(["grid", "merge", f"b={tmp_path / 'ref'}:bound", "--out", str(out)]) == 2
    assert "has no 'bound' column" in capsys.readouterr().err
    bounded = _grid_result("ref", ["policy", "guide", "bound"], {
        "nominal": ([], [_figures(1.0, 150, 30), _figures(1.0, 210, 28), _figures(0.9, 200, 3)]),
    })  # fmt: skip
    (tmp_path / "bounded").mkdir()
    (tmp_path / "bounded" / "grid.json").write_text(json.dumps(bounded))
    argv = ["grid", "merge", f"bound={tmp_path / 'bounded'}:bound", "--out", str(out)]
    assert main(argv) == 0
    merged = json.loads((out / "grid.json").read_text())
    assert merged["controllers"] == ["bound"]
    assert merged["conditions"][0]["results"]["bound"]["success_rate"] == 0.9


def test_a_cell_plays_under_the_recipe_eval_threads_and_restores_the_caller_s(
    thread_probe, tiny_recipe
):
    """A cell acts under its recipe's `train.eval.threads` wherever it runs; in the
    command's own process (`--jobs 1`) the caller's thread count is back afterwards."""
    import dataclasses

    cfg = tiny_recipe([SHORT, "train.eval.threads=1"])
    guide = load_policy("guide", "insert", recipe=cfg)
    probed = dataclasses.replace(guide, module=thread_probe.wrap(guide.module))
    records = grid_module.play_cell(grid_module.Cell("nominal", "policy", probed), 1, GRID_SEED)
    assert len(records) == 1
    thread_probe.assert_acted_under(1)
