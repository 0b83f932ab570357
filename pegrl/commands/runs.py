"""`pegrl runs diff A B`: where two runs differ (recipe, environment, first metrics
divergence); `pegrl runs profile RUN`: where a run's wall time went."""

from __future__ import annotations

import argparse
import json
from typing import Any

from pegrl.errors import PegrlError


def _rtol(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number >= 0")
    return value


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "runs",
        help="compare run folders (recipes, what each ran on, where their metrics part), or "
        "profile one (its time by stage)",
    )
    p.add_argument("action", choices=["diff", "profile"],
                   help="diff: compare two run folders; profile: time by stage")  # fmt: skip
    p.add_argument("a", metavar="A", help="a run folder (runs/<name>)")
    p.add_argument("b", metavar="B", nargs="?", default=None,
                   help="diff: the run folder to compare it with")  # fmt: skip
    p.add_argument(
        "--rtol",
        type=_rtol,
        default=0.0,
        help="relative tolerance for metric values (default 0: the first value that is not "
        "bit-identical); time/ metrics are never compared",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def _show(value: Any) -> str:
    return json.dumps(value) if isinstance(value, (list, dict)) else str(value)


def run(args: argparse.Namespace) -> int:
    """Prints the differences; exit 0 whether or not the runs differ (it is a report)."""
    from pegrl.commands._format import jsonable, write_json

    if args.action == "profile":
        from pegrl.runs.profile import profile_markdown, run_profile

        if args.b is not None:
            raise PegrlError(f"runs profile takes one run folder, got a second: {args.b}")
        profile = run_profile(args.a)
        if args.json:
            write_json(jsonable(profile), sort_keys=False)
        else:
            print(profile_markdown(profile))
        return 0
    if args.b is None:
        raise PegrlError("runs diff needs two run folders: pegrl runs diff A B")
    from pegrl.runs.info import diff_runs

    d = diff_runs(args.a, args.b, rtol=args.rtol)
    if args.json:
        write_json(jsonable(d.to_json()), sort_keys=False)
        return 0
    print(f"A: {d.a}\nB: {d.b}")
    print(f"recipe: {len(d.recipe) or 'no'} key(s) differ")
    for key, x, y in d.recipe:
        print(f"  {key}: {_show(x)} | {_show(y)}")
    if d.sessions == (0, 0):
        print("environment: neither run recorded one (run.yaml)")
    else:
        print(
            f"environment: {len(d.environment) or 'no'} key(s) differ "
            f"({d.sessions[0]} | {d.sessions[1]} session(s))"
        )
    for key, x, y in d.environment:
        print(f"  {key}: {_show(x)} | {_show(y)}")
    div, (la, lb) = d.divergence, d.last_steps
    tol = "exact" if d.rtol == 0 else f"rtol {d.rtol:g}"
    if la is None or lb is None:
        print("metrics: nothing to compare (a run has no metrics.csv rows)")
    elif div is None:
        line = f"metrics: no divergence ({tol}) in {d.rows_compared} rows up to step {min(la, lb)}"
        if la == lb:
            print(f"{line} (last steps {la} | {lb})")
        else:  # the longer run's rest is not compared: say so, not a bare "no divergence"
            short, long_ = ("A", "B") if la < lb else ("B", "A")
            print(
                f"{line}, where {short}'s metrics stop; {long_} goes on to step {max(la, lb)}, "
                "not compared"
            )
    else:
        rel = "" if div.relative is None else f" (relative {div.relative:.3g})"
        print(
            f"metrics: first divergence ({tol}) at step {div.step}, {div.key}: "
            f"{_show(div.a)} | {_show(div.b)}{rel}; {d.rows_compared} rows agreed before it"
        )
    return 0
