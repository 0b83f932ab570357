"""The run's final evaluation (`train.eval`, held-out seeds): the last actor, or with
`train.selection` the best tested actor with the last one's figures beside it
(`pegrl.train.selection`)."""

from __future__ import annotations

import copy
import math
import sys
from typing import Any

from tensordict.nn import TensorDictModule

from pegrl.config import RecipeConfig
from pegrl.evaluation.episodes import evaluate_policy
from pegrl.runs.folder import git_commit
from pegrl.train.selection import ActorSelection
from pegrl.train.state import Counters


def final_evaluation(
    cfg: RecipeConfig,
    counters: Counters,
    selection: ActorSelection,
    actor: TensorDictModule,
    progress: bool | None = None,
) -> dict[str, Any]:
    """What final_eval.json holds: the evaluation of the run's actor (the selected one when
    the selection kept an earlier actor, under "selection" its test, under "last" the last
    actor's figures), the frames and updates, and the commit that finished the run."""

    def evaluate(policy: Any) -> dict[str, Any]:
        return evaluate_policy(
            cfg, policy, cfg.train.eval.episodes, cfg.train.eval.seed,
            progress=progress, progress_stream=sys.stdout,
        )  # fmt: skip

    last = evaluate(actor)
    if selection.best_actor is None:
        final = last
    elif selection.best.updates == counters.updates:  # the last actor is the best tested one
        final = {**last, "selection": selection_record(cfg, selection), "last": dict(last)}
    else:
        best = copy.deepcopy(actor)
        best.load_state_dict(selection.best_actor)
        final = {**evaluate(best), "selection": selection_record(cfg, selection), "last": last}
    final["frames"] = counters.frames
    final["updates"] = counters.updates
    final["commit"] = git_commit()  # the code that finished the run
    return final


def selection_record(cfg: RecipeConfig, selection: ActorSelection) -> dict[str, Any]:
    """What final_eval.json says of the selected actor: its selection test."""
    best = selection.best
    return {
        "frames": best.frames,
        "updates": best.updates,
        "successes": best.successes,
        "episodes": cfg.train.selection.episodes,
        "aborts": best.aborts,
        "mean_steps": best.mean_steps if math.isfinite(best.mean_steps) else None,
        "seed": cfg.train.selection.seed,
    }


def final_eval_metrics(final: dict[str, Any], seconds: float | None = None) -> dict[str, float]:
    """The `eval/final_*` figures to log of a final evaluation (None logged as NaN), and
    `time/final_eval_s`, its `seconds`, where given: a time, kept out of final_eval.json,
    whose figures two identical runs share bit for bit."""
    metrics = {
        f"eval/final_{k}": (math.nan if v is None else v)
        for k, v in final.items()
        if isinstance(v, (int, float)) or v is None
    }
    if seconds is not None:
        metrics["time/final_eval_s"] = seconds
    if "last" in final:
        metrics["eval/final_last_success_rate"] = final["last"]["success_rate"]
    return metrics
