"""The figures the training loop logs of each collector batch: the finished episodes'
return, length and success (episodes may span batches), and the batch mean of every
reward term."""

from __future__ import annotations

import math
from collections.abc import Sequence

from tensordict import TensorDictBase

from pegrl.sim.curriculum import SceneCurriculum

__all__ = ["EpisodeTracker", "record_finished_episodes", "reward_term_means"]


class EpisodeTracker:
    """Sums the reward and steps of each environment's training episode in flight across
    batches. A batch is [T] steps of one environment or [W, T] of W collector workers
    (`pegrl.train.workers`): row w continues row w of the previous batch. With a scene
    `curriculum` (`train.curriculum`) each finished episode is also recorded into it
    (`record_finished_episodes`), and a part curriculum's weights are logged
    (`train/part_weight/<part>`; the family records the parts itself)."""

    def __init__(self, curriculum: SceneCurriculum | None = None) -> None:
        self.reward: list[float] = []
        self.steps: list[int] = []
        self.curriculum = curriculum

    def add(self, batch: TensorDictBase) -> dict[str, float]:
        """The finished-episode figures of `batch` (`n`: how many finished; `train/`
        episode_reward, episode_steps, success_rate, reward_per_step when any did)."""
        rows = math.prod(batch.batch_size[:-1])
        if self.curriculum is not None and self.curriculum.ranges:
            record_finished_episodes(self.curriculum, batch)
        if len(self.reward) != rows:
            self.reward, self.steps = [0.0] * rows, [0] * rows
        reward = batch["next", "reward"].reshape(rows, -1).tolist()
        done = batch["next", "done"].reshape(rows, -1).tolist()
        success = batch["next", "success"].reshape(rows, -1).tolist()
        returns, lengths, wins = [], [], []
        for row in range(rows):
            for r, d, s in zip(reward[row], done[row], success[row], strict=True):
                self.reward[row] += r
                self.steps[row] += 1
                if d:
                    returns.append(self.reward[row])
                    lengths.append(self.steps[row])
                    wins.append(bool(s))
                    self.reward[row], self.steps[row] = 0.0, 0
        out: dict[str, float] = {"n": float(len(returns))}
        if returns:
            out["train/episode_reward"] = sum(returns) / len(returns)
            out["train/episode_steps"] = sum(lengths) / len(lengths)
            out["train/success_rate"] = sum(wins) / len(wins)
            out["train/reward_per_step"] = sum(returns) / sum(lengths)
        cur = self.curriculum
        if cur is not None and cur.parts:  # the part curriculum's weights now
            for name, p in zip(cur.parts, cur.part_probabilities(), strict=True):
                out[f"train/part_weight/{name}"] = float(p)
        return out


def record_finished_episodes(curriculum: SceneCurriculum, batch: TensorDictBase) -> None:
    """Each episode that ends in `batch` into the scene curriculum: its drawn values (the
    env's `("next", "randomized", <name>)`, a bias as its magnitude) and its success."""
    nxt = batch["next"].reshape(-1)
    ended = nxt["done"].reshape(-1).nonzero().reshape(-1).tolist()
    if not ended:
        return
    drawn = nxt["randomized"][ended]
    success = nxt["success"][ended].reshape(-1).tolist()
    for i, won in enumerate(success):
        values = {name: float(drawn[name][i].norm()) for name in curriculum.ranges}
        curriculum.record(values, bool(won))


def reward_term_means(batch: TensorDictBase, names: Sequence[str]) -> dict[str, float]:
    """`reward/<name>`: the batch mean of each named step-reward term (method §4), from the
    env's `("next", "reward_terms", <name>)` entries (`pegrl.sim.phases.Phase.
    reward_term_names`)."""
    return {f"reward/{name}": float(batch["next", "reward_terms", name].mean()) for name in names}
