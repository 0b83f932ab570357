"""`pegrl assemble`: hole search then hole insert in one physics."""

from __future__ import annotations

import argparse
from typing import Any

from pegrl.commands._args import SRC_HELP, add_recipe_args, add_report_arg, add_seed, episode_count


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "assemble",
        help="search then insert in one physics",
        description="Episodes of hole search then hole insert in one physics (no reset at "
        "the hand-over). The scene is the insert policy's recipe; a 'guide' takes --recipe, "
        "else the other policy's recipe; key=value overrides apply to both.",
    )
    p.add_argument("--search", required=True, metavar="SRC", help="search " + SRC_HELP)
    p.add_argument("--insert", required=True, metavar="SRC", help="insert " + SRC_HELP)
    p.add_argument("--episodes", type=episode_count, default=10, help="assembly episodes")
    add_seed(p, 0)
    add_report_arg(p)
    add_recipe_args(p, recipe_help="recipe YAML of a guide (default: the other policy's)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


TOP_KEYS = (
    "episodes", "seed", "seed_range", "success_rate", "wilson_low", "mean_total_steps",
    "peak_force_n", "peak_substep_force_n",
)  # fmt: skip
"""The overall figures of the human-readable table, in order."""
PHASE_KEYS = ("episodes", "success_rate", "mean_steps", "peak_force_n")
"""The per-phase figures of the human-readable table."""


def format_assembly(summary: dict[str, Any]) -> str:
    """Human-readable lines of `pegrl.evaluation.assembly.evaluate_assembly` output."""
    from pegrl.commands._format import table_line
    from pegrl.evaluation.assembly import PHASE_ORDER

    pol = summary["policies"]
    lines = [
        table_line(f"{phase} policy", f"{pol[phase]['source']} ({pol[phase]['kind']})")
        for phase in PHASE_ORDER
    ]
    lines += [table_line(key, summary.get(key)) for key in TOP_KEYS]
    for phase in PHASE_ORDER:
        block = summary[phase]
        lines += [table_line(f"{phase} {key}", block[key]) for key in PHASE_KEYS if key in block]
    lines.append(table_line("failure_reasons", summary["failure_reasons"]))
    lines += [table_line("note", n) for n in summary["notes"]]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """`pegrl assemble --search SRC --insert SRC --episodes N --seed S [--recipe R]
    [key=value ...] [--json]`."""
    from pegrl.commands._args import overrides_of
    from pegrl.commands._policy import check_recipe_use
    from pegrl.policies.sources import resolve_source

    resolve_source(args.search, "search")  # fail fast, before the heavy imports
    resolve_source(args.insert, "insert")
    check_recipe_use([args.search, args.insert], args.recipe)
    overrides = overrides_of(args)
    from pegrl.core.seeding import check_reporting

    check_reporting(args.seed, args.episodes, args.report)
    import torch

    from pegrl.commands._format import jsonable, write_json
    from pegrl.commands._policy import load_pair_with
    from pegrl.evaluation.assembly import evaluate_assembly

    search, insert = load_pair_with(args.search, args.insert, args.recipe, overrides)
    torch.set_num_threads(max(1, min(search.cfg.train.eval.threads, insert.cfg.train.eval.threads)))
    summary = evaluate_assembly(search, insert, args.episodes, args.seed)
    if args.json:
        write_json(jsonable(summary))
    else:
        print(format_assembly(summary))
    return 0
