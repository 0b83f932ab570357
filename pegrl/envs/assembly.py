"""`PhaseView`: one phase of the two-phase `pegrl.sim.assembly.AssemblyEnvironment`, shaped
like a composer environment, so that each phase of an assembly episode is wrapped like any
pegrl env (`ComposerEnv` plus the phase's transform chain from its policy's recipe) and both
policies see exactly the observations they were trained on (docs/method.md, section 2).

The search view's `reset()` starts a new assembly episode; the insert view's `reset()` *is*
the hand-over (no reset, no re-placement: the physics state carries over).
"""

from __future__ import annotations

import dm_env
import numpy as np
from dm_env import specs

from pegrl.errors import PegrlError
from pegrl.sim.assembly import AssemblyEnvironment
from pegrl.sim.phases import SEARCH, get_phase


class PhaseView:
    """One phase of an `AssemblyEnvironment`, with that phase's fixed action spec, for
    `pegrl.envs.composer_env.ComposerEnv`.

    Args:
        env: the shared two-phase composer environment.
        phase: the phase this view acts in; every assembly episode starts in the search
            phase (`pegrl.sim.assembly`), so only the search view starts episodes.
    """

    def __init__(self, env: AssemblyEnvironment, phase: str) -> None:
        spec = get_phase(phase, env.task.cfg)
        self._env = env
        self.phase = spec.name
        self.starts_episodes = spec is SEARCH
        """True for the view whose `reset()` starts an episode (else: the hand-over)."""
        self._action_spec = spec.dm_action_spec()
        self._obs_dim = spec.obs_dim
        # The insert view never starts episodes: re-seeding it must not touch the start
        # distribution's generator, so it gets a private (unused) one.
        self._random_state = env.random_state if self.starts_episodes else np.random.RandomState(0)
        self._physics = None  # ComposerEnv.close must not free the shared physics

    @property
    def task(self):
        return self._env.task

    @property
    def physics(self):
        return self._env.physics

    @property
    def random_state(self) -> np.random.RandomState:
        return self._random_state

    def observation_spec(self):
        # The shared environment's spec is the phase it is in (the search, at first); the
        # insert view's observation is the insert phase's (7 values with yaw control).
        out = dict(self._env.observation_spec())
        for key in [k for k in out if k.split("/")[-1] == "observation"]:
            out[key] = out[key].replace(shape=(self._obs_dim,))
        return out

    def action_spec(self) -> specs.BoundedArray:
        return self._action_spec

    def reset(self) -> dm_env.TimeStep:
        return self._env.reset() if self.starts_episodes else self._env.hand_over()

    def step(self, action: np.ndarray) -> dm_env.TimeStep:
        if self._env.task.phase != self.phase:
            raise PegrlError(f"assembly is in its {self._env.task.phase} phase, not {self.phase}")
        return self._env.step(action)

    def close(self) -> None:
        """The shared environment is closed by its owner (`pegrl.evaluation.Assembly`)."""
