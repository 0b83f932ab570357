"""The insert guide laws (method §5): eq. 10 (`paper`) and the torque-driven `rim` law, on
hand-made observations whose actions are computed by hand; the recipe key that selects the
law, its validation, and that every user of the guide goes through the selected law."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from pegrl.config import load_recipe
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.errors import PegrlError
from pegrl.sim.guide import insert_guide_action, rim_contact_offset
from pegrl.sim.phases import get_phase

# Defaults: 50 mm/s and 0.2 rad/s per unit action; kx5 = ky5 = 0.004 m/s/N, b2 = -0.03 m/s,
# kz5 = 0.001 m/s/N, kx6 = ky6 = 0.3 rad/s/(N m); rim: rim_z = 26.2 mm, entry_z = 24.5 mm,
# min_force 2 N, lateral_gain 20 /s, entry_descent -0.01 m/s. angular_gain is set to 4 here
# so that the hand computations do not follow its tuned default.
RIM = ["insert.guide.law=rim", "insert.guide.rim.angular_gain=4.0"]


def _act(overrides: list[str], obs: list[float]) -> np.ndarray:
    cfg = load_recipe(None, overrides)
    return insert_guide_action(np.array(obs), cfg.insert.guide, cfg.sim.control)


def test_paper_law_is_eq_10_by_hand() -> None:
    # Fx 5 N -> vx 0.02 m/s = 0.4; Fy -2.5 N -> -0.01 m/s = -0.2;
    # vz = -0.03 + 0.001 * 20 = -0.01 m/s = -0.2; wx = 0.3 * 0.1 = 0.03 rad/s = 0.15;
    # wy = 0.3 * -0.2 = -0.06 rad/s = -0.3. pz plays no part.
    for pz in (0.027, 0.025, 0.01):
        action = _act([], [pz, 5.0, -2.5, 20.0, 0.1, -0.2])
        np.testing.assert_allclose(action, [0.4, -0.2, -0.2, 0.15, -0.3], atol=1e-12)


def test_rim_contact_offset_is_where_the_rim_rests() -> None:
    # A 20 N axial force at r = (12 mm, -5 mm, 0) from the tip: T = r x F = (ry Fz, -rx Fz).
    r, fz = np.array([0.012, -0.005]), 20.0
    torque = np.cross(np.array([r[0], r[1], 0.0]), np.array([0.0, 0.0, fz]))
    obs = np.array([0.027, 0.0, 0.0, fz, torque[0], torque[1]])
    cx, cy = rim_contact_offset(obs, min_force=2.0)
    np.testing.assert_allclose([cx, cy], r, atol=1e-15)
    # no contact to locate below min_force (and no division by a small or negative Fz)
    for small in (1.5, 0.0, -3.0):
        cx, cy = rim_contact_offset(np.array([0.027, 0.0, 0.0, small, 0.1, 0.1]), 2.0)
        assert cx == 0.0 and cy == 0.0


def test_rim_law_on_the_chamfer_moves_away_from_the_contact() -> None:
    # pz 27 mm (> rim_z): Fz 20 N, T = (0.02, -0.02) N m -> c = (-Ty, Tx) / Fz = (1, 1) mm:
    # the rim rests on the +x +y side, so the peg moves to -x -y:
    # vx = 0.004 * 1 - 20 * 0.001 = -0.016 m/s = -0.32; vy = 0.004 * -1 - 0.02 = -0.024
    # m/s = -0.48; vz = -0.03 + 0.02 = -0.01 m/s = -0.2; no rotation on the chamfer.
    action = _act(RIM, [0.027, 1.0, -1.0, 20.0, 0.02, -0.02])
    np.testing.assert_allclose(action, [-0.32, -0.48, -0.2, 0.0, 0.0], atol=1e-12)
    # eq. 10 on the same observation: only the compliance and the rotation
    paper = _act([], [0.027, 1.0, -1.0, 20.0, 0.02, -0.02])
    np.testing.assert_allclose(paper, [0.08, -0.08, -0.2, 0.03, -0.03], atol=1e-12)
    # Fz below min_force: eq. 10's lateral compliance alone (vx = 0.004 * 1 = 0.08)
    light = _act(RIM, [0.027, 1.0, -1.0, 1.0, 0.02, -0.02])
    np.testing.assert_allclose(light, [0.08, -0.08, -0.58, 0.0, 0.0], atol=1e-12)


def test_rim_law_in_the_entry_and_the_bore() -> None:
    obs = [0.0, 1.0, -1.0, 20.0, 0.01, -0.02]
    # entry (24.5 mm < pz <= 26.2 mm): vz = -0.01 + 0.001 * 20 = 0.01 m/s = 0.2;
    # w = 4 * T = (0.04, -0.08) rad/s = (0.2, -0.4); no torque-driven lateral term
    obs[0] = 0.025
    np.testing.assert_allclose(_act(RIM, obs), [0.08, -0.08, 0.2, 0.2, -0.4], atol=1e-12)
    # deeper (pz <= entry_z): eq. 10's descent, vz = -0.03 + 0.02 = -0.01 m/s = -0.2
    obs[0] = 0.01
    np.testing.assert_allclose(_act(RIM, obs), [0.08, -0.08, -0.2, 0.2, -0.4], atol=1e-12)
    # the boundaries: rim_z itself is the entry, entry_z itself is the bore
    cfg = load_recipe(None, RIM)
    rim = cfg.insert.guide.rim
    assert (rim.rim_z, rim.entry_z) == pytest.approx((0.0262, 0.0245))
    obs[0] = rim.rim_z
    assert _act(RIM, obs)[2] == pytest.approx(0.2)
    obs[0] = rim.entry_z
    assert _act(RIM, obs)[2] == pytest.approx(-0.2)


def test_rim_law_bore_descent_and_force_gain_act_below_the_entry_only() -> None:
    fast = [*RIM, "insert.guide.rim.bore_descent=-0.05", "insert.guide.rim.bore_force_gain=0.002"]
    obs = [0.01, 1.0, -1.0, 20.0, 0.01, -0.02]
    # bore (pz <= entry_z): vz = -0.05 + 0.002 * 20 = -0.01 m/s = -0.2; the rest unchanged
    np.testing.assert_allclose(_act(fast, obs), [0.08, -0.08, -0.2, 0.2, -0.4], atol=1e-12)
    # free in the bore (Fz 0): the full -0.05 m/s = -1 where eq. 10 gives -0.03 = -0.6
    assert _act(fast, [0.01, 0.0, 0.0, 0.0, 0.0, 0.0])[2] == pytest.approx(-1.0)
    assert _act(RIM, [0.01, 0.0, 0.0, 0.0, 0.0, 0.0])[2] == pytest.approx(-0.6)
    # a jam settles where vz = 0: |Fz| = 0.05 / 0.002 = 25 N
    assert _act(fast, [0.01, 0.0, 0.0, 25.0, 0.0, 0.0])[2] == pytest.approx(0.0, abs=1e-12)
    # bore_descent alone keeps kz5: -0.05 + 0.001 * 20 = -0.03 m/s = -0.6
    alone = [*RIM, "insert.guide.rim.bore_descent=-0.05"]
    assert _act(alone, obs)[2] == pytest.approx(-0.6)
    # the chamfer (27 mm) and the entry (25 mm) do not see them
    for pz in (0.027, 0.025):
        row = [pz, 1.0, -1.0, 20.0, 0.02, -0.02]
        np.testing.assert_array_equal(_act(fast, row), _act(RIM, row))


def test_rim_law_entry_force_gain_acts_in_the_entry_only() -> None:
    fast = [*RIM, "insert.guide.rim.entry_descent=-0.03", "insert.guide.rim.entry_force_gain=0.003"]
    entry = [0.025, 0.0, 0.0, 5.0, 0.0, 0.0]  # between entry_z 24.5 and rim_z 26.2 mm
    # vz = -0.03 + 0.003 * 5 = -0.015 m/s = -0.3 of the 0.05 m/s cap; kz5 keeps the
    # recipe's -0.01 + 0.001 * 5 = -0.005 = -0.1
    assert _act(fast, entry)[2] == pytest.approx(-0.3)
    assert _act(RIM, entry)[2] == pytest.approx(-0.1)
    # free (Fz 0): the full -0.03 m/s = -0.6; resisting at 10 N it stops, as -0.01 with kz5
    assert _act(fast, [0.025, 0.0, 0.0, 0.0, 0.0, 0.0])[2] == pytest.approx(-0.6)
    assert _act(fast, [0.025, 0.0, 0.0, 10.0, 0.0, 0.0])[2] == pytest.approx(0.0, abs=1e-12)
    assert _act(RIM, [0.025, 0.0, 0.0, 10.0, 0.0, 0.0])[2] == pytest.approx(0.0, abs=1e-12)
    # the chamfer (27 mm) and the bore (20 mm) do not see the gain
    gain_only = [*RIM, "insert.guide.rim.entry_force_gain=0.003"]
    for pz in (0.027, 0.02):
        row = [pz, 1.0, -1.0, 20.0, 0.02, -0.02]
        np.testing.assert_array_equal(_act(gain_only, row), _act(RIM, row))


def test_rim_law_bore_fast_z_keeps_b2_in_the_upper_bore() -> None:
    # entry_z = 24.5 mm (default); the fast descent only below 23.5 mm
    fast = [*RIM, "insert.guide.rim.bore_descent=-0.05", "insert.guide.rim.bore_force_gain=0.002"]
    slow_top = [*fast, "insert.guide.rim.bore_fast_z=0.0235"]
    upper = [0.024, 0.0, 0.0, 5.0, 0.0, 0.0]
    # upper bore: b2 + bore_force_gain Fz = -0.03 + 0.002 * 5 = -0.02 m/s = -0.4 (kz5 would
    # give -0.025 = -0.5); without bore_fast_z the fast -0.05 + 0.01 = -0.04 = -0.8
    assert _act(slow_top, upper)[2] == pytest.approx(-0.4)
    assert _act(fast, upper)[2] == pytest.approx(-0.8)
    # below bore_fast_z, and exactly at it, the fast descent
    for pz in (0.023, 0.0235):
        assert _act(slow_top, [pz, 0.0, 0.0, 5.0, 0.0, 0.0])[2] == pytest.approx(-0.8)
    # the entry (25 mm) and the chamfer (27 mm) do not see it
    for pz in (0.027, 0.025):
        row = [pz, 1.0, -1.0, 20.0, 0.02, -0.02]
        np.testing.assert_array_equal(_act(slow_top, row), _act(RIM, row))


def test_rim_law_approach_descent_acts_above_the_chamfer_before_contact_only() -> None:
    fast = [*RIM, "insert.guide.rim.approach_descent=-0.05"]
    # free above the chamfer (pz 28 mm > rim_z, Fz 1 N <= min_force 2 N): vz = -0.05 +
    # kz5 1 = -0.049 m/s = -0.98, where eq. 10's b2 gives -0.03 + 0.001 = -0.029 = -0.58
    free = [0.028, 0.0, 0.0, 1.0, 0.0, 0.0]
    assert _act(fast, free)[2] == pytest.approx(-0.98)
    assert _act(RIM, free)[2] == pytest.approx(-0.58)
    # touching (Fz 20 N > min_force): b2 again, -0.03 + 0.02 = -0.01 m/s = -0.2, and the
    # lateral correction of the chamfer as without it
    row = [0.027, 1.0, -1.0, 20.0, 0.02, -0.02]
    np.testing.assert_array_equal(_act(fast, row), _act(RIM, row))
    # exactly min_force is no contact yet
    assert _act(fast, [0.028, 0.0, 0.0, 2.0, 0.0, 0.0])[2] == pytest.approx(-0.96)
    # the entry (25 mm) and the bore (10 mm), free or not, do not see it
    for pz in (0.025, 0.01):
        for fz in (0.0, 20.0):
            row = [pz, 0.0, 0.0, fz, 0.0, 0.0]
            np.testing.assert_array_equal(_act(fast, row), _act(RIM, row))


def test_rim_law_approach_slow_z_slows_the_free_approach_before_the_chamfer() -> None:
    fast = [*RIM, "insert.guide.rim.approach_descent=-0.05"]
    slowing = [*fast, "insert.guide.rim.approach_slow_z=0.0275"]
    # free at 28 mm, above approach_slow_z: the fast approach, -0.05 + 0.001 = -0.98
    assert _act(slowing, [0.028, 0.0, 0.0, 1.0, 0.0, 0.0])[2] == pytest.approx(-0.98)
    # free at 27.2 mm and exactly at 27.5 mm: b2 again, -0.03 + 0.001 = -0.58
    for pz in (0.0272, 0.0275):
        assert _act(slowing, [pz, 0.0, 0.0, 1.0, 0.0, 0.0])[2] == pytest.approx(-0.58)
    # in contact, in the entry and in the bore it acts as without it
    for row in ([0.028, 1.0, -1.0, 20.0, 0.02, -0.02], [0.025, 0.0, 0.0, 1.0, 0.0, 0.0]):
        np.testing.assert_array_equal(_act(slowing, row), _act(fast, row))


def test_rim_law_turning_push_acts_on_the_chamfer_while_tz_reads() -> None:
    # turn_torque 0.01 N m, turn_descent -0.005 m/s; the 7th column is Tz (yaw control).
    # On the chamfer (pz 27 mm, Fz 20 N): |Tz| 0.02 > 0.01 -> vz = -0.005 + 0.001 * 20 =
    # 0.015 m/s = 0.3; the lateral terms as on the chamfer above (-0.32, -0.48).
    turn = [*RIM, "insert.guide.rim.turn_torque=0.01", "insert.guide.rim.turn_descent=-0.005"]
    chamfer = [0.027, 1.0, -1.0, 20.0, 0.02, -0.02]
    for tz in (0.02, -0.02):
        np.testing.assert_allclose(
            _act(turn, [*chamfer, tz]), [-0.32, -0.48, 0.3, 0.0, 0.0], atol=1e-12
        )
    # |Tz| at or below turn_torque, no Tz column, or turn_torque unset: b2, vz = -0.2
    assert _act(turn, [*chamfer, 0.01])[2] == pytest.approx(-0.2)
    assert _act(turn, chamfer)[2] == pytest.approx(-0.2)
    assert _act(RIM, [*chamfer, 0.02])[2] == pytest.approx(-0.2)
    # before the first contact (Fz 1 N): the approach, -0.03 + 0.001 = -0.029 m/s = -0.58
    assert _act(turn, [0.027, 1.0, -1.0, 1.0, 0.02, -0.02, 0.02])[2] == pytest.approx(-0.58)
    # in the bore entry (pz 25 mm) the entry law, vz = -0.01 + 0.02 = 0.2, whatever Tz
    assert _act(turn, [0.025, 1.0, -1.0, 20.0, 0.01, -0.02, 0.02])[2] == pytest.approx(0.2)


def test_rim_law_lateral_speed_caps_the_chamfer_correction_keeping_its_direction() -> None:
    # pz 27 mm, Fz 20 N, T = (0.02, -0.02) N m: c = (1, 1) mm, so -lateral_gain c =
    # (-0.02, -0.02) m/s, |v| = 0.0283 m/s. A 0.01 m/s cap scales it to
    # (-0.00707, -0.00707) m/s = -0.1414 each; Fx 1 N adds eq. 10's 0.004 m/s = 0.08 on x,
    # uncapped; vz = -0.2 as before.
    capped = [*RIM, "insert.guide.rim.lateral_speed=0.01"]
    obs = [0.027, 1.0, 0.0, 20.0, 0.02, -0.02]
    side = -0.01 / np.sqrt(2.0) / 0.05
    np.testing.assert_allclose(_act(capped, obs), [0.08 + side, side, -0.2, 0.0, 0.0], atol=1e-12)
    # a cap above the correction's speed changes nothing: -0.4 + 0.08 and -0.4
    wide = [*RIM, "insert.guide.rim.lateral_speed=0.05"]
    np.testing.assert_allclose(_act(wide, obs), [-0.32, -0.4, -0.2, 0.0, 0.0], atol=1e-12)


def test_rim_law_holds_the_chamfer_correction_while_tz_reads_a_turn() -> None:
    # lateral_hold_tz 0.005 N m; on the chamfer (pz 27 mm, Fz 20 N, T = (0.02, -0.02) N m,
    # c = (1, 1) mm) with Fx 1 N: |Tz| 0.01 > 0.005 -> no correction, only eq. 10's
    # 0.004 m/s = 0.08 on x; |Tz| 0.004, or no Tz column: the correction, (-0.32, -0.4).
    hold = [*RIM, "insert.guide.rim.lateral_hold_tz=0.005"]
    chamfer = [0.027, 1.0, 0.0, 20.0, 0.02, -0.02]
    for tz in (0.01, -0.01):
        np.testing.assert_allclose(_act(hold, [*chamfer, tz])[:2], [0.08, 0.0], atol=1e-12)
    for obs in ([*chamfer, 0.004], chamfer):
        np.testing.assert_allclose(_act(hold, obs)[:2], [-0.32, -0.4], atol=1e-12)
    # in the bore entry there is no correction to hold: eq. 10's 0.08 and 0 either way
    entry = [0.025, 1.0, 0.0, 20.0, 0.02, -0.02, 0.01]
    np.testing.assert_allclose(_act(hold, entry)[:2], [0.08, 0.0], atol=1e-12)


def test_a_yaw_phase_guide_pushes_lightly_while_turning() -> None:
    # Through the insert phase with yaw control: the rim law reads Tz (7th column) and
    # wz = yaw_gain Tz / 0.2 rad/s: 40 * 0.004 = 0.16 rad/s = 0.8.
    cfg = load_recipe(
        None,
        [*RIM, "insert.yaw_control=true", "insert.guide.yaw_gain=40",
         "insert.guide.rim.turn_torque=0", "insert.guide.rim.turn_descent=-0.003"],
    )  # fmt: skip
    action = get_phase("insert", cfg).guide_action(
        cfg, np.array([0.027, 0.0, 0.0, 20.0, 0.0, 0.0, 0.004])
    )
    # vz = -0.003 + 0.001 * 20 = 0.017 m/s = 0.34
    np.testing.assert_allclose(action, [0.0, 0.0, 0.34, 0.0, 0.0, 0.8], atol=1e-12)


def test_rim_law_saturates_and_broadcasts() -> None:
    rows = np.array(
        [
            [0.027, 1.0, -1.0, 20.0, 0.02, -0.02],
            [0.025, 1.0, -1.0, 20.0, 0.01, -0.02],
            [0.01, 1.0, -1.0, 20.0, 0.01, -0.02],
            [0.027, 0.0, 0.0, 3.0, 1.0, 1.0],  # c = (-1/3, 1/3) m: saturated at +-1
        ]
    )
    cfg = load_recipe(None, RIM)
    batch = insert_guide_action(rows.reshape(2, 2, 6), cfg.insert.guide, cfg.sim.control)
    assert batch.shape == (2, 2, 5)
    for row, action in zip(rows, batch.reshape(4, 5), strict=True):
        np.testing.assert_array_equal(action, _act(RIM, list(row)))
    np.testing.assert_allclose(batch[1, 1], [1.0, -1.0, -0.54, 0.0, 0.0], atol=1e-12)


def test_rim_heights_follow_the_geometry() -> None:
    # bore top = goal_depth - chamfer_depth = 28.5 - 3 = 25.5 mm; rim_z = 25.5 - 0.3 mm
    # (edge fillet); entry_z = 25.5 - 2 mm
    cfg = load_recipe(None, ["sim.geometry.chamfer_depth=0.003"])
    assert cfg.insert.guide.rim.rim_z == pytest.approx(0.0252)
    assert cfg.insert.guide.rim.entry_z == pytest.approx(0.0235)
    set_here = load_recipe(None, ["insert.guide.rim.rim_z=0.027"])
    assert set_here.insert.guide.rim.rim_z == 0.027


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("insert.guide.law=spiral", "insert.guide.law"),
        ("insert.guide.rim.lateral_gain=-1", "insert.guide.rim.lateral_gain"),
        ("insert.guide.rim.angular_gain=-0.5", "insert.guide.rim.angular_gain"),
        ("insert.guide.rim.min_force=-1", "insert.guide.rim.min_force"),
        ("insert.guide.rim.entry_descent=0.0", "insert.guide.rim.entry_descent"),
        ("insert.guide.rim.entry_z=0.03", "insert.guide.rim.entry_z"),
        ("insert.guide.rim.bore_descent=0.01", "insert.guide.rim.bore_descent"),
        ("insert.guide.rim.bore_force_gain=-0.001", "insert.guide.rim.bore_force_gain"),
        ("insert.guide.rim.entry_force_gain=-0.001", "insert.guide.rim.entry_force_gain"),
        ("insert.guide.rim.bore_fast_z=0.025", "insert.guide.rim.bore_fast_z"),
        ("insert.guide.rim.bore_fast_z=.nan", "insert.guide.rim.bore_fast_z"),
        ("insert.guide.rim.approach_descent=0.01", "insert.guide.rim.approach_descent"),
        ("insert.guide.rim.approach_descent=.inf", "insert.guide.rim.approach_descent"),
        ("insert.guide.rim.approach_slow_z=0.026", "insert.guide.rim.approach_slow_z"),
        ("insert.guide.rim.approach_slow_z=.nan", "insert.guide.rim.approach_slow_z"),
        ("insert.guide.rim.turn_torque=-0.01", "insert.guide.rim.turn_torque"),
        ("insert.guide.rim.turn_descent=0.0", "insert.guide.rim.turn_descent"),
        ("insert.guide.rim.lateral_speed=0", "insert.guide.rim.lateral_speed"),
        ("insert.guide.rim.lateral_speed=.nan", "insert.guide.rim.lateral_speed"),
        ("insert.guide.rim.lateral_hold_tz=-0.001", "insert.guide.rim.lateral_hold_tz"),
    ],
)
def test_bad_law_or_gain_is_one_line_naming_the_key(override: str, key: str) -> None:
    with pytest.raises(PegrlError) as err:
        load_recipe(None, [override])
    message = str(err.value)
    assert key in message and "\n" not in message


def test_unknown_law_at_call_time_is_one_line() -> None:
    cfg = load_recipe()
    cfg.insert.guide.law = "spiral"  # set past validation
    with pytest.raises(PegrlError, match="insert.guide.law must be one of paper, rim"):
        insert_guide_action(np.zeros(6), cfg.insert.guide, cfg.sim.control)


def test_every_guide_user_acts_by_the_selected_law() -> None:
    """The phase's guide action (pretraining labels) and the GuidePolicy module (guided
    collection, the TD3+BC anchor, evaluation) both follow `insert.guide.law`."""
    obs = np.array([0.027, 1.0, -1.0, 20.0, 0.02, -0.02])
    expected = {"paper": [0.08, -0.08, -0.2, 0.03, -0.03], "rim": [-0.32, -0.48, -0.2, 0, 0]}
    for law, action in expected.items():
        cfg = load_recipe(None, [f"insert.guide.law={law}"])
        np.testing.assert_allclose(get_phase("insert").guide_action(cfg, obs), action, atol=1e-12)
        scale = np.asarray(cfg.insert.observation_scale)
        td = TensorDict({"observation": torch.as_tensor(obs * scale, dtype=torch.float32)}, [])
        module_action = GuidePolicy("insert", cfg)(td)["action"].numpy()
        np.testing.assert_allclose(module_action, action, atol=1e-5)


# the privileged teacher: the rim law with a second gain set at low friction
PRIVILEGED = [
    *RIM,
    "insert.guide.low_friction_below=0.15",
    "insert.guide.low_friction_rim.angular_gain=4.0",
    "insert.guide.low_friction_rim.entry_descent=-0.05",
]


def test_privileged_teacher_uses_the_low_friction_gains_at_or_below_the_threshold() -> None:
    cfg = load_recipe(None, PRIVILEGED)
    # two rows in the entry (pz 25 mm), Fz = 0, no torque: vz = entry_descent
    obs = np.array([[0.025, 0.0, 0.0, 0.0, 0.0, 0.0]] * 3)
    friction = np.array([[0.05], [0.15], [0.3]])
    action = insert_guide_action(obs, cfg.insert.guide, cfg.sim.control, friction)
    # -0.05 m/s / 0.05 m/s = -1 at friction 0.05 and at the threshold itself; the recipe's
    # -0.01 m/s = -0.2 above it; the other axes are 0 in every row
    np.testing.assert_allclose(action[:, 2], [-1.0, -1.0, -0.2], atol=1e-12)
    np.testing.assert_allclose(action[:, [0, 1, 3, 4]], 0.0, atol=1e-12)
    # without a scene (pretraining's drawn states) the recipe's gains act
    alone = insert_guide_action(obs, cfg.insert.guide, cfg.sim.control)
    np.testing.assert_allclose(alone[:, 2], [-0.2, -0.2, -0.2], atol=1e-12)
    # the low-friction set's heights follow the geometry as rim's do
    fast = cfg.insert.guide.low_friction_rim
    assert (fast.rim_z, fast.entry_z) == pytest.approx((0.0262, 0.0245))


def test_privileged_guide_module_reads_the_scene_friction() -> None:
    cfg = load_recipe(None, PRIVILEGED)
    scale = np.asarray(cfg.insert.observation_scale)
    obs = torch.as_tensor(np.array([0.025, 0, 0, 0, 0, 0]) * scale, dtype=torch.float32)
    guide = GuidePolicy("insert", cfg)
    assert guide.in_keys == ["observation", "friction"]
    # the env's float32 friction: 0.15 is at the threshold, 0.1500001 above it
    for friction, vz in ((0.05, -1.0), (0.15, -1.0), (0.1500001, -0.2), (0.3, -0.2)):
        td = TensorDict({"observation": obs, "friction": torch.tensor([friction])}, [])
        assert guide(td)["action"][2].item() == pytest.approx(vz, abs=1e-6)
    with pytest.raises(PegrlError, match="needs the scene's 'friction' entry"):
        guide(TensorDict({"observation": obs}, []))
    # an unprivileged guide reads the observation alone
    assert GuidePolicy("insert", load_recipe(None, RIM)).in_keys == ["observation"]


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        (["insert.guide.law=rim", "insert.guide.low_friction_below=-0.1"], "low_friction_below"),
        (["insert.guide.low_friction_below=0.15"], "needs insert.guide.law rim"),
        (
            [*PRIVILEGED, "insert.guide.low_friction_rim.entry_descent=0.01"],
            "insert.guide.low_friction_rim.entry_descent",
        ),
        (
            [*PRIVILEGED, "insert.guide.low_friction_rim.bore_fast_z=0.025"],
            "insert.guide.low_friction_rim.bore_fast_z",
        ),
    ],
)
def test_bad_privileged_teacher_is_one_line_naming_the_key(overrides: list[str], key: str) -> None:
    with pytest.raises(PegrlError) as err:
        load_recipe(None, overrides)
    assert key in str(err.value) and "\n" not in str(err.value)
