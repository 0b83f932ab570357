"""The hard-grid score of the five-seed rule for the equivariant actor (docs/journal/, "A
budget that stops, and the lateral drift", "The rule for five seeds"): a run's screening
hard grid (results/grids/hard-RUN/grid.json) with each deterministic row counted once.

A row whose start has neither tilt nor offset (`f<friction>-c<clearance>-t0-l0`) is one
scene played 20 times with every draw off, so its 20 episodes are one outcome: it adds its
success fraction (0 to 1), every other row its successes (0 to 20). The most is 22 x 20 +
4 = 444.

    python investigations/lateral-drift/score.py stop2-s0 equi-s0
"""

import json
import re
import sys
from pathlib import Path

DETERMINISTIC = re.compile(r"f[\d.]+-c\d+-t0-l0$")
GRIDS = Path(__file__).resolve().parents[2] / "results" / "grids"


def score(run: str) -> float:
    """The run's score on its screening hard grid (see the module docstring)."""
    grid = json.loads((GRIDS / f"hard-{run}" / "grid.json").read_text())
    total = 0.0
    for condition in grid["conditions"]:
        r = condition["results"]["policy"]
        wins = r["success_rate"] * r["episodes"]
        total += r["success_rate"] if DETERMINISTIC.match(condition["name"]) else wins
    return total


if __name__ == "__main__":
    for run in sys.argv[1:]:
        print(f"{run}: {score(run):.1f} of 444")
