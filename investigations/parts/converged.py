"""Is the contact converged on every shape? The teacher (the shipped recipe's rim law with
yaw compliance) on one training part of each shape, 30 episodes from the screening seed
700000 on the nominal scene with the peg started up to 10 deg off its hole's yaw, at the
recipe's 0.25 ms timestep and at half of it; prints each part's outcomes at both and the
episodes whose outcome (success, or the abort or truncation) differs.

    python investigations/parts/converged.py > investigations/parts/converged.txt
"""

from __future__ import annotations

import json
import subprocess
import sys

PARTS = ("round-15", "square-20", "rectangle-24x12", "hexagon-14")
EPISODES, SEED = 30, 700000
SCENE = ["insert.start_yaw_deg=10", "insert.yaw_control=true"]


def outcomes(part: str, timestep: float) -> list[str]:
    cmd = [sys.executable, "-m", "pegrl.cli", "eval", "guide", "--recipe", "recipes/insert.yaml",
           "--phase", "insert", "--part", part, "--nominal", "--episodes", str(EPISODES),
           "--seed", str(SEED), "--per-episode", "--json", *SCENE,
           f"sim.physics.timestep={timestep}"]  # fmt: skip
    out = json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    return [
        "success" if e["success"] else (e.get("failure") or e.get("abort_reason") or "fail")
        for e in out["per_episode"]
    ]


def main() -> None:
    print(f"teacher, {EPISODES} episodes from {SEED}, {' '.join(SCENE)}, --nominal")
    for part in PARTS:
        full, half = outcomes(part, 0.00025), outcomes(part, 0.000125)
        changed = [i for i, (a, b) in enumerate(zip(full, half, strict=True)) if a != b]
        print(
            f"{part}: 0.25 ms {full.count('success')}/{EPISODES}, "
            f"0.125 ms {half.count('success')}/{EPISODES}; outcome changed in "
            f"{len(changed)} episode(s){': ' + str([SEED + i for i in changed]) if changed else ''}"
        )


if __name__ == "__main__":
    main()
