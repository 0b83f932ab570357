"""`pegrl train`: train a TD3 agent from a recipe, or resume (and extend) a run folder."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from pegrl.commands._args import add_part_arg, add_set_arg, part_overrides_of
from pegrl.errors import PegrlError

if TYPE_CHECKING:
    from pegrl.train import TrainResult

EXTRA_ARGS_ARE_OVERRIDES = True
"""`--key=value` arguments argparse does not know are recipe overrides (the form a wandb
sweep agent passes)."""


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "train",
        help="train a TD3 agent (pegrl.train)",
        description="Train from a recipe with key=value (or --key=value, as a wandb sweep "
        "agent passes them) overrides, or resume a run folder: `--resume RUN` continues it "
        "from its checkpoint, `--resume RUN train.collector.total_frames=N` extends it (also "
        "a finished run); only keys that do not change what was learned may be given with "
        "--resume. One trainer per run folder (RUN/.lock).",
        allow_abbrev=False,
    )
    p.add_argument("recipe", nargs="?", default=None, help="recipe YAML (recipes/*.yaml)")
    p.add_argument("overrides", nargs="*", help="recipe overrides key=value")
    add_set_arg(p)
    add_part_arg(p)
    p.add_argument(
        "--resume",
        metavar="RUN_DIR",
        default=None,
        help="continue runs/<name> from its checkpoint (key=value: extend it)",
    )
    p.add_argument("--runs-dir", default="runs", help="parent of run folders (default: runs)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing run folder")
    p.add_argument(
        "--help-config",
        action="store_true",
        help="list every recipe key with its type, default and meaning, then exit",
    )


def _resume_overrides(args: argparse.Namespace) -> list[str]:
    """With --resume every positional is an override (argparse takes the first for the
    recipe)."""
    from pegrl.config import normalise_override

    given = [*([args.recipe] if args.recipe else []), *args.overrides, *(args.set or [])]
    for text in given:
        if "=" not in text:
            raise PegrlError(
                f"--resume takes the run folder and key=value overrides, not {text!r} (the "
                "run's own config.yaml is its recipe)"
            )
    return [normalise_override(text) for text in given]


def run(args: argparse.Namespace) -> int:
    """`pegrl train RECIPE [key=value ...]` or `pegrl train --resume runs/<name>
    [key=value ...]`; exit status 130 when Ctrl-C interrupted the run (resume it), 0 when
    it completed or was finished already."""
    from pegrl.config import load_recipe, require_extras
    from pegrl.config.parts import refuse_held_out
    from pegrl.experiments.sweeps import sweep_run_overrides
    from pegrl.runs.folder import CONFIG_FILE, check_unlocked, resume_config, run_dir_of

    if args.help_config:
        from pegrl.config.docs import format_field_docs

        print(format_field_docs())
        return 0
    # The arguments (and the run folder's lock) are checked before pegrl.train is
    # imported: importing TorchRL's collectors prints deprecation warnings, and a bad
    # argument gets one line only.
    if args.resume:
        from pathlib import Path

        run_dir = Path(args.resume)
        if not (run_dir / CONFIG_FILE).is_file():
            raise PegrlError(f"{run_dir}: not a pegrl run folder (no {CONFIG_FILE})")
        if args.part is not None:
            raise PegrlError("--part changes what a run learns: it cannot be given with --resume")
        overrides = _resume_overrides(args)
        check_unlocked(run_dir)
        resume_config(load_recipe(run_dir / CONFIG_FILE), overrides, 0)  # the keys only
        cfg = None
    else:
        if not args.recipe:
            raise PegrlError("pegrl train needs a recipe file (or --resume runs/<name>)")
        # Under a wandb sweep agent each trial gets its own run folder (first: `name=` wins).
        given = [*part_overrides_of(args), *args.overrides, *(args.set or [])]
        cfg = load_recipe(args.recipe, [*sweep_run_overrides(), *given])
        require_extras(cfg)
        refuse_held_out(cfg)
        check_unlocked(run_dir_of(args.runs_dir, cfg.name))

    from pegrl.train import resume, train

    if cfg is None:
        result = resume(run_dir, overrides=overrides)
    else:
        result = train(cfg, args.runs_dir, args.overwrite)
    print(exit_line(result))
    return 130 if result.status == "interrupted" else 0


def exit_line(result: TrainResult) -> str:
    """The one line a session ends with: what happened and what to run next."""
    c, run_dir, status = result.counters, result.run_dir, result.status
    if status == "finished" and c.stopped:
        return (
            f"pegrl: run {run_dir} is finished ({c.frames} frames, {c.stopped}); to train on: "
            f"pegrl train --resume {run_dir} train.guidance.converged_tests=0"
        )
    if status == "finished":
        return (
            f"pegrl: run {run_dir} is finished ({c.frames} frames, {run_dir}/final_eval.json);"
            f" to train on: pegrl train --resume {run_dir} "
            f"train.collector.total_frames={2 * c.frames}"
        )
    if status == "interrupted" and not c.pretrained:
        return (
            f"pegrl: run {run_dir} interrupted during pretraining (no checkpoint kept): "
            f"`pegrl train --resume {run_dir}` starts pretraining again"
        )
    line = f"pegrl: run {run_dir} {status}: {c.frames} frames, {c.updates} updates"
    if status == "interrupted":
        return line + f" (checkpointed): `pegrl train --resume {run_dir}` continues it"
    if result.final_eval is not None:
        line += f", final success rate {result.final_eval['success_rate']:.3f}"
    return line + (f"; stopped early, {c.stopped}" if c.stopped else "")
