"""A scene curriculum (`train.curriculum`, method §6): the randomised scene parameters drawn
more often where the policy being trained fails, in the spirit of the sampling-based
curricula of IndustReal and AutoMate.

    curriculum = SceneCurriculum(cfg)              # the recipe's ranged sim.randomize fields
    task.use_curriculum(curriculum)                # the collector env's task draws from it
    curriculum.record({"friction": 0.41, ...}, success=False)   # each finished episode

Each ranged scalar field of `sim.randomize` (friction, clearance, holder stiffness, peg
mass, start tilt and offset, the bias magnitudes) is cut into `bins` equal bins over its
range. Per field and bin the curriculum counts finished training episodes n and failures
f; a field's draw picks bin k with probability

    p_k = mix / K + (1 - mix) * r_k / sum_j r_j,   r_k = (f_k + 1) / (n_k + 2)

(r_k the bin's smoothed failure rate: 1/2 before any episode, so an unseen bin is drawn as
often as a half-failing one), then a value uniform in the bin. `mix` keeps every bin
drawn (the policy must not forget the easy scenes); the ends of each range are bins of
their own, so the corners of the training box are drawn as often as their failures say.
The counts are marginal, per field: a corner's failures raise each of its fields' bins.
Everything is drawn from the task's random state: the same seed and the same recorded
episodes give the same draws, and the counts are checkpointed (`state_dict`).

A part curriculum (`train.curriculum.parts`, a recipe with a family in `sim.parts`) weighs
the family's parts the same way, each part a bin of its own: the family
(`pegrl.sim.family.PartFamilyEnvironment`) draws each episode's part with p_k of the
formula over the parts' smoothed failure rates, and records each finished episode's part
and success itself (docs/turning.md, "A part curriculum"). Without it the part is uniform.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from pegrl.config import RecipeConfig


class SceneCurriculum:
    """Failure-weighted draws of the ranged `sim.randomize` fields (see the module)."""

    def __init__(self, cfg: RecipeConfig) -> None:
        c = cfg.train.curriculum
        self.bins, self.mix = int(c.bins), float(c.mix)
        randomize = cfg.sim.randomize
        self.ranges: dict[str, tuple[float, float]] = {}
        for name in randomize.__dataclass_fields__ if self.bins else ():
            bounds = getattr(randomize, name)
            if bounds is not None and len(bounds) == 2 and bounds[1] > bounds[0]:
                self.ranges[name] = (float(bounds[0]), float(bounds[1]))
        self.episodes = {name: np.zeros(self.bins) for name in self.ranges}
        self.failures = {name: np.zeros(self.bins) for name in self.ranges}
        family = tuple(cfg.sim.parts or ())
        self.parts: tuple[str, ...] = family if c.parts and len(family) > 1 else ()
        """The family's parts the curriculum weighs (`train.curriculum.parts`), or none
        (off, or no family of two parts or more: one part has nothing to weigh)."""
        self.part_episodes = np.zeros(len(self.parts))
        self.part_failures = np.zeros(len(self.parts))

    def bin_of(self, name: str, value: float) -> int:
        """The bin of `value` in `name`'s range (the ends into the first and last bins)."""
        low, high = self.ranges[name]
        k = int((float(value) - low) / (high - low) * self.bins)
        return min(max(k, 0), self.bins - 1)

    def probabilities(self, name: str) -> np.ndarray:
        """p_k of the module's formula for `name`'s bins."""
        return self._weights(self.episodes[name], self.failures[name])

    def _weights(self, episodes: np.ndarray, failures: np.ndarray) -> np.ndarray:
        rate = (failures + 1.0) / (episodes + 2.0)
        return self.mix / len(rate) + (1.0 - self.mix) * rate / rate.sum()

    def part_probabilities(self) -> np.ndarray:
        """p_k of the module's formula over the family's parts (in `parts` order)."""
        return self._weights(self.part_episodes, self.part_failures)

    def draw_part(self, random_state: np.random.RandomState) -> int:
        """The index (in `parts`) of the next episode's part: one draw by
        `part_probabilities`."""
        return int(random_state.choice(len(self.parts), p=self.part_probabilities()))

    def record_part(self, index: int, success: bool) -> None:
        """One finished episode of part `index` and whether it succeeded."""
        self.part_episodes[index] += 1
        self.part_failures[index] += 0 if success else 1

    def draw(self, name: str, random_state: np.random.RandomState) -> float:
        """A value of `name`: a bin by `probabilities`, then uniform in it (two draws)."""
        low, high = self.ranges[name]
        k = int(random_state.choice(self.bins, p=self.probabilities(name)))
        width = (high - low) / self.bins
        return float(random_state.uniform(low + k * width, low + (k + 1) * width))

    def record(self, values: Mapping[str, float], success: bool) -> None:
        """One finished episode with its drawn `values` (by field; a bias as its
        magnitude) and whether it succeeded."""
        for name, value in values.items():
            if name in self.ranges:
                k = self.bin_of(name, value)
                self.episodes[name][k] += 1
                self.failures[name][k] += 0 if success else 1

    def state_dict(self) -> dict[str, dict[str, list[float]]]:
        counts = zip(self.parts, self.part_episodes, self.part_failures, strict=True)
        return {
            "episodes": {n: v.tolist() for n, v in self.episodes.items()},
            "failures": {n: v.tolist() for n, v in self.failures.items()},
            "parts": {n: [float(e), float(f)] for n, e, f in counts},
        }

    def load_state_dict(self, state: Mapping[str, Mapping[str, list[float]]]) -> None:
        for name in self.ranges:
            self.episodes[name] = np.asarray(state["episodes"][name], dtype=float)
            self.failures[name] = np.asarray(state["failures"][name], dtype=float)
        for k, name in enumerate(self.parts):
            self.part_episodes[k], self.part_failures[k] = state["parts"][name]
