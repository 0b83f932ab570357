"""The TorchRL env over the real composer tasks: specs, termination versus
truncation, info keys, transforms on reset and step, seeding (single and batched), the
guide as a policy module, bad input. Short rollouts only."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModule
from torchrl.data import Bounded
from torchrl.envs import ParallelEnv, SerialEnv
from torchrl.envs.utils import check_env_specs
from torchrl.objectives.value import TD0Estimator

from pegrl.config import RecipeConfig, load_recipe
from pegrl.envs.composer_env import ComposerEnv
from pegrl.envs.factory import PegrlEnv, make_base_env, make_batched_env, make_env
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.errors import PegrlError
from pegrl.sim.phases import INSERT


class ConstantPolicy:
    """Writes the same action at every step."""

    def __init__(self, action: list[float]) -> None:
        self.action = torch.tensor(action, dtype=torch.float32)

    def __call__(self, td: TensorDict) -> TensorDict:
        td.set("action", self.action.expand(*td.batch_size, -1).clone())
        return td


@pytest.fixture(scope="module")
def cfg() -> RecipeConfig:
    return RecipeConfig()


# ---------------------------------------------------------------- specs


@pytest.mark.parametrize(("phase", "dim"), [("search", 3), ("insert", 5)])
def test_specs_single_env(phase, dim):
    env = make_env(phase)
    assert isinstance(env, PegrlEnv) and isinstance(env.base_env, ComposerEnv)
    check_env_specs(env)
    check_env_specs(env.base_env)
    obs = env.observation_spec
    assert obs["observation"].shape == (6,) and obs["observation"].dtype == torch.float32
    for key in ("position", "orientation", "force", "torque"):
        assert obs[key].shape == (3,) and obs[key].dtype == torch.float32
    assert obs["abort_reason"].dtype == torch.int64 and obs["success"].dtype == torch.bool
    act = env.action_spec
    assert isinstance(act, Bounded) and act.shape == (dim,) and act.dtype == torch.float32
    assert act.space.low.tolist() == [-1.0] * dim and act.space.high.tolist() == [1.0] * dim
    assert env.reward_spec.shape == (1,)
    assert set(env.done_keys) == {"done", "terminated", "truncated"}
    terms = {
        "search": {"force", "position", "total"},
        "insert": {"force", "torque", "depth", "total"},
    }
    assert set(obs["reward_terms"].keys()) == terms[phase]


@pytest.mark.parametrize("phase", ["search", "insert"])
def test_specs_batched_parallel_and_serial(phase):
    par = make_batched_env(phase, 2, parallel=True)
    try:
        assert isinstance(par, ParallelEnv) and par.batch_size == (2,)
        check_env_specs(par)
    finally:
        par.close()
    ser = make_batched_env(phase, 2, parallel=False)
    assert isinstance(ser, SerialEnv)
    check_env_specs(ser)
    ser.close()


def test_step_limit_truncates_and_bootstraps():
    # 3-step search episodes with a zero command: the peg hovers, no success, no abort.
    env = make_env("search", **{"search.max_steps": 3})
    data = env.rollout(10, ConstantPolicy([0.0, 0.0, 0.0]))
    assert data.shape == (3,)  # stops at the first done
    nxt = data["next"]
    assert nxt["truncated"].squeeze(-1).tolist() == [False, False, True]
    assert not nxt["terminated"].any() and not nxt["success"].any()
    assert nxt["abort_reason"].squeeze(-1).tolist() == [0, 0, 0]
    assert nxt["done"].squeeze(-1).tolist() == [False, False, True]
    # On an ordinary step the reward is the method §4 shaped term.
    torch.testing.assert_close(nxt["reward"], nxt["reward_terms", "total"])
    # TorchRL's TD(0) target bootstraps through the truncation: r + gamma * V(s').
    value = TensorDictModule(
        lambda obs: torch.ones(*obs.shape[:-1], 1), in_keys=["observation"], out_keys=["v"]
    )
    est = TD0Estimator(gamma=0.9, value_network=value)
    est.set_keys(value="v")
    target = est.value_estimate(data.clone())
    torch.testing.assert_close(target, nxt["reward"] + 0.9)


def test_step_after_the_end_is_refused_and_reset_starts_again():
    # dm_control would start a new episode silently; the env says so in one line instead
    env = make_env("search", **{"search.max_steps": 2})
    data = env.rollout(10, ConstantPolicy([0.0, 0.0, 0.0]), break_when_any_done=False)
    assert data.shape == (10,)  # rollout itself resets on done: 5 two-step episodes
    assert data["next", "done"].squeeze(-1).tolist() == [False, True] * 5
    td = env.reset()
    for _ in range(2):
        td = env.step(td.set("action", torch.zeros(3)))["next"]
    assert td["done"].item()
    with pytest.raises(PegrlError, match=r"^step after the episode ended \(done\)"):
        env.step(td.set("action", torch.zeros(3)))
    td = env.reset()
    assert not env.step(td.set("action", torch.zeros(3)))["next", "done"].item()


def test_abort_terminates_and_does_not_bootstrap():
    # Full speed +x: px leaves the +-9 mm search region within 18 steps (1 mm per step).
    env = make_env("search", seed=1)
    data = env.rollout(25, ConstantPolicy([1.0, 0.0, 0.0]))
    last = data["next"][-1]
    assert last["terminated"].item() and not last["truncated"].item()
    assert last["abort_reason"].item() == 2  # LATERAL
    assert last["reward"].item() == -1.0 and not last["success"].item()
    assert data["position"][-1, 0].item() < 0.009 <= data["next", "position"][-1, 0].item()
    value = TensorDictModule(
        lambda obs: torch.ones(*obs.shape[:-1], 1), in_keys=["observation"], out_keys=["v"]
    )
    est = TD0Estimator(gamma=0.9, value_network=value)
    est.set_keys(value="v")
    target = est.value_estimate(data.clone())
    assert target[-1].item() == -1.0  # no bootstrap through termination
    assert target[:-1].squeeze(-1).tolist() == pytest.approx(
        (data["next", "reward"][:-1] + 0.9).squeeze(-1).tolist()
    )


def test_search_guide_success_terminates_with_success_reward():
    env = make_env("search", seed=0)
    data = env.rollout(30, GuidePolicy("search"))
    last = data["next"][-1]
    n = data.shape[0]
    assert last["success"].item() and last["terminated"].item() and not last["truncated"].item()
    assert last["abort_reason"].item() == 0
    assert last["reward"].item() == pytest.approx(1.0 - n / 20)  # method §4: 1 - n / nmax


# ---------------------------------------------------------------- transforms in the env


def test_reset_and_step_observations_go_through_the_chain(cfg):
    # default search chain (recipe order): deadband(px, py), a 1 mm sensor bias on p and
    # 2 N on F, then scale (method §3); computed here from the raw, true keys.
    assert cfg.env.transforms == ["action_noise", "sensor_noise", "deadband", "scale"]
    env = make_env("search", cfg, **{"env.position_noise.bias": 0.001, "env.force_noise.bias": 2.0})
    a = cfg.env.deadband
    scale = np.array(cfg.search.observation_scale)

    def expected(td: TensorDict) -> np.ndarray:
        p = td["position"].double().numpy()
        f = td["force"].double().numpy()
        xy = np.sign(p[:2]) * np.maximum(np.abs(p[:2]) - a, 0.0)
        return (np.concatenate([xy, p[2:], f]) + np.array([0.001] * 3 + [2.0] * 3)) * scale

    reset = env.reset()
    np.testing.assert_allclose(reset["observation"].numpy(), expected(reset), rtol=1e-5, atol=1e-6)
    data = env.rollout(3, ConstantPolicy([0.2, -0.2, -0.5]))
    for t in range(3):
        step = data["next"][t]
        np.testing.assert_allclose(
            step["observation"].numpy(), expected(step), rtol=1e-5, atol=1e-5
        )
    # the raw keys stay raw: the base env reports the same true values
    raw = make_base_env(cfg, "search", cfg.seed)
    raw.set_seed(cfg.seed)
    torch.testing.assert_close(raw.reset()["position"], reset["position"])


def test_action_noise_reaches_the_env_and_the_data_keeps_the_policy_action():
    # a +0.25 bias on every axis: a zero command moves the peg at a quarter of the maximum
    # tool speed, 0.25 * 50 mm/s * 4 x 50 ms = 2.5 mm per axis (seed 0 starts at
    # pz = 36 mm: stays in bounds)
    env = make_env("search", seed=0, **{"env.action_noise.bias": 0.25})
    cfg = load_recipe()
    expected = 0.25 * cfg.sim.control.max_linear_speed * 4 * cfg.search.control_period
    data = env.rollout(4, ConstantPolicy([0.0, 0.0, 0.0]))
    assert data.shape == (4,)
    assert data["action"].abs().max().item() == 0.0  # the policy's action is recorded
    moved = (data["next", "position"][-1] - data["position"][0]).numpy()
    assert np.all(moved > 0.8 * expected) and np.all(moved < 1.05 * expected)
    quiet = make_env("search", seed=0)
    still = quiet.rollout(4, ConstantPolicy([0.0, 0.0, 0.0]))
    assert np.abs((still["next", "position"][-1] - still["position"][0]).numpy()).max() < 1e-4


# ---------------------------------------------------------------- seeding


def _noisy(phase: str, seed: int):
    return make_env(
        phase,
        seed=seed,
        **{"env.force_noise.gaussian_std": 0.5, "env.action_noise.gaussian_std": 0.1},
    )


def test_same_seed_same_rollout_different_seed_different_start():
    a = _noisy("search", 4).rollout(5, ConstantPolicy([0.1, 0.1, -0.3]))
    b = _noisy("search", 4).rollout(5, ConstantPolicy([0.1, 0.1, -0.3]))
    assert (a == b).all()
    c = _noisy("search", 5).rollout(5, ConstantPolicy([0.1, 0.1, -0.3]))
    assert not torch.equal(a["position"][0], c["position"][0])
    # set_seed on a used env replays it, noise included
    env = _noisy("search", 4)
    env.rollout(3, ConstantPolicy([0.0, 0.0, 0.0]))
    env.set_seed(4)
    assert (env.rollout(5, ConstantPolicy([0.1, 0.1, -0.3])) == a).all()


def test_batched_seeding_reproducible_and_workers_differ():
    runs = []
    for _ in range(2):
        env = make_batched_env(
            "search", 2, parallel=True, seed=11, **{"env.force_noise.gaussian_std": 0.5}
        )
        runs.append(env.rollout(4, ConstantPolicy([0.0, 0.0, -0.2])))
        env.close()
    assert (runs[0] == runs[1]).all()
    assert not torch.equal(runs[0]["position"][0, 0], runs[0]["position"][1, 0])
    # worker 0 of the batch is the single env of the same seed
    single = make_env("search", seed=11, **{"env.force_noise.gaussian_std": 0.5})
    one = single.rollout(4, ConstantPolicy([0.0, 0.0, -0.2]))
    assert (runs[0][0] == one).all()
    serial = make_batched_env(
        "search", 2, parallel=False, seed=11, **{"env.force_noise.gaussian_std": 0.5}
    )
    assert (serial.rollout(4, ConstantPolicy([0.0, 0.0, -0.2])) == runs[0]).all()


# ---------------------------------------------------------------- guide module


def test_guide_module_unscales_before_the_law(cfg):
    obs_si = np.array([0.0285 * 0.6, 3.0, -2.0, 20.0, 0.1, -0.05])
    scaled = torch.tensor(obs_si * np.array(cfg.insert.observation_scale), dtype=torch.float32)
    td = GuidePolicy("insert", cfg)(TensorDict(observation=scaled))
    np.testing.assert_allclose(td["action"].numpy(), INSERT.guide_action(cfg, obs_si), atol=1e-6)
    raw = GuidePolicy("insert", cfg, scaled=False)(TensorDict(observation=scaled))
    assert not np.allclose(raw["action"].numpy(), td["action"].numpy())
    batch = GuidePolicy("insert", cfg)(TensorDict(observation=scaled.expand(4, 6), batch_size=[4]))
    assert batch["action"].shape == (4, 5)
    unscaled_env = make_env("insert", cfg, **{"env.transforms": []})
    assert not GuidePolicy.from_env(unscaled_env).scaled
    assert GuidePolicy.from_env(make_env("insert", cfg)).scaled


def _raw_guide_episode(composer, cfg, seed: int) -> tuple[bool, int, int]:
    """(success, steps, abort reason) of the guide law on the raw composer env's float64
    observations, the episode starting from seed `seed` as `ComposerEnv.set_seed` does."""
    from pegrl.sim.phases import INSERT

    composer.random_state.seed(seed)
    ts = composer.reset()
    while not ts.last():
        obs = ts.observation
        ts = composer.step(INSERT.guide_action(cfg, obs["observation"], obs["friction"]))
    task = composer.task
    return bool(task.success), int(task.steps), int(task.abort_reason)


def test_guide_module_reproduces_the_raw_guide_law_insert(cfg):
    """The guide as a TorchRL module (float32, scaled observations un-scaled) plays the law
    of the raw composer env (float64 observations): the same starts, the same outcomes,
    nearly the same lengths."""
    from pegrl.sim.tasks import make_composer_env

    episodes, seed = 3, 0
    raw = make_composer_env(cfg, "insert", seed)
    records = [_raw_guide_episode(raw, cfg, seed + i) for i in range(episodes)]
    env = make_env("insert", cfg, seed=seed)
    policy = GuidePolicy.from_env(env)
    runs = [env.rollout(cfg.insert.max_steps, policy) for _ in range(episodes)]
    # the same episodes: identical starts from the same seed ...
    composer = make_composer_env(cfg, "insert", seed)
    for data in runs:
        start = composer.reset().observation["position"]
        np.testing.assert_array_equal(data["position"][0].numpy(), start.astype(np.float32))
    # ... the same outcome, and (float32 observations round the law's input, contact is
    # chaotic) nearly the same episode length
    ours = [bool(d["next", "success"][-1]) for d in runs]
    assert ours == [success for success, _, _ in records]
    for data, (_, steps, abort) in zip(runs, records, strict=True):
        assert int(data["next", "abort_reason"][-1]) == abort
        assert abs(data.shape[0] - steps) <= max(2, 0.1 * steps)


# ---------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"phase": "grasp"}, "'grasp'"),
        ({"phase": "search", "env.transforms": ["deadband", "blur"]}, "'blur'"),
        ({"phase": "insert", "env.force_noise.gaussian_std": -0.5}, "-0.5"),
        ({"phase": "search", "env.deadband": -0.001}, "-0.001"),
        ({"phase": "insert", "env.action_noise.uniform_half_width": -2.0}, "-2.0"),
        ({"phase": "insert", "env.no_such_key": 1}, "no_such_key"),
    ],
)
def test_bad_input_raises_pegrl_error_naming_the_value(kwargs, needle):
    kwargs = dict(kwargs)
    phase = kwargs.pop("phase")
    with pytest.raises(PegrlError, match=needle.replace(".", r"\.")) as info:
        make_env(phase, **kwargs)
    assert "\n" not in str(info.value)
