"""The report's sections as markdown lines, from what was read and measured.

Each builder returns its section's lines, ending with a blank line; `pegrl.report.build`
joins them. Nothing here reads a file or measures a run.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from pegrl.experiments.ablations import DEFAULT_SEEDS, VARIANTS, PlannedRun
from pegrl.report.data import BUDGET_KEYS, MIN_EVAL_EPISODES, Run
from pegrl.report.evidence import ClaimRow, Evidence
from pegrl.report.figures import DrawnFigures
from pegrl.report.intervals import BOOTSTRAP_DRAWS, CI_LEVEL
from pegrl.report.noise import NoiseClaim
from pegrl.report.stats import NOT_RUN, REDUCED, shortfall

TOL = NoiseClaim.peak_ratio_tol

Link = Callable[[Path], str]
"""A path as the report links it (relative to the report's folder where possible)."""

MEASURES = (
    "Measures: *final eval* = `final_eval.json` (the run's deterministic actor on "
    "`train.eval.episodes` fresh seeds); curves and first completions come from the "
    "annealing tests (`eval/*` rows of `metrics.csv`, `guidance.test_episodes` episodes "
    "every `guidance.test_every_episodes` training episodes). Fluctuation = RMS of the "
    "step-to-step change of the contact force vector; ratios are against the same run's "
    "noise-free (`none`) evaluation. Control noise is in normalised action units (1 = full "
    "speed), F/T noise in N (forces) and N m (torques). Peak ratio = mean per-episode peak "
    "|F| (the largest step-mean contact force of an episode) under noise over that without, "
    f"pooled over the seeds, with a {100 * CI_LEVEL:.0f}% percentile bootstrap interval "
    f"({BOOTSTRAP_DRAWS:,} resamples of each side, seeded), on every episode's peak where the "
    "robustness JSON stores it (`episode_peak_force_n`, evaluations since 2026-12-24), else "
    "on the stored force traces, one episode per seed and setting (the first successful "
    "one). The "
    f"noise claim's peak part holds if the whole interval lies within 1 ± {TOL}, does not "
    'hold if it lies wholly outside, and is inconclusive otherwise. "was:" gives the '
    "verdict of the criterion a row had before (noise: the mean over seeds of the ratio of "
    f"the two settings' maxima within 1 ± {TOL}; strict no-guidance: under 10% alone, "
    "without the variant that differs in guidance only)."
)
"""How the claims table's measures are defined."""
BUILD_STAMP = re.compile(
    r"(?<=Built by `pegrl report` on )\d{4}-\d\d-\d\d \d\d:\d\d|(?m:^Report built on: .*$)"
)
"""What differs between two builds of the same report: its date and the building machine
(`pegrl.io.replace_text` leaves the file alone when nothing else changed)."""
LOG_NAME = "results/driver-log.jsonl"
"""The driver's log as the report names it."""


def header(
    dirs: Sequence[Path], built_at: str, reduced: Sequence[str], missing: Sequence[str]
) -> list[str]:
    """The title, where the numbers come from and, at the top, whether the runs are the
    whole matrix at its budget."""
    where = " and ".join(f"`{d}/`" for d in dirs)
    md = [
        "# pegrl: reproduction report (method §7)",
        "",
        f"Built by `pegrl report` on {built_at} from {where} (the first wins where both "
        "hold a run; no training). Every number below is read from the run folders; a claim "
        'without runs says "not run". Spread: mean ± sample s.d. over seeds, n = seeds.',
        "",
    ]
    if reduced:
        md += [
            f"**{REDUCED.capitalize()}: {len(reduced)} run(s) are below their recipe's budget "
            f"(fewer frames, a smaller batch, or fewer than {MIN_EVAL_EPISODES} final "
            "evaluation episodes; the Runs table says which).** A claim measured on them "
            f'says "{REDUCED}": it neither holds nor fails to hold.',
            "",
        ]
    if missing:
        md += [f"Not yet run: {len(missing)} of the matrix's runs ({', '.join(missing)}).", ""]
    return md


def claims_section(rows: Sequence[ClaimRow]) -> list[str]:
    """The claims table (one row per method §7 claim) and how its measures are defined."""
    return [
        "## Claims",
        "",
        "| experiment | claim (method §7) | paper | pegrl measured | budget (runs) | criterion "
        "| verdict | figure |",
        "|---|---|---|---|---|---|---|---|",
        *[r.markdown() for r in rows],
        "",
        MEASURES,
        "",
    ]


def runs_section(runs: dict[str, list[Run]], ev: Evidence) -> list[str]:
    """Every ablation run: where it was read, training steps reached, batch, its final
    evaluation and how it falls short of its recipe's budget."""
    md = [
        "## Runs",
        "",
        "| experiment | run | read from | training steps reached | batch | final success "
        "(episodes) | final mean steps | budget |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for variant in VARIANTS.values():
        if not runs[variant.name]:
            md.append(f"| {variant.title} | {NOT_RUN} | - | - | - | - | - | - |")
        for r in runs[variant.name]:
            if r.final:
                st = r.final.get("mean_steps")
                succ = f"{100 * r.final['success_rate']:.1f}% ({r.budget.eval_episodes})"
                steps = "-" if st is None else f"{st:.1f}"
            else:
                succ, steps = "unfinished", "-"
            short = shortfall(r.budget, ev.recipes.get(variant.name))
            budget = f"{REDUCED}: {'; '.join(short)}" if short else "the recipe's"
            batch = "?" if r.budget.batch_size is None else r.budget.batch_size
            md.append(
                f"| {variant.title} | `{r.name}` | `{r.path.parent}/` | {r.max_step} | {batch} "
                f"| {succ} | {steps} | {budget} |"
            )
    return [*md, ""]


def figure_links(drawn: DrawnFigures, link: Link) -> dict[str, str]:
    """Figure key -> `[name](path)`, as the claims table links the figures."""
    return {key: f"[{p.name}]({link(p)})" for key, p in drawn.by_key.items()}


def figures_section(
    drawn: DrawnFigures, link: Link, guide_steps: float | None, guide_path: Path
) -> list[str]:
    """The curves per variant (paper Figs. 4-7), the force traces (Figs. 8a, 9, 10) and the
    guide's mean steps, the dashed line of the steps curves."""
    links = figure_links(drawn, link)
    md = ["## Figures", ""]
    for variant in VARIANTS.values():
        # pegrl's own ablations reproduce no figure of the paper ("none"): no bracket
        figure = "" if variant.paper_figure == "none" else f" (paper {variant.paper_figure})"
        what = f"- {variant.title}{figure}"
        if variant.name in drawn.by_key:
            md.append(f"{what}: ![{variant.name}]({link(drawn.by_key[variant.name])})")
        else:
            md.append(f"{what}: {NOT_RUN}")
    forces = [k for k in links if k.startswith("forces-")]
    if forces:
        md.append(f"- contact forces over one assembly, full method seed {drawn.trace_seed} "
                  "(paper Figs. 8a, 9, 10):")  # fmt: skip
        for k in forces:
            md.append(f"  - {k.removeprefix('forces-')}: {links[k]}")
    else:
        md.append(f"- contact forces with and without noise (paper Figs. 9, 10): {NOT_RUN}")
    if drawn.guide_forces is not None:
        md.append(f"- guide alone, no noise: [forces-guide.png]({link(drawn.guide_forces)})")
    if guide_steps is None:
        gtxt = NOT_RUN
    elif math.isfinite(guide_steps):
        gtxt = f"{guide_steps:.1f}"
    else:
        gtxt = "none (the guide completed no episode)"
    md += ["", f"Guide reference (dashed line): mean steps to complete {gtxt} "
           f"(from `{guide_path}`).", ""]  # fmt: skip
    return md


def comparison_lines(
    actor: dict[str, dict[str, Any]],
    guide: dict[str, dict[str, Any]],
    main_run: Path,
    guide_path: Path,
    source: str | None = None,
) -> list[str]:
    """Markdown table: the main run's actor against the guide, setting by setting, on the
    seeds both robustness JSONs share (`make main-robustness`, `make guide-eval`); a note
    when either is missing or their seeds differ. `actor` and `guide` map setting labels
    to results (`pegrl.report.data.read_settings`); `source` is the policy the actor's
    JSON names."""
    if "none" not in actor or "none" not in guide:
        return [f"{NOT_RUN} (needs `{main_run}/robustness/actor.json` and `{guide_path}`)"]
    a0, g0 = actor["none"], guide["none"]
    if (a0["seed"], a0["episodes"]) != (g0["seed"], g0["episodes"]):
        return [f"{NOT_RUN}: actor and guide were evaluated on different seeds"]
    lines = [
        f"`{main_run}` ({f'policy `{source}`, ' if source else ''}deterministic actor) "
        f"and the guide on the same {a0['episodes']} "
        f"seeds from {a0['seed']}; steps ratio = actor / guide mean steps (paper: about "
        "0.25, a quarter of the guide's).",
        "",
        "| setting | actor success | guide success | actor steps | guide steps | steps ratio "
        "| actor peak / RMS \\|F\\| (N) | guide peak / RMS \\|F\\| (N) |",
        "|---|---|---|---|---|---|---|---|",
    ]

    def steps(r: dict[str, Any]) -> str:
        return "-" if r.get("mean_steps") is None else f"{r['mean_steps']:.1f}"

    for label, a in actor.items():
        g = guide.get(label)
        if g is None:
            continue
        ratio = (
            f"{a['mean_steps'] / g['mean_steps']:.2f}"
            if a.get("mean_steps") and g.get("mean_steps")
            else "-"
        )
        lines.append(
            f"| {label} | {100 * a['success_rate']:.0f}% | {100 * g['success_rate']:.0f}% "
            f"| {steps(a)} | {steps(g)} | {ratio} "
            f"| {a['peak_force_n']:.1f} / {a['rms_force_n']:.2f} "
            f"| {g['peak_force_n']:.1f} / {g['rms_force_n']:.2f} |"
        )
    return lines


def comparison_section(lines: list[str]) -> list[str]:
    """The learned insertion policy against the guide (`comparison_lines`)."""
    return ["## Learned insertion policy against the guide", "", *lines, ""]


def discussion_section(source: str, text: str) -> list[str]:
    """Why pegrl disagrees where it does: written by people from the measured runs, quoted
    from `source`."""
    return ["## Discussion", "", f"From `{source}`:", "", text.strip(), ""]


def commands_section(
    runs_dir: Path, planned: Sequence[PlannedRun], launched: Sequence[Any]
) -> list[str]:
    """The commands that reproduce the runs (`make` targets, then one `pegrl train` per
    planned run) and, when the driver logged any, the commands it launched."""
    lines = [
        "make ablations    # pegrl ablations --seeds "
        + " ".join(map(str, DEFAULT_SEEDS))
        + " (runs in results/ are skipped)",
        "make guide-eval   # pegrl eval recipes/paper/insert.yaml --guide --out runs/guide-insert",
        "make robustness   # pegrl eval runs/abl-full-s<seed> --noise ... (each finished seed)",
        "make report       # pegrl report",
        "",
        "# per run, as `make ablations` launches them (fresh runs; interrupted ones resume",
        "# with `pegrl train --resume runs/<name>`):",
    ]
    for p in planned:
        recipe = f"recipes/ablations/{p.variant}.yaml"
        lines.append(f"pegrl train {recipe} seed={p.seed} name={p.name} --runs-dir {runs_dir}")
    md = ["## Commands", "", "```", *lines, "```", ""]
    log = [
        f"{rec.get('started', '?')}  {rec.get('command')}  -> exit "
        f"{rec.get('returncode')} after {rec.get('wall_s')} s"
        for rec in launched
        if rec.get("event") == "run"
    ]
    if log:
        md += [f"Launched by the driver (`{LOG_NAME}`):", "", "```", *log, "```", ""]
    return md


def budget_section(budgets: dict[tuple[Any, ...], list[str]]) -> list[str]:
    """One line per distinct budget the runs were trained with; nothing without any."""
    if not budgets:
        return []
    lines = [
        "- "
        + ", ".join(f"`{k}={v}`" for k, v in zip(BUDGET_KEYS, values, strict=True))
        + f": {len(names)} run(s) ({', '.join(names)})"
        for values, names in budgets.items()
    ]
    return [
        "## Budget",
        "",
        "What the runs were trained with (their `config.yaml`):",
        "",
        *lines,
        "",
    ]


def machine_line(m: dict[str, Any]) -> str:
    """One machine (`pegrl.experiments.ablations.machine_info`) on one line."""
    parts = [f"{m.get('cpu')} ({m.get('cpus')} CPUs)", str(m.get("os"))]
    parts.append(f"Python {m.get('python')}, torch {m.get('torch', '?')}")
    if m.get("cuda"):
        parts.append(f"GPU {m['cuda']}")
    return f"`{m.get('host')}`: " + "; ".join(parts)


def machine_section(launched: Sequence[Any], here: dict[str, Any]) -> list[str]:
    """The distinct machines the driver trained on (from its log) and the one building the
    report."""
    machines: list[dict[str, Any]] = []
    for rec in launched:
        if rec.get("event") == "session-start" and rec.get("machine") not in machines:
            machines.append(rec["machine"])
    md = ["## Machine", ""]
    if machines:
        md += ["Training runs:", *[f"- {machine_line(m)}" for m in machines], ""]
    else:
        md += [f"Training runs: no driver log (`{LOG_NAME}`), machine not recorded.", ""]
    return [*md, f"Report built on: {machine_line(here)}", ""]
