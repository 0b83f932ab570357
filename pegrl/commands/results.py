"""`pegrl results collect RUN...`: a finished run's small files into results/<run>/;
`pegrl results grids LABEL=DIR... --out DIR`: grid results side by side."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "results",
        help="keep finished runs' small files in results/ (pegrl.runs.results)",
        description="Copy each finished run's resolved recipe, run record, metrics, final "
        "evaluation and noise evaluations (never its checkpoint or replay) into "
        "--results-dir/<run>/, atomically; a copy of another run is replaced only with "
        "--force. `pegrl ablations` does this for every run it finishes. `grids`: several "
        "grid results (`pegrl eval SRC --grid`) as one table and heat map, a column per "
        "input and controller, on the conditions they share.",
    )
    p.add_argument("action", choices=["collect", "grids"],
                   help="collect: copy runs' small files; grids: compare grid results")  # fmt: skip
    p.add_argument("runs", nargs="+", metavar="RUN",
                   help="collect: run folders (runs/<name>); grids: LABEL=DIR, DIR holding "
                   "grid.json, or LABEL=DIR:policy|guide for that column alone")  # fmt: skip
    p.add_argument("--out", default=None, metavar="DIR",
                   help="grids: the folder of the merged grid.json, grid.md, grid.png")  # fmt: skip
    p.add_argument("--results-dir", default="results", metavar="DIR", help="the results folder")
    p.add_argument("--force", action="store_true", help="replace a copy of another run")


def run(args: argparse.Namespace) -> int:
    """Collect every run or stop at the first that cannot be (a one-line error, exit 2);
    or merge grid results."""
    from pegrl.io import writable_dir

    if args.action == "grids":
        return merge_grid_dirs(args.runs, args.out)
    if args.out is not None:
        from pegrl.errors import PegrlError

        raise PegrlError("--out goes with `pegrl results grids`")
    from pegrl.runs.results import collect_run

    writable_dir(args.results_dir, "--results-dir")
    for run_dir in args.runs:
        print(f"pegrl: {collect_run(run_dir, args.results_dir, force=args.force).describe()}")
    return 0


def merge_grid_dirs(items: list[str], out: str | None) -> int:
    """`LABEL=DIR` grid results merged (`pegrl.report.grid.merge_grids`) into `out`."""
    import json
    from pathlib import Path

    from pegrl.errors import PegrlError
    from pegrl.evaluation.grid import GRID_JSON, read_grid_result
    from pegrl.io import atomic_write_json, writable_dir
    from pegrl.report.grid import merge_grids, write_grid_outputs

    if out is None:
        raise PegrlError("grids: --out DIR is required")
    labelled: dict[str, dict] = {}
    for item in items:
        # the last "=" splits: a label may read "bc=0.15", a folder rarely holds one
        label, sep, folder = item.rpartition("=")
        if not sep or not label or not folder:
            raise PegrlError(f"grids: {item!r} is not LABEL=DIR")
        if label in labelled:
            raise PegrlError(f"grids: label {label!r} given twice")
        head, _, column = folder.rpartition(":")
        folder, column = (head, column) if head and column in ("policy", "guide") else (folder, "")
        path = Path(folder) / GRID_JSON
        if not path.is_file():
            raise PegrlError(f"grids: {path} not found (DIR is a `pegrl eval --grid --out` folder)")
        result = read_grid_result(path, "grids")
        if column:  # LABEL=DIR:policy|guide: that column of the grid alone
            if column not in result.get("controllers", []):
                raise PegrlError(f"grids: {path} has no {column!r} column")
            result["controllers"] = [column]
        labelled[label] = result
    merged = merge_grids(labelled)
    target = Path(out) / GRID_JSON
    if target.is_file():  # a merge is rebuilt from its inputs; a grid that episodes produced is not
        try:
            merged_before = "sources" in json.loads(target.read_text())
        except ValueError:
            merged_before = False
        if not merged_before:
            raise PegrlError(
                f"grids: {target} is an evaluated grid, not a merge: choose another --out"
            )
    writable_dir(out, "--out")
    atomic_write_json(Path(out) / GRID_JSON, merged)
    write_grid_outputs(merged, out)
    print(f"pegrl: {len(merged['conditions'])} condition(s) x {len(merged['controllers'])} "
          f"column(s) in {out}/ (grid.json, grid.md, grid.png)")  # fmt: skip
    return 0
