"""pegrl.report on synthetic run folders and on the committed fixture of results/
(tests/fixtures/results/, hand-made so that every verdict is known), and the ablation
driver's skip/resume plan."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from pegrl.cli import main
from pegrl.errors import PegrlError
from pegrl.experiments.ablations import RECIPES_DIR, VARIANTS, plan, run_name
from pegrl.report import NOT_RUN, REDUCED, build_report
from pegrl.report.claims import CLAIMS, claims_for
from pegrl.report.data import TRACE_COLUMNS, _dedup_series
from pegrl.report.evidence import Evidence
from pegrl.report.stats import held_on_grid
from pegrl.runs.folder import METRICS_HEADER

PNG = b"\x89PNG\r\n\x1a\n"
FIXTURE = Path(__file__).parent / "fixtures" / "results"
FULL_BUDGET = (36_000, 1024, 100)
"""The ablation recipes' frames and batch, and the final evaluation's episodes."""


def _build(runs: Path, out: Path, **kwargs):
    """build_report on `runs` alone (an empty results/ beside it), replacing `out`."""
    kwargs.setdefault("results_dir", runs.parent / "no-results")
    return build_report(runs, out, force=True, **kwargs)


def _write_run(
    runs: Path,
    name: str,
    tests: list[tuple],
    final: dict | None = None,
    budget: tuple[int, int, int] | None = FULL_BUDGET,
) -> Path:
    """A run folder: metrics.csv with one block of eval rows per test
    (step, completion_rate, completions, reward_per_step, steps_to_complete), an optional
    final_eval.json (with the budget's frames and episodes) and, unless `budget` is None,
    a config.yaml with its total frames and batch."""
    d = runs / name
    d.mkdir(parents=True)
    if budget is not None:
        frames, batch, episodes = budget
        train = {"collector": {"total_frames": frames}, "replay": {"batch_size": batch}}
        (d / "config.yaml").write_text(yaml.safe_dump({"name": name, "train": train}))
        if final is not None:
            final = {"frames": frames, "episodes": episodes, **final}
    with (d / "metrics.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(METRICS_HEADER)
        for step, rate, completions, reward, steps in tests:
            w.writerow([step, step, step // 450, 1.0, "train/epsilon", 0.5])  # ignored key
            for key, value in (
                ("eval/completion_rate", rate),
                ("eval/completions", completions),
                ("eval/mean_reward_per_step", reward),
                ("eval/steps_to_complete", steps),
            ):
                w.writerow([step, step, step // 450, 1.0, key, repr(float(value))])
    if final is not None:
        (d / "final_eval.json").write_text(json.dumps(final))
    return d


def _write_robustness(run: Path, settings: list[dict]) -> None:
    folder = run / "robustness"
    folder.mkdir()
    for s in settings:
        s["trace"] = f"actor-{s['setting']}.csv"
        with (folder / s["trace"]).open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(TRACE_COLUMNS)
            for k in range(1, 6):
                w.writerow([k, 0.005 * k, 0.1 * k, -0.1 * k, 2.0 * k, 28.5 - k])
    (folder / "actor.json").write_text(json.dumps({"policy": "actor", "settings": settings}))


@pytest.fixture
def runs(tmp_path: Path) -> Path:
    r = tmp_path / "runs"
    nan = math.nan
    # full method, two seeds: first completing tests at 200 and 300 steps
    _write_run(
        r, "abl-full-s0",
        [(900, 0.0, 0, -0.5, nan), (1800, 0.3, 3, -0.3, 200.0), (2700, 1.0, 10, -0.1, 150.0)],
        {"success_rate": 1.0, "mean_steps": 100.0},
    )  # fmt: skip
    s1 = _write_run(
        r, "abl-full-s1",
        [(900, 0.2, 2, -0.4, 300.0), (1800, 0.6, 6, -0.2, 250.0), (2700, 0.9, 9, -0.1, 200.0)],
        {"success_rate": 0.9, "mean_steps": 120.0},
    )  # fmt: skip
    # a resumed session re-logs step 1800 with another value: the later one counts
    with (s1 / "metrics.csv").open("a", newline="") as fh:
        csv.writer(fh).writerow([1800, 1800, 4, 2.0, "eval/completion_rate", "0.5"])
    # without pretraining: no completion up to 20,000 steps, unfinished
    _write_run(r, "abl-no-pretrain-s0", [(s, 0.0, 0, -0.6, nan) for s in (5000, 10000, 20000)])
    _write_robustness(
        r / "abl-full-s0",
        [
            {"setting": "none", "success_rate": 1.0, "peak_force_n": 40.0,
             "force_fluctuation_n": 2.0, "trace_success": True, "episodes": 20},
            {"setting": "gaussian-ft-1", "success_rate": 1.0, "peak_force_n": 42.0,
             "force_fluctuation_n": 3.0, "trace_success": True, "episodes": 20},
        ],
    )  # fmt: skip
    guide = r / "guide-insert" / "robustness"
    guide.mkdir(parents=True)
    (guide / "guide.json").write_text(
        json.dumps({"settings": [{"setting": "none", "mean_steps": 500.0}]})
    )
    return r


def test_dedup_and_hold():
    x, y = _dedup_series([(1000, 1.0), (2000, 2.0), (1500, 3.0), (2500, 4.0)])
    assert x.tolist() == [1000, 1500, 2500] and y.tolist() == [1.0, 3.0, 4.0]
    grid, held = held_on_grid([(np.array([1.0, 3.0]), np.array([10.0, 30.0])),
                               (np.array([2.0]), np.array([20.0]))])  # fmt: skip
    assert grid.tolist() == [1, 2, 3]
    assert held[0].tolist() == [10, 10, 30]
    assert held[1, 0] != held[1, 0] and held[1, 1] == 20 and held[1, 2] != held[1, 2]


def test_report_from_synthetic_runs(runs: Path, tmp_path: Path):
    out = tmp_path / "docs" / "report.md"
    result = _build(runs, out)
    names = sorted(p.name for p in result.figures)
    assert names == [
        "forces-gaussian-ft-1.png", "forces-none.png", "full-curves.png",
        "no-pretrain-curves.png", "variants-completion.png",
    ]  # fmt: skip
    for p in result.figures:
        assert p.parent == out.parent / "figures" and p.read_bytes()[:8] == PNG
    text = out.read_text()
    rows = {(r.experiment, r.claim[:20]): r for r in result.rows}

    # full: final success 100% and 90% -> 95.0 ± 7.1 %
    r = rows[("full method", "completion rate rise")]
    assert r.measured.startswith("95.0 ± 7.1 % (n=2)") and r.holds == "holds"
    # steps: final / first completing test = 100/200, 120/300 -> 0.45 ± 0.07
    r = rows[("full method", "steps to complete fa")]
    assert r.measured.startswith("0.45 ± 0.07 (n=2)") and r.holds == "holds"
    # vs the guide's 500 steps: 0.2, 0.24 -> 0.22 ± 0.03
    r = rows[("full method", "steps to complete a ")]
    assert "0.22 ± 0.03 (n=2)" in r.measured and "guide 500.0 steps" in r.measured
    assert r.holds == "holds"
    # no run of these: "not run", no number
    for exp in ("without normalised return", "without guidance, anchor kept", "uniform replay"):
        for row in result.rows:
            if row.experiment == exp:
                assert row.measured == NOT_RUN and row.holds == NOT_RUN
    # unfinished: measured, but it decides nothing
    r = rows[("without pretraining", "no completion within")]
    assert r.measured.startswith("0.0 (n=1)") and r.holds == REDUCED
    assert r.budget == "1 seed(s), 20,000 frames, batch 1024, ? eval episodes"
    r = rows[("noise gaussian-ft-1", "forces fluctuate mor")]
    assert "fluctuation x1.50 (n=1)" in r.measured
    assert "peak of the maxima x1.05 (n=1)" in r.measured
    # one traced episode a side gives no interval for the peak: undecided, where the
    # earlier criterion (the maxima's ratio 42 / 40 = 1.05 within 1 ± 0.25) held
    assert "peak: 1 / 1 traced episodes (< 3), no interval" in r.measured
    assert "; 20-20 episodes per setting" in r.measured and r.holds == "inconclusive"
    assert r.was == "holds" and "(was: holds)" in r.markdown()
    for row in result.rows:
        assert row.markdown() in text
    # runs table and figure links
    assert (
        f"| full method | `abl-full-s1` | `{runs}/` | 2700 | 1024 | 90.0% (100) | 120.0 "
        "| the recipe's |" in text
    )
    assert (
        f"| without pretraining | `abl-no-pretrain-s0` | `{runs}/` | 20000 | 1024 | unfinished "
        f"| - | {REDUCED}: unfinished; 20,000 of 36,000 frames |" in text
    )
    assert "(figures/full-curves.png)" in text and "## Machine" in text
    assert "## Budget" in text and "## Discussion" not in text
    notes = tmp_path / "notes.md"
    notes.write_text("seed 1 is slower because ...\n")
    text = _build(runs, out, notes=notes).path.read_text()
    assert "## Discussion" in text and "seed 1 is slower because ..." in text
    # the resumed row replaced the first value logged at step 1800
    s1 = next(r for r in result.runs["full"] if r.seed == 1)
    assert s1.curves["eval/completion_rate"][1].tolist() == [0.2, 0.5]


def test_short_no_guidance_runs_bound_the_window_rate(tmp_path: Path):
    """Runs stopped at 16,000 of the 25,000-step window: the rate over the window is at
    least the mean test rate so far times 16,000 / 25,000 (later tests counted as failures);
    being below the recipe's budget, the bound refutes nothing ("reduced budget")."""
    runs = tmp_path / "runs"
    # rates 1.0 and 0.9 -> 0.95 * 0.64 = 60.8 % >= 10 %: "only a few" would be refuted
    _write_run(runs, "abl-no-guidance-s0", [(8000, 1.0, 10, -0.1, 150.0),
                                            (16000, 0.9, 9, -0.1, 140.0)], budget=None)  # fmt: skip
    rows = {r.experiment: r for r in _build(runs, tmp_path / "r.md").rows}
    r = rows["without guidance, anchor kept"]
    assert r.measured.startswith(">= 60.8 % (n=1) of test episodes") and "16000" in r.measured
    assert r.holds == REDUCED
    (runs / "abl-no-guidance-s0" / "config.yaml").write_text(
        yaml.safe_dump({"train": {"collector": {"total_frames": 16000, "sync": True}}})
    )
    text = _build(runs, tmp_path / "r.md").path.read_text()
    assert (
        "- `train.collector.total_frames=16000`, `train.replay.batch_size=None`, "
        "`train.collector.sync=True`" in text
    )
    # rates 0.0 and 0.1 -> 0.05 * 0.64 = 3.2 %: consistent with the claim, not decided
    other = tmp_path / "other"
    _write_run(other, "abl-no-guidance-s0", [(8000, 0.0, 0, -0.5, math.nan),
                                             (16000, 0.1, 1, -0.4, 300.0)])  # fmt: skip
    rows = {r.experiment: r for r in _build(other, tmp_path / "r.md").rows}
    r = rows["without guidance, anchor kept"]
    assert r.measured.startswith(">= 3.2 % (n=1)") and r.holds == NOT_RUN


def test_a_bias_setting_is_reported_but_not_judged_by_the_papers_noise_claim(tmp_path: Path):
    """The paper's noise claim (method §7) covers Gaussian and uniform noise: a constant bias
    (alone or in a `+` setting) gets its figures and "n/a", never a verdict, even where the
    Gaussian criterion would fail (here: fluctuation x0.5, success 50 %)."""
    runs = tmp_path / "runs"
    full = _write_run(runs, "abl-full-s0", [(2700, 1.0, 10, -0.1, 200.0)],
                      final={"success_rate": 1.0, "mean_steps": 100.0})  # fmt: skip
    base = {"success_rate": 1.0, "peak_force_n": 40.0, "force_fluctuation_n": 2.0,
            "trace_success": True, "episodes": 20}  # fmt: skip
    worse = {**base, "success_rate": 0.5, "force_fluctuation_n": 1.0}
    _write_robustness(full, [{**base, "setting": "none"},
                             {**worse, "setting": "bias-control-0.1"},
                             {**worse, "setting": "gaussian-force-1+bias-torque-0.05"},
                             {**worse, "setting": "uniform-ft-1"}])  # fmt: skip
    rows = {r.experiment: r for r in _build(runs, tmp_path / "r.md").rows}
    for name in ("noise bias-control-0.1", "noise gaussian-force-1+bias-torque-0.05"):
        r = rows[name]
        assert r.holds == "n/a" and r.claim.startswith("(no paper claim")
        # 1.0 / 2.0 and 40 / 40: the figures are still there
        assert "fluctuation x0.50 (n=1)" in r.measured and "success 50.0 % (n=1)" in r.measured
    r = rows["noise uniform-ft-1"]  # the same figures on a paper setting: decided
    assert r.holds == "does not hold" and r.claim.startswith("forces fluctuate more")


def test_report_compares_the_main_run_with_the_guide_on_the_same_seeds(tmp_path: Path):
    runs = tmp_path / "runs"

    def write(path: Path, settings: list[tuple], source: str) -> None:
        path.parent.mkdir(parents=True)
        keys = ("setting", "success_rate", "mean_steps", "peak_force_n", "rms_force_n")
        same = {"seed": 10000, "episodes": 100}
        rows = [{**dict(zip(keys, v, strict=True)), **same} for v in settings]
        path.write_text(json.dumps({"source": source, "settings": rows}))

    write(
        runs / "main-insert" / "robustness" / "actor.json",
        [("none", 0.97, 160.0, 50.0, 4.0), ("gaussian-ft-1", 0.95, 170.0, 52.0, 5.0)],
        "results/abl-full-s0/policy",
    )
    guide_rows = [("none", 0.97, 200.0, 60.0, 4.5), ("gaussian-ft-1", 0.9, 250.0, 61.0, 6.0)]
    write(runs / "guide-insert" / "robustness" / "guide.json", guide_rows, "guide")
    text = _build(runs, tmp_path / "r.md").path.read_text()
    # steps ratio 160 / 200 = 0.80 and 170 / 250 = 0.68
    assert "| none | 97% | 97% | 160.0 | 200.0 | 0.80 | 50.0 / 4.00 | 60.0 / 4.50 |" in text
    assert (
        "| gaussian-ft-1 | 95% | 90% | 170.0 | 250.0 | 0.68 | 52.0 / 5.00 | 61.0 / 6.00 |" in text
    )
    assert "same 100 seeds from 10000" in text
    assert "(policy `results/abl-full-s0/policy`, deterministic actor)" in text
    # guide on other seeds: no table
    guide = runs / "guide-insert" / "robustness" / "guide.json"
    guide.write_text(guide.read_text().replace("10000", "0"))
    text = _build(runs, tmp_path / "r.md").path.read_text()
    assert "evaluated on different seeds" in text and "| none | 97%" not in text


def test_report_without_runs_says_not_run(tmp_path: Path):
    result = _build(tmp_path / "none", tmp_path / "r.md")
    assert result.figures == []
    assert all(r.holds == NOT_RUN for r in result.rows)
    assert NOT_RUN in (tmp_path / "r.md").read_text()


def _cfg(run: Path, name: str, seed: int) -> None:
    run.mkdir(parents=True, exist_ok=True)
    (run / "config.yaml").write_text(yaml.safe_dump({"name": name, "seed": seed}))


def test_ablation_plan_skip_resume_restart(tmp_path: Path, capsys):
    r = tmp_path / "runs"
    done = r / run_name("full", 0)
    _cfg(done, "abl-full-s0", 0)
    (done / "final_eval.json").write_text("{}")
    part = r / run_name("full", 1)
    _cfg(part, "abl-full-s1", 1)
    (part / "checkpoint.pt").write_bytes(b"x")
    _cfg(r / run_name("full", 2), "abl-full-s2", 2)  # killed before its first checkpoint
    argv = [
        "ablations", "--variants", "full", "no-pretrain", "--seeds", "0", "1", "2",
        "--runs-dir", str(r), "--results-dir", str(tmp_path / "results"), "--dry-run",
        "--set", "train.collector.total_frames=900",
    ]  # fmt: skip
    assert main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 6
    assert lines[0].startswith("collect  abl-full-s0")
    assert lines[1] == f"resume   abl-full-s1: pegrl train --resume {part}"
    assert lines[2].startswith("restart  abl-full-s2: pegrl train recipes/ablations/full.yaml")
    assert lines[2].endswith("--overwrite")
    assert lines[3] == (
        "train    abl-no-pretrain-s0: pegrl train recipes/ablations/no-pretrain.yaml seed=0 "
        f"name=abl-no-pretrain-s0 train.collector.total_frames=900 --runs-dir {r}"
    )
    assert not (r / "abl-no-pretrain-s0").exists()  # a dry run creates nothing


def test_ablation_plan_errors(tmp_path: Path, capsys):
    # an empty results/: the repository's own (where abl-full-s0 is committed) would skip
    # the run before its folder is read
    results = tmp_path / "no-results"
    with pytest.raises(PegrlError, match="unknown ablation variant 'nope'"):
        plan(["nope"], runs_dir=tmp_path, results_dir=results)
    wrong = tmp_path / "abl-full-s0"
    _cfg(wrong, "abl-full-s0", 7)
    (wrong / "checkpoint.pt").write_bytes(b"x")
    with pytest.raises(PegrlError, match="seed 7, expected 'abl-full-s0' seed 0"):
        plan(["full"], seeds=[0], runs_dir=tmp_path, results_dir=results)
    assert main(["ablations", "--seeds", "0", "--set", "seed=3", "--dry-run"]) == 2
    assert "set by the driver" in capsys.readouterr().err


def test_ablation_recipes_set_their_switch():
    from pegrl.config import load_recipe

    def cfg(v):
        return load_recipe(f"recipes/ablations/{v}.yaml")

    assert cfg("full").train.loss.normalized_return is True
    assert cfg("no-normret").train.loss.normalized_return is False
    assert cfg("no-guidance").train.guidance.epsilon == 0.0
    assert not cfg("no-pretrain").train.pretrain.actor
    assert not cfg("no-pretrain").train.pretrain.critic
    assert cfg("uniform-replay").train.replay.prioritized is False
    assert cfg("paper-actor-loss").train.loss.guide_bc is False
    strict = cfg("no-guidance-strict").train
    assert strict.guidance.epsilon == 0.0 and strict.loss.guide_bc is False
    base = load_recipe("recipes/paper/insert.yaml")
    assert cfg("full").train == base.train and cfg("full").insert == base.insert


def test_every_ablation_variant_has_its_recipe():
    for name, variant in VARIANTS.items():
        assert variant.name == name and variant.title and variant.paper_figure
        assert (RECIPES_DIR / f"{name}.yaml").is_file()


def test_claims_have_distinct_ids_and_link_the_variants_figures():
    claims = claims_for(Evidence({v: [] for v in VARIANTS}, None, [], {}))
    assert len({c.id for c in claims}) == len(claims) == len(CLAIMS) + 1
    assert {v for c in claims for v in c.variants} <= set(VARIANTS)
    assert {c.figure_key for c in CLAIMS} <= set(VARIANTS)


# ---- the committed fixture of results/ (tests/fixtures/results/, hand-made) ----------------
# Every variant's recipe budget is 36,000 frames at batch 1024; the fixture holds:
#   full, no-normret, no-guidance-strict: 3 seeds at the budget, 100 eval episodes;
#   no-guidance: 3 seeds at 16,200 frames, batch 256, 20 episodes (the old report's budget);
#   no-pretrain: 1 seed at the budget's frames and batch, evaluated on 3 episodes (a smoke);
#   paper-actor-loss: 1 seed at the budget; uniform-replay: none;
#   full seed 0's noise evaluation on 5 episodes; the guide's on 100 (210 steps).


def test_fixture_report_decides_only_full_budget_claims(tmp_path: Path):
    result = build_report(tmp_path / "no-runs", tmp_path / "report.md", results_dir=FIXTURE)
    rows = {(r.experiment, r.claim[:20]): r for r in result.rows}
    full_budget = "3 seed(s), 36,000 frames, batch 1024, 100 eval episodes"

    # full: success 100, 98, 96 % -> 98.0 ± 2.0 % >= 95 %
    r = rows[("full method", "completion rate rise")]
    assert r.measured.startswith("98.0 ± 2.0 % (n=3)") and r.holds == "holds"
    assert r.budget == full_budget
    # final / first completing test: 100/200, 110/220, 105/210 = 0.5 each
    r = rows[("full method", "steps to complete fa")]
    assert r.measured.startswith("0.50 ± 0.00 (n=3)") and r.holds == "holds"
    # final / guide's 210 steps: 0.476, 0.524, 0.5 -> 0.50 > 0.35
    r = rows[("full method", "steps to complete a ")]
    assert r.measured.startswith("0.50 ± 0.02 (n=3)") and r.holds == "does not hold"
    # no-normret: first completion at 7,200 against the full method's 3,600; final 97.7 %;
    # test-to-test change 0.75 (0.5, 1.0) against the full method's 0.25 ± 0.05
    r = rows[("without normalised return", "first completion onl")]
    assert "7200 ± 0 (n=3) steps (full: 3600 ± 0 (n=3))" in r.measured and r.holds == "holds"
    assert r.budget == f"no-normret: {full_budget}; full: {full_budget}"
    r = rows[("without normalised return", "more volatile")]
    assert "0.750 ± 0.000 (n=3) (full: 0.250 ± 0.050 (n=3))" in r.measured
    assert r.holds == "holds"
    # strict no-guidance at the budget: tests <= 25,000 at 0, 10, 0 % -> 3.3 % < 10 %, but
    # the variant with guidance and otherwise the same (paper-actor-loss) has one seed
    # (20 % at 18,000): 1 against 3 seeds separate by chance 1 in 4, guidance not isolated
    r = rows[("without guidance, strict (no anchor)", "only a few completio")]
    assert r.measured.startswith("3.3 ± 0.0 % (n=3) of test episodes")
    assert "(`paper-actor-loss`): 20.0 %" in r.measured
    assert r.holds == "inconclusive" and r.was == "holds"
    assert "1 against 3 seed(s), too few to tell apart" in r.why

    # reduced budgets: measured and shown, never a verdict
    r = rows[("without guidance, anchor kept", "only a few completio")]
    assert r.measured.startswith(">= 61.6 ± 0.0 % (n=3)")  # would refute "only a few"
    assert r.holds == REDUCED
    assert r.budget == "3 seed(s), 16,200 frames, batch 256, 20 eval episodes"
    r = rows[("without pretraining", "no completion within")]
    assert r.measured.startswith("0.0 (n=1)") and r.holds == REDUCED  # would hold
    assert r.budget == "1 seed(s), 36,000 frames, batch 1024, 3 eval episodes"
    r = rows[("noise gaussian-ft-1", "forces fluctuate mor")]
    assert "fluctuation x1.50 (n=1)" in r.measured and r.holds == REDUCED  # 5 episodes
    assert rows[("uniform replay", "(no paper claim: peg")].holds == NOT_RUN
    assert rows[("paper's actor loss", "(no paper claim: peg")].holds == "n/a"

    assert sorted(result.reduced) == [
        "abl-no-guidance-s0: 16,200 of 36,000 frames; batch 256 < 1024",
        "abl-no-guidance-s1: 16,200 of 36,000 frames; batch 256 < 1024",
        "abl-no-guidance-s2: 16,200 of 36,000 frames; batch 256 < 1024",
        "abl-no-pretrain-s0: 3 < 20 eval episodes",
    ]
    assert len(result.missing) == 7  # 21 runs in the matrix, 14 in the fixture
    text = result.path.read_text()
    assert text.splitlines()[4].startswith(f"**{REDUCED.capitalize()}: 4 run(s)")
    for row in result.rows:
        assert row.markdown() in text
    names = {p.name for p in result.figures}
    assert {"no-guidance-curves.png", "no-guidance-strict-curves.png"} <= names
    assert "variants-completion.png" in names


def test_report_refuses_to_replace_a_report_from_reduced_runs(tmp_path: Path, capsys):
    out = tmp_path / "docs" / "report.md"
    out.parent.mkdir()
    out.write_text("the full-budget report\n")
    with pytest.raises(PegrlError, match="4 run\\(s\\) below their recipe's budget"):
        build_report(tmp_path / "no-runs", out, results_dir=FIXTURE)
    assert out.read_text() == "the full-budget report\n"
    assert not (out.parent / "figures").exists()  # refused before drawing anything
    argv = ["report", "--results-dir", str(FIXTURE), "--runs-dir", str(tmp_path),
            "--out", str(out), "--notes", str(tmp_path / "none.md")]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "not replaced" in err and "--force" in err
    assert "abl-no-guidance-s0: 16,200 of 36,000 frames" in err
    assert out.read_text() == "the full-budget report\n"
    assert main([*argv, "--force"]) == 0
    assert "4 run(s) below budget" in capsys.readouterr().out
    assert out.read_text().startswith("# pegrl: reproduction report")


def test_full_matrix_at_budget_replaces_the_report(tmp_path: Path):
    """Every variant x seed at its recipe's budget: the report replaces the old one
    without --force, and every claim with runs is decided."""
    results = tmp_path / "results"
    for v in VARIANTS:
        for seed in (0, 1, 2):
            tests = [(3600, 0.0, 0, -0.5, math.nan), (36000, 1.0, 10, 0.2, 120.0)]
            final = {"success_rate": 1.0, "mean_steps": 120.0}
            _write_run(results, run_name(v, seed), tests, final)
    out = tmp_path / "report.md"
    out.write_text("old\n")
    result = build_report(tmp_path / "no-runs", out, results_dir=results)
    assert result.reduced == [] and result.missing == []
    assert out.read_text().startswith("# pegrl: reproduction report")
    assert REDUCED not in {r.holds for r in result.rows}
    assert "Reduced budget" not in out.read_text()


def test_results_win_over_runs_in_progress(tmp_path: Path):
    results, runs = tmp_path / "results", tmp_path / "runs"
    tests = [(3600, 1.0, 10, 0.2, 100.0)]
    _write_run(results, "abl-full-s0", tests, {"success_rate": 1.0, "mean_steps": 100.0})
    _write_run(runs, "abl-full-s0", tests, {"success_rate": 0.0, "mean_steps": None})
    _write_run(runs, "abl-full-s1", tests)  # in progress, only here
    found = build_report(runs, tmp_path / "r.md", results_dir=results).runs["full"]
    assert [(r.name, r.path.parent) for r in found] == [
        ("abl-full-s0", results), ("abl-full-s1", runs),
    ]  # fmt: skip
    assert found[0].final["success_rate"] == 1.0
