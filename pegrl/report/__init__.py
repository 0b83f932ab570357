"""`pegrl report`: docs/report.md and docs/figures/*.png from existing runs (no training).

Inputs, all optional (whatever is missing is reported as "not run", never estimated), each
read from `results/` (the repository's finished runs, `pegrl.runs.results`) and else from `runs/`
(runs in progress):

- ablation runs `abl-<variant>-s<seed>/` (`pegrl ablations`): `config.yaml` (the budget:
  frames, batch), `metrics.csv` (the annealing tests' `eval/completion_rate`,
  `eval/mean_reward_per_step`, `eval/steps_to_complete`, `eval/completions` rows, x-axis
  `step` = training environment steps) and `final_eval.json` (success, steps, episodes);
- robustness results `abl-full-s<seed>/robustness/actor.json` and their force traces
  (`pegrl eval RUN --noise ...`);
- a guide evaluation JSON (default `guide-insert/robustness/guide.json`, written by
  `pegrl eval recipes/paper/insert.yaml --guide --out runs/guide-insert`; a `pegrl eval --json`
  output with a top-level `mean_steps` works too);
- `results/driver-log.jsonl` (the driver's sessions: machines, commands, wall times).

The claims table has one row per method §7 claim with the paper's figure, pegrl's measured
value (mean ± s.d. over seeds, n = seeds), the budget of the runs behind it, the criterion
applied and whether it holds; runs below their recipe's budget decide nothing ("reduced
budget").

Modules, in import order: `data` (reading run folders), `stats` (spreads and per-run
measures), `evidence` (what a claim reads and gives), `intervals` (bootstrap intervals and
the verdicts drawn from them), `noise` and `claims` (one object per claim), `figures` (the
PNGs, like the paper's), `markdown` (the sections), `build` (`build_report`, which ties
them together). A verdict is "holds", "does not hold", "inconclusive" (the runs are at
their budget but the measure cannot tell the claim from its alternative), "reduced
budget", "not run" or "n/a"; a row whose criterion was replaced shows the earlier one's
verdict beside it ("was: ...").
"""

from pegrl.report.build import ReportResult, build_report
from pegrl.report.evidence import DOES_NOT_HOLD, HOLDS, INCONCLUSIVE, ClaimRow
from pegrl.report.stats import NOT_RUN, REDUCED

__all__ = [
    "DOES_NOT_HOLD",
    "HOLDS",
    "INCONCLUSIVE",
    "NOT_RUN",
    "REDUCED",
    "ClaimRow",
    "ReportResult",
    "build_report",
]
