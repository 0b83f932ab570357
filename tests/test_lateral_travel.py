"""The insert phase's travel wall (`insert.lateral_travel`, docs/turning.md, "A travel
limit"): on the arm's own position, the sideways move of every insert controller is
clipped so that the tool nears the wall at +-travel from where the insert began at most
at (room left) / 20 ms."""

from __future__ import annotations

import numpy as np
import pytest

from pegrl.config import load_recipe, with_overrides
from pegrl.errors import PegrlError
from pegrl.sim.controller import WALL_APPROACH_TIME
from pegrl.sim.phases import INSERT, AbortReason, PegState
from pegrl.sim.tasks import make_composer_env

CFG = load_recipe("recipes/insert.yaml")


def _state(travel) -> PegState:
    z3 = np.zeros(3)
    return PegState(z3, np.eye(3), z3, z3, z3, tool_travel=np.asarray(travel, dtype=float))


def test_the_tool_nears_the_wall_at_the_room_left_over_20_ms() -> None:
    cfg = with_overrides(CFG, ["insert.lateral_travel=0.001"])
    assert cfg.control("insert").max_linear_speed == 0.075 and WALL_APPROACH_TIME == 0.02
    # 0.8 mm out in x, 0.5 mm back in y: +x may go at 0.2 mm / 20 ms = 0.01 m/s (not
    # 0.075), -y at 0.5 mm / 20 ms = 0.025 m/s; vz is not touched
    state = _state([0.0008, -0.0005])
    out = INSERT.tool_twist(cfg, state, np.array([1.0, -1.0, -0.5, 0.0, 0.0]))
    assert out[:3].tolist() == pytest.approx([0.01, -0.025, -0.5 * 0.075])
    # away from the wall: up to 1.8 mm / 20 ms = 0.09 m/s allowed, the full 0.075 kept
    back = INSERT.tool_twist(cfg, state, np.array([-1.0, 1.0, 0.0, 0.0, 0.0]))
    assert back[:2].tolist() == pytest.approx([-0.075, 0.075])
    # past the wall (1.1 mm): back towards it at 0.1 mm / 20 ms = 0.005 m/s
    past = INSERT.tool_twist(cfg, _state([0.0011, 0.0]), np.array([1.0, 0.0, 0.0, 0.0, 0.0]))
    assert past[0] == pytest.approx(-0.005)
    # off (the default): the command alone, 0.8 mm out or not
    free = INSERT.tool_twist(CFG, state, np.array([1.0, -1.0, -0.5, 0.0, 0.0]))
    assert free[:2].tolist() == pytest.approx([0.075, -0.075])


def _travel(cfg, steps: int) -> tuple[list[float], AbortReason]:
    """The tool's x travel (m) after each of `steps` insert steps at full speed in +x from
    rest, the tip 29.2 mm up in free space, and how the episode stands after them."""
    env = make_composer_env(cfg, "insert", seed=0)
    env.reset()
    env.task.place_peg(env.physics, np.array([0.0, 0.0, 0.0292]), 0.0, 0.0)
    travel = []
    for _ in range(steps):
        env.step(np.array([1.0, 0.0, 0.0, 0.0, 0.0]))
        travel.append(float(env.task.state(env.physics).tool_travel[0]))
        if env.task.terminated:
            break
    return travel, env.task.abort_reason


def test_the_arm_holds_the_tool_at_the_wall() -> None:
    """At 0.375 mm a step the tool would cross the 2 mm LATERAL limit within 8 steps; with
    a 1 mm wall it settles on the wall: the approach's time constant is 20 ms, so after 30
    steps (150 ms, 7.5 of them) it is within 0.02 mm of it, and the servos' lag carries it
    at most 0.1 mm past it on the way. The exported controller names the wall."""
    base = with_overrides(CFG, ["sim.randomize.start_tilt_deg=null"])
    free, reason = _travel(base, 30)
    assert reason == AbortReason.LATERAL and len(free) <= 8
    walled = with_overrides(base, ["insert.lateral_travel=0.001"])
    travel, reason = _travel(walled, 30)
    assert reason == AbortReason.NONE and len(travel) == 30
    assert max(travel) < 0.0011 and travel[-1] == pytest.approx(0.001, abs=2e-5)
    assert any("insert.lateral_travel" in loop for loop in INSERT.inner_loops(walled))
    assert not any("lateral_travel" in loop for loop in INSERT.inner_loops(base))


@pytest.mark.parametrize("value", ["0", "-0.001"])
def test_a_wall_that_is_no_room_is_refused(value: str) -> None:
    with pytest.raises(PegrlError, match="insert.lateral_travel must be > 0 m"):
        with_overrides(CFG, [f"insert.lateral_travel={value}"])
