"""The insert phase's travel wall (`insert.lateral_travel`, docs/rectangles.md, "A travel
limit"): on the arm's own set point, the sideways move of every insert controller is
clipped so that the tool's set point stays within +-travel of where the insert began."""

from __future__ import annotations

import numpy as np
import pytest

from pegrl.config import load_recipe, with_overrides
from pegrl.errors import PegrlError
from pegrl.sim.phases import INSERT, AbortReason, PegState
from pegrl.sim.tasks import make_composer_env

CFG = load_recipe("recipes/insert.yaml")


def _state(travel) -> PegState:
    z3 = np.zeros(3)
    return PegState(z3, np.eye(3), z3, z3, z3, tool_travel=np.asarray(travel, dtype=float))


def test_a_step_ends_on_the_wall_at_most() -> None:
    cfg = with_overrides(CFG, ["insert.lateral_travel=0.001"])
    v_max, dt = cfg.control("insert").max_linear_speed, cfg.insert.control_period
    assert (v_max, dt) == (0.075, 0.005)  # 0.375 mm a step at full speed
    # 0.8 mm out in x, 0.5 mm back in y: +x may go 0.2 mm more (0.04 m/s, not 0.075);
    # -y has 0.5 mm of room, more than a step's 0.375 mm: kept; vz is not touched
    state = _state([0.0008, -0.0005])
    out = INSERT.tool_twist(cfg, state, np.array([1.0, -1.0, -0.5, 0.0, 0.0]))
    assert out[:3].tolist() == pytest.approx([0.0002 / 0.005, -0.075, -0.5 * 0.075])
    # away from the wall: the full speed
    back = INSERT.tool_twist(cfg, state, np.array([-1.0, 1.0, 0.0, 0.0, 0.0]))
    assert back[:2].tolist() == pytest.approx([-0.075, 0.075])
    # on the wall: nothing further out, at any commanded speed
    on = INSERT.tool_twist(cfg, _state([0.001, 0.0]), np.array([0.3, 0.0, 0.0, 0.0, 0.0]))
    assert on[0] == pytest.approx(0.0)
    # off (the default): the command alone, 0.8 mm out or not
    free = INSERT.tool_twist(CFG, state, np.array([1.0, -1.0, -0.5, 0.0, 0.0]))
    assert free[:2].tolist() == pytest.approx([0.075, -0.075])


def _travel(cfg, steps: int) -> tuple[list[float], list[float], AbortReason]:
    """After each of `steps` insert steps at full speed in +x from rest, the tip 29.2 mm up
    in free space: the set point's x travel and the tool site's (m), and how the episode
    stands after them."""
    env = make_composer_env(cfg, "insert", seed=0)
    env.reset()
    env.task.place_peg(env.physics, np.array([0.0, 0.0, 0.0292]), 0.0, 0.0)
    site = env.physics.data.site_xpos[env.task._tool_id]
    start, travel, tool = float(site[0]), [], []
    for _ in range(steps):
        env.step(np.array([1.0, 0.0, 0.0, 0.0, 0.0]))
        travel.append(float(env.task.state(env.physics).tool_travel[0]))
        tool.append(float(site[0]) - start)
        if env.task.terminated:
            break
    return travel, tool, env.task.abort_reason


def test_the_arm_holds_the_tool_at_the_wall() -> None:
    """At 0.375 mm a step the tool would cross the 2 mm LATERAL limit within 8 steps. With
    a 1 mm wall its set point travels 0.375, 0.75, then 1 mm and stays; the tool follows
    it with the servos' lag (0.11 mm after the first step), passes the wall by at most
    0.15 mm (measured 0.14) and settles on it within 0.01 mm by the 30th step. The
    exported controller names the wall."""
    base = with_overrides(CFG, ["sim.randomize.start_tilt_deg=null"])
    free, _, reason = _travel(base, 30)
    assert reason == AbortReason.LATERAL and len(free) <= 8
    walled = with_overrides(base, ["insert.lateral_travel=0.001"])
    travel, tool, reason = _travel(walled, 30)
    assert reason == AbortReason.NONE and len(travel) == 30
    assert travel[:4] == pytest.approx([0.000375, 0.00075, 0.001, 0.001])
    assert max(tool) < 0.00115 and tool[-1] == pytest.approx(0.001, abs=1e-5)
    assert any("insert.lateral_travel" in loop for loop in INSERT.inner_loops(walled))
    assert not any("lateral_travel" in loop for loop in INSERT.inner_loops(base))


@pytest.mark.parametrize("value", ["0", "-0.001"])
def test_a_wall_that_is_no_room_is_refused(value: str) -> None:
    with pytest.raises(PegrlError, match="insert.lateral_travel must be > 0 m"):
        with_overrides(CFG, [f"insert.lateral_travel={value}"])
