"""Policy sources: a run folder, a shipped policy folder (`models/<phase>/`) or the guide.

One function, `load_policy(src, phase)`, the one way pegrl loads a trained actor, turns any
of them into a `LoadedPolicy`: the recipe the policy was trained with, the actor (a TorchRL
`TensorDictModule`, `observation -> action`) or the guide (`GuidePolicy`), and `make_env` /
`transforms` that build the same observation transform chain (method §3) the policy saw in
training. `SRC` may be:

- a run folder `runs/<name>/` (its `config.yaml` and the actor of its `checkpoint.pt`);
- a shipped policy folder, written by `pegrl export RUN --out models/<phase>`;
- a shipped policy name: `pretrained` resolves to `models/<phase>/` (the repository's
  `models/` folder, or `$PEGRL_MODELS_DIR`);
- `guide`: the method §5 guide controller (recipe: the one given, else the defaults).

A shipped policy folder holds only two small files:

- `actor.pt`: the actor's `state_dict` (tensors only, loaded with `weights_only=True`);
- `policy.yaml`: `format`, `phase`, `seed`, `commit` (of the code that finished the
  training run, from its final_eval.json; else of the code at export), `run`
  (the source run's name), `frames`/`updates` (training progress), `evaluation` (the run's
  final evaluation figures, if any), `actor_sha256` (of `actor.pt`) and `recipe` (the
  resolved recipe, so that the network and the transform chain are rebuilt exactly).

A missing or damaged file is a one-line `PegrlError`.
"""

from __future__ import annotations

import hashlib
import io
import json
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from torchrl.data import Bounded

from pegrl.agents.memory import RecurrentActor
from pegrl.agents.networks import make_actor
from pegrl.config import (
    RecipeConfig,
    check_phase,
    for_phase,
    load_recipe,
    override_keys,
    recipe_from_dict,
    resolve_recipe,
    with_overrides,
)
from pegrl.core.resources import locate
from pegrl.core.resources import models_dir as shipped_models_dir
from pegrl.envs.chain import build_transforms, network_scale, stacked_dim
from pegrl.envs.factory import PegrlEnv, make_env
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.errors import PegrlError, PegrlWarning
from pegrl.io import portable_path
from pegrl.runs.folder import (
    CHECKPOINT_FILE,
    CONFIG_FILE,
    FINAL_EVAL_FILE,
    load_checkpoint,
    require_run_dir,
)
from pegrl.sim.phases import get_phase

MODEL_FILE = "actor.pt"

META_FILE = "policy.yaml"

MODEL_FORMAT = 1

SHIPPED_NAMES = ("pretrained",)
"""Names that resolve to `models/<phase>/`."""

GUIDE = "guide"

EVAL_KEYS = (
    "episodes",
    "seed",
    "success_rate",
    "wilson_low",
    "mean_steps",
    "p95_steps",
    "peak_force_n",
    "mean_abs_force_n",
    "mean_reward_per_step",
)
"""The evaluation figures copied from a run's final_eval.json into policy.yaml."""


def models_dir() -> Path:
    """The shipped policies' folder: `$PEGRL_MODELS_DIR`, else `models/` of the source
    checkout or of the installed wheel (`pegrl.core.resources.models_dir`)."""
    return shipped_models_dir()


@dataclass
class LoadedPolicy:
    """A policy ready to act in one phase, with the recipe that defines its inputs."""

    phase: str
    cfg: RecipeConfig
    """The recipe the policy was trained with (guide: the recipe it was given)."""
    module: Any
    """`observation -> action` TensorDictModule (actor in eval mode, or GuidePolicy)."""
    kind: str
    """"run", "model" or "guide"."""
    source: str
    """What the user named (path or name)."""
    meta: dict[str, Any] = field(default_factory=dict)
    """policy.yaml contents (model), or the run's counters (run); empty for the guide."""

    @property
    def recipe(self) -> RecipeConfig:
        """The recipe with `phase` set to this policy's phase."""
        return for_phase(self.cfg, self.phase)

    def transforms(self) -> list[Any]:
        """The policy's observation/action transform chain (method §3), fresh modules."""
        return build_transforms(self.cfg, self.phase)

    def build_env(self, seed: int | None = None) -> PegrlEnv:
        """A TorchRL env of this phase with the policy's recipe and transform chain."""
        return make_env(self.phase, self.recipe, seed=seed)

    def describe(self) -> dict[str, Any]:
        """Where the policy came from (for JSON reports)."""
        out: dict[str, Any] = {
            "source": portable_path(self.source),
            "kind": self.kind,
            "phase": self.phase,
        }
        for key in ("run", "commit", "seed", "frames", "updates"):
            if key in self.meta:
                out[key] = self.meta[key]
        return out

    def with_overrides(self, overrides: Sequence[str] | Mapping[str, Any] | None) -> LoadedPolicy:
        """This policy under its own recipe with `overrides` applied
        (`pegrl.config.with_overrides`), the way every command applies `key=value`. A guide
        is rebuilt on the new recipe. A learned actor keeps what training fixed, its
        network, its observation history and its observation scaling (`network_scale`),
        while the scene (`sim.*`, the env noise, the start and abort rules) follows the
        overrides: an override of `train.network.*` (but `memory_window`, how a recurrent
        actor acts: the actor is rebuilt on the same weights), of `env.history`, of `phase`, or of
        the scaling itself (`<phase>.observation_scale`, a chain without `scale`) is a
        one-line `PegrlError`; a scale the recipe derives from the geometry (insert's pz
        scale, 1 / goal_depth) stays the trained one.
        Without overrides: itself."""
        if not overrides:
            return self
        cfg = with_overrides(self.cfg, overrides)
        if self.kind == "guide":
            return LoadedPolicy(self.phase, cfg, GuidePolicy(self.phase, cfg), "guide", self.source)
        cfg = self._keep_trained_inputs(cfg, overrides)
        module = self.module
        window = cfg.train.network.memory_window
        if isinstance(module, RecurrentActor) and window != module.window:
            # how far back the GRU reads when acting: the same weights, another acting step
            module = RecurrentActor(module.sequence, window).eval()
        return replace(self, cfg=cfg, module=module)

    def _keep_trained_inputs(
        self, cfg: RecipeConfig, overrides: Sequence[str] | Mapping[str, Any]
    ) -> RecipeConfig:
        """`cfg` (this learned policy's recipe with `overrides`) with the network and the
        observation scaling this policy was trained with, or a `PegrlError` naming the
        override that would change them."""
        why = "its weights were trained with"
        trained_net = self.cfg.train.network
        # memory_window is how the GRU acts, not what it learned
        if replace(cfg.train.network, memory_window=trained_net.memory_window) != trained_net:
            raise PegrlError(
                f"{self.source}: train.network.* cannot be overridden for a learned policy "
                "(its weights fix the network; train.network.memory_window may be)"
            )
        if cfg.env.history != self.cfg.env.history:
            raise PegrlError(
                f"{self.source}: env.history cannot be overridden for a learned policy (its "
                f"weights take {self.cfg.env.history} observation frame(s))"
            )
        width = get_phase(self.phase, self.cfg).obs_dim  # the search phase is never told
        told = cfg.insert.observe_part != self.cfg.insert.observe_part
        if told and get_phase(self.phase, cfg).obs_dim != width:
            raise PegrlError(
                f"{self.source}: insert.observe_part cannot be overridden for a learned policy "
                f"(its weights take {width} observation "
                "channels; a part override tells a told policy the part it plays)"
            )
        if cfg.phase != self.cfg.phase:
            raise PegrlError(
                f"{self.source}: phase cannot be overridden for a learned policy (it acts in "
                f"the {self.phase} phase: its input and output sizes are that phase's)"
            )
        trained = network_scale(self.cfg, self.phase)
        scale = network_scale(cfg, self.phase)
        if _same_scale(trained, scale):
            return cfg
        scale_keys = (f"{self.phase}.observation_scale", "env.transforms")
        named = [k for k in override_keys(overrides) if k.startswith(scale_keys)]
        if named or trained is None or scale is None:
            key = named[0] if named else "env.transforms"
            raise PegrlError(
                f"{self.source}: {key} cannot be overridden for a learned policy (it changes "
                f"the observation scaling {why}: {_scale_text(trained)})"
            )
        # a geometry override moved a derived scale: the scene moves, the inputs do not
        return with_overrides(cfg, {f"{self.phase}.observation_scale": trained.tolist()})


def _same_scale(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return bool(np.array_equal(a, b))


def _scale_text(scale: np.ndarray | None) -> str:
    return "none" if scale is None else "[" + ", ".join(f"{v:.6g}" for v in scale) + "]"


def build_actor(cfg: RecipeConfig, phase: str) -> Any:
    """A freshly initialised actor of `phase` shaped by `cfg` (pegrl.agents.networks.make_actor),
    without building an environment: the method §2 sizes (times `env.history` frames) and
    [-1, 1] action bounds."""
    dim = get_phase(phase, cfg).action_dim
    spec = Bounded(low=-torch.ones(dim), high=torch.ones(dim), shape=(dim,), dtype=torch.float32)
    return make_actor(cfg, stacked_dim(cfg, phase), spec)


def _actor_from_state(cfg: RecipeConfig, phase: str, state: Any, where: str) -> Any:
    actor = build_actor(cfg, phase)
    if not isinstance(state, dict):
        raise PegrlError(f"{where}: actor weights are not a state dict")
    try:
        actor.load_state_dict(state)
    except (RuntimeError, KeyError, TypeError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise PegrlError(
            f"{where}: actor weights do not match the recipe's network ({first})"
        ) from None
    actor.eval()
    return actor


def is_run_dir(path: Path) -> bool:
    """A training run folder (it holds the run's resolved recipe)."""
    return (path / CONFIG_FILE).is_file()


def is_model_dir(path: Path) -> bool:
    """A shipped policy folder (`pegrl export`)."""
    return (path / META_FILE).is_file() or (path / MODEL_FILE).is_file()


def _a(word: str) -> str:
    """`word` with its indefinite article: "an insert", "a search"."""
    return f"an {word}" if word[:1] in "aeiou" else f"a {word}"


def resolve_source(src: str | Path, phase: str | None = None) -> tuple[str, Path | None]:
    """("guide" | "model" | "run", folder) for a policy source `src` of `phase` (a shipped
    name and the guide need the phase; a folder says its own)."""
    text = str(src)
    if phase is not None:
        check_phase(phase)
    elif text == GUIDE or text in SHIPPED_NAMES:
        raise PegrlError(f"policy source {text!r} needs a phase")
    if text == GUIDE:
        return "guide", None
    if text in SHIPPED_NAMES:
        folder = models_dir() / phase
        if not folder.is_dir():
            raise PegrlError(
                f"no shipped {phase} policy: {folder} does not exist "
                f"(write one with `pegrl export RUN --out {folder}`)"
            )
        return "model", folder
    path = locate(text)  # models/insert: the packaged one outside a checkout
    if not path.is_dir():
        names = ", ".join((GUIDE, *SHIPPED_NAMES))
        raise PegrlError(f"policy source {text!r} is neither a folder nor one of: {names}")
    if is_run_dir(path):
        return "run", path
    if is_model_dir(path):
        return "model", path
    raise PegrlError(
        f"{path}: neither a run folder (config.yaml) nor a policy folder ({META_FILE})"
    )


def read_model_meta(folder: str | Path) -> dict[str, Any]:
    """policy.yaml of a shipped policy folder, checked for the keys the loader needs."""
    path = Path(folder) / META_FILE
    if not path.is_file():
        raise PegrlError(f"{path}: missing (not a pegrl policy folder)")
    try:
        meta = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise PegrlError(f"{path}: corrupt ({type(exc).__name__})") from None
    if not isinstance(meta, dict):
        raise PegrlError(f"{path}: corrupt (not a mapping)")
    if meta.get("format") != MODEL_FORMAT:
        raise PegrlError(f"{path}: unsupported policy format {meta.get('format')!r}")
    for key in ("phase", "recipe"):
        if key not in meta:
            raise PegrlError(f"{path}: corrupt (no {key!r})")
    return meta


def sha256_hex(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def load_model_dir(
    folder: str | Path, phase: str | None = None, source: str | None = None
) -> LoadedPolicy:
    """The actor of a shipped policy folder (`actor.pt` + `policy.yaml`), of `phase`
    (default: the folder's own)."""
    folder = Path(folder)
    meta = read_model_meta(folder)
    phase = meta["phase"] if phase is None else phase
    if meta["phase"] != phase:
        raise PegrlError(f"{folder}: {_a(meta['phase'])} policy, not {_a(phase)} policy")
    cfg = recipe_from_dict(meta["recipe"], str(folder / META_FILE))
    model = folder / MODEL_FILE
    if not model.is_file():
        raise PegrlError(f"{model}: missing model file")
    data = model.read_bytes()
    expected = meta.get("actor_sha256")
    if expected and sha256_hex(data) != expected:
        raise PegrlError(f"{model}: corrupt (checksum does not match {META_FILE})")
    try:
        state = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except Exception as exc:  # a truncated or foreign file
        raise PegrlError(f"{model}: corrupt model file ({type(exc).__name__})") from None
    actor = _actor_from_state(cfg, phase, state, str(model))
    return LoadedPolicy(phase, cfg, actor, "model", source or str(folder), meta)


def _finished(run_dir: Path, frames: Any) -> bool:
    """Whether a run's final evaluation (`final_eval.json`) is of its checkpoint's `frames`
    (one that records no frames counts); False: the run was interrupted, is still training,
    or was extended since."""
    try:
        final = json.loads((run_dir / FINAL_EVAL_FILE).read_text())
    except (OSError, ValueError):
        return False
    return not isinstance(final, dict) or final.get("frames", frames) == frames


def load_run_dir(
    run_dir: str | Path, phase: str | None = None, source: str | None = None
) -> LoadedPolicy:
    """The actor of a training run folder, of `phase` (default: the run's own): the best
    tested one when the run selects one (`train.selection`, pegrl.train.selection), else
    the latest; `meta["actor"]` says which."""
    path = require_run_dir(run_dir)
    cfg = load_recipe(path / CONFIG_FILE)
    phase = cfg.phase if phase is None else phase
    if cfg.phase != phase:
        raise PegrlError(f"{path}: {_a(cfg.phase)} run, not {_a(phase)} policy")
    state = load_checkpoint(path / CHECKPOINT_FILE)
    if "actor" not in state:
        raise PegrlError(f"{path / CHECKPOINT_FILE}: no actor in the checkpoint")
    selection = state.get("selection") or {}
    selected = selection.get("best_actor") is not None
    weights = selection["best_actor"] if selected else state["actor"]
    actor = _actor_from_state(cfg, phase, weights, str(path / CHECKPOINT_FILE))
    counters = state.get("counters") or {}
    meta = {
        "run": path.name,
        "seed": cfg.seed,
        "frames": counters.get("frames"),
        "updates": counters.get("updates"),
        "actor": f"best tested at {selection['best']['frames']} frames" if selected else "last",
        # a checkpoint without counters is not a trainer's: nothing to say of its frames
        "finished": "frames" not in counters or _finished(path, counters["frames"]),
    }
    if not meta["finished"]:
        warnings.warn(
            f"{path} is an unfinished run ({meta['frames']} of "
            f"{cfg.train.collector.total_frames} frames, no final evaluation at them): this is "
            "its last checkpoint's actor",
            PegrlWarning,
            stacklevel=2,
        )
    return LoadedPolicy(phase, cfg, actor, "run", source or str(path), meta)


def load_guide(phase: str, recipe: RecipeConfig | str | Path | None = None) -> LoadedPolicy:
    """The method §5 guide of `phase` under `recipe` (default: the built-in defaults)."""
    cfg = resolve_recipe(recipe)
    return LoadedPolicy(phase, cfg, GuidePolicy(phase, cfg), "guide", GUIDE)


def load_policy(
    src: str | Path, phase: str | None = None, recipe: RecipeConfig | str | Path | None = None
) -> LoadedPolicy:
    """Load a policy of `phase` from a run folder, a policy folder, `pretrained` or `guide`.

    `phase` may be left out for a folder (the run's or the policy's own phase); `recipe` is
    used by the guide only (a run or a shipped policy carries its own).
    """
    kind, folder = resolve_source(src, phase)
    if kind == "guide":
        assert phase is not None  # resolve_source checked
        return load_guide(phase, recipe)
    assert folder is not None
    if kind == "model":
        return load_model_dir(folder, phase, source=str(src))
    return load_run_dir(folder, phase, source=str(src))


Reevaluate = Callable[["LoadedPolicy", int, int], Mapping[str, Any]]
"""(policy, episodes, seed) -> evaluation figures (`pegrl.evaluation.evaluate_policy`'s);
passed in by the export command, as the evaluation layer sits above this module."""
