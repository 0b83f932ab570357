"""method §3 transforms on hand-made tensordicts: exact deadband, noise statistics over
10,000 samples (within 3 standard errors), exact bias, spec transformation, bad input."""

from __future__ import annotations

import math

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Bounded, Composite, Unbounded

from pegrl.config import RecipeConfig
from pegrl.envs.chain import build_transforms
from pegrl.envs.transforms import ActionNoise, Deadband, ObservationScale, SensorNoise
from pegrl.errors import PegrlError

N = 10_000


def _obs_td(rows: list[list[float]]) -> TensorDict:
    x = torch.tensor(rows, dtype=torch.float32)
    return TensorDict(observation=x, batch_size=[x.shape[0]])


# ------------------------------------------------------------------ deadband (method §3)


def test_deadband_exact_at_hand_computed_points_including_both_boundaries():
    a = 0.5  # binary-exact values: results compare with ==
    px = [-2.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 3.0]
    expected = [-1.5, -0.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.25, 2.5]
    rows = [[x, -x, 7.0, 1.0, 2.0, 3.0] for x in px]
    out = Deadband(a)._call(_obs_td(rows))["observation"]
    assert out[:, 0].tolist() == expected
    assert out[:, 1].tolist() == [-e for e in expected]  # odd function, py too
    assert out[:, 2:].tolist() == [[7.0, 1.0, 2.0, 3.0]] * len(px)  # pz, F untouched
    assert not torch.signbit(out[2:7, :2]).any()  # inside the band: +0, not -0


def test_deadband_default_width_boundaries_are_zero_in_float32():
    a = 0.0005  # the recipe default, 0.5 mm
    out = Deadband(a)._call(_obs_td([[a, -a, 0, 0, 0, 0], [0.0015, -0.0025, 0, 0, 0, 0]]))
    obs = out["observation"]
    assert obs[0, :2].tolist() == [0.0, 0.0]
    assert obs[1, 0].item() == pytest.approx(0.001, abs=1e-9)
    assert obs[1, 1].item() == pytest.approx(-0.002, abs=1e-9)


def test_deadband_on_named_channels_of_another_layout():
    layout = ("pz", "px", "Fx")
    out = Deadband(1.0, channels=("px",), layout=layout)._call(_obs_td([[5.0, 3.0, -4.0]]))
    assert out["observation"].tolist() == [[5.0, 2.0, -4.0]]


def test_deadband_bounded_spec_is_transformed():
    spec = Composite(observation=Bounded(low=-2.0, high=2.0, shape=(6,), dtype=torch.float32))
    out = Deadband(0.5).transform_observation_spec(spec.clone())["observation"]
    assert out.space.low.tolist() == [-1.5, -1.5, -2, -2, -2, -2]
    assert out.space.high.tolist() == [1.5, 1.5, 2, 2, 2, 2]


# ------------------------------------------------------------------ sensor noise


def _noise_samples(t: SensorNoise, value: float = 1.0) -> torch.Tensor:
    td = _obs_td([[value] * 6] * N)
    return t._call(td)["observation"].double() - value


@pytest.mark.parametrize(
    ("std", "half", "bias"),
    [(0.3, 0.0, 0.0), (0.0, 0.2, 0.0), (0.1, 0.05, -0.4)],
)
def test_sensor_noise_statistics_within_three_standard_errors(std, half, bias):
    t = SensorNoise(
        ("Fx", "Fy", "Fz"), gaussian_std=std, uniform_half_width=half, bias=bias, seed=1
    )
    noise = _noise_samples(t)
    assert noise[:, :3].abs().max().item() == 0.0  # px, py, pz untouched
    var = std**2 + half**2 / 3.0  # Gaussian + uniform(-h, h)
    for c in range(3, 6):
        x = noise[:, c]
        se_mean = math.sqrt(var / N)
        assert abs(x.mean().item() - bias) < 3 * se_mean
        # standard error of the sample std: sqrt((mu4 - sigma^4) / n) / (2 sigma)
        mu4 = 3 * std**4 + 6 * std**2 * half**2 / 3 + half**4 / 5
        se_std = math.sqrt((mu4 - var**2) / N) / (2 * math.sqrt(var))
        assert abs(x.std().item() - math.sqrt(var)) < 3 * se_std
        if std == 0.0:  # uniform alone: inside +-h, reaching both ends
            assert (x - bias).abs().max().item() <= half + 1e-6
            assert (x - bias).max().item() > 0.99 * half
            assert (x - bias).min().item() < -0.99 * half


def test_sensor_noise_per_channel_values():
    stds = [0.5, 0.0, 2.0]
    t = SensorNoise(("Fx", "Fy", "Fz"), gaussian_std=stds, seed=2)
    noise = _noise_samples(t)
    for c, s in zip(range(3, 6), stds, strict=True):
        assert abs(noise[:, c].std().item() - s) < 3 * s / math.sqrt(2 * N) + 1e-12
    assert noise[:, 4].abs().max().item() == 0.0


def test_sensor_bias_is_exact():
    t = SensorNoise(("px", "Fz"), bias=[0.25, -1.5])
    out = t._call(_obs_td([[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]]))["observation"]
    assert out.tolist() == [[1.25, 2.0, 3.0, 4.0, 5.0, 4.5]]


def test_sensor_noise_is_seeded():
    a = SensorNoise(("Fx",), gaussian_std=1.0, seed=7)
    b = SensorNoise(("Fx",), gaussian_std=1.0, seed=7)
    c = SensorNoise(("Fx",), gaussian_std=1.0, seed=8)
    na, nb, nc = (_noise_samples(t)[:100, 3] for t in (a, b, c))
    assert torch.equal(na, nb)
    assert not torch.equal(na, nc)
    a.seed(7)
    assert torch.equal(_noise_samples(a)[:100, 3], na)


def test_sensor_noise_spec_widens_bounds_and_gaussian_unbounds():
    spec = Composite(observation=Bounded(low=-1.0, high=1.0, shape=(6,), dtype=torch.float32))
    uni = SensorNoise(("Fx",), uniform_half_width=0.5, bias=0.25)
    out = uni.transform_observation_spec(spec.clone())["observation"]
    assert out.space.low.tolist() == [-1, -1, -1, -1.25, -1, -1]
    assert out.space.high.tolist() == [1, 1, 1, 1.75, 1, 1]
    gauss = SensorNoise(("Fx",), gaussian_std=0.5)
    assert isinstance(gauss.transform_observation_spec(spec.clone())["observation"], Unbounded)


# ------------------------------------------------------------------ action noise


def test_action_noise_statistics_and_original_action_kept():
    t = ActionNoise(
        gaussian_std=[0.1, 0.0, 0.0],
        uniform_half_width=[0.0, 0.3, 0.0],
        bias=[0.0, 0.0, 0.125],
        action_dim=3,
        low=-5.0,
        high=5.0,
        seed=3,
    )
    td = TensorDict(action=torch.zeros(N, 3), batch_size=[N])
    out = t.inv(td)
    assert td["action"].abs().max().item() == 0.0  # the policy's action is not touched
    noise = out["action"].double()
    assert abs(noise[:, 0].mean().item()) < 3 * 0.1 / math.sqrt(N)
    assert abs(noise[:, 0].std().item() - 0.1) < 3 * 0.1 / math.sqrt(2 * N)
    sd_u = 0.3 / math.sqrt(3)
    assert abs(noise[:, 1].mean().item()) < 3 * sd_u / math.sqrt(N)
    se_std_u = math.sqrt((0.3**4 / 5 - sd_u**4) / N) / (2 * sd_u)
    assert abs(noise[:, 1].std().item() - sd_u) < 3 * se_std_u
    assert noise[:, 1].abs().max().item() <= 0.3 + 1e-6
    assert noise[:, 2].unique().tolist() == [0.125]  # bias exact


def test_action_noise_is_kept_inside_the_bounds():
    t = ActionNoise(bias=0.5, gaussian_std=0.0, action_dim=5, low=-1.0, high=1.0)
    td = TensorDict(action=torch.tensor([0.75, -0.875, 0.25, -1.0, 1.0]), batch_size=[])
    assert t.inv(td)["action"].tolist() == [1.0, -0.375, 0.75, -0.5, 1.0]
    big = ActionNoise(gaussian_std=10.0, action_dim=3, low=-1.0, high=1.0)
    out = big.inv(TensorDict(action=torch.zeros(1000, 3), batch_size=[1000]))["action"]
    assert out.min().item() == -1.0 and out.max().item() == 1.0


# ------------------------------------------------------------------ scale


def test_observation_scale_is_fixed_per_channel():
    t = ObservationScale([100.0, 100.0, 100.0, 0.02, 0.02, 0.02])
    rows = [[0.001, -0.002, 0.03, 50.0, -25.0, 10.0]]
    out = t._call(_obs_td(rows))["observation"][0]
    assert out.tolist() == pytest.approx([0.1, -0.2, 3.0, 1.0, -0.5, 0.2], rel=1e-6)
    again = t._call(_obs_td(rows))["observation"][0]  # no running statistics
    assert torch.equal(out, again)
    assert t.unscale(out).tolist() == pytest.approx(rows[0], rel=1e-6)
    spec = Composite(observation=Bounded(low=-1.0, high=1.0, shape=(6,), dtype=torch.float32))
    s = t.transform_observation_spec(spec.clone())["observation"]
    assert s.space.high.tolist() == pytest.approx([100, 100, 100, 0.02, 0.02, 0.02])


# ------------------------------------------------------------------ recipe chain, bad input


def test_default_chain_per_phase():
    cfg = RecipeConfig()  # no noise: the noise transforms are identities and left out
    search = build_transforms(cfg, "search")
    insert = build_transforms(cfg, "insert")
    assert [type(t).__name__ for t in search] == ["Deadband", "ObservationScale"]
    assert [type(t).__name__ for t in insert] == ["ObservationScale"]  # no px, py in insert
    assert search[0].a == 0.0005 and search[0].channels == ("px", "py")
    assert insert[-1].scales.tolist() == pytest.approx(cfg.insert.observation_scale)
    cfg.env.action_noise.gaussian_std = 0.1
    cfg.env.force_noise.uniform_half_width = 0.5
    names = [type(t).__name__ for t in build_transforms(cfg, "search")]
    assert names == ["ActionNoise", "SensorNoise", "Deadband", "ObservationScale"]
    cfg.env.transforms = ["scale", "deadband"]  # the recipe sets the order
    names = [type(t).__name__ for t in build_transforms(cfg, "search")]
    assert names == ["ObservationScale", "Deadband"]


def test_recipe_noise_groups_reach_the_right_channels():
    cfg = RecipeConfig()
    cfg.env.position_noise.gaussian_std = 0.001
    cfg.env.force_noise.bias = 2.0  # N on Fx, Fy, Fz only
    cfg.env.torque_noise.bias = 0.05  # N m on Tx, Ty only
    cfg.env.torque_noise.uniform_half_width = 0.25
    (noise,) = [t for t in build_transforms(cfg, "insert") if isinstance(t, SensorNoise)]
    assert noise.channels == ("pz", "Fx", "Fy", "Fz", "Tx", "Ty")
    assert noise.gaussian_std.tolist() == pytest.approx([0.001, 0, 0, 0, 0, 0])
    assert noise.bias.tolist() == pytest.approx([0.0, 2.0, 2.0, 2.0, 0.05, 0.05])
    assert noise.uniform_half_width.tolist() == [0.0, 0.0, 0.0, 0.0, 0.25, 0.25]
    (search,) = [t for t in build_transforms(cfg, "search") if isinstance(t, SensorNoise)]
    assert search.bias.tolist() == [0.0, 0.0, 0.0, 2.0, 2.0, 2.0]  # search sees no torque


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (lambda: Deadband(-0.001), "-0.001"),
        (lambda: SensorNoise(("Fx",), gaussian_std=-0.5), "-0.5"),
        (lambda: SensorNoise(("Fx",), uniform_half_width=-2.0), "-2.0"),
        (lambda: ActionNoise(gaussian_std=-0.25), "-0.25"),
        (lambda: SensorNoise(("Qx",)), "Qx"),
        (lambda: ObservationScale([1.0, 0.0, 1, 1, 1, 1]), "0.0"),
    ],
)
def test_bad_values_raise_pegrl_error_naming_the_value(make, needle):
    with pytest.raises(PegrlError, match=needle.replace(".", r"\.")) as info:
        make()
    assert "\n" not in str(info.value)


def test_unknown_transform_name_raises():
    cfg = RecipeConfig()
    cfg.env.transforms = ["deadband", "blur"]
    with pytest.raises(PegrlError, match="'blur'"):
        build_transforms(cfg, "search")
