"""The part tables of docs/parts.md from the committed grids (results/grids/parts-*):
one row a part, a column per (grid, controller) with its successes, mean steps of the
successes and aborts; with `--report`, the generalist's report (reporting seeds 800000 +
i, 100 a part) beside the teacher, the bound and each part's specialist
(results/parts/report/), and the assemblies.

    python investigations/parts/tables.py [--report | --turn generalist-turn-sS]

`--turn NAME`: the turning teacher's generalists (docs/turning.md, "A turning push"), their
screening, and NAME's report beside the turning teacher, the rim law and the bound.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

GRIDS = Path("results/grids")
ALIGNED = (  # (title, grid folder, controller)
    ("shipped policy", "parts-shipped", "policy"),
    ("teacher", "parts-shipped", "guide"),
    ("teacher, 0.125 ms", "parts-halfdt-teacher", "guide"),
)
TURNED = (
    ("teacher, no yaw control", "parts-yaw10-noyaw-teacher", "guide"),
    ("teacher, yaw control", "parts-yaw10-teacher", "guide"),
    ("teacher, yaw control, friction 0.3, tilt 2 deg", "parts-yaw10-f0.3-t2-teacher", "guide"),
)
TRANSFER = (
    ("teacher, yaw control", "parts-yaw10-teacher", "guide"),
    ("square-20 specialist", "parts-yaw10-spec-square-20", "policy"),
    ("square-35 specialist", "parts-yaw10-spec-square-35", "policy"),
)
SCREEN = (  # the generalists' choice (docs/parts.md, "The generalist"): 30 a part, 700000+
    ("teacher", "parts-yaw10-f0.3-t2-teacher", "guide"),
    ("generalist-s0", "parts-hard-generalist-s0", "policy"),
    ("generalist-s1", "parts-hard-generalist-s1", "policy"),
    ("generalist-q-s0", "parts-hard-generalist-q-s0", "policy"),
    ("generalist-q-s1", "parts-hard-generalist-q-s1", "policy"),
)
TURN_SCREEN = (  # the turning teacher's generalists (docs/turning.md, "A turning push")
    ("rim law", "parts-yaw10-f0.3-t2-teacher", "guide"),
    ("turning teacher", "parts-turn-screen/hard-turn0-d0.003-g40-ls0.05", "guide"),
    ("generalist-turn-s0", "parts-hard-generalist-turn-s0", "policy"),
    ("generalist-turn-s1", "parts-hard-generalist-turn-s1", "policy"),
    ("generalist-turn-tz-s0", "parts-hard-generalist-turn-tz-s0", "policy"),
    ("generalist-turn-tz-s1", "parts-hard-generalist-turn-tz-s1", "policy"),
    *(  # the rectangles' variants (docs/turning.md, "The rectangles' slow turn")
        (f"{v}-s{s}", f"parts-hard-{v}-s{s}", "policy")
        for v in (
            "generalist-turn-tz100",
            "generalist-turn-ft",
            "generalist-turn-tz-told",
            "generalist-turn-ft-pc",  # the part curriculum ("A part curriculum")
            "generalist-turn-ft-pc0",
            "generalist-turn-ft-pc-hold",  # its held-correction teacher ("Sliding while turning")
        )
        for s in (0, 1)
    ),
)
SPECIALISTS = Path("results/parts")
REPORT = SPECIALISTS / "report"
CHOSEN = "generalist-s1"  # by the rule of docs/parts.md, on the screening table


def cell(result: dict) -> str:
    wins = round(result["success_rate"] * result["episodes"])
    steps = "" if result["mean_steps"] is None else f", {result['mean_steps']:.0f} steps"
    aborts = ", ".join(f"{k} {v}" for k, v in sorted(result["aborts"].items()))
    truncated = f"{result['truncated']} trunc." if result["truncated"] else ""
    tail = "; ".join(t for t in (aborts, truncated) if t)
    return f"{wins}{steps}" + (f" ({tail})" if tail else "")


def grid_column(folder: str, controller: str) -> Callable[[str], str]:
    """A column of one grid's controller: its cell for a part, `-` where the grid is not
    (yet) there."""
    path = GRIDS / folder / "grid.json"
    if not path.is_file():
        return lambda name: "-"
    by_name = {c["name"]: c for c in json.loads(path.read_text())["conditions"]}
    return lambda name: cell(by_name[name]["results"][controller]) if name in by_name else "-"


def specialist_column(condition: str) -> Callable[[str], str]:
    """A column of the specialists' reporting evaluations on their own part."""

    def one(name: str) -> str:
        path = REPORT / f"spec-{name}-{condition}.json"
        text = path.read_text() if path.is_file() else ""
        return cell(json.loads(text)) if text.strip() else "-"

    return one


def table(columns: tuple[tuple[str, str, str], ...]) -> str:
    return rows([(title, grid_column(folder, ctl)) for title, folder, ctl in columns])


def rows(columns: list[tuple[str, Callable[[str], str]]]) -> str:
    names = [c["name"] for c in json.loads((GRIDS / "parts-shipped" / "grid.json").read_text())[
        "conditions"]]  # fmt: skip
    lines = ["| part | " + " | ".join(t for t, _ in columns) + " |",
             "|---|" + "---|" * len(columns)]  # fmt: skip
    for name in names:
        lines.append(f"| {name} | " + " | ".join(fn(name) for _, fn in columns) + " |")
    return "\n".join(lines)


def report(chosen: str = CHOSEN) -> str:
    """A generalist on the reporting seeds, both conditions, beside its teacher, the bound
    and the part's specialist on the same seeds; a turning teacher's generalist (not
    CHOSEN) beside the turning teacher's grids and the rim law of CHOSEN's (the same
    seeds)."""
    hard, aligned = f"parts-report-hard-{chosen}", f"parts-report-aligned-{chosen}"
    first, first_aligned = f"parts-report-hard-{CHOSEN}", f"parts-report-aligned-{CHOSEN}"
    turn = chosen != CHOSEN
    teacher = (
        ("parts-report-hard-teacher-turn", "parts-report-aligned-teacher-turn")
        if turn
        else (hard, aligned)
    )
    columns = [
        ("generalist, hard", grid_column(hard, "policy")),
        ("teacher, hard", grid_column(teacher[0], "guide")),
        *([("rim law, hard", grid_column(first, "guide"))] if turn else []),
        ("bound, hard", grid_column(first, "bound")),
        ("specialist, hard", specialist_column("hard")),
        ("generalist, aligned", grid_column(aligned, "policy")),
        ("teacher, aligned", grid_column(teacher[1], "guide")),
        *([("rim law, aligned", grid_column(first_aligned, "guide"))] if turn else []),
        ("specialist, aligned", specialist_column("aligned")),
    ]
    return rows(columns)


def assemblies(chosen: str = CHOSEN, search: str = "") -> str:
    """The assemblies per part: the shipped search (or `search`, a file-name prefix such
    as "search-family-s0-"), then a generalist (CHOSEN: the reported one), beside the
    shipped search then the rim law on the same seeds (training parts)."""
    lines = ["| part | assembly (100) | search | insert | teacher's assembly | its insert |",
             "|---|---|---|---|---|---|"]  # fmt: skip
    for path in sorted(REPORT.glob(f"assembly-{search}{chosen}-*.json")):
        part = path.stem.removeprefix(f"assembly-{search}{chosen}-")
        ours = json.loads(path.read_text())
        teacher = REPORT / f"assembly-teacher-{part}.json"  # the training parts'
        theirs = json.loads(teacher.read_text()) if teacher.is_file() else None
        row = [part, whole(ours), cell(ours["search"]), cell(ours["insert"])]
        row += [whole(theirs), cell(theirs["insert"])] if theirs else ["-", "-"]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def whole(assembly: dict) -> str:
    """An assembly's successes and, if any, its failures by reason."""
    fails = ", ".join(f"{k} {v}" for k, v in sorted(assembly["failure_reasons"].items()))
    return rate(assembly) + (f" ({fails})" if fails else "")


def rate(result: dict) -> str:
    return f"{round(result['success_rate'] * result['episodes'])} of {result['episodes']}"


def specialists() -> str:
    """One row a specialist: its own part at 10 deg (30 episodes from 700000) and its final
    evaluation (100 of its training scenes from 10000), each beside the teacher's on the
    same seeds."""
    teacher = json.loads((GRIDS / "parts-yaw10-teacher" / "grid.json").read_text())
    by_part = {c["name"]: c["results"]["guide"] for c in teacher["conditions"]}
    lines = [
        "| run | part | own part, 10 deg (30) | teacher | final evaluation (100) | teacher |",
        "|---|---|---|---|---|---|",
    ]
    for run in sorted(SPECIALISTS.glob("spec-*")):
        part = next((p for p in by_part if run.name.startswith(f"spec-{p}-")), None)
        if part is None:  # the turning teacher's (docs/turning.md), another table
            continue
        own = json.loads((run / "own_part_700000.json").read_text())
        final = json.loads((run / "final_eval.json").read_text())
        guide = json.loads((run / "teacher_final_eval.json").read_text())
        lines.append(
            f"| {run.name} | {part} | {cell(own)} | {cell(by_part[part])} | "
            f"{rate(final)} | {rate(guide)} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    if "--turn" in sys.argv[1:]:
        chosen = sys.argv[sys.argv.index("--turn") + 1]
        print("The turning teacher's generalists, hard condition (screening, 30 a part):\n")
        print(table(TURN_SCREEN))
        print(f"\n{chosen} on the reporting seeds (100 a part, 800000+):\n")
        print(report(chosen))
        print(f"\nAssemblies, the shipped search then {chosen} (100 a part, 800000+):\n")
        print(assemblies(chosen))
        print(f"\nAssemblies, search-family-s0 then {chosen} (100 a part, 800000+):\n")
        print(assemblies(chosen, "search-family-s0-"))
        sys.exit(0)
    if "--report" in sys.argv[1:]:
        print("The generalists on the hard condition (screening, 30 a part, 700000+):\n")
        print(table(SCREEN))
        print(f"\n{CHOSEN} on the reporting seeds (100 a part, 800000+):\n")
        print(report())
        print(f"\nAssemblies, the shipped search then {CHOSEN} (100 a part, 800000+):\n")
        print(assemblies())
        sys.exit(0)
    print("Aligned (start yaw 0):\n")
    print(table(ALIGNED))
    print("\nStarted up to 10 deg off the hole's yaw (insert.start_yaw_deg=10):\n")
    print(table(TURNED))
    print("\nThe two specialists on every part at 10 deg:\n")
    print(table(TRANSFER))
    print("\nSpecialists:\n")
    print(specialists())
