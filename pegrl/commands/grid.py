"""`pegrl grid`: a policy and the guide over a grid file's named conditions (`run`), and
grid results side by side (`merge`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from pegrl.commands._args import (
    SRC_HELP,
    add_ray_arg,
    add_recipe_args,
    add_report_arg,
    add_seed,
    comma_list,
    episode_count,
    positive_int,
)
from pegrl.errors import PegrlError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "grid",
        help="a policy and the guide over named conditions; grid results side by side",
        description="`run`: every named condition (recipe overrides) of a grid file for the "
        "policy and the guide on the same seeds (JSON, markdown table, heat map in --out "
        "DIR), resumable. `merge`: several grid results as one table and heat map, a column "
        "per input and controller, on the conditions they share.",
    )
    actions = p.add_subparsers(
        dest="action", required=True, metavar="ACTION",
        help="run: a policy and the guide over a grid file; merge: grid results side by side",
    )  # fmt: skip
    r = actions.add_parser("run", help="evaluate a policy and the guide over a grid file")
    r.add_argument("src", metavar="SRC", help=SRC_HELP)
    r.add_argument("file", metavar="FILE",
                   help="a grid file of named conditions, e.g. "
                   "recipes/grids/robustness.yaml")  # fmt: skip
    r.add_argument("--out", required=False, default=None, metavar="DIR",
                   help="the folder of grid.json, grid.md and grid.png (required)")  # fmt: skip
    r.add_argument("--phase", choices=["search", "insert"], default=None,
                   help="the phase of 'pretrained' or 'guide' (a folder says its own)")  # fmt: skip
    r.add_argument("--episodes", type=episode_count, default=None,
                   help="episodes per condition and controller (default: the file's)")  # fmt: skip
    add_seed(r, None, " (default: the file's)")
    add_report_arg(r)
    r.add_argument("--controllers", type=comma_list, default=None, metavar="NAMES",
                   help="only these columns: policy, guide and (an insert grid) bound, the "
                   "feasibility bound, the true state's servo (default: policy,guide)")  # fmt: skip
    r.add_argument("--resume", action="store_true",
                   help="skip the conditions in --out DIR/grid.json")  # fmt: skip
    r.add_argument("--force", action="store_true", help="replace the results in --out DIR")
    r.add_argument("--jobs", type=positive_int, default=1, metavar="N",
                   help="grid cells (condition x controller) N at a time, in local worker "
                   "processes")  # fmt: skip
    add_ray_arg(r, "every grid cell a task of one CPU")
    add_recipe_args(r)
    m = actions.add_parser("merge", help="grid results side by side")
    m.add_argument("inputs", nargs="+", metavar="LABEL=DIR",
                   help="DIR holding grid.json, or LABEL=DIR:policy|guide|bound for that column "
                   "alone")  # fmt: skip
    m.add_argument("--out", required=True, metavar="DIR",
                   help="the folder of the merged grid.json, grid.md, grid.png")  # fmt: skip


def run(args: argparse.Namespace) -> int:
    """`pegrl grid run ...` or `pegrl grid merge ...`."""
    if args.action == "merge":
        return merge_grid_dirs(args.inputs, args.out)
    return run_grid(args)


def _grid_out(args: argparse.Namespace) -> Path:
    """--out DIR of a grid: writable, and holding no earlier results unless --resume or
    --force says what to do with them."""
    from pegrl.evaluation.grid import GRID_JSON
    from pegrl.io import writable_dir
    from pegrl.report.grid import GRID_MD, GRID_PNG

    if args.out is None:
        raise PegrlError(
            "pegrl grid run needs --out DIR (grid.json, grid.md and grid.png go there)"
        )
    if args.resume and args.force:
        raise PegrlError("--resume continues the results in --out, --force replaces them: one")
    out = Path(args.out)
    held = [name for name in (GRID_JSON, GRID_MD, GRID_PNG) if (out / name).exists()]
    if held and not (args.resume or args.force):
        raise PegrlError(
            f"--out {args.out}: holds {', '.join(held)}; pass --resume to continue it or "
            "--force to replace it"
        )
    return writable_dir(out, "--out")


def run_grid(args: argparse.Namespace) -> int:
    """`pegrl grid run SRC FILE --out DIR [--episodes N] [--seed S] [--resume | --force]
    [--jobs N | --ray ADDRESS] [key=value ...]`: the grid file and every condition are
    checked, then the output folder, before any episode runs (`pegrl.evaluation.grid`)."""
    from pegrl.evaluation.grid import condition_policies, controllers_of, load_grid

    grid = load_grid(args.file).with_run(args.episodes, args.seed)
    from pegrl.core.seeding import check_reporting

    check_reporting(grid.seed, grid.episodes, args.report)
    from pegrl.core.dispatch import placement_of

    placement = placement_of(args.jobs, args.ray)

    from pegrl.commands._args import overrides_of
    from pegrl.commands._policy import load_one

    src, recipe = args.src, args.recipe
    overrides = overrides_of(args)
    policy = load_one(src, args.phase, recipe, overrides)
    condition_policies(grid, policy)  # every condition's overrides, before the folder
    controllers_of(policy, args.controllers)
    out = _grid_out(args)

    from pegrl.evaluation.grid import run_grid as evaluate_grid
    from pegrl.report.grid import write_grid_outputs

    result = evaluate_grid(
        grid, policy, out, resume=args.resume,
        on_condition=lambda r: write_grid_outputs(r, out), placement=placement,
        controllers=args.controllers, overrides=overrides,
    )  # fmt: skip
    print(
        f"pegrl: {len(result['conditions'])} condition(s) x {len(result['controllers'])} "
        f"controller(s) x {grid.episodes} episodes in {out}/ (grid.json, grid.md, grid.png)"
    )
    return 0


def merge_grid_dirs(items: list[str], out: str | None) -> int:
    """`LABEL=DIR` grid results merged (`pegrl.report.grid.merge_grids`) into `out`."""
    import json
    from pathlib import Path

    from pegrl.evaluation.grid import BOUND, CONTROLLERS, GRID_JSON, read_grid_result
    from pegrl.io import atomic_write_json, writable_dir
    from pegrl.report.grid import merge_grids, write_grid_outputs

    if out is None:
        raise PegrlError("grids: --out DIR is required")
    labelled: dict[str, dict] = {}
    columns = (*CONTROLLERS, BOUND)  # what LABEL=DIR:COLUMN may pick
    for item in items:
        # the last "=" splits: a label may read "bc=0.15", a folder rarely holds one
        label, sep, folder = item.rpartition("=")
        if not sep or not label or not folder:
            raise PegrlError(f"grids: {item!r} is not LABEL=DIR")
        if label in labelled:
            raise PegrlError(f"grids: label {label!r} given twice")
        head, _, column = folder.rpartition(":")
        folder, column = (head, column) if head and column in columns else (folder, "")
        path = Path(folder) / GRID_JSON
        if not path.is_file():
            raise PegrlError(f"grids: {path} not found (DIR is a `pegrl grid run --out` folder)")
        result = read_grid_result(path, "grids")
        if column:  # LABEL=DIR:policy|guide|bound: that column of the grid alone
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
