"""A trained actor for a robot controller: ONNX or TorchScript, raw SI observations in.

`pegrl export SRC --out DIR --format onnx|torchscript` writes into DIR:

- `actor.onnx` (ONNX opset `ONNX_OPSET`, input `observation`, output `action`) or
  `actor.torchscript.pt` (`torch.jit.load`, `module(observation) -> action`);
- `controller.yaml`: what the file takes and gives (`describe_controller`), and where it
  came from.

**The observation goes in raw.** The exported module is `ControllerPolicy`: the
deterministic part of the policy's observation chain (the recipe's `deadband` on px, py
and the phase's `observation_scale`, in the recipe's order, exactly as
`pegrl.envs.transforms` applies them in training) followed by the actor network. A
controller feeds the phase's observation vector in SI units, task frame (search
`[px, py, pz, Fx, Fy, Fz]` in m and N; insert `[pz, Fx, Fy, Fz, Tx, Ty]` in m, N, N m),
float32, shape `(batch, 6)`. The simulator's noise models (`sensor_noise`,
`action_noise`) are not part of the policy and are left out. So is the sensor tare
(`env.tare`): a policy trained with it saw F/T readings zeroed at each episode start, and
on a robot that is the cell's job (zero the sensor in free space before each insertion, as
a UR's `zero_ftsensor()` does); controller.yaml says so under `input.tare`.

**The action comes out normalised**, float32 `(batch, action_dim)` in [-1, 1] along the
phase's action names; the commanded tool twist is the action times the phase's
`max_linear_speed` (m/s, vx vy vz; unset: `sim.control.max_linear_speed`) and
`sim.control.max_angular_speed` (rad/s, insert's wx wy), once per `control_period` (all
written into controller.yaml).

**A recurrent policy** (`train.network.memory: gru`) carries its GRU's hidden state
through the episode, so its controller has a second input and a second output:
`memory_state` float32 `(batch, 1, hidden)` in, `next_memory_state` of the same shape out
(TorchRL's `GRUModule` layout, one layer). Feed zeros on an episode's first step (what the
training env's primer and `is_init` do) and the previous call's `next_memory_state` on
every later one; `RecurrentControllerPolicy` computes exactly what the acting
`RecurrentActor` does one step at a time. With `train.network.memory_window: K` the state
is the window of the last K observations instead, `(batch, K, obs_dim + 1)`, fed the same
way (zeros first, then the previous output). controller.yaml describes the state under
`memory`.

`export_policy` never overwrites: a file it would write that already exists is a
`PegrlError` unless `force=True` (the tracked `models/<phase>` folders included).
"""

from __future__ import annotations

import io
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from torch import nn

from pegrl.agents.memory import RecurrentActor, turned_window_step, window_step
from pegrl.agents.symmetry import HalfTurn
from pegrl.config import RecipeConfig, RecipeLike, resolve_recipe
from pegrl.config.parts import PART_CHANNELS, part_channel_rows, part_of
from pegrl.core.extras import require
from pegrl.envs.transforms import Deadband, ObservationScale
from pegrl.errors import PegrlError
from pegrl.io import atomic_write_bytes, atomic_write_text
from pegrl.policies.export import export_run
from pegrl.policies.sources import META_FILE, MODEL_FILE, LoadedPolicy, Reevaluate, load_policy
from pegrl.runs.folder import git_commit
from pegrl.sim.phases import get_phase

FORMATS = ("policy", "onnx", "torchscript")
"""`pegrl export --format`: a pegrl policy folder (the default), ONNX, TorchScript."""
ONNX_FILE = "actor.onnx"
TORCHSCRIPT_FILE = "actor.torchscript.pt"
CONTROLLER_FILE = "controller.yaml"
ONNX_OPSET = 17
INPUT_NAME, OUTPUT_NAME = "observation", "action"
STATE_INPUT_NAME, STATE_OUTPUT_NAME = "memory_state", "next_memory_state"
"""The hidden state's names in a recurrent controller (`RecurrentControllerPolicy`)."""
OUTPUT_FILES: dict[str, tuple[str, ...]] = {
    "policy": (MODEL_FILE, META_FILE),
    "onnx": (ONNX_FILE, CONTROLLER_FILE),
    "torchscript": (TORCHSCRIPT_FILE, CONTROLLER_FILE),
}
"""The files each format writes into the output folder."""


class _Deadband(nn.Module):
    """`x - clamp(x, -w, w)` per channel (`Deadband`'s rule; w = 0 leaves a channel as is)."""

    def __init__(self, width: torch.Tensor) -> None:
        super().__init__()
        self.register_buffer("width", width.to(torch.float32))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x - torch.clamp(x, -self.width, self.width)


class _Scale(nn.Module):
    """`x * s` per channel (`ObservationScale`'s rule)."""

    def __init__(self, scale: torch.Tensor) -> None:
        super().__init__()
        self.register_buffer("scale", scale.to(torch.float32))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x * self.scale


class ControllerPolicy(nn.Module):
    """Raw SI observation (batch, obs_dim) -> normalised action (batch, action_dim) in
    [-1, 1]: the policy's deterministic observation transforms, then its actor network."""

    def __init__(self, observation_steps: list[nn.Module], network: nn.Module) -> None:
        super().__init__()
        self.observation_steps = nn.Sequential(*observation_steps)
        self.network = network

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return self.network(self.observation_steps(observation))


class RecurrentControllerPolicy(nn.Module):
    """One control step of a recurrent policy: (raw SI observation (batch, obs_dim), state
    (batch, *state_shape)) -> (normalised action (batch, action_dim), next state).

    The observation transforms, then `RecurrentActor`'s acting step (pegrl.agents.memory)
    with the state passed in and out instead of carried in the env's TensorDict: with
    `window` 0 the state is the GRU's hidden state (1, hidden), one GRU step from it; with
    a window of K steps it is the last K transformed observations with their observed flag
    (K, obs_dim + 1), the new observation pushed in and the GRU re-run over them from zero
    (`window_step`, its masked loop: the traced graph does not branch on the data). A
    zero state is the state at an episode's start."""

    def __init__(
        self,
        observation_steps: list[nn.Module],
        gru: nn.GRU,
        head: nn.Module,
        window: int = 0,
        turn: HalfTurn | None = None,
    ) -> None:
        super().__init__()
        self.observation_steps = nn.Sequential(*observation_steps)
        self.gru = gru
        self.head = head
        self.window = int(window)
        self.turn = turn
        """An equivariant actor's half-turn average (`turned_window_step`); None: plain."""

    @property
    def state_shape(self) -> tuple[int, int]:
        """The state's shape per batch row (`recurrent_state_shape`)."""
        return recurrent_state_shape(self.gru, self.window)

    def forward(
        self, observation: torch.Tensor, memory_state: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        x = self.observation_steps(observation)
        if self.turn is not None:
            return turned_window_step(self.gru, self.head, self.turn, memory_state, x, True)
        if self.window:
            memory, state = window_step(self.gru, memory_state, x, traceable=True)
            return self.head(torch.cat([x, memory], -1)), state
        # nn.GRU (batch_first) wants the state as (layers, batch, hidden)
        out, state = self.gru(x.unsqueeze(1), memory_state.transpose(0, 1).contiguous())
        action = self.head(torch.cat([x, out[:, 0]], -1))
        return action, state.transpose(0, 1)


def observation_steps(policy: LoadedPolicy) -> tuple[list[nn.Module], list[str]]:
    """The policy's deterministic observation transforms as plain modules, in chain order,
    and their names (for controller.yaml)."""
    dim = get_phase(policy.phase, policy.cfg).obs_dim
    steps: list[nn.Module] = []
    names: list[str] = []
    for t in policy.transforms():
        if isinstance(t, Deadband):
            width = torch.zeros(dim)
            width[list(t.indices)] = t.a
            steps.append(_Deadband(width))
            names.append(f"deadband(a={t.a:g} on {', '.join(t.channels)})")
        elif isinstance(t, ObservationScale):
            steps.append(_Scale(t.scales.detach().clone().float()))
            names.append("observation_scale")
    return steps, names


def controller_policy(policy: LoadedPolicy) -> ControllerPolicy | RecurrentControllerPolicy:
    """The exportable module of a trained policy (a run, a policy folder, `pretrained`):
    `RecurrentControllerPolicy` for a recurrent one, `ControllerPolicy` otherwise."""
    if policy.kind == "guide":
        raise PegrlError("the guide is a control law, not a network: export a trained policy")
    if policy.cfg.env.history > 1:
        # the controller maps one raw observation to an action; a stack needs state
        raise PegrlError(
            f"{policy.source}: a policy with env.history={policy.cfg.env.history} cannot be "
            "exported (the exported controller takes one observation, not a history)"
        )
    steps, _ = observation_steps(policy)
    module: nn.Module
    if is_recurrent(policy):
        sequence = policy.module.sequence  # RecurrentActor's learner view: its GRU and head
        module = RecurrentControllerPolicy(
            steps, sequence.gru, sequence.head, policy.module.window, sequence.turn
        )
    else:
        network = policy.module.module  # the TensorDictModule's nn.Module (MLP + bounded tanh)
        module = ControllerPolicy(steps, network)
    module.eval()
    for p in module.parameters():
        p.requires_grad_(False)
    return module


def is_recurrent(policy: LoadedPolicy) -> bool:
    """Whether the policy keeps a hidden state: its actor is a `RecurrentActor`
    (`train.network.memory: gru`)."""
    return isinstance(policy.module, RecurrentActor)


def recurrent_state_shape(gru: nn.GRU, window: int) -> tuple[int, int]:
    """A recurrent controller's state, per batch row: (layers, hidden) of its GRU, or with
    a window of K steps (K, obs_dim + 1), the observations and their observed flag."""
    if window:
        return window, gru.input_size + 1
    return gru.num_layers, gru.hidden_size


def state_shape(policy: LoadedPolicy) -> tuple[int, int]:
    """A recurrent policy's exported state, per batch row (`recurrent_state_shape` of its
    actor's GRU and `memory_window`)."""
    return recurrent_state_shape(policy.module.sequence.gru, policy.module.window)


def describe_controller(policy: LoadedPolicy, fmt: str, file: str) -> dict[str, Any]:
    """controller.yaml: the exported file's inputs, outputs and origin."""
    spec = get_phase(policy.phase, policy.cfg)
    cfg = policy.cfg
    _, names = observation_steps(policy)
    units = {"px": "m", "py": "m", "pz": "m", "Fx": "N", "Fy": "N", "Fz": "N"}
    units |= {"Tx": "N m", "Ty": "N m", "Tz": "N m"} | dict.fromkeys(PART_CHANNELS, "1")
    control = cfg.control(policy.phase)
    meta: dict[str, Any] = {
        "format": fmt,
        "file": file,
        "phase": policy.phase,
        "input": {
            "name": INPUT_NAME,
            "shape": ["batch", spec.obs_dim],
            "dtype": "float32",
            "channels": list(spec.observation_names),
            "units": [units[c] for c in spec.observation_names],
            "frame": "task frame: z up along the hole axis, origin on the axis at the goal depth",
            "raw_si": True,
            "inside_the_graph": names,
            "note": "feed raw SI values: the deadband and observation scale are applied "
            "inside the exported module; sensor/action noise models are not",
            "tare": (
                "trained on tared F/T: zero the sensor in free space before each episode "
                "(not done inside the exported module)"
                if cfg.env.tare
                else "not trained with a tare"
            ),
        },
        "output": {
            "name": OUTPUT_NAME,
            "shape": ["batch", spec.action_dim],
            "dtype": "float32",
            "axes": list(spec.action_names),
            "range": [-1.0, 1.0],
            "max_linear_speed_m_s": float(control.max_linear_speed),
            "max_angular_speed_rad_s": float(control.max_angular_speed),
            "control_period_s": float(cfg.phase_config(policy.phase).control_period),
        },
        "inner_loops": spec.inner_loops(cfg),
        "source": policy.describe(),
        "commit": policy.meta.get("commit") or git_commit(),
    }
    if spec.part_rows(cfg) is not None:
        meta["input"]["part"] = told_part(cfg)
    if is_recurrent(policy):
        meta["memory"] = {
            "kind": str(cfg.train.network.memory),
            "input": STATE_INPUT_NAME,
            "output": STATE_OUTPUT_NAME,
            "shape": ["batch", *state_shape(policy)],
            "window": int(policy.module.window),
            "dtype": "float32",
            "note": f"zeros on an episode's first step; afterwards feed the previous call's "
            f"{STATE_OUTPUT_NAME} (a fresh zero state for every insertion)",
        }
    return meta


def told_part(cfg: RecipeConfig) -> dict[str, Any]:
    """controller.yaml's `input.part` for a policy told its part (`insert.observe_part`):
    what its last channels take, and their values for each part its recipe plays."""
    names = cfg.sim.parts or [part.name if (part := part_of(cfg)) else "sim.geometry"]
    rows = part_channel_rows(cfg)
    return {
        "channels": list(PART_CHANNELS),
        "note": "the part being inserted, constant over the insertion and fed as it is "
        "(already scaled): the shape's one-hot, the hole's size across its x flats and "
        "its short side / 0.04 m, the radial clearance / 5e-5 m "
        "(pegrl.config.parts.part_channel_values)",
        "values": {n: [round(v, 9) for v in r] for n, r in zip(names, rows, strict=True)},
    }


def _check_out(out: Path, fmt: str, force: bool) -> None:
    if out.exists() and not out.is_dir():
        raise PegrlError(f"{out}: exists and is not a folder")
    existing = [name for name in OUTPUT_FILES[fmt] if (out / name).exists()]
    if existing and not force:
        raise PegrlError(
            f"{out} already holds {', '.join(existing)}: pass --force to replace "
            f"{'it' if len(existing) == 1 else 'them'}"
        )


def controller_inputs(
    module: ControllerPolicy | RecurrentControllerPolicy, observation: torch.Tensor
) -> tuple[torch.Tensor, ...]:
    """The exported module's inputs for a batch of observations: the observation, and for
    a recurrent controller a zero hidden state (an episode's first step)."""
    if isinstance(module, RecurrentControllerPolicy):
        return observation, torch.zeros(len(observation), *module.state_shape)
    return (observation,)


def _sample_input(policy: LoadedPolicy) -> torch.Tensor:
    return torch.zeros(2, get_phase(policy.phase, policy.cfg).obs_dim)


def _ignore_gru_trace_warnings() -> None:
    """nn.GRU's input-size checks warn under tracing (they are constants of the trace,
    true for every batch), and the ONNX exporter warns that a GRU traced at batch > 1
    needs its initial state as an input, which the recurrent controller has
    (tests/test_export_formats.py runs it at another batch size)."""
    warnings.simplefilter("ignore", torch.jit.TracerWarning)
    warnings.filterwarnings("ignore", message="Exporting a model to ONNX with a batch_size")


def write_onnx(
    module: ControllerPolicy | RecurrentControllerPolicy, example: torch.Tensor, path: Path
) -> None:
    """ONNX (opset `ONNX_OPSET`) with a dynamic batch axis; a recurrent controller has
    the hidden state as a second input and output (`STATE_INPUT_NAME`, `STATE_OUTPUT_NAME`).

    torch's TorchScript-based exporter (`dynamo=False`): these small networks need no graph
    capture, and it spares the `onnxscript` dependency of the torch.export-based one."""
    inputs = controller_inputs(module, example)
    names_in, names_out = [INPUT_NAME], [OUTPUT_NAME]
    if isinstance(module, RecurrentControllerPolicy):
        names_in, names_out = [INPUT_NAME, STATE_INPUT_NAME], [OUTPUT_NAME, STATE_OUTPUT_NAME]
    buf = io.BytesIO()
    with warnings.catch_warnings():
        # torch 2.14 marks the TorchScript-based exporter deprecated; it is what runs here
        warnings.simplefilter("ignore", DeprecationWarning)
        _ignore_gru_trace_warnings()
        torch.onnx.export(
            module,
            inputs,
            buf,
            dynamo=False,
            input_names=names_in,
            output_names=names_out,
            dynamic_axes={name: {0: "batch"} for name in names_in + names_out},
            opset_version=ONNX_OPSET,
        )
    atomic_write_bytes(path, buf.getvalue())


def write_torchscript(
    module: ControllerPolicy | RecurrentControllerPolicy, example: torch.Tensor, path: Path
) -> None:
    """TorchScript by tracing (the module has no data-dependent control flow); a recurrent
    controller is `module(observation, memory_state) -> (action, next_memory_state)`."""
    buf = io.BytesIO()
    with warnings.catch_warnings():
        # torch 2.14 marks TorchScript deprecated (for torch.export); it still runs, and it
        # is what a libtorch controller loads
        warnings.simplefilter("ignore", FutureWarning)
        _ignore_gru_trace_warnings()
        torch.jit.save(torch.jit.trace(module, controller_inputs(module, example)), buf)
    atomic_write_bytes(path, buf.getvalue())


def load_torchscript(path: str | Path) -> torch.jit.ScriptModule:
    """`torch.jit.load` of an exported file (torch 2.14's deprecation notice silenced, as
    in `write_torchscript`)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        return torch.jit.load(str(path))


def export_policy(
    src: str | Path,
    out: str | Path,
    fmt: str = "policy",
    *,
    phase: str | None = None,
    force: bool = False,
    overrides: Sequence[str] = (),
    reevaluate: Reevaluate | None = None,
) -> Path:
    """`pegrl export SRC --out DIR [--format F] [--force]`; returns the file it wrote
    (`policy`: the folder). `policy` takes a run folder; onnx and torchscript any trained
    policy source (a run folder, a policy folder, `pretrained` with `phase`). `overrides`:
    recipe overrides as any evaluation applies them (e.g. `train.network.memory_window=16`),
    kept in the written recipe; `reevaluate`: how a policy folder written with overrides
    gets its `evaluation` (`export_run`)."""
    if fmt not in FORMATS:
        raise PegrlError(f"unknown export format {fmt!r}: expected one of {', '.join(FORMATS)}")
    if fmt == "onnx":
        require("pegrl export --format onnx", "onnx")
    out = Path(out)
    _check_out(out, fmt, force)
    if fmt == "policy":
        return export_run(src, out, overrides, reevaluate)
    policy = load_policy(src, phase).with_overrides(list(overrides))
    module = controller_policy(policy)
    file = ONNX_FILE if fmt == "onnx" else TORCHSCRIPT_FILE
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PegrlError(f"cannot create {out}: {exc.strerror or exc}") from None
    writer = write_onnx if fmt == "onnx" else write_torchscript
    writer(module, _sample_input(policy), out / file)
    meta = describe_controller(policy, fmt, file)
    atomic_write_text(out / CONTROLLER_FILE, yaml.safe_dump(meta, sort_keys=False))
    return out / file


def raw_observations(phase: str, n: int, seed: int = 0, cfg: RecipeLike = None) -> np.ndarray:
    """`n` raw observations drawn uniformly over the phase's pretraining ranges (SI), for
    equality tests and the latency benchmark."""
    recipe = resolve_recipe(cfg)
    low, high = get_phase(phase, recipe).state_ranges(recipe)
    rng = np.random.default_rng(seed)
    return rng.uniform(low, high, size=(n, len(low))).astype(np.float32)
