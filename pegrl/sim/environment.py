"""The composer environment of the peg tasks, with the physics substeps in one tight loop.

`composer.Environment.step` runs every physics substep through Python hooks (entity and
task `before_substep`/`after_substep`, dm_control's invalid-state check, the observation
updater): about 25 us a substep, more than MuJoCo's own step of this scene. The peg tasks
need one thing per substep (the F/T reading for the step mean), so `PegEnvironment` lets
the task integrate its substeps itself (`PegTask.integrate`) with the same MuJoCo calls
dm_control makes (`mj_step2` then `mj_step1`, its "legacy step"), and keeps everything else
of composer's step: hooks before and after the step, observables, reward, discount,
termination. Divergence is detected by the task from MuJoCo's warnings (an UNSTABLE abort).
"""

from __future__ import annotations

import dm_env
from dm_control import composer


class PegEnvironment(composer.Environment):
    """A composer.Environment whose task advances its own substeps (`task.integrate`)."""

    def step(self, action) -> dm_env.TimeStep:
        if self._reset_next_step:
            self._reset_next_step = False
            return self.reset()
        physics, random_state = self._physics_proxy, self._random_state
        self._hooks.before_step(physics, action, random_state)
        updater = self._observation_updater
        updater.prepare_for_next_control_step()
        self._task.integrate(physics, self._n_sub_steps)
        for _ in range(self._n_sub_steps - 1):
            updater.update()  # keeps the updater's substep count (no observable is sampled)
        self._hooks.after_step(physics, random_state)
        updater.update()
        reward = self._task.get_reward(physics)
        discount = self._task.get_discount(physics)
        terminating = (
            self._task.should_terminate_episode(physics) or physics.time() >= self._time_limit
        )
        obs = updater.get_observation()
        if not terminating:
            return dm_env.TimeStep(dm_env.StepType.MID, reward, discount, obs)
        self._reset_next_step = True
        return dm_env.TimeStep(dm_env.StepType.LAST, reward, discount, obs)
