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
    add_report_arg,
    add_seed,
    episode_count,
    positive_int,
)
from pegrl.core.resources import locate
from pegrl.core.seeding import check_reporting
from pegrl.errors import PegrlError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "eval",
        help="evaluate a policy on seeded episodes (success, steps, forces)",
        description="Deterministic episodes of a policy on seeds S, S+1, ... (success rate, "
        "Wilson bound, steps, forces); with --noise / --noise-sweep, the robustness "
        "evaluation (one trace per setting, merged JSON); named conditions are `pegrl "
        "grid`. `pegrl eval RECIPE.yaml --guide` is short for `pegrl eval guide --recipe "
        "RECIPE.yaml`.",
    )
    p.add_argument("src", metavar="SRC", help=SRC_HELP + ", or a recipe file with --guide")
    p.add_argument("--phase", choices=["search", "insert"], default=None,
                   help="the phase of 'pretrained' or 'guide' (a folder says its own)")  # fmt: skip
    p.add_argument("--episodes", type=episode_count, default=None,
                   help="episodes (default: the recipe's train.eval.episodes)")  # fmt: skip
    add_seed(p, None, " (default: the recipe's train.eval.seed)")
    add_report_arg(p)
    p.add_argument("--guide", action="store_true",
                   help="evaluate the guide on the policy's recipe and the same seeds")  # fmt: skip
    p.add_argument("--per-episode", action="store_true", help="include per-episode figures")
    p.add_argument("--penetration", action="store_true",
                   help="track the deepest contact penetration at every physics substep "
                   "(slower; adds max_penetration_mm, the accuracy bar of method §1)")  # fmt: skip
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
    # moved to its own command; kept hidden so that an old command line gets one line
    p.add_argument("--grid", default=None, help=argparse.SUPPRESS)
    p.add_argument("--jobs", type=positive_int, default=1, metavar="N",
                   help="--noise: noise settings N at a time, in local worker "
                   "processes")  # fmt: skip
    add_ray_arg(p, "--noise: every noise setting a task of one CPU")
    p.add_argument("--resume", action="store_true",
                   help="--noise: skip the settings in --out DIR/robustness/<policy>.json "
                   "evaluated on the same seeds and episodes")  # fmt: skip
    add_recipe_args(p)
    p.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="folder of robustness/ (default: the run folder; runs/guide-<recipe name> for "
        "a guide, runs/model-<folder name> for a policy folder)",
    )


SUMMARY_KEYS = (
    "policy", "phase", "episodes", "seed", "seed_range", "success_rate", "wilson_low", "mean_steps",
    "p95_steps", "peak_force_n", "mean_abs_force_n", "peak_abs_fz_success_n",
    "max_penetration_mm", "mean_reward_per_step", "aborts", "truncated", "video",
)  # fmt: skip
"""The figures of the human-readable `pegrl eval` table, in order."""
EPISODE_COLUMNS = ("seed", "success", "steps", "peak_force_n", "mean_abs_force_n", "abort_name")
"""The columns of `--per-episode`'s table in text mode (`--json` has every figure)."""

ROBUSTNESS_OPTIONS = ("noise", "noise_sweep", "out")
"""Options that make `pegrl eval` a robustness evaluation."""


def format_summary(summary: dict[str, Any]) -> str:
    """Human-readable lines of `pegrl.evaluation.episodes.evaluate_policy` output."""
    from pegrl.commands._format import format_table, format_value

    text = format_table(summary, SUMMARY_KEYS)
    rows = summary.get("per_episode")
    if rows:  # --per-episode: one line per episode under the figures
        widths = [max(len(c), 6) for c in EPISODE_COLUMNS]
        lines = ["  ".join(f"{c:>{w}}" for c, w in zip(EPISODE_COLUMNS, widths, strict=True))]
        for row in rows:
            cells = (format_value(row.get(c)) for c in EPISODE_COLUMNS)
            lines.append("  ".join(f"{v:>{w}}" for v, w in zip(cells, widths, strict=True)))
        text += "\n" + "\n".join(lines)
    return text


def source_of(args: argparse.Namespace) -> tuple[str, str | None]:
    """(source, recipe): a recipe file given as SRC is the guide on that recipe."""
    if locate(args.src).is_file():  # recipes/...: also the packaged recipe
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

    src, recipe = source_of(args)
    policy = load_one(src, args.phase, recipe, overrides_of(args))
    from pegrl.policies.sources import GUIDE, load_policy

    cfg = policy.recipe
    if args.guide and policy.kind != "guide":  # the guide on the policy's recipe and seeds
        return cfg, load_policy(GUIDE, policy.phase, recipe=cfg).module, "guide"
    return cfg, policy.module, "guide" if policy.kind == "guide" else "actor"


def run(args: argparse.Namespace) -> int:
    """`pegrl eval SRC [--phase P] [--episodes N] [--seed S] [--guide] [--recipe R]
    [key=value ...] [--json] [--per-episode] [--video]`; with noise settings or --out, the
    robustness evaluation (`pegrl.evaluation.robustness`)."""
    if args.grid is not None:
        raise PegrlError(
            f"grids are their own command now: pegrl grid run {args.src} {args.grid} --out DIR"
        )
    if any(getattr(args, k, None) for k in ROBUSTNESS_OPTIONS):
        return run_robustness(args)
    if args.resume:
        raise PegrlError("--resume goes with --noise / --noise-sweep")
    if args.jobs != 1 or args.ray is not None:
        option = "--ray" if args.ray is not None else "--jobs"
        raise PegrlError(f"{option} goes with --noise / --noise-sweep")
    if args.video:
        from pegrl.core.gl import check_gl_backend
        from pegrl.policies.sources import is_run_dir

        if not is_run_dir(Path(args.src)):
            raise PegrlError(f"--video writes into a run folder's videos/: {args.src} is none")
        check_gl_backend()

    cfg, module, label = _load(args)  # bad input fails here, before the episode machinery

    from pegrl.commands._format import write_json
    from pegrl.evaluation.episodes import evaluate_policy
    from pegrl.io import portable_path

    seed = cfg.train.eval.seed if args.seed is None else args.seed
    episodes = cfg.train.eval.episodes if args.episodes is None else args.episodes
    check_reporting(seed, episodes, args.report)
    summary = evaluate_policy(
        cfg, module, episodes, seed, with_episodes=args.per_episode,
        track_penetration=args.penetration,
    )  # fmt: skip
    summary["policy"] = label
    summary["run"] = portable_path(args.src)  # no committed result names this machine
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

    src = locate(args.src)
    if src.is_dir() and is_run_dir(src):
        return src
    if src.is_file() or args.src == "guide":
        return Path("runs") / f"guide-{cfg.name}"
    return Path("runs") / f"model-{cfg.phase if args.src == 'pretrained' else src.name}"


def run_robustness(args: argparse.Namespace) -> int:
    """`pegrl eval SRC [--guide] [--noise ...] [--noise-sweep ...] [key=value ...]
    [--out DIR] [--jobs N | --ray ADDRESS] [--resume]`: every noise setting, its trace and
    the merged JSON."""
    from pegrl.evaluation.robustness import build_settings
    from pegrl.io import writable_dir

    for flag in ("video", "penetration"):
        if getattr(args, flag):
            raise PegrlError(f"--{flag} goes with a plain evaluation; drop --noise/--out for it")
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
    check_reporting(seed, episodes, args.report)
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
