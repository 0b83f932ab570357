"""The stiff-holder rule (docs/journal/, "A stiff holder", "The rule"): over two seeds of a
variant, the rigid-holder row of the screening hard grid at least 12 of 40, the other 25
rows at least 951 of 1000, each screening nominal at least 199 of 200.

    python investigations/stiff-holder/rule.py stiff
"""

import json
import sys
from pathlib import Path

GRIDS = Path(__file__).resolve().parents[2] / "results" / "grids"


def wins(cell: dict) -> int:
    return round(cell["success_rate"] * cell["episodes"])


variant = sys.argv[1]
rigid = other = 0
nominal = []
for seed in (0, 1):
    hard = json.loads((GRIDS / f"hard-{variant}-s{seed}" / "grid.json").read_text())
    cells = {c["name"]: c["results"]["policy"] for c in hard["conditions"]}
    assert hard["seed"] == 700000 and hard["episodes"] == 20
    r = wins(cells.pop("rigid-holder"))
    o = sum(wins(c) for c in cells.values())
    nom = json.loads((GRIDS / f"nominal200-screen-{variant}-s{seed}" / "grid.json").read_text())
    n = wins(nom["conditions"][0]["results"]["policy"])
    print(
        f"{variant}-s{seed}: rigid holder {r} of 20, the other rows {o} of 500, nominal {n} of 200"
    )
    rigid, other = rigid + r, other + o
    nominal.append(n)
passed = rigid >= 12 and other >= 951 and min(nominal) >= 199
print(
    f"{variant}: rigid {rigid} of 40 (>= 12), other rows {other} of 1000 (>= 951), "
    f"nominal {min(nominal)} at least (>= 199): {'passes' if passed else 'fails'}"
)
