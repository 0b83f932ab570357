"""Where a finished run's wall time went (`pegrl runs profile RUN`), from what it logged.

The trainer's main thread pretrains, then learns (TD3 updates), runs the annealing and
selection tests and writes checkpoints, while the collector fills batches in a background
thread (method §6; `train.collector.sync: true` runs it in the main thread instead). So the
shares of the main thread add up to the session's wall time, with "waiting" the rest (for
a batch, for the logger), and the collector's busy time is shown beside them, in parallel.

Read from `metrics.csv`, summed over the run's sessions:
- `time/pretrain_s`, `time/checkpoint_s`, `time/tests_total_s`, `time/wall_s`;
- the learner's and the collector's busy seconds, `time/stage_learn_s` and
  `time/stage_collect_s` where the run logged them, else from each session's rates
  (`time/learn_updates_per_s` over the session's updates, `time/collect_fps` over its
  frames);
- the final evaluation's seconds, `time/final_eval_s` (logged after the last session's
  `time/wall_s`; runs before 2026-12-24 did not log it: the row says so).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pegrl.errors import PegrlError
from pegrl.runs.folder import METRICS_FILE, read_metrics


def _sessions(rows: list[dict[str, Any]]) -> list[dict[str, float]]:
    """One dict of the `time/` figures per session, each ended by its `time/wall_s` row;
    with the session's own updates and frames (the counters' rise since the previous)."""
    out: list[dict[str, float]] = []
    current: dict[str, float] = {}
    last_updates = last_frames = 0
    for row in rows:
        key = row["key"]
        if not key.startswith("time/"):
            continue
        name = key.removeprefix("time/")
        if name in ("pretrain_s", "checkpoint_s"):
            current[name] = current.get(name, 0.0) + row["value"]
        else:
            current[name] = row["value"]
        if name == "wall_s":
            current["updates"] = float(row["updates"] - last_updates)
            current["frames"] = float(row["step"] - last_frames)
            last_updates, last_frames = row["updates"], row["step"]
            out.append(current)
            current = {}
    if current and out:  # the last checkpoint and the final evaluation, after wall_s
        out[-1]["checkpoint_s"] = out[-1].get("checkpoint_s", 0.0) + current.get(
            "checkpoint_s", 0.0
        )
        if "final_eval_s" in current:
            out[-1]["final_eval_s"] = current["final_eval_s"]
    return out


def _busy(session: dict[str, float], stage: str, rate: str, count: str) -> float:
    if f"stage_{stage}_s" in session:
        return session[f"stage_{stage}_s"]
    per_s = session.get(rate, 0.0)
    return session[count] / per_s if per_s > 0 else 0.0


def run_profile(run_dir: str | Path) -> dict[str, Any]:
    """The run's time by stage: seconds and share of the whole (sessions' wall time plus the
    final evaluation), the collector in parallel; `PegrlError` if it has no finished
    session."""
    path = Path(run_dir)
    metrics = path / METRICS_FILE
    if not metrics.is_file():
        raise PegrlError(f"{path}: not a run folder (no {METRICS_FILE})")
    sessions = _sessions(read_metrics(metrics))
    if not sessions:
        raise PegrlError(f"{path}: no finished training session in {METRICS_FILE} (no time/wall_s)")
    total = {
        "pretraining": sum(s.get("pretrain_s", 0.0) for s in sessions),
        "learner (TD3 updates)": sum(
            _busy(s, "learn", "learn_updates_per_s", "updates") for s in sessions
        ),
        "annealing and selection tests": sum(s.get("tests_total_s", 0.0) for s in sessions),
        "checkpoints": sum(s.get("checkpoint_s", 0.0) for s in sessions),
    }
    wall = sum(s["wall_s"] for s in sessions)
    total["waiting (for a batch, the logger)"] = max(0.0, wall - sum(total.values()))
    final_s = sessions[-1].get("final_eval_s")
    whole = wall + (final_s or 0.0)
    stages = {k: {"s": v, "share": v / whole} for k, v in total.items()}
    stages["final evaluation"] = (
        {"s": final_s, "share": final_s / whole} if final_s is not None else {"s": None}
    )
    collect = sum(_busy(s, "collect", "collect_fps", "frames") for s in sessions)
    return {
        "run": path.name,
        "sessions": len(sessions),
        "frames": int(sum(s["frames"] for s in sessions)),
        "updates": int(sum(s["updates"] for s in sessions)),
        "wall_s": whole,
        "stages": stages,
        "collector_in_parallel": {"s": collect, "share": collect / whole},
    }


def profile_markdown(profile: dict[str, Any]) -> str:
    """The profile as a markdown table (stage | seconds | share)."""
    lines = [
        f"Run `{profile['run']}`: {profile['frames']:,} frames, {profile['updates']:,} updates, "
        f"{profile['sessions']} session(s), {profile['wall_s'] / 60:.1f} min in all.",
        "",
        "| stage | seconds | share |",
        "|---|---|---|",
    ]
    for name, figure in profile["stages"].items():
        if figure["s"] is None:
            lines.append(f"| {name} | not recorded by this run | - |")
        else:
            lines.append(f"| {name} | {figure['s']:.0f} | {100 * figure['share']:.1f} % |")
    c = profile["collector_in_parallel"]
    lines.append(
        f"| collector, in parallel (env steps, guide, policy) | {c['s']:.0f} | "
        f"{100 * c['share']:.1f} % |"
    )
    return "\n".join(lines)
