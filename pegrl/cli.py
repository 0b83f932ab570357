"""`pegrl` command line: guide, bench, train, eval.

Each sub-command lives in its own module; this file only parses arguments. A
`PegrlError` (bad input) prints one line on stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import os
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pegrl", description=__doc__.splitlines()[0])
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

    return parser


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering (STACK.md); before dm_control
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "guide":
            from pegrl.sim.guide_run import run_guide_command

            return run_guide_command(args)
        if args.command == "bench":
            from pegrl.bench import run_bench_command

            return run_bench_command(args)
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
