"""The composer scene: geometry, force sign, control tracking, aborts, determinism."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from pegrl.config import load_recipe, with_overrides
from pegrl.sim.entities import edge_capsules, hole_boxes
from pegrl.sim.phases import INSERT
from pegrl.sim.tasks import AbortReason, make_composer_env


@pytest.fixture(scope="module")
def cfg():
    return load_recipe(None, [])


def _env(cfg, phase, seed=0):
    env = make_composer_env(cfg, phase, seed=seed)
    env.reset()
    return env


def _bore_inner_radii(physics, task):
    """Distance from the hole axis to the inner face of every bore box (compiled model)."""
    radii = []
    for geom in task.hole.geoms:
        if not geom.name.startswith("bore_"):
            continue
        bound = physics.bind(geom)
        centre = bound.xpos - task.origin
        radial = np.array([centre[0], centre[1], 0.0])
        radial /= np.linalg.norm(radial)
        # The box's local x axis is radial; its inner face sits size[0] towards the axis.
        xaxis = bound.xmat.reshape(3, 3)[:, 0]
        assert abs(abs(xaxis @ radial) - 1) < 1e-9
        radii.append(float(centre @ radial - bound.size[0]))
    return np.array(radii)


def test_compiled_clearance_equals_config(cfg):
    env = _env(cfg, "insert")
    radii = _bore_inner_radii(env.physics, env.task)
    assert len(radii) == cfg.sim.geometry.bore_segments
    peg_radius = env.physics.bind(env.task.peg.geom).size[0]
    clearance = radii - peg_radius
    # 0.025 mm to 1e-6 mm (1e-9 m)
    np.testing.assert_allclose(clearance, 0.025e-3, atol=1e-9)


def test_clearance_follows_recipe():
    custom = load_recipe(None, ["sim.geometry.hole_diameter=0.0251"])
    env = _env(custom, "insert")
    radii = _bore_inner_radii(env.physics, env.task)
    np.testing.assert_allclose(radii - 0.02495 / 2, 0.075e-3, atol=1e-9)


def test_chamfer_and_depth_geometry(cfg):
    g = cfg.sim.geometry
    boxes = {b["name"]: b for b in hole_boxes(g)}
    # Chamfer face: on the cone from (r = 12.5 mm, z = 26.5 mm) to (r = 20 mm, z = 28.5 mm),
    # meeting the 0.3 mm edge fillet at r = 12.5 + 0.3 (1 - sin phi).
    import mujoco

    box = boxes["chamfer_0"]
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.array(box["quat"]))
    rot = rot.reshape(3, 3)
    face_centre = np.array(box["pos"]) + box["size"][2] * rot[:, 2]
    low = face_centre - box["size"][0] * rot[:, 0]
    high = face_centre + box["size"][0] * rot[:, 0]
    phi = math.atan2(2.0, 7.5)
    r_low = 0.0003 * (1 - math.sin(phi))
    np.testing.assert_allclose(low, [0.0125 + r_low, 0.0, 0.0265 + r_low * 2 / 7.5], atol=1e-12)
    np.testing.assert_allclose(high, [0.020, 0.0, 0.0285], atol=1e-12)
    slope = math.degrees(math.atan2(0.002, 0.0075))
    assert slope == pytest.approx(14.93, abs=0.01)
    # The bore runs from the chamfer down to the bottom plate 36 mm below the top face.
    bore = boxes["bore_0"]
    z_fillet = 0.0265 - 0.0003 * (1 - math.sin(phi)) / math.cos(phi)
    assert bore["pos"][2] + bore["size"][2] == pytest.approx(z_fillet)
    # The fillet capsules touch the bore wall at z_fillet and the cone at (r_low, z_low).
    edge = edge_capsules(cfg.sim.geometry)[0]
    assert edge["size"][0] == pytest.approx(0.0003)
    np.testing.assert_allclose(edge["pos"], [0.0125 + 0.0003, 0.0, z_fillet], atol=1e-12)
    centre = np.array([edge["pos"][0], edge["pos"][2]])
    normal = np.array([-math.sin(phi), math.cos(phi)])
    tangent_point = centre + 0.0003 * normal
    np.testing.assert_allclose(
        tangent_point, [0.0125 + r_low, 0.0265 + r_low * 2 / 7.5], atol=1e-12
    )
    assert bore["pos"][2] - bore["size"][2] == pytest.approx(0.0285 - 0.036)
    bottom = boxes["bottom"]
    assert bottom["pos"][2] + bottom["size"][2] == pytest.approx(-0.0075)
    top = boxes["top_0"]
    assert top["pos"][2] + top["size"][2] == pytest.approx(0.0285)


def test_centred_peg_has_no_contact_inside_bore(cfg):
    env = _env(cfg, "insert")
    task, physics = env.task, env.physics
    task.place_peg(physics, np.array([0.0, 0.0, 0.005]), 0.0, 0.0)
    assert physics.data.ncon == 0
    # 0.03 mm off-centre is more than the 0.025 mm clearance: the peg overlaps a wall.
    task.place_peg(physics, np.array([0.00003, 0.0, 0.005]), 0.0, 0.0)
    assert physics.data.ncon > 0


def test_pressing_down_reads_positive_fz(cfg):
    """Push the peg onto the flat top face: the environment pushes up, so Fz > 0."""
    env = _env(cfg, "search")
    task, physics = env.task, env.physics
    task.place_peg(physics, np.array([0.0085, 0.0, 0.0287]), 0.0, 0.0)
    ts = None
    for _ in range(3):
        ts = env.step(np.array([0.0, 0.0, -0.2]))
    force = ts.observation["force"]
    assert force[2] > 1.0
    assert force[2] > abs(force[0]) and force[2] > abs(force[1])


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_free_space_linear_velocity_tracking(cfg, axis):
    env = _env(cfg, "search", seed=3)
    task, physics = env.task, env.physics
    task.place_peg(physics, np.array([0.0, 0.0, 0.036]), 0.0, 0.0)
    action = np.zeros(3)
    action[axis] = 0.25 if axis < 2 else 0.2
    ts = None
    for _ in range(3):
        ts = env.step(action)
    p0 = ts.observation["position"].copy()
    for _ in range(3):
        ts = env.step(action)
    velocity = (ts.observation["position"] - p0) / (3 * cfg.search.control_period)
    commanded = action[axis] * cfg.sim.control.max_linear_speed
    assert velocity[axis] == pytest.approx(commanded, rel=0.05)


def _insert_descent(cfg, action_z: float, steps: int) -> np.ndarray:
    """Tip heights of a centred, upright peg commanded vz = action_z from 29.2 mm (below
    the insert's 29.5 mm withdrawal limit, in free space above the bore's top edge)."""
    env = _env(cfg, "insert", seed=3)
    env.task.place_peg(env.physics, np.array([0.0, 0.0, 0.0292]), 0.0, 0.0)
    heights = []
    for _ in range(steps):
        ts = env.step(np.array([0.0, 0.0, action_z, 0.0, 0.0]))
        assert not ts.last()
        heights.append(ts.observation["position"][2])
    return np.asarray(heights)


def test_a_phase_max_linear_speed_scales_that_phase_alone(cfg):
    """insert.max_linear_speed = 0.075: the insert tool moves at action x 75 mm/s (read
    from the simulated peg over free space; 1.5x the 50 mm/s default's path at every step,
    the servo's transient included), the search phase keeps sim.control's 50 mm/s, and
    the insert guide's actions are its m/s over the new scale (b2 = -0.03 m/s -> -0.4)."""
    fast = with_overrides(cfg, {"insert": {"max_linear_speed": 0.075}})
    assert fast.control("search").max_linear_speed == cfg.sim.control.max_linear_speed == 0.05
    assert fast.sim.control.max_linear_speed == 0.05
    start = 0.0292
    slow_path = start - _insert_descent(cfg, -0.1, 40)
    fast_path = start - _insert_descent(fast, -0.1, 40)
    np.testing.assert_allclose(fast_path, 1.5 * slow_path, rtol=2e-3)
    vz = (fast_path[-11] - fast_path[-1]) / (10 * fast.insert.control_period)
    assert vz == pytest.approx(-0.1 * 0.075, rel=0.03)  # -7.5 mm/s once the servo settles
    free = np.array([[0.029, 0.0, 0.0, 0.0, 0.0, 0.0]])  # [pz, F, T] in free space
    guide = INSERT.guide_action(fast, free)
    assert guide[0, 2] == pytest.approx(fast.insert.guide.b2 / 0.075)


@pytest.mark.parametrize(
    ("overrides", "action", "axis"),
    [
        ([], [0.0, 0.0, 0.0, 0.0, 0.5], 1),  # wy
        # wz, the sixth action of insert.yaw_control (a square part, docs/parts.md)
        (
            ["sim.geometry.shape=square", "sim.geometry.peg_diameter=0.01996",
             "sim.geometry.hole_diameter=0.02", "sim.geometry.chamfer_top_diameter=0.035",
             "insert.yaw_control=true"],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.5],
            2,
        ),
    ],
)  # fmt: skip
def test_free_space_angular_velocity_tracking(cfg, overrides, action, axis):
    cfg = with_overrides(cfg, overrides) if overrides else cfg
    env = _env(cfg, "insert", seed=3)
    task, physics = env.task, env.physics
    task.place_peg(physics, np.array([0.0, 0.0, 0.029]), 0.0, 0.0)
    action = np.array(action)
    for _ in range(20):
        ts = env.step(action)
    b0 = ts.observation["orientation"][axis]
    for _ in range(20):
        ts = env.step(action)
    rate = (ts.observation["orientation"][axis] - b0) / (20 * cfg.insert.control_period)
    assert rate == pytest.approx(0.5 * cfg.sim.control.max_angular_speed, rel=0.05)


def _abort_after_placing(cfg, phase, position, tilt_deg=0.0, action=None, steps=1):
    env = _env(cfg, phase)
    task, physics = env.task, env.physics
    task.place_peg(physics, np.asarray(position), 0.0, math.radians(tilt_deg))
    action = np.zeros(task.action_dim) if action is None else np.asarray(action)
    ts = None
    for _ in range(steps):
        ts = env.step(action)
        if ts.last():
            break
    return task, ts


@pytest.mark.parametrize(
    ("phase", "position", "tilt", "reason"),
    [
        ("search", [0.0095, 0.0, 0.035], 0.0, AbortReason.LATERAL),
        ("search", [0.0, -0.0092, 0.035], 0.0, AbortReason.LATERAL),
        ("search", [0.0, 0.0, 0.0410], 0.0, AbortReason.HEIGHT),
        ("insert", [0.0025, 0.0, 0.0290], 0.0, AbortReason.LATERAL),
        ("insert", [0.0, 0.0, 0.0300], 0.0, AbortReason.HEIGHT),
        ("insert", [0.0, 0.0, 0.0290], 4.5, AbortReason.TILT),
    ],
)
def test_region_aborts(cfg, phase, position, tilt, reason):
    task, ts = _abort_after_placing(cfg, phase, position, tilt)
    assert ts.last()
    assert task.abort_reason == reason
    assert ts.reward == -1.0
    assert ts.discount == 0.0  # terminated, not truncated


@pytest.mark.parametrize(
    ("position", "handed_over"),
    [
        ([0.0005, -0.0005, 0.0282], True),  # inside the 1 mm hand-over box, below 28.5 mm
        ([0.0015, 0.0, 0.0282], False),  # inside the chamfer, but off the insert start region
        ([0.0, 0.0, 0.0290], False),  # centred, above the chamfer top
    ],
)
def test_search_hands_over_only_inside_the_insert_start_region(cfg, position, handed_over):
    # search.handover_lateral = insert.start_lateral = 1 mm (pegrl.config.SearchConfig).
    task, ts = _abort_after_placing(cfg, "search", position)
    assert task.success == handed_over
    assert task.abort_reason == AbortReason.NONE
    assert ts.last() == handed_over


def test_force_abort_on_the_top_face(cfg):
    # Outside the chamfer (rim at 21 mm > 20 mm) the peg lands on the flat top face.
    task, ts = _abort_after_placing(
        cfg, "search", [0.006, 0.006, 0.0287], action=[0.0, 0.0, -0.3], steps=20
    )
    assert task.abort_reason == AbortReason.FORCE
    assert ts.reward == -1.0 and ts.discount == 0.0


def test_unstable_physics_is_an_abort(cfg):
    env = _env(cfg, "insert")
    env.physics.data.qvel[0] = np.nan
    ts = env.step(np.zeros(5))
    assert ts.last() and ts.discount == 0.0
    assert env.task.abort_reason == AbortReason.UNSTABLE


def test_step_limit_truncates(cfg):
    short = load_recipe(None, ["insert.max_steps=5"])
    env = _env(short, "insert")
    ts = None
    for _ in range(5):
        ts = env.step(np.zeros(5))
    assert ts.last()
    assert ts.discount == 1.0  # truncated: the critic bootstraps
    assert env.task.abort_reason == AbortReason.NONE and not env.task.success
    assert ts.reward == pytest.approx(env.task.reward_terms["total"])


def test_start_distributions_cover_spec_ranges(cfg):
    env = make_composer_env(cfg, "insert", seed=7)
    starts = []
    for _ in range(30):
        ts = env.reset()
        starts.append(np.concatenate([ts.observation["position"], ts.observation["orientation"]]))
    starts = np.array(starts)
    assert np.all(np.abs(starts[:, :2]) <= 0.001 + 1e-7)
    np.testing.assert_allclose(starts[:, 2], 0.0285, atol=1e-7)
    assert np.all(np.abs(starts[:, 3:5]) <= math.radians(2.0) + 1e-7)
    assert np.ptp(starts[:, 0]) > 0.001  # spread over most of +-1 mm
    env = make_composer_env(cfg, "search", seed=7)
    zs = np.array([env.reset().observation["position"] for _ in range(30)])
    assert np.all(np.abs(zs[:, :2]) < 0.009)
    assert np.all((zs[:, 2] > 0.030 - 1e-7) & (zs[:, 2] < 0.0405 + 1e-7))


def test_same_seed_same_trajectory(cfg):
    def rollout(seed):
        env = make_composer_env(cfg, "insert", seed=seed)
        rng = np.random.default_rng(0)
        ts = env.reset()
        out = [ts.observation["position"]]
        for _ in range(30):
            ts = env.step(rng.uniform(-1, 1, 5))
            out.append(np.concatenate([ts.observation["position"], ts.observation["force"]]))
        return out

    a, b, c = rollout(11), rollout(11), rollout(12)
    np.testing.assert_array_equal(np.concatenate(a), np.concatenate(b))
    assert not np.allclose(a[0], c[0])


@pytest.mark.parametrize("phase", ["search", "insert"])
def test_no_nan_under_random_and_saturated_actions(cfg, phase):
    env = make_composer_env(cfg, phase, seed=5)
    rng = np.random.default_rng(1)
    dim = env.task.action_dim
    policies = [lambda: rng.uniform(-1, 1, dim)]
    for axis in range(dim):
        for sign in (-1.0, 1.0):
            action = np.zeros(dim)
            action[axis] = sign
            policies.append(lambda a=action: a)
    g = cfg.sim.geometry
    bore_top = g.goal_depth - g.chamfer_depth
    bottom = g.goal_depth - g.hole_depth
    # Inside the bore the tip centre can be off the axis by the clearance, plus what a tilt
    # up to the 4 deg abort limit allows (r (1 - cos 4 deg) = 0.03 mm), plus the
    # penetration bar: anything beyond means the peg went through a wall.
    max_offset = g.radial_clearance + 0.5 * g.peg_diameter * (1 - math.cos(math.radians(4)))
    max_offset += 0.5 * g.radial_clearance
    for policy in policies:
        ts = env.reset()
        while not ts.last():
            ts = env.step(policy())
            assert np.all(np.isfinite(ts.observation["observation"]))
            p = ts.observation["position"]
            assert p[2] > bottom - 0.5 * g.radial_clearance  # never through the bottom
            if p[2] < bore_top - 0.001:
                assert math.hypot(p[0], p[1]) <= max_offset
        assert env.task.abort_reason != AbortReason.UNSTABLE


def _guide_episodes(phase: str, episodes: int) -> tuple[Any, dict]:
    """The guide alone (`pegrl eval guide --penetration`) on the defaults, seeds 0.."""
    from pegrl.evaluation.episodes import evaluate_policy
    from pegrl.policies.sources import GUIDE, load_policy

    cfg = load_recipe(None, [f"phase={phase}"])
    guide = load_policy(GUIDE, phase, recipe=cfg).module
    summary = evaluate_policy(
        cfg, guide, episodes, 0, with_episodes=True, progress=False, track_penetration=True
    )
    return cfg, summary


def test_short_guide_run_inserts():
    """The guide alone, 10 insert episodes from the start distribution."""
    cfg, summary = _guide_episodes("insert", 10)
    assert summary["success_rate"] >= 0.8
    assert summary["peak_abs_fz_success_n"] <= cfg.insert.force_abort
    # Accuracy bar (method §1): penetration below half the radial clearance.
    assert summary["max_penetration_mm"] < 0.5 * cfg.sim.geometry.radial_clearance * 1e3


def test_short_guide_run_searches():
    cfg, summary = _guide_episodes("search", 10)
    assert summary["success_rate"] >= 0.9
    assert max(r["steps"] for r in summary["per_episode"]) <= cfg.search.max_steps
