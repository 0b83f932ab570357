"""The insert phase's tilt hold (`insert.tilt_hold_gain`, docs/method.md §2): the search
phase's inner orientation loop, on the arm's own tilt, added to every insert controller's
rotation command."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pegrl.config import load_recipe, with_overrides
from pegrl.errors import PegrlError
from pegrl.sim.phases import INSERT, PegState
from pegrl.sim.tasks import make_composer_env

CFG = load_recipe("recipes/insert.yaml")


def _state(orientation, tool_orientation=None) -> PegState:
    return PegState(
        np.zeros(3), np.eye(3), np.asarray(orientation, dtype=float), np.zeros(3),
        np.zeros(3), None if tool_orientation is None else np.asarray(tool_orientation, float),
    )  # fmt: skip


def test_the_hold_adds_gain_times_the_tool_tilt_to_the_commanded_rotation() -> None:
    cfg = with_overrides(CFG, ["insert.tilt_hold_gain=-10"])
    w_max = cfg.control("insert").max_angular_speed  # 0.2 rad/s per unit action
    # the peg (below the holder) is tilted otherwise than the tool: the tool's tilt counts
    state = _state([0.05, 0.05, 0.0], tool_orientation=[0.01, -0.02, 0.0])
    twist = INSERT.tool_twist(cfg, state, np.array([0.0, 0.0, 0.0, 0.5, 0.0]))
    # wx = 0.5 * 0.2 - 10 * 0.01 = 0.0; wy = 0 - 10 * (-0.02) = 0.2 rad/s
    assert twist[3:5].tolist() == pytest.approx([0.5 * w_max - 0.1, 0.2])
    # off (the schema's default, the paper's eq. 9): the action's rotation alone
    paper = with_overrides(CFG, ["insert.tilt_hold_gain=0"])
    off = INSERT.tool_twist(paper, state, np.array([0.0, 0.0, 0.0, 0.5, 0.0]))
    assert off[3:5].tolist() == pytest.approx([0.5 * w_max, 0.0])


def test_without_a_tool_frame_the_tilt_is_the_pegs() -> None:
    assert _state([0.03, -0.04, 0.1]).tool_tilt.tolist() == [0.03, -0.04]


def test_a_gain_that_tilts_the_peg_further_is_refused() -> None:
    with pytest.raises(PegrlError, match="insert.tilt_hold_gain must be <= 0"):
        with_overrides(CFG, ["insert.tilt_hold_gain=5"])


def _tilt_after(cfg, steps: int) -> tuple[float, float]:
    """The tool's tilt (rad) at the start and after `steps` insert steps of zero action,
    the tip at 29.2 mm, its low rim 0.65 mm above the chamfer top (free space: nothing but
    the hold turns the peg)."""
    env = make_composer_env(cfg, "insert", seed=0)
    env.reset()
    tilt = math.radians(3.0)
    env.task.place_peg(env.physics, np.array([0.0, 0.0, 0.0292]), tilt, 0.0)
    start = float(np.linalg.norm(env.task.state(env.physics).tool_tilt))
    for _ in range(steps):
        ts = env.step(np.zeros(5))
        assert not ts.last()
    return start, float(np.linalg.norm(env.task.state(env.physics).tool_tilt))


def test_the_hold_levels_a_tilted_tool_at_its_gains_rate() -> None:
    """d(tilt)/dt = gain x tilt: after 20 steps of 5 ms at gain -10 the tilt is exp(-1) =
    0.37 of its start (measured 0.36: the discrete 5 ms step and the servo move it by a few
    per cent); without the hold it stays."""
    cfg = with_overrides(CFG, ["insert.tilt_hold_gain=-10", "sim.randomize.start_tilt_deg=null"])
    start, end = _tilt_after(cfg, 20)
    assert start == pytest.approx(math.radians(3.0), rel=1e-3)
    assert end / start == pytest.approx(math.exp(-1.0), rel=0.1)
    held_start, held_end = _tilt_after(with_overrides(cfg, ["insert.tilt_hold_gain=0"]), 20)
    assert held_end / held_start == pytest.approx(1.0, abs=0.02)
