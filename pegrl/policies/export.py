"""A trained actor shipped as a policy folder (`pegrl export RUN --out DIR`): actor.pt, its
recipe and policy.yaml (format, phase, checksum, the run's evaluation figures), written
atomically; the folder `pegrl.policies.sources.load_model_dir` reads back. The deployment
formats (ONNX, TorchScript) are `pegrl.policies.formats`.
"""

from __future__ import annotations

import io
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import torch
import yaml

from pegrl.config import (
    RecipeConfig,
    check_phase,
    to_dict,
)
from pegrl.errors import PegrlError
from pegrl.io import atomic_write_bytes, atomic_write_text
from pegrl.policies.sources import (
    EVAL_KEYS,
    META_FILE,
    MODEL_FILE,
    MODEL_FORMAT,
    Reevaluate,
    is_run_dir,
    load_run_dir,
    sha256_hex,
)
from pegrl.runs.folder import (
    FINAL_EVAL_FILE,
    git_commit,
)


def write_model_dir(
    out: str | Path,
    cfg: RecipeConfig,
    phase: str,
    actor_state: dict[str, Any],
    *,
    run: str | None = None,
    evaluation: dict[str, Any] | None = None,
    run_evaluation: dict[str, Any] | None = None,
    frames: int | None = None,
    updates: int | None = None,
    commit: str | None = None,
    overrides: Sequence[str] = (),
) -> Path:
    """Write `actor.pt` (the state dict only) and `policy.yaml` into `out` (atomically).
    `commit`: the code that trained the actor (default: the code exporting it);
    `overrides`: the export's recipe overrides (already in `cfg`), recorded as such;
    `evaluation`: the figures of the policy as written (with the overrides);
    `run_evaluation`: the run's own figures, where they differ (written only when given)."""
    check_phase(phase)
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise PegrlError(f"{out}: exists and is not a folder")
    if out.is_dir() and is_run_dir(out):
        raise PegrlError(f"{out}: is a run folder; export into a separate folder")
    buf = io.BytesIO()
    torch.save({k: v.detach().cpu().clone() for k, v in actor_state.items()}, buf)
    data = buf.getvalue()
    recipe = to_dict(cfg)
    recipe["phase"] = phase
    meta = {
        "format": MODEL_FORMAT,
        "phase": phase,
        "seed": cfg.seed,
        "commit": commit or git_commit(),
        "run": run,
        "frames": frames,
        "updates": updates,
        "evaluation": evaluation,
        **({"run_evaluation": run_evaluation} if run_evaluation is not None else {}),
        "export_overrides": list(overrides),
        "actor_sha256": sha256_hex(data),
        "recipe": recipe,
    }
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(out / MODEL_FILE, data)
    atomic_write_text(out / META_FILE, yaml.safe_dump(meta, sort_keys=False))
    return out


def _eval_figures(summary: dict[str, Any]) -> dict[str, Any]:
    """The `EVAL_KEYS` figures of an evaluation summary that has them (a policy.yaml's
    `evaluation`)."""
    return {k: summary[k] for k in EVAL_KEYS if k in summary}


def export_run(
    run_dir: str | Path,
    out: str | Path,
    overrides: Sequence[str] = (),
    reevaluate: Reevaluate | None = None,
) -> Path:
    """`pegrl export RUN --out models/<phase> [key=value ...]`: the run's actor and a small
    policy.yaml (with the run's final evaluation figures `EVAL_KEYS` and the commit that
    trained it). `overrides` apply as to any evaluation (`LoadedPolicy.with_overrides`:
    the scene, or how a recurrent actor acts, `train.network.memory_window`; never the
    weights) and the policy folder's recipe keeps them (listed under `export_overrides`).
    With overrides the run's figures are not the written policy's: `reevaluate` plays the
    final evaluation's episodes (its count and seeds) again with them, as `evaluation`,
    and the run's own figures go to `run_evaluation`; without `reevaluate`, `evaluation`
    stays the run's."""
    loaded = load_run_dir(run_dir).with_overrides(list(overrides))
    evaluation, commit, run_evaluation = None, None, None
    eval_path = Path(run_dir) / FINAL_EVAL_FILE
    if eval_path.is_file():
        try:
            full = json.loads(eval_path.read_text())
            evaluation = _eval_figures(full)
            commit = full.get("commit")
        except (json.JSONDecodeError, TypeError, AttributeError):
            evaluation = None
    if overrides and reevaluate is not None and evaluation and "episodes" in evaluation:
        figures = reevaluate(loaded, int(evaluation["episodes"]), int(evaluation["seed"]))
        run_evaluation, evaluation = evaluation, _eval_figures(figures)
    return write_model_dir(
        out,
        loaded.cfg,
        loaded.phase,
        loaded.module.state_dict(),
        run=loaded.meta.get("run"),
        evaluation=evaluation,
        run_evaluation=run_evaluation,
        frames=loaded.meta.get("frames"),
        updates=loaded.meta.get("updates"),
        commit=commit,
        overrides=overrides,
    )
