"""The `pegrl` command line: the top-level parser and the table of sub-commands.

Each sub-command is a module of `pegrl.commands` (`add_parser`, `run`). A `PegrlError`
(bad input) prints one line on stderr and exits with status 2, and so does an `OSError` on a
file the user named (a folder that cannot be created, a full disk); Ctrl-C exits with 130,
and output into a pipe its reader closed (`| head`) with 141, quietly.
Arguments argparse does not know are recipe overrides only in the forms `key=value` and
`--key=value` with `key` a recipe key (`pegrl.commands._args.split_extra_args`), for the
commands that take overrides; anything else (`--episode 3`) is `unrecognized arguments`.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import sys
import warnings
from importlib import metadata
from types import ModuleType

from pegrl.commands import COMMANDS, module_name
from pegrl.commands._args import split_extra_args
from pegrl.core.extras import require
from pegrl.errors import PegrlError, PegrlWarning


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Every option's default in its help (unless the help already says it, or there is
    none to say: a flag, or None meaning "see the help"); the commands' names in a column
    wide enough for each to keep its help on its line."""

    def add_argument(self, action: argparse.Action) -> None:
        super().add_argument(action)
        if isinstance(action, argparse._SubParsersAction):  # listed one indent deeper
            names = [len(self._format_action_invocation(a)) for a in action._get_subactions()]
            widest = max(names, default=0) + self._current_indent + 2
            self._action_max_length = max(self._action_max_length, widest)

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if "default" in text or default is None or default is False or default == []:
            return text  # (0 == False: compared by identity)
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (no usage block), exit status 2, no abbreviated
    options (a prefix of a flag is a mistake, not a shorthand), defaults in the help."""

    def __init__(self, *args, **kwargs) -> None:  # type: ignore[no-untyped-def]
        kwargs.setdefault("allow_abbrev", False)
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def command_module(command: str) -> ModuleType:
    """The `pegrl.commands` module of a sub-command."""
    return importlib.import_module(f"pegrl.commands.{module_name(command)}")


def _version() -> str:
    try:
        return metadata.version("pegrl")
    except metadata.PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every sub-command's sub-parser."""
    parser = _Parser(
        prog="pegrl",
        description="TD3 with an annealed guide controller for UR5 peg-in-hole insertion.",
    )
    parser.add_argument("--version", action="version", version=f"pegrl {_version()}")
    sub = parser.add_subparsers(
        dest="command", required=True, parser_class=_Parser, title="commands", metavar="COMMAND"
    )
    for command in COMMANDS:
        command_module(command).add_parser(sub)
    return parser


_SHOW_WARNING = warnings.showwarning
_SHOWN: set[str] = set()


def _show_warning(message, category, filename, lineno, file=None, line=None):  # type: ignore[no-untyped-def]
    """A `PegrlWarning` as one line, `pegrl: warning: ...` (no file, line or source text),
    each text once per process (a recipe built twice, as a guide's check and its policy,
    says it once); every other warning as Python shows it."""
    if issubclass(category, PegrlWarning):
        if str(message) not in _SHOWN:
            _SHOWN.add(str(message))
            print(f"pegrl: warning: {message}", file=sys.stderr if file is None else file)
        return
    _SHOW_WARNING(message, category, filename, lineno, file, line)


FULL_DISK = (
    "the disk is full (No space left on device): free space and run the command again (a "
    "training run continues from its last checkpoint, which a full disk leaves intact, with "
    "`pegrl train --resume RUN`)"
)
"""The line of a write the disk refused, where no file is named (atomic writes leave the
previous file whole)."""

MOVED: dict[str, str] = {
    "guide": "pegrl eval guide --phase P --penetration (episode i from seed S + i, as before)",
}
"""Sub-commands that became part of another, and what to type instead."""


def _quiet_stdout() -> None:
    """Point stdout at /dev/null after its pipe closed, so that the interpreter's last flush
    at exit does not print a second BrokenPipeError (Python's documented recipe, "Note on
    SIGPIPE")."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout replaced by something without a descriptor
        pass
    finally:
        os.close(devnull)


def main(argv: list[str] | None = None) -> int:
    """Parse `argv` (default: the command line), run the sub-command, return its status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in MOVED:
        print(f"pegrl: error: `pegrl {argv[0]}` is now `{MOVED[argv[0]]}`", file=sys.stderr)
        return 2
    warnings.showwarning = _show_warning
    _SHOWN.clear()  # once per command (main() runs many in one process in the tests)
    # TorchRL logs INFO lines ("Initialized LazyTensorStorage ...") to stdout, where they
    # would break `--json` output; its own variable, read when torchrl is first imported
    # (the commands import it lazily, after this line), keeps warnings and errors only.
    os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")
    parser = build_parser()
    if not argv:  # bare `pegrl`: the commands, not "the following arguments are required"
        parser.print_help()
        return 2
    args, extra = parser.parse_known_args(argv)
    module = command_module(args.command)
    if extra:
        # argparse leaves over a key=value that follows an option (a positional list after
        # another positional ends at the first option) and every --key=value
        overrides, unknown = split_extra_args(extra, hasattr(args, "overrides"))
        if unknown:
            parser.error(f"unrecognized arguments: {' '.join(unknown)}")
        args.overrides = [*args.overrides, *overrides]
    try:
        if getattr(args, "ray", None) and not getattr(args, "dry_run", False):
            require("--ray", "ray")  # before the command makes its output folder
        return module.run(args)
    except PegrlError as exc:
        print(f"pegrl: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `pegrl train --help-config | head`: the reader has had enough
        _quiet_stdout()
        return 141  # 128 + SIGPIPE, what a shell reports for a writer the pipe stopped
    except OSError as exc:
        if exc.errno == errno.ENOSPC and exc.filename is None:  # a write the disk refused
            print(f"pegrl: error: {FULL_DISK}", file=sys.stderr)
            return 2
        if exc.filename is None:  # not about a file: a bug, keep its traceback
            raise
        print(f"pegrl: error: {exc.filename}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pegrl: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
