"""`pegrl bench`: speed figures (printed; never timed tests)."""

from __future__ import annotations

import argparse
import json
from typing import Any

from pegrl.commands._args import add_recipe_args, bench_steps, positive_int


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="benchmarks (print figures, never timed tests)")
    p.add_argument(
        "what",
        choices=["physics", "env", "inference", "threads", "learner", "collector"],
        help="what to time (inference: the exported actor's single-observation latency in "
        "torch, TorchScript and ONNX Runtime; --steps is the number of calls; threads: "
        "pretraining steps, learner updates and evaluation steps at 1 and 2 torch threads, "
        "interleaved, --repeats times; learner: updates/s of pegrl's TD3 update and train "
        "step against a plain PyTorch TD3 update at batch 1024 and 256 (a recurrent recipe: "
        "its own batch and 256 in whole slices), 2 and 1 threads, "
        "--steps updates each; collector: frames/s of the trainer's collector alone with "
        "each --workers count, --steps frames each)",
    )
    p.add_argument("--phase", choices=["search", "insert"], default="insert", help="the phase")
    p.add_argument("--steps", type=bench_steps, default=2000, help="agent steps per timing")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument(
        "--repeats", type=positive_int, default=3, help="timed rounds (threads; default 3)"
    )
    p.add_argument(
        "--clock",
        choices=["wall", "cpu"],
        default="wall",
        help="learner: wall (elapsed seconds, for a quiet machine) or cpu (this process's "
        "CPU seconds, steadier while other processes load the machine; default wall)",
    )
    p.add_argument(
        "--workers",
        type=positive_int,
        nargs="+",
        default=[1, 2],
        help="collector worker counts (collector; default 1 2)",
    )
    p.add_argument(
        "--src",
        default="pretrained",
        metavar="SRC",
        help="inference: the policy to export and time (a run folder, a policy folder such "
        "as models/insert, or pretrained; default pretrained); a recurrent one is timed with "
        "its hidden state in and out",
    )
    add_recipe_args(p, recipe_help="recipe YAML of the timed scene (default: the defaults)")


def run(args: argparse.Namespace) -> int:
    if args.what == "inference":
        from pegrl.core.extras import require

        require("pegrl bench inference", "onnx", "onnxruntime")  # before torch is imported
    from pegrl.bench.collector import bench_collector
    from pegrl.bench.env import bench_env, bench_physics
    from pegrl.bench.inference import bench_inference
    from pegrl.bench.learner import bench_learner
    from pegrl.bench.threads import bench_threads
    from pegrl.commands._args import overrides_of
    from pegrl.config import for_phase, load_recipe

    recipe = load_recipe(args.recipe, overrides_of(args))
    # what -> (the benchmark, called with the parsed arguments; its printer)
    table = {
        "env": (lambda: bench_env(args.phase, args.steps, recipe=recipe), _print_env),
        "physics": (
            lambda: bench_physics(args.phase, args.steps, recipe=recipe),
            _print_physics,
        ),
        "inference": (
            lambda: bench_inference(args.phase, args.steps, recipe=recipe, src=args.src),
            _print_inference,
        ),
        "threads": (
            lambda: bench_threads(args.phase, recipe=recipe, repeats=args.repeats),
            _print_threads,
        ),
        "collector": (
            lambda: bench_collector(
                for_phase(recipe, args.phase), workers=args.workers, frames=args.steps
            ),
            _print_collector,
        ),
        "learner": (
            lambda: bench_learner(
                for_phase(recipe, args.phase), updates=args.steps, clock=args.clock
            ),
            _print_learner,
        ),
    }
    measure, show = table[args.what]
    result = measure()
    if args.json:
        print(json.dumps(result))
    else:
        show(result)
    return 0


def _print_learner(r: dict[str, Any]) -> None:
    print(
        f"pegrl bench learner: recipe {r['recipe']} (memory {r['memory']}), "
        f"{r['updates']} updates per implementation, {r['clock']} clock"
    )
    print("  batch threads   plain  update (x plain)  train step (x plain)   updates/s")
    for s in r["settings"]:
        u = s["updates_per_s"]
        print(
            f"  {s['batch_size']:5d} {s['threads']:7d} {u['plain']:7.1f} {u['update']:7.1f} "
            f"({s['update_vs_plain']:.2f}) {u['train_step']:11.1f} ({s['train_step_vs_plain']:.2f})"
        )


def _print_collector(r: dict[str, Any]) -> None:
    print(
        f"pegrl bench collector: phase {r['phase']}, backend {r['backend']}, "
        f"{r['frames_per_batch']} frames per batch, epsilon {r['epsilon']:g}, "
        f"{r['cpus']} CPUs, load "
        f"{r['load_before'][0]:.2f} -> {r['load_after'][0]:.2f} (1-min average)"
    )
    print("  workers   frames/s  (x 1st)  CPU ms/frame  frames  start-up s")
    for f in r["figures"]:
        cpu = "-" if f["cpu_ms_per_frame"] is None else f"{f['cpu_ms_per_frame']:.2f}"
        print(
            f"  {f['workers']:7d} {f['frames_per_s']:10.0f} ({f['speedup']:5.2f}) {cpu:>12s} "
            f"{f['frames']:7d} {f['startup_s']:10.1f}"
        )


def _print_env(r: dict[str, Any]) -> None:
    print(f"pegrl bench env: phase {r['phase']}, {r['steps']} steps, best of {r['repeats']}")
    for name, v in r["steps_per_s"].items():
        print(f"  {name:34s} {v:9.0f} steps/s")
    ok = "ok" if r["wrapper_within_budget"] else "OVER BUDGET"
    print(
        f"  wrapper cost over raw: {r['wrapper_cpu_ms_per_step_in_loop']:.3f} ms/step CPU "
        f"in-loop (budget {r['wrapper_budget_ms']} ms: {ok}); wall clock "
        f"{r['wrapper_ms_per_step_in_loop']:.3f} in-loop, "
        f"{r['wrapper_ms_per_step']:.3f} loop difference"
    )
    print(
        f"  transforms on top (CPU): default {r['default_transforms_cpu_ms_per_step']:.3f} "
        f"ms/step, all active {r['all_transforms_cpu_ms_per_step']:.3f} ms/step"
    )
    for name, what in (("machinery", "nominal values"), ("ranges", "insert-robust ranges")):
        print(
            f"  randomised ({what}) + tare vs default transforms: "
            f"{100 * (r[f'randomization_{name}_slowdown'] - 1):+.1f} % wall time per step, "
            f"{100 * (r[f'randomization_{name}_slowdown_cpu'] - 1):+.1f} % CPU time"
        )
    print(
        f"  randomisation machinery (CPU): {r['randomization_cpu_ms_per_step']:.3f} ms/step "
        f"(tare, randomized keys), {r['randomization_cpu_ms_per_episode']:.3f} ms/episode "
        "(draws, model writes, mj_setConst)"
    )


def _print_physics(r: dict[str, Any]) -> None:
    print(
        f"pegrl bench physics: phase {r['phase']}, {r['steps']} agent steps x "
        f"{r['substeps_per_step']} substeps of {r['timestep_s'] * 1e3:g} ms"
    )
    print(f"  raw mj_step                 {r['raw_mj_steps_per_s']:9.0f} physics steps/s")
    print(f"  raw (same substeps)         {r['raw_agent_steps_per_s']:9.0f} agent steps/s")
    print(f"  composer env                {r['composer_agent_steps_per_s']:9.0f} agent steps/s")
    print(f"  composer / raw time         {r['composer_over_raw']:9.3f}")


def _print_inference(r: dict[str, Any]) -> None:
    print(
        f"pegrl bench inference: {r['source']} {r['phase']} actor, raw observation in, "
        f"{r['calls']} single-observation calls, {r['threads']} thread"
    )
    for name, v in r["latency_us"].items():
        print(f"  {name:12s} p50 {v['p50']:8.1f} us   p99 {v['p99']:8.1f} us")


def _print_threads(r: dict[str, Any]) -> None:
    print(
        f"pegrl bench threads: phase {r['phase']}, recipe {r['recipe']}, {r['cpus']} CPUs, "
        f"{r['repeats']} interleaved rounds, load {r['load_before'][0]:.2f} -> "
        f"{r['load_after'][0]:.2f} (1-min average)"
    )
    for stage, per in r["figures"].items():
        print(f"  {stage} ({r['units'][stage]}), ms: mean / median / best / worst")
        for t, v in per.items():
            keys = ("mean_s", "median_s", "best_s", "worst_s")
            ms = " / ".join(f"{1e3 * v[k]:.2f}" for k in keys)
            print(f"    {t} thread(s): {ms}")
        print(f"    lowest mean: {r['best_threads'][stage]} thread(s)")
