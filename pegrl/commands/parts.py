"""`pegrl parts`: the part family, each part's dimensions and the overrides that play it."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "parts",
        help="list the part family (shapes, sizes, clearances; --part NAME plays one)",
        description="The named parts of the family (docs/parts.md): the training parts, then "
        "the held-out ones. A command that builds a recipe takes --part NAME, the same as "
        "the part's sim.geometry overrides.",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object per part")


def run(args: argparse.Namespace) -> int:
    """Prints the family as a table (or JSON lines)."""
    from pegrl.commands._format import write_json
    from pegrl.config.parts import PARTS

    if args.json:
        for part in PARTS:
            write_json(
                {
                    "name": part.name,
                    "set": "held-out" if part.held_out else "training",
                    "shape": part.shape,
                    "hole_mm": part.dimensions,
                    "clearance_mm": part.clearance * 1e3,
                    "overrides": part.overrides(),
                }
            )
        return 0
    print(f"{'part':<17} {'set':<9} {'shape':<10} {'hole, mm':<10} {'clearance, mm':<14}")
    for part in PARTS:
        group = "held-out" if part.held_out else "training"
        print(
            f"{part.name:<17} {group:<9} {part.shape:<10} {part.dimensions:<10} "
            f"{part.clearance * 1e3:<14.3f}"
        )
    print(
        "play one: --part NAME on any command that takes a recipe (pegrl parts --json: "
        "its sim.geometry overrides)"
    )
    return 0
