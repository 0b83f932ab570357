"""The `pegrl` sub-commands, one module each: argument parsing and printing only.

Every module here exports `add_parser(subparsers)` (its `argparse` sub-parser, with help
for every option) and `run(args) -> int` (the exit status). The library code they call
lives in the layers below (`pegrl.evaluation`, `pegrl.train`, `pegrl.report`, ...); this
is the only package whose imports sit inside functions, so that `pegrl --help` does not
load torch or MuJoCo.
"""

from __future__ import annotations

COMMANDS: tuple[str, ...] = (
    "train",
    "eval",
    "grid",
    "assemble",
    "render",
    "parts",
    "export",
    "bench",
    "ablations",
    "seeds",
    "report",
    "plot",
    "runs",
    "results",
)
"""Sub-command names, in `pegrl --help` order; each is the module `pegrl.commands.<name>`
(`eval` is `pegrl.commands.eval_`, as `eval` is a Python builtin)."""


def module_name(command: str) -> str:
    """The module of `command` inside this package."""
    return "eval_" if command == "eval" else command
