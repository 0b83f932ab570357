"""The part tables of docs/parts.md from the committed grids (results/grids/parts-*):
one row a part, a column per (grid, controller) with its successes of 30, mean steps of
the successes and aborts.

    python investigations/parts/tables.py
"""

from __future__ import annotations

import json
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
SPECIALISTS = Path("results/parts")


def cell(result: dict) -> str:
    wins = round(result["success_rate"] * result["episodes"])
    steps = "" if result["mean_steps"] is None else f", {result['mean_steps']:.0f} steps"
    aborts = ", ".join(f"{k} {v}" for k, v in sorted(result["aborts"].items()))
    truncated = f"{result['truncated']} trunc." if result["truncated"] else ""
    tail = "; ".join(t for t in (aborts, truncated) if t)
    return f"{wins}{steps}" + (f" ({tail})" if tail else "")


def table(columns: tuple[tuple[str, str, str], ...]) -> str:
    folders = {folder for _, folder, _ in columns}
    grids = {folder: json.loads((GRIDS / folder / "grid.json").read_text()) for folder in folders}
    names = [c["name"] for c in next(iter(grids.values()))["conditions"]]
    lines = ["| part | " + " | ".join(t for t, _, _ in columns) + " |",
             "|---|" + "---|" * len(columns)]  # fmt: skip
    for name in names:
        row = []
        for _, folder, controller in columns:
            by_name = {c["name"]: c for c in grids[folder]["conditions"]}
            row.append(cell(by_name[name]["results"][controller]))
        lines.append(f"| {name} | " + " | ".join(row) + " |")
    return "\n".join(lines)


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
        part = next(p for p in by_part if run.name.startswith(f"spec-{p}-"))
        own = json.loads((run / "own_part_700000.json").read_text())
        final = json.loads((run / "final_eval.json").read_text())
        guide = json.loads((run / "teacher_final_eval.json").read_text())
        lines.append(
            f"| {run.name} | {part} | {cell(own)} | {cell(by_part[part])} | "
            f"{rate(final)} | {rate(guide)} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    print("Aligned (start yaw 0):\n")
    print(table(ALIGNED))
    print("\nStarted up to 10 deg off the hole's yaw (insert.start_yaw_deg=10):\n")
    print(table(TURNED))
    print("\nThe two specialists on every part at 10 deg:\n")
    print(table(TRANSFER))
    print("\nSpecialists:\n")
    print(specialists())
