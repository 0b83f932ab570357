"""`pegrl` command line: guide, bench, train, eval, ablations, report.

Each sub-command lives in its own module; this file only parses arguments. A
`PegrlError` (bad input) prints one line on stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import sys

from pegrl.errors import PegrlError


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (no usage block), exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="pegrl", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("guide", help="run the guide controller alone and report its figures")
    p.add_argument("--phase", choices=["search", "insert"], required=True)
    p.add_argument("--episodes", type=_positive_int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--recipe", default=None, help="recipe YAML (default: built-in defaults)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("overrides", nargs="*", help="recipe overrides key=value")

    p = sub.add_parser("bench", help="benchmarks (print figures, never timed tests)")
    p.add_argument("what", choices=["physics", "env"])
    p.add_argument("--phase", choices=["search", "insert"], default="insert")
    p.add_argument("--steps", type=_positive_int, default=2000)
    p.add_argument("--json", action="store_true")

    p = sub.add_parser(
        "train",
        help="train a TD3 agent (pegrl.train)",
        description="Train from a recipe with key=value (or --key=value, as a wandb sweep "
        "agent passes them) overrides, or resume a run folder.",
        allow_abbrev=False,
    )
    p.add_argument("recipe", nargs="?", default=None, help="recipe YAML (recipes/*.yaml)")
    p.add_argument("overrides", nargs="*", help="recipe overrides key=value")
    p.add_argument("--resume", metavar="RUN_DIR", default=None, help="continue runs/<name>")
    p.add_argument("--runs-dir", default="runs", help="parent folder of run folders")
    p.add_argument("--overwrite", action="store_true", help="replace an existing run folder")

    p = sub.add_parser("eval", help="evaluate a trained run (pegrl.evaluate)", allow_abbrev=False)
    p.add_argument("run_dir", help="runs/<name>")
    p.add_argument("--episodes", type=_positive_int, default=None, help="default: recipe's")
    p.add_argument("--seed", type=int, default=None, help="default: train.eval.seed")
    p.add_argument("--guide", action="store_true", help="evaluate the guide on the same seeds")
    p.add_argument("--per-episode", action="store_true", help="include per-episode figures")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument(
        "--video",
        action="store_true",
        help="also render episode --seed to RUN/videos/*.mp4, logged to wandb if the run uses it",
    )
    # Robustness evaluation (pegrl.robustness): RUN may also be a recipe file with --guide.
    p.add_argument(
        "--noise", nargs="+", action="extend", metavar="KIND:TARGET:LEVEL",
        help="noise settings (KIND gaussian|uniform|bias, TARGET control|ft; join with +)",
    )  # fmt: skip
    p.add_argument(
        "--noise-sweep", nargs="+", action="extend", metavar="KIND:TARGET:L1,L2",
        help="one setting per level, e.g. gaussian:ft:0,1,2,5",
    )  # fmt: skip
    p.add_argument(
        "--set",
        nargs="+",
        action="extend",
        metavar="KEY=VALUE",
        help="recipe overrides for the evaluation, e.g. insert.max_steps=40",
    )
    p.add_argument("--out", default=None, help="folder for robustness/ (default: the run)")

    p = sub.add_parser("ablations", help="SPEC §7 ablation runs, resumable (pegrl.ablations)")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--variants", nargs="+", default=None, help="default: all")
    p.add_argument("--runs-dir", default="runs")
    p.add_argument("--recipes-dir", default="recipes/ablations")
    p.add_argument(
        "--set",
        nargs="+",
        action="extend",
        metavar="KEY=VALUE",
        help="extra overrides for fresh runs",
    )
    p.add_argument("--dry-run", action="store_true", help="print what would run, run nothing")

    p = sub.add_parser("report", help="docs/report.md and figures from runs (pegrl.report)")
    p.add_argument("--runs-dir", default="runs")
    p.add_argument("--out", default="docs/report.md")
    p.add_argument("--figures", default=None, help="default: figures/ beside --out")
    p.add_argument(
        "--guide-json",
        default=None,
        help="guide evaluation JSON (default: runs/guide-insert/robustness/guide.json)",
    )
    p.add_argument(
        "--main-run",
        default=None,
        help="run compared with the guide on the same seeds (default: runs/insert)",
    )
    p.add_argument(
        "--notes",
        default="docs/report-notes.md",
        help="markdown quoted as the report's Discussion (why pegrl disagrees where it does)",
    )

    _add_issue6_parsers(sub)
    return parser


_SRC_HELP = (
    "a run folder, a policy folder (pegrl export), 'pretrained' (models/<phase>/) or 'guide'"
)


def _add_issue6_parsers(sub: argparse._SubParsersAction) -> None:
    """assemble, export, render (pegrl.assembly, pegrl.policies, pegrl.render)."""
    p = sub.add_parser("assemble", help="search then insert in one physics (pegrl.assembly)")
    p.add_argument("--search", required=True, metavar="SRC", help=_SRC_HELP)
    p.add_argument("--insert", required=True, metavar="SRC", help=_SRC_HELP)
    p.add_argument("--episodes", type=_positive_int, default=10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--recipe", default=None, help="recipe YAML for a guide (default: the other's)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")

    p = sub.add_parser("export", help="write a shipped policy folder from a run (pegrl.policies)")
    p.add_argument("run_dir", help="runs/<name>")
    p.add_argument("--out", required=True, help="e.g. models/insert")

    p = sub.add_parser("render", help="headless mp4 of one episode with a force inset")
    p.add_argument("src", metavar="SRC", help=_SRC_HELP + " (assemble: the insert policy)")
    p.add_argument("--phase", choices=["search", "insert", "assemble"], default="insert")
    p.add_argument("--out", required=True, help="output .mp4")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--search", default=None, metavar="SRC", help="assemble: search policy")
    p.add_argument("--recipe", default=None, help="recipe YAML for a guide")
    p.add_argument("--width", type=_positive_int, default=640)
    p.add_argument("--height", type=_positive_int, default=480)
    p.add_argument("--fps", type=_positive_int, default=30)
    p.add_argument("--json", action="store_true", help="print the episode's figures as JSON")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:
        if args.command != "train":
            parser.error(f"unrecognized arguments: {' '.join(extra)}")
        # `--key=value` (wandb sweep agent style) lands here: recipe overrides.
        args.overrides = [*args.overrides, *extra]
    if args.command == "train" and not args.resume:
        from pegrl.sweeps import sweep_run_overrides

        # Under a wandb sweep agent each trial gets its own run folder (first: `name=` wins).
        args.overrides = [*sweep_run_overrides(), *args.overrides]
    try:
        if args.command == "guide":
            from pegrl.sim.guide_run import run_guide_command

            return run_guide_command(args)
        if args.command == "bench":
            from pegrl.bench import run_bench_command

            return run_bench_command(args)
        if args.command == "train":
            from pegrl.train import run_train_command

            return run_train_command(args)
        if args.command == "eval":
            from pegrl.evaluate import run_eval_command

            return run_eval_command(args)
        if args.command == "assemble":
            from pegrl.assembly import run_assemble_command

            return run_assemble_command(args)
        if args.command == "export":
            from pegrl.policies import run_export_command

            return run_export_command(args)
        if args.command == "render":
            from pegrl.render import run_render_command

            return run_render_command(args)
        if args.command == "ablations":
            from pegrl.ablations import run_ablations_command

            return run_ablations_command(args)
        if args.command == "report":
            from pegrl.report import run_report_command

            return run_report_command(args)
    except PegrlError as exc:
        print(f"pegrl: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pegrl: interrupted", file=sys.stderr)
        return 130
    parser.error(f"unknown command {args.command}")
    return 2


if __name__ == "__main__":
    sys.exit(main())
