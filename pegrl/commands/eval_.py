"""`pegrl eval`: deterministic evaluation of a policy (and the guide on the same seeds),
with optional sensor/control noise settings."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from pegrl.commands._args import (
    SRC_HELP,
    add_ray_arg,
    add_recipe_args,
    add_seed,
    comma_list,
    positive_int,
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "eval",
        help="evaluate a policy on seeded episodes (success, steps, forces)",
        description="Deterministic episodes of a policy on seeds S, S+1, ... (success rate, "
        "Wilson bound, steps, forces); with --noise / --noise-sweep, the robustness "
        "evaluation (one trace per setting, merged JSON); with --grid FILE, every named "
        "condition of the file for the policy and the guide on the same seeds (JSON, "
        "markdown table, heat map in --out DIR). `pegrl eval RECIPE.yaml --guide` "
        "is short for `pegrl eval guide --recipe RECIPE.yaml`.",
    )
    p.add_argument("src", metavar="SRC", help=SRC_HELP + ", or a recipe file with --guide")
    p.add_argument("--phase", choices=["search", "insert"], default=None,
                   help="the phase of 'pretrained' or 'guide' (a folder says its own)")  # fmt: skip
    p.add_argument("--episodes", type=positive_int, default=None,
                   help="episodes (default: the recipe's train.eval.episodes; with --grid, "
                   "per condition and controller, the file's)")  # fmt: skip
    add_seed(p, None, " (default: the recipe's train.eval.seed; with --grid, the file's)")
    p.add_argument("--guide", action="store_true",
                   help="evaluate the guide on the policy's recipe and the same seeds")  # fmt: skip
    p.add_argument("--per-episode", action="store_true", help="include per-episode figures")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument(
        "--video",
        action="store_true",
        help="also render episode --seed to RUN/videos/*.mp4 (a run folder only), logged to "
        "wandb if the run uses it",
    )
    p.add_argument(
        "--noise", nargs="+", action="extend", metavar="KIND:TARGET:LEVEL",
        help="noise settings (KIND gaussian|uniform|bias, TARGET control|force|torque|ft, "
        "ft = force and torque with the same number; join with +)",
    )  # fmt: skip
    p.add_argument(
        "--noise-sweep", nargs="+", action="extend", metavar="KIND:TARGET:L1,L2",
        help="one setting per level, e.g. gaussian:force:0,1,2,5",
    )  # fmt: skip
    p.add_argument(
        "--grid", default=None, metavar="FILE",
        help="a grid file of named conditions (recipe overrides), e.g. "
        "recipes/grids/robustness.yaml; --episodes and --seed replace the file's",
    )  # fmt: skip
    p.add_argument("--jobs", type=positive_int, default=1, metavar="N",
                   help="--grid / --noise: grid cells (condition x controller) or noise "
                   "settings N at a time, in local worker processes")  # fmt: skip
    add_ray_arg(p, "--grid / --noise: every grid cell or noise setting a task of one CPU")
    p.add_argument("--controllers", type=comma_list, default=None, metavar="NAMES",
                   help="--grid: only these columns, e.g. policy (default: both)")  # fmt: skip
    p.add_argument("--resume", action="store_true",
                   help="--grid: skip the conditions in --out DIR/grid.json; --noise: skip "
                   "the settings in --out DIR/robustness/<policy>.json evaluated on the "
                   "same seeds and episodes")  # fmt: skip
    p.add_argument("--force", action="store_true",
                   help="--grid: replace the results in --out DIR")  # fmt: skip
    add_recipe_args(p, set_alias=True)
    p.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="folder of robustness/ (default: the run folder; runs/guide-<recipe name> for "
        "a guide, runs/model-<folder name> for a policy folder); with --grid, the folder of "
        "grid.json, grid.md and grid.png (required)",
    )


SUMMARY_KEYS = (
    "policy", "phase", "episodes", "seed", "success_rate", "wilson_low", "mean_steps",
    "p95_steps", "peak_force_n", "mean_abs_force_n", "mean_reward_per_step", "aborts",
    "truncated",
)  # fmt: skip
"""The figures of the human-readable `pegrl eval` table, in order."""

ROBUSTNESS_OPTIONS = ("noise", "noise_sweep", "out")
"""Options that make `pegrl eval` a robustness evaluation."""
NOT_WITH_GRID = ("noise", "noise_sweep", "guide", "video", "per_episode", "json")
"""Options of the other modes, refused with --grid (a grid runs the guide itself)."""
GRID_ONLY = ("force", "controllers")
"""Options only --grid takes."""


def format_summary(summary: dict[str, Any]) -> str:
    """Human-readable lines of `pegrl.evaluation.episodes.evaluate_policy` output."""
    from pegrl.commands._format import format_table

    return format_table(summary, SUMMARY_KEYS)


def _source(args: argparse.Namespace) -> tuple[str, str | None]:
    """(source, recipe): a recipe file given as SRC is the guide on that recipe."""
    from pegrl.errors import PegrlError

    if Path(args.src).is_file():
        if not args.guide:
            raise PegrlError(f"{args.src} is a recipe file: evaluating it needs --guide")
        if args.recipe is not None:
            raise PegrlError(f"{args.src} is a recipe file: --recipe {args.recipe} is a second")
        return "guide", args.src
    return args.src, args.recipe


def _load(args: argparse.Namespace) -> tuple[Any, Any, str]:
    """(the policy's recipe for its phase, the module to evaluate, its label)."""
    from pegrl.commands._args import overrides_of
    from pegrl.commands._policy import load_one
    from pegrl.policies.sources import GUIDE, load_policy

    src, recipe = _source(args)
    policy = load_one(src, args.phase, recipe, overrides_of(args))
    cfg = policy.recipe
    if args.guide and policy.kind != "guide":  # the guide on the policy's recipe and seeds
        return cfg, load_policy(GUIDE, policy.phase, recipe=cfg).module, "guide"
    return cfg, policy.module, "guide" if policy.kind == "guide" else "actor"


def run(args: argparse.Namespace) -> int:
    """`pegrl eval SRC [--phase P] [--episodes N] [--seed S] [--guide] [--recipe R]
    [key=value ...] [--json] [--per-episode] [--video]`; with noise settings or --out, the
    robustness evaluation (`pegrl.evaluation.robustness`)."""
    from pegrl.errors import PegrlError

    if args.grid is not None:
        return run_grid(args)
    given = [k for k in GRID_ONLY if getattr(args, k)]
    if given:
        raise PegrlError(f"--{given[0]} goes with --grid FILE")
    if any(getattr(args, k, None) for k in ROBUSTNESS_OPTIONS):
        return run_robustness(args)
    if args.resume:
        raise PegrlError("--resume goes with --grid FILE or --noise / --noise-sweep")
    if args.jobs != 1 or args.ray is not None:
        option = "--ray" if args.ray is not None else "--jobs"
        raise PegrlError(f"{option} goes with --grid or --noise / --noise-sweep")
    if args.video:
        from pegrl.core.gl import check_gl_backend
        from pegrl.policies.sources import is_run_dir

        if not is_run_dir(Path(args.src)):
            raise PegrlError(f"--video writes into a run folder's videos/: {args.src} is none")
        check_gl_backend()

    from pegrl.commands._format import write_json
    from pegrl.evaluation.episodes import evaluate_policy

    cfg, module, label = _load(args)
    seed = cfg.train.eval.seed if args.seed is None else args.seed
    episodes = cfg.train.eval.episodes if args.episodes is None else args.episodes
    summary = evaluate_policy(cfg, module, episodes, seed, with_episodes=args.per_episode)
    summary["policy"] = label
    summary["run"] = str(args.src)
    if args.video:  # an mp4 of episode `seed`, logged to wandb if the run uses it
        from pegrl.evaluation.video import eval_video

        summary["video"] = eval_video(args.src, seed, guide=label == "guide")["video"]
    if args.json:
        write_json(summary)
    else:
        print(format_summary(summary))
    return 0


def _default_out(args: argparse.Namespace, cfg: Any) -> Path:
    """Where robustness/ goes: a run folder holds its own; anything else (a policy folder
    may be the installed package's read-only copy) goes under runs/."""
    from pegrl.policies.sources import is_run_dir

    src = Path(args.src)
    if src.is_dir() and is_run_dir(src):
        return src
    if src.is_file() or args.src == "guide":
        return Path("runs") / f"guide-{cfg.name}"
    return Path("runs") / f"model-{cfg.phase if args.src == 'pretrained' else src.name}"


def run_robustness(args: argparse.Namespace) -> int:
    """`pegrl eval SRC [--guide] [--noise ...] [--noise-sweep ...] [key=value ...]
    [--out DIR] [--jobs N | --ray ADDRESS] [--resume]`: every noise setting, its trace and
    the merged JSON."""
    from pegrl.errors import PegrlError
    from pegrl.evaluation.robustness import build_settings
    from pegrl.io import writable_dir

    if args.video:
        raise PegrlError("--video renders a plain evaluation; drop --noise/--out for it")
    settings = build_settings(args.noise, args.noise_sweep)  # bad specs fail first
    from pegrl.core.dispatch import placement_of

    placement = placement_of(args.jobs, args.ray)
    if args.out is not None:
        writable_dir(args.out, "--out")

    from pegrl.commands._format import write_json
    from pegrl.evaluation.robustness import run_robustness as evaluate_settings

    cfg, module, label = _load(args)
    actor = None if label == "guide" else module
    out_dir = Path(args.out) if args.out else writable_dir(_default_out(args, cfg), "--out")
    seed = cfg.train.eval.seed if args.seed is None else args.seed
    episodes = cfg.train.eval.episodes if args.episodes is None else args.episodes
    result = evaluate_settings(
        cfg, actor, settings, episodes, seed, out_dir, str(args.src), progress=not args.json,
        placement=placement, resume=args.resume,
    )  # fmt: skip
    if args.json:
        write_json(result)
    else:
        kept = f" ({len(result['resumed'])} kept from before)" if result["resumed"] else ""
        print(f"pegrl: {len(settings)} setting(s){kept} written to {result['path']}")
    return 0


def _grid_out(args: argparse.Namespace) -> Path:
    """--out DIR of a grid: writable, and holding no earlier results unless --resume or
    --force says what to do with them."""
    from pegrl.errors import PegrlError
    from pegrl.evaluation.grid import GRID_JSON
    from pegrl.io import writable_dir
    from pegrl.report.grid import GRID_MD, GRID_PNG

    if args.out is None:
        raise PegrlError("--grid needs --out DIR (grid.json, grid.md and grid.png go there)")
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
    """`pegrl eval SRC --grid FILE --out DIR [--episodes N] [--seed S] [--resume | --force]
    [--jobs N | --ray ADDRESS] [key=value ...]`: the grid file and every condition are
    checked, then the output folder, before any episode runs (`pegrl.evaluation.grid`)."""
    from pegrl.errors import PegrlError

    given = [k for k in NOT_WITH_GRID if getattr(args, k, None)]
    if given:
        raise PegrlError(f"--{given[0].replace('_', '-')} does not go with --grid")
    from pegrl.evaluation.grid import condition_policies, controllers_of, load_grid

    grid = load_grid(args.grid).with_run(args.episodes, args.seed)
    from pegrl.core.dispatch import placement_of

    placement = placement_of(args.jobs, args.ray)

    from pegrl.commands._args import overrides_of
    from pegrl.commands._policy import load_one

    src, recipe = _source(args)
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
