"""`build_report`: read the runs, draw the figures, measure the claims, write the markdown."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from pegrl.errors import PegrlError
from pegrl.experiments.ablations import (
    DEFAULT_SEEDS,
    RECIPES_DIR,
    VARIANTS,
    machine_info,
    plan,
    run_name,
)
from pegrl.io import replace_text
from pegrl.report.claims import claim_marks, claim_rows
from pegrl.report.data import (
    DEFAULT_GUIDE_JSON,
    ROBUSTNESS_JSON,
    Run,
    find_runs,
    load_guide_steps,
    read_budgets,
    read_launch_log,
    read_robustness,
    read_settings,
    recipe_budget,
    robustness_results,
)
from pegrl.report.evidence import ClaimRow, Evidence
from pegrl.report.figures import GUIDE_TRACE, draw_figures
from pegrl.report.markdown import (
    BUILD_STAMP,
    budget_section,
    claims_section,
    commands_section,
    comparison_lines,
    comparison_section,
    discussion_section,
    figure_links,
    figures_section,
    header,
    machine_section,
    runs_section,
)
from pegrl.runs.results import RESULTS_DIR


@dataclass
class ReportResult:
    """What `build_report` wrote and measured."""

    path: Path
    figures: list[Path]
    rows: list[ClaimRow]
    runs: dict[str, list[Run]]
    reduced: list[str]
    """`run: why` for every run below its recipe's budget."""
    missing: list[str]
    """The runs of the full matrix (every variant x `DEFAULT_SEEDS`) not found."""
    written: bool = True
    """False: `path` already held this report but for its build date and machine, and was
    left untouched."""


def _first_file(*paths: Path) -> Path:
    """The first of `paths` that exists, else the last."""
    return next((p for p in paths if p.exists()), paths[-1])


def check_replace(out: Path, reduced: list[str], missing: list[str], force: bool) -> None:
    """Refuse (one line) to replace an existing report unless it is built from the whole
    matrix at its recipes' budget, or `force`: a smoke or reduced-budget run never
    replaces a report silently (method §7)."""
    if force or not out.exists() or not (reduced or missing):
        return
    why = []
    if reduced:
        shown = "; ".join(reduced[:3]) + ("; ..." if len(reduced) > 3 else "")
        why.append(f"{len(reduced)} run(s) below their recipe's budget ({shown})")
    if missing:
        why.append(f"{len(missing)} of the matrix's runs missing")
    raise PegrlError(f"{out}: not replaced: {' and '.join(why)}; pass --force to replace it")


def build_report(
    runs_dir: str | Path = "runs",
    out: str | Path = "docs/report.md",
    figures_dir: str | Path | None = None,
    guide_json: str | Path | None = None,
    main_run: str | Path | None = None,
    notes: str | Path | None = None,
    *,
    results_dir: str | Path = RESULTS_DIR,
    recipes_dir: str | Path = RECIPES_DIR,
    force: bool = False,
) -> ReportResult:
    """Write the report and its figures from whatever runs exist; returns what it wrote.
    Runs are read from `results_dir` (the repository's) and `runs_dir` (in progress);
    `results_dir` wins where both hold a run. Each variant's runs are checked against the
    budget of its recipe in `recipes_dir`. An existing `out` is replaced only when every
    run of the matrix is there at its budget, or with `force` (`check_replace`), and then
    before any figure is drawn. `main_run` (default `main-insert` in results/, else runs/:
    `make main-robustness`, the matrix's full-method seed 0 on the guide's seeds) is
    compared with the guide on the same seeds, with and without noise. `notes` (a markdown
    file, e.g. docs/report-notes.md) is quoted as the Discussion section."""
    runs_dir, results_dir, out = Path(runs_dir), Path(results_dir), Path(out)
    fig_dir = Path(figures_dir) if figures_dir else out.parent / "figures"
    guide_path = (
        Path(guide_json)
        if guide_json
        else _first_file(results_dir / DEFAULT_GUIDE_JSON, runs_dir / DEFAULT_GUIDE_JSON)
    )
    if main_run is None:
        main_run = _first_file(results_dir / "main-insert", runs_dir / "main-insert")
    main_run = Path(main_run)
    runs = {v: find_runs([results_dir, runs_dir], v) for v in VARIANTS}
    recipes = {v: recipe_budget(Path(recipes_dir) / f"{v}.yaml") for v in VARIANTS}
    found = {r.name for rs in runs.values() for r in rs}
    matrix = [run_name(v, seed) for v in VARIANTS for seed in DEFAULT_SEEDS]
    missing = [name for name in matrix if name not in found]
    reduced = Evidence(runs, None, [], {}, recipes).shortfalls(tuple(VARIANTS))
    check_replace(out, reduced, missing, force)

    fig_dir.mkdir(parents=True, exist_ok=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    guide_steps = load_guide_steps(guide_path)
    robustness = robustness_results(runs["full"])

    def link(p: Path) -> str:
        try:
            return str(p.resolve().relative_to(out.parent.resolve()))
        except ValueError:
            return str(p.resolve())

    drawn = draw_figures(
        runs,
        robustness,
        guide_path.parent / GUIDE_TRACE,
        guide_steps,
        fig_dir,
        recipes,
        claim_marks(),
    )
    evidence = Evidence(runs, guide_steps, robustness, figure_links(drawn, link), recipes)
    rows = claim_rows(evidence)
    main_settings, main_source = read_robustness(main_run / ROBUSTNESS_JSON)
    comparison = comparison_lines(
        main_settings, read_settings(guide_path), main_run, guide_path, main_source
    )
    md = [
        *header([results_dir, runs_dir], time.strftime("%Y-%m-%d %H:%M"), reduced, missing),
        *claims_section(rows),
        *runs_section(runs, evidence),
        *figures_section(drawn, link, guide_steps, guide_path),
        *comparison_section(comparison),
    ]
    if notes is not None and Path(notes).is_file():
        md += discussion_section(str(notes), Path(notes).read_text())
    try:
        planned = plan(runs_dir=runs_dir, recipes_dir=recipes_dir, results_dir=results_dir)
    except PegrlError:  # e.g. no recipes/ablations here: the make targets are still listed
        planned = []
    launched = read_launch_log(results_dir)
    md += [
        *commands_section(runs_dir, planned, launched),
        *budget_section(read_budgets(runs)),
        *machine_section(launched, machine_info()),
    ]
    written = replace_text(out, "\n".join(md), BUILD_STAMP)
    return ReportResult(out, drawn.paths, rows, runs, reduced, missing, written)
