"""`pegrl report`: docs/report.md and its figures from finished runs (no training)."""

from __future__ import annotations

import argparse

from pegrl.errors import PegrlError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "report",
        help="docs/report.md and figures from runs (pegrl.report)",
        description="Build the report (claims, figures, discussion) from the runs in "
        "--results-dir and --runs-dir (results/ wins where both hold a run); it trains "
        "nothing. A claim measured on runs below their recipe's budget says 'reduced "
        "budget'. An existing --out file is replaced only when the whole matrix is there at "
        "its budget, or with --force.",
    )
    p.add_argument("--results-dir", default=None, metavar="DIR",
                   help="the repository's finished runs, pegrl results collect (default: "
                   "results, if there)")  # fmt: skip
    p.add_argument("--runs-dir", default=None,
                   help="folder of runs in progress (default: runs, if there)")  # fmt: skip
    p.add_argument("--out", default="docs/report.md", metavar="FILE", help="report markdown")
    p.add_argument("--force", action="store_true",
                   help="replace an existing --out file built from reduced-budget or missing "
                   "runs")  # fmt: skip
    p.add_argument("--figures", default=None, metavar="DIR",
                   help="folder of the figures (default: figures/ beside --out)")  # fmt: skip
    p.add_argument(
        "--guide-json",
        default=None,
        help="guide evaluation JSON (default: guide-insert/robustness/guide.json in "
        "--results-dir, else in --runs-dir)",
    )
    p.add_argument(
        "--main-run",
        default=None,
        help="evaluation folder (robustness/actor.json) compared with the guide on the "
        "same seeds (default: main-insert in --results-dir, else in --runs-dir; `make "
        "main-robustness` writes it)",
    )
    p.add_argument(
        "--notes",
        default="docs/report-notes.md",
        help="markdown quoted as the report's Discussion (why pegrl disagrees where it does)",
    )


def run(args: argparse.Namespace) -> int:
    """`pegrl report [--results-dir results] [--runs-dir runs] [--out docs/report.md] ...`:
    build the report and say what it wrote (a one-line refusal, exit 2, where it would
    replace a report with one from reduced-budget or missing runs without --force)."""
    from pathlib import Path

    from pegrl.io import writable_dir, writable_file

    for flag, value in (("--results-dir", args.results_dir), ("--runs-dir", args.runs_dir)):
        if value is not None and not Path(value).is_dir():
            raise PegrlError(f"{flag} {value}: no such folder")
    results_dir = args.results_dir or "results"
    runs_dir = args.runs_dir or "runs"
    out = writable_file(args.out, "--out", suffix=".md")
    writable_dir(args.figures or out.parent / "figures", "--figures")
    from pegrl.report import DOES_NOT_HOLD, HOLDS, INCONCLUSIVE, build_report

    result = build_report(
        runs_dir, args.out, args.figures, args.guide_json, args.main_run, args.notes,
        results_dir=results_dir, force=args.force,
    )  # fmt: skip
    # "decided": holds or does not hold; an inconclusive row has runs at the budget but
    # decides nothing, and "n/a" rows have no claim to decide
    done = sum(1 for r in result.rows if r.holds in (HOLDS, DOES_NOT_HOLD))
    open_ = sum(1 for r in result.rows if r.holds == INCONCLUSIVE)
    verb = "wrote" if result.written else "kept (the same but its build date and machine)"
    print(
        f"pegrl: {verb} {result.path} ({len(result.rows)} claims, {done} decided, "
        f"{open_} inconclusive, {len(result.reduced)} run(s) below budget) and "
        f"{len(result.figures)} figure(s)"
    )
    return 0
