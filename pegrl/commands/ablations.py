"""`pegrl ablations`: the paper's ablation runs, several seeds per variant, resumable."""

from __future__ import annotations

import argparse
from pathlib import Path

from pegrl.commands._args import add_ray_arg, add_recipe_args, positive_int, seed_int


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "ablations",
        help="ablation runs of the paper's method, resumable",
        description="Train every ablation variant with several seeds, --jobs `pegrl train` "
        "processes at a time (or as Ray tasks with --ray); runs already in --results-dir "
        "are skipped, interrupted ones resumed, and every finished run is copied into "
        "--results-dir (pegrl results). Each variant is its recipe in --recipes-dir (so "
        "there is no --recipe); key=value overrides go to every fresh run.",
    )
    p.add_argument("--seeds", type=seed_int, nargs="+", default=[0, 1, 2], metavar="S",
                   help="training seeds of every variant")  # fmt: skip
    p.add_argument("--variants", nargs="+", default=None, metavar="NAME",
                   help="variants to run (default: all)")  # fmt: skip
    p.add_argument("--runs-dir", default="runs", help="parent folder of the run folders")
    p.add_argument("--results-dir", default="results", metavar="DIR",
                   help="where finished runs are kept (skipped when already there) and the "
                   "driver log is appended")  # fmt: skip
    p.add_argument("--jobs", type=positive_int, default=1, metavar="N",
                   help="runs trained at a time, each with train.threads=1 when N > 1")  # fmt: skip
    add_ray_arg(p, "every run a task of one CPU (train.threads=1)")
    p.add_argument(
        "--recipes-dir",
        default=None,
        metavar="DIR",
        help="the variants' recipes (default: recipes/ablations, else pegrl's own)",
    )
    add_recipe_args(p, recipe_help=None, nominal=False)
    p.add_argument("--dry-run", action="store_true", help="print what would run, run nothing")


def run(args: argparse.Namespace) -> int:
    """`pegrl ablations [--seeds ...] [--variants ...] [--jobs N | --ray ADDRESS] [--dry-run]
    [key=value ...]`:
    print the plan (`--dry-run`) or run it; the exit status of
    `pegrl.experiments.ablations.execute`."""
    import sys

    from pegrl.commands._args import overrides_of
    from pegrl.core.dispatch import placement_of
    from pegrl.experiments.ablations import RECIPES_DIR, execute, plan
    from pegrl.io import writable_dir

    placement_of(args.jobs, args.ray)  # --jobs with --ray fails before anything is planned
    overrides = overrides_of(args)
    if not args.dry_run:
        writable_dir(args.runs_dir, "--runs-dir")
        writable_dir(args.results_dir, "--results-dir")
    # from a checkout, the relative path keeps the printed commands short
    local = Path("recipes/ablations")
    recipes = args.recipes_dir or (local if local.is_dir() else RECIPES_DIR)
    runs = plan(
        args.variants, args.seeds, args.runs_dir, recipes, overrides, args.results_dir,
        args.jobs, args.ray,
    )  # fmt: skip
    if args.dry_run:
        for planned in runs:
            print(planned.describe())
        return 0
    argv = ["pegrl", *sys.argv[1:]]
    return execute(
        runs, args.runs_dir, results_dir=args.results_dir, jobs=args.jobs, ray=args.ray,
        argv=argv,
    )  # fmt: skip
