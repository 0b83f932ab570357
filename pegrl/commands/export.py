"""`pegrl export`: a trained actor as a pegrl policy folder, ONNX or TorchScript."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from pegrl.commands._args import SRC_HELP, add_recipe_args, overrides_of


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "export",
        help="write a trained actor as a policy folder, ONNX or TorchScript",
        description="Write a trained actor: a pegrl policy folder (actor.pt + policy.yaml, "
        "from a run folder), or for a robot controller ONNX / TorchScript taking the raw "
        "SI observation (deadband and observation scale inside) and giving the normalised "
        "action in [-1, 1], with controller.yaml describing both. Never overwrites an "
        "existing file without --force.",
    )
    p.add_argument("src", metavar="SRC", help=SRC_HELP + " (policy format: a run folder)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder, e.g. models/insert")
    p.add_argument(
        "--format",
        choices=["policy", "onnx", "torchscript"],
        default="policy",
        help="policy: pegrl policy folder (default); onnx: actor.onnx; "
        "torchscript: actor.torchscript.pt",
    )
    p.add_argument(
        "--phase",
        choices=["search", "insert"],
        default=None,
        help="the phase of a shipped name such as 'pretrained' (a folder knows its own)",
    )
    p.add_argument("--force", action="store_true", help="replace files already in DIR")
    add_recipe_args(p, recipe_help=None, nominal=False)


def run(args: argparse.Namespace) -> int:
    """`pegrl export SRC --out DIR [--format F] [--phase P] [--force] [key=value ...]`."""
    if args.format == "onnx":
        from pegrl.core.extras import require

        require("pegrl export --format onnx", "onnx")  # before torch or any folder
    if args.format == "policy":
        from pegrl.runs.folder import require_run_dir

        require_run_dir(args.src)  # fail fast, before the heavy imports
    from pegrl.policies.formats import export_policy

    written = export_policy(
        args.src,
        args.out,
        args.format,
        phase=args.phase,
        force=args.force,
        overrides=overrides_of(args),
        reevaluate=_reevaluate,
    )
    if args.format == "policy":
        from pegrl.policies.sources import read_model_meta

        phase = read_model_meta(written)["phase"]
        print(f"pegrl: exported {phase} actor of {args.src} to {written}")
    else:
        print(f"pegrl: exported {args.src} as {args.format} to {written} (see controller.yaml)")
    return 0


def _reevaluate(policy: Any, episodes: int, seed: int) -> dict[str, Any]:
    """The run's final evaluation (its episodes and seeds, `train.eval.threads`) played
    again by `policy`, the exported actor with the command line's overrides."""
    from pegrl.evaluation.episodes import evaluate_policy

    print(
        f"pegrl: evaluating the export with its overrides on the run's final-evaluation "
        f"episodes ({episodes} from seed {seed})",
        file=sys.stderr,
    )
    return evaluate_policy(policy.recipe, policy.module, episodes, seed)
