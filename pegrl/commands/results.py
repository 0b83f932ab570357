"""`pegrl results collect RUN...`: a finished run's small files into results/<run>/."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "results",
        help="keep finished runs' small files in results/ (pegrl.results)",
        description="Copy each finished run's resolved recipe, run record, metrics, final "
        "evaluation and noise evaluations (never its checkpoint or replay) into "
        "--results-dir/<run>/, atomically; a copy of another run is replaced only with "
        "--force. `pegrl ablations` does this for every run it finishes.",
    )
    p.add_argument("action", choices=["collect"], help="collect: copy the runs' small files")
    p.add_argument("runs", nargs="+", metavar="RUN", help="run folders (runs/<name>)")
    p.add_argument("--results-dir", default="results", metavar="DIR", help="the results folder")
    p.add_argument("--force", action="store_true", help="replace a copy of another run")


def run(args: argparse.Namespace) -> int:
    """Collect every run or stop at the first that cannot be (a one-line error, exit 2)."""
    from pegrl.io import writable_dir
    from pegrl.results import collect_run

    writable_dir(args.results_dir, "--results-dir")
    for run_dir in args.runs:
        print(f"pegrl: {collect_run(run_dir, args.results_dir, force=args.force).describe()}")
    return 0
