"""Per-episode domain randomisation (`sim.randomize`, pegrl.sim.randomize): every drawn
value is read back from the compiled `physics.model` and compared with the formula it must
satisfy, the draws are reproducible per seed, a fixed `[v]` gives v, the nominal scene is
untouched, and the recipe's ranges are checked at load."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from pegrl.bench.env import RANDOMIZED
from pegrl.config import load_recipe
from pegrl.envs.factory import make_env
from pegrl.errors import PegrlError
from pegrl.sim.tasks import make_composer_env

# recipes/history/insert-robust.yaml's ranges (pegrl.bench.env times the same ones)
RANGES = {k: v for k, v in RANDOMIZED.items() if k.startswith("sim.randomize.")}
PEG_RADIUS, PEG_LENGTH = 0.02495 / 2, 0.060


def _recipe(**overrides):
    return load_recipe(None, overrides)


def _model_arrays(physics) -> dict[str, np.ndarray]:
    model = physics.model.ptr
    out = {}
    for name in dir(model):
        if name.startswith("_"):
            continue
        value = getattr(model, name)
        if isinstance(value, np.ndarray):
            out[name] = value.copy()
    return out


def _bore_radii(physics, task) -> np.ndarray:
    """Axis to inner face of every bore box, from the model's geom_pos and geom_size (the
    hole body's frame is the task frame; a bore box's local x axis is radial)."""
    ids = [physics.bind(g).element_id for g in task.hole.geoms if g.name.startswith("bore_")]
    pos, size = physics.model.geom_pos[ids], physics.model.geom_size[ids]
    return np.hypot(pos[:, 0], pos[:, 1]) - size[:, 0]


def test_nominal_recipe_leaves_the_compiled_model_bit_identical() -> None:
    env = make_composer_env(_recipe(), "insert", seed=0)
    env.reset()
    compiled = _model_arrays(env.physics)
    for _ in range(3):
        env.reset()
    after = _model_arrays(env.physics)
    assert [k for k in compiled if not np.array_equal(compiled[k], after[k], equal_nan=True)] == []
    assert env.task.randomized == {} and env.task.randomized_names == ()
    assert "randomized" not in make_env("insert", seed=0).reset().keys()  # noqa: SIM118


def test_values_land_in_the_model() -> None:
    cfg = _recipe(**RANGES)
    env = make_composer_env(cfg, "insert", seed=1)
    env.reset()
    task, physics = env.task, env.physics
    model = physics.model
    peg = physics.bind(task.peg.geom).element_id
    hole = np.array(physics.bind(task.hole.geoms).element_id)
    body = physics.bind(task.peg.body).element_id
    joints = {j.name: physics.bind(j) for j in task.peg.holder_joints}
    nominal_inertia = make_composer_env(_recipe(), "insert", seed=0)
    nominal_inertia.reset()
    inertia0 = nominal_inertia.physics.model.body_inertia[body].copy()
    seen = []
    for _ in range(4):
        env.reset()
        v = task.randomized
        seen.append(v["friction"])
        assert model.geom_friction[peg, 0] == v["friction"]
        np.testing.assert_array_equal(model.geom_friction[hole, 0], v["friction"])
        # holder: k = scale * nominal, damping critical (ratio 1) for the drawn mass: 2 sqrt(k m)
        m, s = v["peg_mass"], v["holder_stiffness_scale"]
        tip_inertia = m * (3 * PEG_RADIUS**2 + PEG_LENGTH**2) / 12 + m * (PEG_LENGTH / 2) ** 2
        for name, k0, carried in (
            ("holder_x", 10_000.0, m),
            ("holder_y", 10_000.0, m),
            ("holder_roll", 20.0, tip_inertia),
            ("holder_pitch", 20.0, tip_inertia),
        ):
            j = joints[name]
            assert model.jnt_stiffness[j.element_id] == pytest.approx(s * k0, rel=1e-12)
            damping = model.dof_damping[j.dofadr]
            assert damping == pytest.approx(2 * math.sqrt(s * k0 * carried), rel=1e-12)
        assert model.body_mass[body] == m
        assert model.body_subtreemass[body] == pytest.approx(m, rel=1e-12)  # constants redone
        np.testing.assert_allclose(model.body_inertia[body], inertia0 * m / 0.2, rtol=1e-12)
    assert len(set(seen)) == 4 and all(0.02 <= f <= 0.35 for f in seen)


def test_clearance_is_exact_per_episode_in_the_model_and_in_the_world() -> None:
    env = make_composer_env(_recipe(**{"sim.randomize.clearance": [1.0e-5, 1.0e-4]}), "insert", 2)
    drawn = []
    for _ in range(6):
        env.reset()
        task, physics = env.task, env.physics
        c = task.randomized["clearance"]
        drawn.append(c)
        np.testing.assert_allclose(_bore_radii(physics, task) - PEG_RADIUS, c, rtol=0, atol=1e-12)
        # the world poses MuJoCo collides with moved too (static geoms: placed at reset)
        ids = [physics.bind(g).element_id for g in task.hole.geoms if g.name.startswith("bore_")]
        xy = physics.data.geom_xpos[ids] - task.origin
        inner = np.hypot(xy[:, 0], xy[:, 1]) - physics.model.geom_size[ids, 0]
        np.testing.assert_allclose(inner - PEG_RADIUS, c, rtol=0, atol=1e-12)
    assert len(set(drawn)) == 6 and all(1.0e-5 <= c <= 1.0e-4 for c in drawn)


@pytest.mark.parametrize("clearance", [1.0e-5, 1.0e-4])
def test_the_contact_sees_the_randomized_bore(clearance: float) -> None:
    # Both ends of the range (faces moved towards and away from the peg): a peg 10 mm
    # deep, pushed 5 um past the drawn clearance towards +x, penetrates the +x bore face
    # by exactly 5 um: the contact collides with the moved faces where they now are.
    env = make_composer_env(_recipe(**{"sim.randomize.clearance": [1.0e-5, 1.0e-4]}), "insert", 0)
    env.reset()
    task, physics = env.task, env.physics
    task._randomizer.apply(physics, {"clearance": clearance})
    task.place_peg(physics, np.array([clearance + 5e-6, 0.0, 0.010]), 0.0, 0.0)
    data = physics.data
    depths = -data.contact.dist[: data.ncon]
    assert data.ncon > 0
    assert depths.max() == pytest.approx(5e-6, abs=2e-8)


def test_same_seed_same_draws_other_seed_other_draws() -> None:
    cfg = _recipe(**RANGES)

    def draws(seed: int) -> list[dict]:
        env = make_composer_env(cfg, "insert", seed=seed)
        out = []
        for _ in range(3):
            env.reset()
            out.append({k: np.array(v, copy=True) for k, v in env.task.randomized.items()})
        return out

    a, b, c = draws(7), draws(7), draws(8)
    for x, y in zip(a, b, strict=True):
        assert all(np.array_equal(x[k], y[k]) for k in x)
    assert all(not np.array_equal(x[k], y[k]) for x, y in zip(a, c, strict=True) for k in x)


def test_fixed_values_are_exact_and_draw_nothing() -> None:
    fixed = {
        "sim.randomize.friction": [0.2],
        "sim.randomize.clearance": [5.0e-5],
        "sim.randomize.holder_stiffness_scale": [2.0],
        "sim.randomize.peg_mass": [0.25],
    }
    env = make_composer_env(_recipe(**fixed), "insert", seed=3)
    nominal = make_composer_env(_recipe(), "insert", seed=3)
    for _ in range(2):
        env.reset()
        nominal.reset()
        assert env.task.randomized == {
            "friction": 0.2,
            "clearance": 5.0e-5,
            "holder_stiffness_scale": 2.0,
            "peg_mass": 0.25,
        }
        peg = env.physics.bind(env.task.peg.geom).element_id
        assert env.physics.model.geom_friction[peg, 0] == 0.2
        np.testing.assert_allclose(
            _bore_radii(env.physics, env.task) - PEG_RADIUS, 5e-5, atol=1e-12
        )
        # nothing drawn: the episode starts where the nominal scene's starts
        s, n = env.task.state(env.physics), nominal.task.state(nominal.physics)
        np.testing.assert_allclose(s.position, n.position, atol=1e-9)


def test_start_magnitudes_and_the_free_space_start() -> None:
    # The largest start the validation allows: the rim is still clear of the chamfer, so
    # the reset F/T reading (what a tare zeroes) is the free-space one, exactly 0.
    cfg = _recipe(
        **{"sim.randomize.start_tilt_deg": [3.99], "sim.randomize.start_lateral": [1.99e-3]}
    )
    env = make_composer_env(cfg, "insert", seed=4)
    azimuths = []
    for _ in range(8):
        env.reset()
        state = env.task.state(env.physics)
        assert math.degrees(math.acos(state.rotation[2, 2])) == pytest.approx(3.99, abs=1e-6)
        assert math.hypot(*state.position[:2]) == pytest.approx(1.99e-3, abs=1e-9)
        assert state.position[2] == pytest.approx(cfg.insert.start_z, abs=1e-9)
        assert env.physics.data.ncon == 0
        np.testing.assert_array_equal(np.concatenate([state.force, state.torque]), 0.0)
        azimuths.append(math.atan2(state.position[1], state.position[0]))
    assert np.ptp(azimuths) > 1.0  # directions vary


def test_sensor_bias_reaches_the_observation_only() -> None:
    cfg = _recipe(**{"sim.randomize.force_bias": [1.0], "sim.randomize.torque_bias": [0.05]})
    env = make_env("insert", cfg, seed=5, **{"env.transforms": []})
    td = env.reset()
    task = env.base_env.task
    fb, tb = task.randomized["force_bias"], task.randomized["torque_bias"]
    assert np.linalg.norm(fb) == pytest.approx(1.0, rel=1e-12)
    assert np.linalg.norm(tb) == pytest.approx(0.05, rel=1e-12)
    expected = torch.tensor(np.concatenate([fb, tb[:2]]), dtype=torch.float32)
    torch.testing.assert_close(td["observation"][1:], expected, rtol=0, atol=0)  # true F/T = 0
    np.testing.assert_array_equal(td["force"].numpy(), 0.0)  # the raw key stays true
    recorded = torch.tensor(fb, dtype=torch.float32)
    torch.testing.assert_close(td["randomized", "force_bias"], recorded, rtol=0, atol=0)
    action = torch.tensor([0.0, 0.0, -0.4, 0.0, 0.0])
    peak = 0.0
    for _ in range(60):  # down onto the chamfer
        td = env.step(td.set("action", action))["next"]
        biased = td["force"].double().numpy() + fb
        np.testing.assert_allclose(td["observation"][1:4].double().numpy(), biased, atol=2e-5)
        torch.testing.assert_close(td["randomized", "force_bias"], recorded, rtol=0, atol=0)
        peak = max(peak, float(td["force"].norm()))
        if td["done"]:
            break
    assert peak > 5.0  # it reached contact


def test_the_torchrl_env_reports_each_episodes_values() -> None:
    from torchrl.envs.utils import check_env_specs

    env = make_env("insert", _recipe(**RANGES), seed=6)
    check_env_specs(env)
    td = env.rollout(5)
    task = env.base_env.task
    for name, value in task.randomized.items():
        want = torch.tensor(np.atleast_1d(value), dtype=torch.float32)
        for row in td["randomized", name]:
            torch.testing.assert_close(row, want, rtol=0, atol=0)


def test_the_scene_friction_entry_is_the_compiled_contact_friction() -> None:
    """`friction` (the privileged teacher's scene entry) is the peg geom's compiled sliding
    friction of the current episode, randomised or fixed, at reset and every step."""
    fixed = make_env("insert", _recipe(**{"sim.contact.friction": 0.3}), seed=3)
    td = fixed.rollout(3)
    physics = fixed.base_env.composer_env.physics
    peg = physics.bind(fixed.base_env.task._peg.geom).friction[0]
    assert peg == pytest.approx(0.3)
    torch.testing.assert_close(td["friction"], torch.full((3, 1), 0.3), rtol=0, atol=1e-7)
    env = make_env("insert", _recipe(**{"sim.randomize.friction": [0.02, 0.45]}), seed=6)
    seen = []
    for _ in range(3):
        td = env.rollout(2)
        drawn = env.base_env.task.randomized["friction"]
        compiled = env.base_env.composer_env.physics.bind(env.base_env.task._peg.geom).friction[0]
        assert compiled == pytest.approx(drawn)
        want = torch.full((2, 1), float(drawn))
        torch.testing.assert_close(td["friction"], want, rtol=0, atol=1e-7)
        torch.testing.assert_close(td["next", "friction"], td["friction"], rtol=0, atol=0)
        seen.append(float(drawn))
    assert len(set(seen)) == 3 and all(0.02 <= f <= 0.45 for f in seen)


@pytest.mark.parametrize(
    ("override", "needle"),
    [
        ("sim.randomize.friction=[0.3,0.1]", "sim.randomize.friction: low 0.3 is above high"),
        ("sim.randomize.friction=[0.1,0.2,0.3]", "sim.randomize.friction needs"),
        ("sim.randomize.friction=[-0.1,0.2]", "sim.randomize.friction must be >= 0"),
        ("sim.randomize.clearance=[0.0,1e-4]", "sim.randomize.clearance must be > 0"),
        ("sim.randomize.clearance=[0.008]", "sim.randomize.clearance must stay below"),
        ("sim.randomize.peg_mass=[0]", "sim.randomize.peg_mass must be > 0"),
        ("sim.randomize.holder_stiffness_scale=[0]", "holder_stiffness_scale must be > 0"),
        ("sim.randomize.start_tilt_deg=[0,4]", "must stay below insert.limit_tilt_deg"),
        ("sim.randomize.start_lateral=[0.002]", "must stay below insert.limit_lateral"),
        ("sim.randomize.force_bias=[-1]", "sim.randomize.force_bias must be >= 0"),
        ("sim.randomize.torque_bias=[.nan]", "sim.randomize.torque_bias needs"),
        ("sim.randomize.friction=high", "sim.randomize.friction"),
    ],
)
def test_bad_ranges_are_one_line_errors_naming_the_key(override: str, needle: str) -> None:
    with pytest.raises(PegrlError) as err:
        load_recipe(None, [override])
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_holder_scale_needs_a_compliant_holder() -> None:
    with pytest.raises(PegrlError, match="needs sim.holder.compliant"):
        load_recipe(
            None, ["sim.holder.compliant=false", "sim.randomize.holder_stiffness_scale=[2]"]
        )


def test_the_shipped_recipe_covers_the_evaluation_conditions() -> None:
    r = load_recipe("recipes/insert.yaml").sim.randomize
    assert r.friction[0] <= 0.05 and r.friction[1] >= 0.3
    assert r.clearance[0] <= 1.25e-5 and r.clearance[1] >= 1.0e-4
    assert r.holder_stiffness_scale == [0.5, 2.0]
    assert r.peg_mass == pytest.approx([0.16, 0.24])
    assert r.start_tilt_deg[1] >= 3.0 and r.start_lateral[1] >= 1.5e-3
    assert r.force_bias[1] >= 1.0 and r.torque_bias[1] >= 0.05


def test_gymnasium_info_carries_the_episodes_values() -> None:
    from pegrl.gym import PegrlGymEnv

    env = PegrlGymEnv("insert", _recipe(**{"sim.randomize.friction": [0.1, 0.2]}))
    _, info = env.reset(seed=9)
    friction = env.torchrl_env.base_env.task.randomized["friction"]
    assert info["randomized"]["friction"][0] == pytest.approx(friction, rel=1e-7)
    _, _, _, _, info = env.step(np.zeros(5))
    assert info["randomized"]["friction"][0] == pytest.approx(friction, rel=1e-7)
