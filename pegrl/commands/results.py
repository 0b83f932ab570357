"""`pegrl results collect RUN...`: a finished run's small files into results/<run>/ (grid
results side by side are `pegrl grid merge`)."""

from __future__ import annotations

import argparse

from pegrl.errors import PegrlError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "results",
        help="keep finished runs' small files in results/ (pegrl.runs.results)",
        description="Copy each finished run's resolved recipe, run record, metrics, final "
        "evaluation and noise evaluations (never its checkpoint or replay) into "
        "--results-dir/<run>/, atomically; a copy of another run is replaced only with "
        "--force. `pegrl ablations` does this for every run it finishes.",
    )
    # `grids` moved to `pegrl grid merge`; still a choice so that it gets one line
    p.add_argument("action", choices=["collect", "grids"],
                   help="collect: copy runs' small files")  # fmt: skip
    p.add_argument("runs", nargs="+", metavar="RUN", help="run folders (runs/<name>)")
    p.add_argument("--out", default=None, help=argparse.SUPPRESS)
    p.add_argument("--results-dir", default="results", metavar="DIR", help="the results folder")
    p.add_argument("--force", action="store_true", help="replace a copy of another run")


def run(args: argparse.Namespace) -> int:
    """Collect every run or stop at the first that cannot be (a one-line error, exit 2);
    or merge grid results."""
    from pegrl.io import writable_dir

    if args.action == "grids":
        raise PegrlError(
            "grid results side by side are their own command now: pegrl grid merge "
            "LABEL=DIR ... --out DIR"
        )
    if args.out is not None:
        raise PegrlError("--out goes with `pegrl grid merge`")
    from pegrl.runs.results import collect_run

    writable_dir(args.results_dir, "--results-dir")
    for run_dir in args.runs:
        print(f"pegrl: {collect_run(run_dir, args.results_dir, force=args.force).describe()}")
    return 0
