"""`pegrl export --format onnx|torchscript`: the exported actor takes raw SI observations
and gives the same actions as pegrl's own chain + actor; export never overwrites without
--force (the shipped models/<phase> folders included)."""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import numpy as np
import onnxruntime as ort
import pytest
import torch
import yaml
from tensordict import TensorDict
from test_memory import GRU, TRAINED_GRU  # the memory tests' small GRU and trained policy
from torchrl.envs.transforms import Compose

from pegrl.cli import main
from pegrl.config import save_recipe
from pegrl.envs.transforms import SensorTare
from pegrl.policies.formats import (
    CONTROLLER_FILE,
    ONNX_FILE,
    TORCHSCRIPT_FILE,
    describe_controller,
    export_policy,
    load_torchscript,
    raw_observations,
)
from pegrl.policies.sources import load_policy, models_dir
from pegrl.runs.folder import save_checkpoint
from pegrl.sim.phases import get_phase

N_OBS = 1000
REPO = Path(__file__).resolve().parents[1]
MEMORYLESS = {
    "search": str(REPO / "models" / "search"),
    "insert": str(REPO / "results" / "robust" / "slowtop-bc02-s1" / "policy"),
}
"""A memoryless trained actor per phase: the shipped search policy and the previous
shipped insert policy (models/insert is recurrent: its export is tested further down)."""


def _reference_actions(phase: str, obs: np.ndarray) -> np.ndarray:
    """pegrl's own path: the policy's TorchRL transform chain, then its actor module. The
    exported controller takes the F/T reading as the cell delivers it, tared (a tare is a
    reset-time step of the cell, not of the controller), so `obs` stands for tared readings
    and the chain's SensorTare (a policy trained with env.tare) is left out here too."""
    policy = load_policy(MEMORYLESS[phase], phase)
    td = TensorDict({"observation": torch.from_numpy(obs)}, batch_size=[len(obs)])
    chain = [t for t in policy.transforms() if not isinstance(t, SensorTare)]
    with torch.no_grad():
        td = Compose(*chain)(td)
        return policy.module(td)["action"].numpy()


@pytest.fixture(scope="module", params=["search", "insert"])
def exported(request, tmp_path_factory):
    phase = request.param
    out = tmp_path_factory.mktemp(f"export-{phase}")
    onnx_path = export_policy(MEMORYLESS[phase], out, "onnx", phase=phase)
    ts_path = export_policy(MEMORYLESS[phase], out, "torchscript", phase=phase, force=True)
    obs = raw_observations(phase, N_OBS, seed=1)
    return phase, out, onnx_path, ts_path, obs, _reference_actions(phase, obs)


def test_onnx_runtime_matches_torch(exported) -> None:
    phase, _, onnx_path, _, obs, expected = exported
    assert onnx_path.name == ONNX_FILE
    session = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    (inp,) = session.get_inputs()
    assert inp.name == "observation" and inp.shape[1] == get_phase(phase).obs_dim
    got = session.run(["action"], {"observation": obs})[0]
    assert got.shape == (N_OBS, get_phase(phase).action_dim)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-5)
    assert np.abs(got).max() <= 1.0 + 1e-6  # tanh in float32
    single = session.run(["action"], {"observation": obs[:1]})[0]  # dynamic batch axis
    np.testing.assert_allclose(single, expected[:1], rtol=0, atol=1e-5)


def test_torchscript_matches_torch(exported) -> None:
    _, _, _, ts_path, obs, expected = exported
    assert ts_path.name == TORCHSCRIPT_FILE
    module = load_torchscript(ts_path)
    with torch.no_grad():
        got = module(torch.from_numpy(obs)).numpy()
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-5)


def test_the_observation_scale_is_inside_the_graph(exported) -> None:
    """The bare network on raw SI values acts differently: the export did not skip the
    scale, and controller.yaml says the input is raw."""
    phase, out, _, _, obs, expected = exported
    net = load_policy(MEMORYLESS[phase], phase).module.module
    with torch.no_grad():
        bare = net(torch.from_numpy(obs)).numpy()
    assert np.abs(bare - expected).max() > 0.05
    meta = yaml.safe_load((out / CONTROLLER_FILE).read_text())
    spec = get_phase(phase)
    assert meta["input"]["raw_si"] is True and meta["input"]["channels"] == list(
        spec.observation_names
    )
    assert "observation_scale" in meta["input"]["inside_the_graph"]
    assert meta["output"]["axes"] == list(spec.action_names)
    assert meta["output"]["range"] == [-1.0, 1.0] and meta["phase"] == phase


def test_controller_yaml_gives_the_phase_s_own_tool_speed() -> None:
    """The action scale a cell needs is the phase's: `insert.max_linear_speed` where set
    (a policy of a 75 mm/s tool), else `sim.control.max_linear_speed`; the search phase
    of the same recipe keeps the latter."""
    insert = load_policy(MEMORYLESS["insert"], "insert")
    assert describe_controller(insert, "onnx", "x")["output"]["max_linear_speed_m_s"] == 0.05
    fast = insert.with_overrides(["insert.max_linear_speed=0.075"])
    assert describe_controller(fast, "onnx", "x")["output"]["max_linear_speed_m_s"] == 0.075
    search = load_policy(MEMORYLESS["search"], "search").with_overrides(
        ["insert.max_linear_speed=0.075"]
    )
    assert describe_controller(search, "onnx", "x")["output"]["max_linear_speed_m_s"] == 0.05


def test_controller_yaml_names_the_inner_loops_the_policy_was_trained_with() -> None:
    """A deployment must add what the arm added in training: the yaw hold always, the
    search phase's eq. 5 loop, and the insert tilt hold only where the recipe has it."""
    insert = load_policy(MEMORYLESS["insert"], "insert")
    assert len(describe_controller(insert, "onnx", "x")["inner_loops"]) == 1  # the yaw hold
    held = describe_controller(insert.with_overrides(["insert.tilt_hold_gain=-10"]), "onnx", "x")
    assert held["inner_loops"][1].startswith("[wx, wy] += -10 x [roll, pitch] of the tool")
    search = describe_controller(load_policy(MEMORYLESS["search"], "search"), "onnx", "x")
    assert search["inner_loops"][1].startswith("[wx, wy] = [-5 roll + ")


def test_export_refuses_to_overwrite_without_force(tmp_path: Path, capsys) -> None:
    out = tmp_path / "ctrl"
    args = ["export", "pretrained", "--phase", "insert", "--format", "onnx", "--out", str(out)]
    assert main(args) == 0
    first = (out / ONNX_FILE).stat().st_mtime_ns
    capsys.readouterr()
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        f"pegrl: error: {out} already holds {ONNX_FILE}, {CONTROLLER_FILE}: "
        "pass --force to replace them"
    )
    assert (out / ONNX_FILE).stat().st_mtime_ns == first
    assert main([*args, "--force"]) == 0
    assert "exported pretrained as onnx to" in capsys.readouterr().out


def _sha(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _run_folder(run: Path, recipe, actor: torch.nn.Module) -> Path:
    """A run folder as `pegrl train` leaves one, as far as export reads it: the recipe
    and a checkpoint holding the actor's weights."""
    run.mkdir(parents=True)
    save_recipe(recipe, run / "config.yaml")
    save_checkpoint(run / "checkpoint.pt", {"actor": actor.state_dict(), "counters": {}})
    return run


def test_shipped_policy_folder_is_not_replaced_without_force(tmp_path: Path, capsys) -> None:
    """`pegrl export RUN --out models/insert` (a copy of it here) is refused, unchanged."""
    shipped = tmp_path / "models" / "insert"
    shutil.copytree(models_dir() / "insert", shipped)
    before = _sha(shipped)
    policy = load_policy("pretrained", "insert")
    run = _run_folder(tmp_path / "runs" / "r", policy.recipe, policy.module)
    assert main(["export", str(run), "--out", str(shipped)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        f"pegrl: error: {shipped} already holds actor.pt, policy.yaml: pass --force to replace them"
    )
    assert _sha(shipped) == before
    assert main(["export", str(run), "--out", str(shipped), "--force"]) == 0
    assert _sha(shipped)["actor.pt"] == before["actor.pt"]  # the same weights, rewritten
    assert _sha(shipped)["policy.yaml"] != before["policy.yaml"]


def test_the_guide_is_not_exportable(tmp_path: Path, capsys) -> None:
    args = ["export", "guide", "--phase", "insert", "--format", "onnx", "--out", str(tmp_path)]
    assert main(args) == 2
    assert "the guide is a control law, not a network" in capsys.readouterr().err


STEPS, BATCH = 30, 3


def _recurrent_run(tmp_path: Path, window: int = 0, equivariant: bool = False) -> Path:
    """A run folder holding a freshly initialised recurrent insert actor (seeded), acting
    on a `window` of observations (0: the carried state), averaged over the half turn
    about the hole's axis where `equivariant`."""
    from pegrl.config import load_recipe, with_overrides
    from pegrl.policies.sources import build_actor

    cfg = with_overrides(
        load_recipe("recipes/smoke.yaml"),
        {
            **GRU,
            "phase": "insert",
            "train.network.memory_window": window,
            "train.network.equivariant": equivariant,
        },
    )
    torch.manual_seed(0)
    return _run_folder(tmp_path / "runs" / "gru", cfg, build_actor(cfg, "insert"))


def _recurrent_reference(src: str, raw: np.ndarray) -> np.ndarray:
    """pegrl's acting path over `raw` [T, B, obs]: the policy's observation transforms
    (TorchRL modules, tare left out as above), then its RecurrentActor one step at a time
    with its state (the hidden state or the observation window) carried in the
    TensorDict, is_init on the first step."""
    from pegrl.envs.chain import MEMORY_STATE_KEY, MEMORY_WINDOW_KEY
    from pegrl.envs.transforms import Deadband, ObservationScale

    policy = load_policy(src, "insert")
    chain = Compose(*[t for t in policy.transforms() if isinstance(t, Deadband | ObservationScale)])
    net = policy.cfg.train.network
    key = MEMORY_WINDOW_KEY if net.memory_window else MEMORY_STATE_KEY
    shape = (net.memory_window, raw.shape[2] + 1) if net.memory_window else (1, net.memory_hidden)
    state = torch.zeros(raw.shape[1], *shape)
    actions = []
    with torch.no_grad():
        for t, obs in enumerate(raw):
            td = TensorDict({"observation": torch.from_numpy(obs)}, batch_size=[len(obs)])
            td = chain(td)
            td["is_init"] = torch.full((len(obs), 1), t == 0)
            td[key] = state
            td = policy.module(td)
            actions.append(td["action"].numpy())
            state = td["next", key]
    return np.stack(actions)


@pytest.mark.parametrize(
    ("trained", "window", "equivariant"),
    [(False, 0, False), (True, 0, False), (False, 4, False), (False, 4, True)],
    ids=["fresh-gru8", "trained-gru32", "fresh-gru8-window4", "fresh-gru8-window4-equivariant"],
)
def test_a_recurrent_policy_exports_with_its_hidden_state_in_and_out(
    tmp_path: Path, trained: bool, window: int, equivariant: bool
) -> None:
    """ONNX and TorchScript of a GRU actor (a freshly initialised one, a trained policy
    folder of recipes/insert-memory.yaml, and a fresh one acting on a window of 4
    observations, and that one averaged over the half turn about the hole's axis), called
    once per step with the previous call's state (zeros first),
    give the acting RecurrentActor's actions over a sequence (longer than the window); the
    state is a real input (a zero state at every step acts otherwise) and controller.yaml
    names it."""
    src = str(TRAINED_GRU) if trained else str(_recurrent_run(tmp_path, window, equivariant))
    hidden = load_policy(src, "insert").cfg.train.network.memory_hidden
    state_shape = (window, 7) if window else (1, hidden)  # window: 6 insert inputs + a flag
    onnx_path = export_policy(src, tmp_path / "ctrl", "onnx")
    ts_path = export_policy(src, tmp_path / "ctrl", "torchscript", force=True)
    raw = raw_observations("insert", STEPS * BATCH, seed=2).reshape(STEPS, BATCH, -1)
    expected = _recurrent_reference(src, raw)

    session = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    assert [i.name for i in session.get_inputs()] == ["observation", "memory_state"]
    assert [o.name for o in session.get_outputs()] == ["action", "next_memory_state"]
    scripted = load_torchscript(ts_path)
    zero = np.zeros((BATCH, *state_shape), np.float32)
    state_onnx, state_ts = zero, torch.from_numpy(zero)
    got_onnx, got_ts, stateless = [], [], []
    for obs in raw:
        action, state_onnx = session.run(None, {"observation": obs, "memory_state": state_onnx})
        got_onnx.append(action)
        with torch.no_grad():
            action_ts, state_ts = scripted(torch.from_numpy(obs), state_ts)
        got_ts.append(action_ts.numpy())
        stateless.append(session.run(["action"], {"observation": obs, "memory_state": zero})[0])
    np.testing.assert_allclose(np.stack(got_onnx), expected, rtol=0, atol=1e-5)
    np.testing.assert_allclose(np.stack(got_ts), expected, rtol=0, atol=1e-5)
    assert state_onnx.shape == (BATCH, *state_shape)
    # step 0 starts from zero either way; later steps depend on the carried state
    np.testing.assert_allclose(stateless[0], expected[0], rtol=0, atol=1e-5)
    assert np.abs(np.stack(stateless[5:]) - expected[5:]).max() > 1e-3

    meta = yaml.safe_load((tmp_path / "ctrl" / CONTROLLER_FILE).read_text())
    assert meta["memory"]["input"] == "memory_state"
    assert meta["memory"]["output"] == "next_memory_state"
    assert meta["memory"]["shape"] == ["batch", *state_shape]
    assert meta["memory"]["window"] == window


def test_export_with_a_memory_window_override_keeps_the_weights(tmp_path: Path, capsys) -> None:
    """`pegrl export RUN --out DIR train.network.memory_window=4`: a policy trained with the
    carried GRU state shipped to act on a 4-step window: the same weights, the window in
    the folder's recipe (so every later evaluation and export acts on it), the override
    listed; an override of the weights' shape or a window without a GRU is refused in one
    line, writing nothing."""
    run = _recurrent_run(tmp_path)
    out = tmp_path / "shipped"
    assert main(["export", str(run), "--out", str(out), "train.network.memory_window=4"]) == 0
    meta = yaml.safe_load((out / "policy.yaml").read_text())
    assert meta["export_overrides"] == ["train.network.memory_window=4"]
    assert meta["recipe"]["train"]["network"]["memory_window"] == 4
    shipped, trained = load_policy(str(out), "insert"), load_policy(str(run), "insert")
    assert shipped.module.window == 4 and trained.module.window == 0
    for key, value in trained.module.state_dict().items():
        assert torch.equal(shipped.module.state_dict()[key], value)
    capsys.readouterr()
    bad = tmp_path / "bad"
    assert main(["export", str(run), "--out", str(bad), "train.network.memory_hidden=4"]) == 2
    err = capsys.readouterr().err.strip()
    assert "train.network.* cannot be overridden" in err and "\n" not in err
    assert not bad.exists()
    assert main(["export", MEMORYLESS["insert"], "--format", "onnx", "--out", str(bad),
                 "train.network.memory_window=4"]) == 2  # fmt: skip
    assert "needs train.network.memory: gru" in capsys.readouterr().err
    assert not bad.exists()


def test_export_with_overrides_evaluates_what_it_writes(tmp_path: Path) -> None:
    """With overrides the run's final evaluation is not the written policy's: the export
    plays the final evaluation's episodes (count and seeds from final_eval.json) again with
    them, as `evaluation` (the same figures `evaluate_policy` gives the written folder),
    and keeps the run's under `run_evaluation`; without overrides `evaluation` is the run's."""
    import json

    from pegrl.evaluation.episodes import evaluate_policy
    from pegrl.policies.sources import EVAL_KEYS

    run = _recurrent_run(tmp_path)
    own = {"episodes": 2, "seed": 4242, "success_rate": 1.0, "mean_steps": 7.0, "commit": "abc"}
    (run / "final_eval.json").write_text(json.dumps(own))
    plain, windowed = tmp_path / "plain", tmp_path / "windowed"
    assert main(["export", str(run), "--out", str(plain)]) == 0
    meta = yaml.safe_load((plain / "policy.yaml").read_text())
    assert meta["evaluation"] == {k: v for k, v in own.items() if k != "commit"}
    assert "run_evaluation" not in meta and meta["commit"] == "abc"

    assert main(["export", str(run), "--out", str(windowed), "train.network.memory_window=4"]) == 0
    meta = yaml.safe_load((windowed / "policy.yaml").read_text())
    assert meta["run_evaluation"] == {k: v for k, v in own.items() if k != "commit"}
    shipped = load_policy(str(windowed), "insert")
    expected = evaluate_policy(shipped.recipe, shipped.module, 2, 4242, progress=False)
    assert meta["evaluation"] == {k: expected[k] for k in EVAL_KEYS if k in expected}
    assert meta["evaluation"]["episodes"] == 2 and meta["evaluation"]["seed"] == 4242
    assert meta["evaluation"]["mean_steps"] != 7.0  # not the run's figures copied
