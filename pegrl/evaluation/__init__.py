"""Evaluation: deterministic episodes of a policy (or of the guide) and their figures.

- `episodes`: the one episode record, rollout and summary (method §7 figures), the Wilson
  bound, `evaluate_policy`;
- `robustness`: the same under control or F/T-sensor noise settings (paper Figs. 9-10);
- `assembly`: hole search then hole insert in one physics (`Assembly`);
- `grid`: named conditions of the scene for a policy and the guide (`pegrl grid run`);
- `video`: an episode as an mp4 with a force inset (`pegrl render`).

The guide is one more policy here (`pegrl eval guide`). This layer sits above
`pegrl.policies` and below the commands, `train` and `report`; it prints nothing but
progress.
"""

from pegrl.evaluation.episodes import (
    EpisodeRecord,
    evaluate_policy,
    rollout_episode,
    summarize,
    wilson_lower_bound,
)

__all__ = [
    "EpisodeRecord",
    "evaluate_policy",
    "rollout_episode",
    "summarize",
    "wilson_lower_bound",
]
