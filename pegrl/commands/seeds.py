"""`pegrl seeds`: one recipe trained on several seeds, and the spread (`make seeds`)."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from pegrl.commands._args import add_recipe_args, seed_int
from pegrl.core.resources import SHIPPED_INSERT_RECIPE
from pegrl.errors import PegrlError
from pegrl.io import portable_text

DEFAULT_SEEDS = [0, 1, 2, 3, 4]


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "seeds",
        help="train a recipe on several seeds and tabulate the spread, resumable",
        description="Train RECIPE once per seed (one `pegrl train` at a time; finished runs "
        "are skipped, interrupted ones resumed), copy each finished run's small files into "
        "--out, run the guide on the same evaluation seeds and write seeds.md, seeds.json "
        "and seeds.png there. key=value overrides go to every fresh run.",
    )
    p.add_argument("recipe", nargs="?", default=SHIPPED_INSERT_RECIPE,
                   help=f"the recipe to train (default {SHIPPED_INSERT_RECIPE}, the shipped "
                   "one)")  # fmt: skip
    p.add_argument("--seeds", type=seed_int, nargs="+", default=DEFAULT_SEEDS, metavar="S",
                   help="training seeds")  # fmt: skip
    p.add_argument("--runs-dir", default=None,
                   help="parent folder of the run folders (default runs/seeds/<recipe file "
                   "name>)")  # fmt: skip
    p.add_argument("--out", default=None,
                   help="results folder (committed: small files only; default "
                   "results/seeds/<recipe file name>, e.g. results/seeds/insert)")  # fmt: skip
    p.add_argument("--table-only", action="store_true",
                   help="train nothing: rebuild the table from --out")  # fmt: skip
    p.add_argument("--dry-run", action="store_true", help="print what would run, run nothing")
    add_recipe_args(p, recipe_help=None, nominal=False)


def run(args: argparse.Namespace) -> int:
    """Train (unless --table-only), collect, tabulate; exit 1 if a run failed (the table
    is still written from the finished ones), 130 when interrupted."""
    from pegrl.commands._args import overrides_of
    from pegrl.config import load_recipe
    from pegrl.experiments.ablations import DRIVER_KEYS, execute, plan_run
    from pegrl.experiments.seeds import guide_on_eval_seeds, seed_rows, write_table
    from pegrl.io import writable_dir

    overrides = overrides_of(args)
    for o in overrides:
        if o.split("=", 1)[0] in DRIVER_KEYS:
            raise PegrlError(f"seeds: override {o!r} is set by the driver per run")
    recipe = Path(args.recipe)
    cfg = load_recipe(recipe, overrides)  # a bad recipe or override fails before training
    runs_dir = Path(args.runs_dir) if args.runs_dir else Path("runs/seeds") / recipe.stem
    out = Path(args.out) if args.out else Path("results/seeds") / recipe.stem  # one per recipe
    rc = 0
    if not args.table_only:
        planned = [
            plan_run(recipe, cfg.name, s, f"{cfg.name}-s{s}", runs_dir, overrides, out)
            for s in args.seeds
        ]
        if args.dry_run:
            for p in planned:
                print(p.describe())
            return 0
        writable_dir(runs_dir, "--runs-dir")
        writable_dir(out, "--out")
        # the driver copies each finished run into `out` as it ends (pegrl.runs.results)
        rc = execute(planned, runs_dir, results_dir=out, argv=["pegrl", *sys.argv[1:]])
        if rc == 130:
            return rc
    if not out.is_dir():
        raise PegrlError(f"--out {out}: no such folder (nothing collected yet)")
    rows = seed_rows(out)
    if not rows:
        raise PegrlError(f"{out}: no finished runs")
    run_cfg = load_recipe(out / rows[0].run / "config.yaml")
    print(f"pegrl seeds: the guide on the evaluation seeds ({run_cfg.train.eval.episodes})",
          flush=True)  # fmt: skip
    guide = guide_on_eval_seeds(run_cfg, out)
    command = portable_text("pegrl seeds " + " ".join(shlex.quote(a) for a in sys.argv[2:]))
    data = write_table(rows, guide, out, f"{cfg.name}: {len(rows)} seeds", command)
    kept = data["spread"]["kept"]
    print(
        f"pegrl seeds: {len(rows)} runs; kept actor success {kept['success_mean']:.3f} "
        f"± {kept['success_sd']:.3f} (min {kept['success_min']:.2f}); guide "
        f"{guide['success_rate']:.3f}; {out}/seeds.md"
    )
    return rc
