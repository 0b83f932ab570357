"""The feasibility bound (`pegrl.evaluation.bound`): the privileged servo's law by hand, and
on the real physics it inserts where the teacher fails."""

from __future__ import annotations

import contextlib
import math

import numpy as np
import pytest

from pegrl.config import load_recipe, with_overrides
from pegrl.envs.factory import make_env
from pegrl.errors import PegrlError
from pegrl.evaluation.bound import PrivilegedServo, ServoGains, servo_action
from pegrl.evaluation.episodes import run_episode
from pegrl.evaluation.grid import controllers_of
from pegrl.policies.sources import load_policy
from pegrl.sim.phases import PegState

CFG = load_recipe("recipes/insert.yaml")
V, W = 0.075, 0.2  # the recipe's insert speeds: m/s, rad/s
BORE_Z = 0.0285 - 0.002  # start height minus chamfer depth


def _state(p, roll=0.0, pitch=0.0, fz=0.0) -> PegState:
    return PegState(
        np.asarray(p, dtype=float), np.eye(3), np.array([roll, pitch, 0.0]),
        np.array([0.0, 0.0, fz]), np.zeros(3),
    )  # fmt: skip


def test_servo_law_by_hand():
    g = ServoGains()
    assert (CFG.control("insert").max_linear_speed, CFG.insert.start_z) == (V, 0.0285)
    # 1 mm off the axis above the bore: v_x = -10 * 1e-3 m/s, no descent (not aligned)
    a = servo_action(_state([1e-3, 0.0, 0.028]), CFG)
    assert a.tolist() == pytest.approx([-0.01 / V, 0.0, 0.0, 0.0, 0.0])
    # aligned, 1.2 mm above the gate h = bore + 0.3 mm: 20 * 1.2e-3 = 0.024 m/s down;
    # 0.1 mm above: 0.002 m/s, raised to the entry speed 0.015
    for height, speed in ((1.2e-3, 0.024), (1e-4, 0.015)):
        a = servo_action(_state([0.0, 0.0, BORE_Z + 3e-4 + height]), CFG)
        assert a[2] == pytest.approx(-speed / V)
    # a tilt turns back at 10 /s: roll 0.01 rad -> wx = -0.1 rad/s
    a = servo_action(_state([0.0, 0.0, 0.028], roll=0.01, pitch=-0.005), CFG)
    assert a[3:].tolist() == pytest.approx([-0.1 / W, 0.05 / W])
    # the fine gate at the entry, relative to c = 25 um: lateral 0.5 c = 12.5 um, tilt
    # 0.5 * 2c / D = 1.002e-3 rad
    c, d = CFG.sim.geometry.radial_clearance, CFG.sim.geometry.peg_diameter
    z = BORE_Z - 1e-4  # inside the bore's top
    assert servo_action(_state([12e-6, 0, z]), CFG)[2] == pytest.approx(-g.entry_speed / V)
    assert servo_action(_state([13e-6, 0, z]), CFG)[2] == pytest.approx(g.retreat_speed / V)
    assert servo_action(_state([13e-6, 0, BORE_Z + 1e-4]), CFG)[2] == 0.0  # above: hold
    tilt = 0.5 * 2 * c / d
    assert tilt == pytest.approx(1.002e-3, rel=1e-3)
    inside = servo_action(_state([0, 0, z], roll=0.99 * tilt), CFG)[2]
    assert inside == pytest.approx(-g.entry_speed / V)
    assert servo_action(_state([0, 0, z], roll=1.01 * tilt), CFG)[2] > 0
    # in the bore: full speed, backed off by 0.002 m/s per N above 15 N
    assert servo_action(_state([0, 0, 0.01]), CFG)[2] == -1.0
    assert servo_action(_state([0, 0, 0.01], fz=40.0), CFG)[2] == pytest.approx(
        (-0.075 + 0.002 * 25) / V
    )


@pytest.mark.parametrize(
    "overrides",
    [
        [],  # the 3.5 deg tilt at 10 um that the teacher and the policy lose
        [
            "sim.randomize.clearance=[1.0e-05]",
            "sim.randomize.start_tilt_deg=[3.5]",
            "sim.contact.friction=0.45",
        ],
    ],  # fmt: skip
)
def test_the_bound_inserts_on_the_real_physics(overrides):
    cfg = with_overrides(CFG, ["sim.randomize.friction=null", *overrides])
    with contextlib.closing(make_env("insert", recipe=cfg, seed=0)) as env:
        record = run_episode(env, PrivilegedServo.from_env(env), 700_000, cfg.insert.max_steps)
    assert record.success and record.steps < cfg.insert.max_steps
    assert record.peak_force_n < 20.0  # aligned before it enters: it barely touches
    assert not math.isnan(record.reward_sum)


def test_bound_is_an_insert_grid_column_on_request():
    insert = load_policy("guide", "insert")
    assert controllers_of(insert) == ("guide",)
    assert controllers_of(insert, ["guide", "bound"]) == ("guide", "bound")
    with pytest.raises(PegrlError, match="'bound' is not a controller"):
        controllers_of(load_policy("guide", "search"), ["bound"])
    search = contextlib.closing(make_env("search", recipe=CFG, seed=0))
    with search as env, pytest.raises(PegrlError, match="acts on an insert env"):
        PrivilegedServo.from_env(env)


def _turned(yaw: float, p=(0.0, 0.0, 0.028)) -> PegState:
    return PegState(
        np.asarray(p, dtype=float), np.eye(3), np.array([0.0, 0.0, yaw]), np.zeros(3),
        np.zeros(3),
    )  # fmt: skip


@pytest.mark.parametrize(
    ("part", "yaw_deg", "off_deg"),
    [
        ("square-20", 89.0, -1.0),  # the square fits every 90 deg: 89 is 1 short of a fit
        ("square-20", 46.0, -44.0),
        ("rectangle-24x12", 179.0, -1.0),  # every 180 deg
        ("rectangle-24x12", 91.0, 91.0 - 180.0),
        ("hexagon-14", 59.5, -0.5),  # every 60 deg
        ("hexagon-14", -2.0, -2.0),
        ("round-15", 37.0, 0.0),  # every yaw fits
    ],
)
def test_servo_turns_the_peg_to_its_nearest_fit_by_hand(part, yaw_deg, off_deg):
    from pegrl.config.parts import get_part

    cfg = load_recipe(None, [*get_part(part).overrides(), "insert.yaw_control=true"])
    geometry = cfg.sim.geometry
    psi = geometry.yaw_misalignment(math.radians(yaw_deg))
    assert math.degrees(psi) == pytest.approx(off_deg)
    speed = cfg.control("insert").max_angular_speed
    a = servo_action(_turned(math.radians(yaw_deg)), cfg)
    assert a.shape == (6,)  # the sixth action: wz = -10 psi, at the angular speed scale
    assert a[5] == pytest.approx(float(np.clip(-10.0 * psi / speed, -1, 1)))
    # the coarse gate holds the descent until |psi| < 0.3 deg; the fine one at the entry
    # until |psi| < 0.5 c / (D / 2) (square-20: 0.5 * 20 um / 9.98 mm = 1.0e-3 rad)
    gate = BORE_Z + 3e-4 + 1e-3
    descends = servo_action(_turned(math.radians(yaw_deg), (0, 0, gate)), cfg)[2] < 0
    assert descends == (abs(off_deg) < 0.3)
    if part == "square-20":
        fine = 0.5 * geometry.radial_clearance / (0.5 * geometry.peg_diameter)
        assert fine == pytest.approx(1.002e-3, rel=1e-3)
        z = BORE_Z - 1e-4
        assert servo_action(_turned(0.99 * fine, (0, 0, z)), cfg)[2] < 0
        assert servo_action(_turned(1.01 * fine, (0, 0, z)), cfg)[2] > 0


def test_the_bound_turns_a_square_peg_in_where_the_teacher_chatters():
    # square-20 started up to 10 deg off its hole at friction 0.3 and 2 deg of tilt: the
    # teacher's yaw compliance turns it by ~3 deg in 450 steps (docs/parts.md); the bound
    # turns it above the hole, then enters
    from pegrl.config.parts import get_part

    cfg = load_recipe(
        "recipes/insert.yaml",
        [*get_part("square-20").overrides(), "insert.start_yaw_deg=10", "insert.yaw_control=true",
         "sim.contact.friction=0.3", "sim.randomize.friction=null",
         "sim.randomize.start_tilt_deg=[2.0]"],
    )  # fmt: skip
    with contextlib.closing(make_env("insert", recipe=cfg, seed=0)) as env:
        record = run_episode(env, PrivilegedServo.from_env(env), 700_000, cfg.insert.max_steps)
    assert record.success and record.peak_force_n < 20.0
