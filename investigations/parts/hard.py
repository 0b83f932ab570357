"""The hard condition of the part family's investigations (docs/parts.md, docs/turning.md):
friction 0.3, tilt 2 deg, start yaw up to 10 deg with yaw control, the rest nominal, on
one part, for a learned insert policy or a recipe's teacher. Imported by copy_gap.py,
lateral_trace.py and yaw_trace.py (run from the repository root)."""

from __future__ import annotations

from collections.abc import Sequence

from pegrl.config import load_recipe
from pegrl.config.parts import get_part
from pegrl.config.sim import nominal_overrides
from pegrl.policies.sources import LoadedPolicy, load_policy

HARD = ["insert.start_yaw_deg=10", "insert.yaw_control=true", "sim.contact.friction=0.3",
        "sim.randomize.start_tilt_deg=[2.0]"]  # fmt: skip


def load_hard(part: str, policy: str, teacher: str, overrides: Sequence[str] = ()) -> LoadedPolicy:
    """`policy` (a policy source, or "guide": the guide of the recipe `teacher`) on `part`
    under the hard condition, then `overrides`."""
    if policy == "guide":
        loaded = load_policy("guide", "insert", recipe=load_recipe(teacher))
    else:
        loaded = load_policy(policy, "insert")
    return loaded.with_overrides([*nominal_overrides(), *get_part(part).overrides(), *HARD,
                                  *overrides])  # fmt: skip
