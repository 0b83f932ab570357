"""pegrl's two phases as gymnasium environments, for stable-baselines3, CleanRL and others.

    import gymnasium as gym
    import pegrl.gym  # registers the ids below

    env = gym.make("pegrl/HoleInsert-v0")                              # default recipe
    env = gym.make("pegrl/HoleSearch-v0", recipe="recipes/search.yaml",
                   **{"env.deadband": 0.001})                           # recipe overrides
    env = gym.make("pegrl/HoleInsert-v0", part="hexagon-18",           # a part (pegrl parts)
                   **{"insert.yaw_control": True})
    obs, info = env.reset(seed=3)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

`PegrlGymEnv` wraps pegrl's own TorchRL env (`pegrl.envs.make_env`: the composer env and
the recipe's transform chain, deadband, noise and observation scale), not the bare
composer env, so a gymnasium agent sees exactly the observations, rewards and
terminations a pegrl agent trains on (a test steps both with the same seed and actions).
In particular the observation is the *scaled* vector the networks see (the phase's
`observation_scale` applied when the recipe's chain has `scale`), float32, in the phase's
channel order (`pegrl.sim.phases`); the action is the normalised command in [-1, 1] along
the phase's action names.

- `terminated`: the episode ended on success or on an abort (no bootstrapping);
  `truncated`: it reached the phase's `max_steps` (pegrl bootstraps through it). No
  gymnasium `TimeLimit` is added: the env truncates itself.
- `info`: `success` (bool), `abort_reason` (an `AbortReason` name, "NONE" while not
  aborted), `reward_terms` (each named reward term of the step), `position`,
  `orientation`, `force`, `torque` (the true, raw state, SI units, task frame), and with
  `sim.randomize` set, `randomized` (the episode's drawn values by name).
- `reset(seed=s)` seeds the env as `env.set_seed(s)` does (the same starts as `pegrl eval
  --seed s` gives its first episode); `reset()` without a seed goes on with the env's
  random stream.
- `render_mode="rgb_array"`: `render()` returns the scene camera's view (480x640x3 uint8).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from pegrl.core.extras import install_hint

try:  # an optional extra (pegrl[gym]): the fix in the message, not a bare ModuleNotFoundError
    import gymnasium
    from gymnasium import spaces
except ModuleNotFoundError as exc:
    if exc.name != "gymnasium":
        raise
    raise ModuleNotFoundError(
        f"pegrl.gym needs the gymnasium package: {install_hint('gymnasium')}", name="gymnasium"
    ) from None

from pegrl.config import RecipeLike, check_phase
from pegrl.envs.factory import PegrlEnv, make_env
from pegrl.sim.phases import AbortReason, get_phase

ENV_IDS: dict[str, str] = {"insert": "pegrl/HoleInsert-v0", "search": "pegrl/HoleSearch-v0"}
"""The gymnasium id of each phase."""
RENDER_CAMERA = "hole_closeup"
_STATE_KEYS = ("position", "orientation", "force", "torque")


class PegrlGymEnv(gymnasium.Env):
    """One pegrl phase as a `gymnasium.Env` over the TorchRL env of `pegrl.envs.make_env`.

    Args:
        phase: "search" or "insert".
        recipe: a `RecipeConfig`, a recipe YAML path or None (the defaults).
        render_mode: None or "rgb_array".
        part: a part of the family (`pegrl parts`, e.g. "hexagon-18"), under the overrides.
        **overrides: recipe overrides, dotted (`**{"env.deadband": 0.001}`) or with `__`.
    """

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        phase: str,
        recipe: RecipeLike = None,
        render_mode: str | None = None,
        part: str | None = None,
        **overrides: Any,
    ) -> None:
        check_phase(phase)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.phase = phase
        self.render_mode = render_mode
        self._env: PegrlEnv = make_env(phase, recipe, part=part, **overrides)
        self.recipe = self._env.recipe  # type: ignore[attr-defined]
        spec = get_phase(phase, self.recipe)
        self.observation_names = spec.observation_names
        self.action_names = spec.action_names
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self._control_period())}
        # `env.history` frames of the phase's channels (pegrl.envs.chain.stacked_dim)
        width = self._env.observation_spec["observation"].shape[-1]
        self.observation_space = spaces.Box(-np.inf, np.inf, (width,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (spec.action_dim,), np.float32)
        self._td: Any = None

    def _control_period(self) -> float:
        return float(self.recipe.phase_config(self.phase).control_period)

    @property
    def torchrl_env(self) -> PegrlEnv:
        """The wrapped TorchRL env (its transforms, its composer env)."""
        return self._env

    def _info(self, td: Any) -> dict[str, Any]:
        info: dict[str, Any] = {
            "success": bool(td["success"].item()),
            "abort_reason": AbortReason(int(td["abort_reason"].item())).name,
            "reward_terms": {k: float(v.item()) for k, v in td["reward_terms"].items()},
        }
        for key in _STATE_KEYS:
            info[key] = td[key].numpy().astype(np.float64)
        if "randomized" in td.keys():  # noqa: SIM118 (a TensorDict has no `in`)
            info["randomized"] = {
                k: v.numpy().astype(np.float64) for k, v in td["randomized"].items()
            }
        return info

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._env.set_seed(int(seed))
        self._td = self._env.reset()
        return self._td["observation"].numpy().copy(), self._info(self._td)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._td is None:
            raise RuntimeError("call reset() before step()")
        act = torch.as_tensor(np.asarray(action, dtype=np.float32).reshape(-1))
        self._td.set("action", act)
        nxt = self._env.step(self._td)["next"]
        self._td = nxt.exclude("reward", "done", "terminated", "truncated")
        return (
            nxt["observation"].numpy().copy(),
            float(nxt["reward"].item()),
            bool(nxt["terminated"].item()),
            bool(nxt["truncated"].item()),
            self._info(nxt),
        )

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        physics = self._env.base_env.composer_env.physics
        return physics.render(480, 640, camera_id=RENDER_CAMERA)

    def close(self) -> None:
        if self._env is not None and not self._env.is_closed:
            self._env.close()


def register_envs() -> None:
    """Register `ENV_IDS` with gymnasium (done on import; a second call changes nothing)."""
    for phase, env_id in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=PegrlGymEnv, kwargs={"phase": phase})


register_envs()
