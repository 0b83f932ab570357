"""The paper's method §7 claims, one object each, measured on pegrl's runs.

A claim states the paper's qualitative result, the criterion pegrl applies to decide it
(its thresholds live on the claim), the variants whose runs it reads and how to measure it
from them. Every claim gives one row of the report's claims table, with the budget of
those runs (seeds, frames, batch, evaluation episodes); a claim without runs says "not
run", never a guess, and one whose runs are below their recipe's budget says "reduced
budget" instead of a verdict (`pegrl.report.stats.shortfall`).
`claims_for` lists them in the table's order: the fixed `CLAIMS`, then one noise claim
per noise setting found in the robustness results (`pegrl.report.noise`).
"""

from __future__ import annotations

import math

from pegrl.experiments.ablations import VARIANTS
from pegrl.report.evidence import HOLDS, INCONCLUSIVE, Claim, ClaimRow, Evidence, verdict
from pegrl.report.intervals import can_separate, separated_above
from pegrl.report.noise import noise_claims
from pegrl.report.stats import (
    NOT_RUN,
    early_steps,
    final_values,
    finite,
    first_completion_step,
    fmt_mean_sd,
    mean_sd,
    volatility,
    window_completion_rate,
    window_completion_rate_bound,
    window_completions,
)


class FullSuccess(Claim):
    """Fig. 4a: the full method's completion rate rises to 100%; decided on the final
    evaluation's success rate."""

    min_success = 0.95
    id = "full-success"
    experiment = "full method"
    claim = "completion rate rises to 100%"
    paper = "100% (Fig. 4a)"
    criterion = f"mean >= {100 * min_success:.0f}%"
    figure_key = "full"
    variants = ("full",)

    def measure(self, ev: Evidence) -> ClaimRow:
        succ = final_values(ev.finished("full"), "success_rate")
        m, _, n = mean_sd(succ)
        measured = (
            (fmt_mean_sd([100 * s for s in succ], ".1f", "%") + " final eval") if succ else NOT_RUN
        )
        return self.row(ev, measured, verdict(None if n == 0 else m >= self.min_success))


class FullStepsVsEarly(Claim):
    """Fig. 4c: steps to complete fall to half of early training's; the final evaluation's
    mean steps over those of the first annealing test that completed."""

    max_ratio = 0.6  # paper: "half" (0.5)
    id = "full-steps-vs-early"
    experiment = "full method"
    claim = "steps to complete fall to half of early training"
    paper = "x0.5 (Fig. 4c)"
    criterion = f"ratio <= {max_ratio}"
    figure_key = "full"
    variants = ("full",)

    def measure(self, ev: Evidence) -> ClaimRow:
        ratios = []
        for r in ev.finished("full"):
            late, early = r.final.get("mean_steps"), early_steps(r)
            if late is not None and math.isfinite(early) and early > 0:
                ratios.append(late / early)
        m, _, n = mean_sd(ratios)
        measured = (
            (fmt_mean_sd(ratios, ".2f") + " final / first completing test") if ratios else NOT_RUN
        )
        return self.row(ev, measured, verdict(None if n == 0 else m <= self.max_ratio))


class FullStepsVsGuide(Claim):
    """Fig. 4c: the learned policy needs a quarter of the guide alone's steps; the final
    evaluation's mean steps over the guide evaluation's."""

    max_ratio = 0.35  # paper: "a quarter" (0.25)
    id = "full-steps-vs-guide"
    experiment = "full method"
    claim = "steps to complete a quarter of the guide alone's"
    paper = "x0.25 (Fig. 4c)"
    criterion = f"ratio <= {max_ratio}"
    figure_key = "full"
    variants = ("full",)

    def measure(self, ev: Evidence) -> ClaimRow:
        ratios = []
        if ev.guide_steps is None:
            guide_txt = "; guide eval not run"
        elif not math.isfinite(ev.guide_steps):
            guide_txt = "; the guide completed no episode"
        else:
            guide_txt = f"; guide {ev.guide_steps:.1f} steps"
            ratios = [s / ev.guide_steps for s in final_values(ev.finished("full"), "mean_steps")]
        m, _, n = mean_sd(ratios)
        measured = (fmt_mean_sd(ratios, ".2f") + " final / guide" if n else NOT_RUN) + guide_txt
        return self.row(ev, measured, verdict(None if n == 0 else m <= self.max_ratio))


class NoNormretLaterFirstCompletion(Claim):
    """Fig. 5: without the normalised return the first completion comes later (the paper:
    at about 2,000 training steps), and training still ends at 100%."""

    id = "no-normret-first-completion"
    experiment = "without normalised return"
    claim = "first completion only at ~2,000 training steps, then 100%"
    paper = "~2,000 steps, then 100% (Fig. 5)"
    criterion = f"later than the full method, final >= {100 * FullSuccess.min_success:.0f}%"
    figure_key = "no-normret"
    variants = ("no-normret", "full")
    marks = ((2_000, "paper: first completion at ~2,000"),)

    def measure(self, ev: Evidence) -> ClaimRow:
        nn = ev.runs["no-normret"]
        first_nn = finite([first_completion_step(r) for r in nn])
        first_full = finite([first_completion_step(r) for r in ev.runs["full"]])
        succ_nn = final_values(ev.finished("no-normret"), "success_rate")
        ok = None
        if first_nn and succ_nn:
            later = not first_full or mean_sd(first_nn)[0] > mean_sd(first_full)[0]
            ok = later and mean_sd(succ_nn)[0] >= FullSuccess.min_success
        full_first_txt = fmt_mean_sd(first_full, ".0f") if first_full else NOT_RUN
        measured = (
            (
                f"first completion at {fmt_mean_sd(first_nn, '.0f')} steps "
                f"(full: {full_first_txt}); "
                f"final {fmt_mean_sd([100 * s for s in succ_nn], '.1f', '%')}"
            )
            if nn
            else NOT_RUN
        )
        return self.row(ev, measured, verdict(ok))


class NoNormretVolatile(Claim):
    """Fig. 5: without the normalised return the completion rate is more volatile; the
    mean test-to-test change of the completion rate against the full method's."""

    id = "no-normret-volatile"
    experiment = "without normalised return"
    claim = "more volatile"
    paper = "more volatile (Fig. 5)"
    criterion = "larger than the full method's"
    figure_key = "no-normret"
    variants = ("no-normret", "full")

    def measure(self, ev: Evidence) -> ClaimRow:
        vol_nn = finite([volatility(r) for r in ev.runs["no-normret"]])
        vol_full = finite([volatility(r) for r in ev.runs["full"]])
        ok = None if not (vol_nn and vol_full) else mean_sd(vol_nn)[0] > mean_sd(vol_full)[0]
        measured = (
            (
                "mean absolute test-to-test change of completion rate "
                f"{fmt_mean_sd(vol_nn, '.3f')} (full: {fmt_mean_sd(vol_full, '.3f')})"
            )
            if vol_nn
            else NOT_RUN
        )
        return self.row(ev, measured, verdict(ok))


def per_seed(values: list[float], fmt: str = ".1f", unit: str = "") -> str:
    """The values one by one, `2.1 / 2.1 / 2.8 %`, in seed order."""
    u = f" {unit}" if unit else ""
    return " / ".join(f"{v:{fmt}}" for v in values) + u


class NoGuidanceFewCompletions(Claim):
    """Fig. 6: without guidance only a few test episodes complete in the first 25,000
    training steps, measured on one of the two "without guidance" variants: `no-guidance`
    (epsilon 0, pegrl's guide anchor kept: the guide still pulls the actor on every update)
    or `no-guidance-strict` (epsilon 0 and no anchor: no online use of the guide, the
    paper's experiment). Runs stopped short of the window are measured on a lower bound of
    the window's rate, which can refute "only a few" but never confirm it (and, being
    below the budget, decides nothing).

    With a `control`, the variant that differs from this one in guidance alone, "only a
    few" is credited to the missing guidance only where the control learns: its mean rate
    in the window at least `max_rate` and every control seed above every seed here
    (`separated_above`: at least 3 seeds a side). Otherwise few completions here do not
    tell "no guidance, no learning" from what the two variants share (for
    `no-guidance-strict` against `paper-actor-loss`: no anchor), and the verdict is
    "inconclusive"; the verdict without the comparison is kept as the row's "was"."""

    window = 25_000
    max_rate = 0.1  # "only a few": under 10% of test episodes
    claim = f"only a few completions in {window:,} training steps"
    paper = "a few (Fig. 6)"
    criterion = f"< {100 * max_rate:.0f}% of test episodes"

    def __init__(self, variant: str, control: str | None = None) -> None:
        self.id = f"{variant}-few"
        self.variant = variant
        self.control = control
        self.experiment = VARIANTS[variant].title
        self.figure_key = variant
        self.variants = (variant,) if control is None else (variant, control)
        self.marks = ((self.window, f"paper's window: {self.window:,}"),)
        if control is not None:
            self.criterion = (
                f"< {100 * self.max_rate:.0f}% of test episodes, and with guidance "
                f"(`{control}`, otherwise the same) >= {100 * self.max_rate:.0f}% with every "
                "seed above every seed here (else inconclusive)"
            )

    def measure(self, ev: Evidence) -> ClaimRow:
        ng = ev.runs[self.variant]
        rates = finite([window_completion_rate(r, self.window) for r in ng])
        counts = finite([window_completions(r, self.window) for r in ng])
        m, _, n = mean_sd(rates)
        reached = max((r.max_step for r in ng), default=0)
        ok = None if n == 0 else m < self.max_rate
        if n:
            measured = (
                f"{fmt_mean_sd([100 * x for x in rates], '.1f', '%')} of test episodes, "
                f"{fmt_mean_sd(counts, '.1f')} completions"
            )
        elif ng:
            bounds = finite([window_completion_rate_bound(r, self.window) for r in ng])
            measured = f"{NOT_RUN} to {self.window:,} (runs reached {reached} steps)"
            if bounds:
                measured = (
                    f">= {fmt_mean_sd([100 * b for b in bounds], '.1f', '%')} of test episodes "
                    f"(lower bound: runs reached {reached} of {self.window:,} steps, later "
                    "tests counted as failures)"
                )
                if mean_sd(bounds)[0] >= self.max_rate:
                    ok = False
        else:
            measured = NOT_RUN
        if self.control is None:
            return self.row(ev, measured, verdict(ok))
        return self.against_control(ev, measured, rates, ok)

    def against_control(
        self, ev: Evidence, measured: str, rates: list[float], ok: bool | None
    ) -> ClaimRow:
        """The row decided against the `control` variant (see the class): "holds" only if
        the control clearly learns where this variant does not."""
        old = verdict(ok)
        ctrl = finite([window_completion_rate(r, self.window) for r in ev.runs[self.control]])
        pct, ctrl_pct = [100 * x for x in rates], [100 * x for x in ctrl]
        if rates:
            measured += f" ({per_seed(pct, '.1f', '%')})"
        ctrl_txt = per_seed(ctrl_pct, ".1f", "%") if ctrl else NOT_RUN
        measured += f"; with guidance, otherwise the same (`{self.control}`): {ctrl_txt}"
        if ok is not True:
            # "not run" or "does not hold" stand without the comparison
            return self.row(ev, measured, old, was=old)
        if not ctrl:
            why = f"`{self.control}` not run: guidance cannot be isolated"
            return self.row(ev, measured, INCONCLUSIVE, why=why, was=old)
        if mean_sd(ctrl)[0] >= self.max_rate and separated_above(ctrl, rates):
            return self.row(ev, measured, HOLDS, was=old)
        if mean_sd(ctrl)[0] < self.max_rate:
            why = (
                f"the same without the anchor with guidance (`{self.control}`: {ctrl_txt}, "
                f"also < {100 * self.max_rate:.0f}%); this budget cannot isolate guidance"
            )
        else:
            short = (
                "not every seed above every seed here"
                if can_separate(len(ctrl), len(rates))
                else f"{len(ctrl)} against {len(rates)} seed(s), too few to tell apart"
            )
            why = (
                f"with guidance (`{self.control}`: {ctrl_txt}) not clearly higher: {short}; "
                "guidance is not isolated"
            )
        return self.row(ev, measured, INCONCLUSIVE, why=why, was=old)


class NoPretrainNoCompletion(Claim):
    """Fig. 7: without pretraining no test episode completes within 16,000 training
    steps, in any seed."""

    window = 16_000
    id = "no-pretrain-none"
    experiment = "without pretraining"
    claim = f"no completion within {window:,} training steps"
    paper = "none (Fig. 7)"
    criterion = "0 completions in every seed"
    figure_key = "no-pretrain"
    variants = ("no-pretrain",)
    marks = ((window, f"paper's window: {window:,}"),)

    def measure(self, ev: Evidence) -> ClaimRow:
        npt = ev.runs["no-pretrain"]
        counts = finite([window_completions(r, self.window) for r in npt])
        reached = max((r.max_step for r in npt), default=0)
        measured = (
            f"{fmt_mean_sd(counts, '.1f')} completed test episodes (max {max(counts):.0f})"
            if counts
            else (f"{NOT_RUN} (runs reached {reached} steps)" if npt else NOT_RUN)
        )
        return self.row(ev, measured, verdict(None if not counts else max(counts) == 0))


class OwnAblation(Claim):
    """An ablation of pegrl's own, with no paper claim: its final success and steps are
    reported, nothing is decided."""

    paper = "-"
    criterion = "-"

    def __init__(self, variant: str, experiment: str, claim: str) -> None:
        self.id = variant
        self.variant = variant
        self.experiment = experiment
        self.claim = claim
        self.figure_key = variant
        self.variants = (variant,)

    def measure(self, ev: Evidence) -> ClaimRow:
        done = ev.finished(self.variant)
        succ = final_values(done, "success_rate")
        measured = (
            (
                f"final {fmt_mean_sd([100 * s for s in succ], '.1f', '%')}, steps "
                f"{fmt_mean_sd(final_values(done, 'mean_steps'), '.1f')}"
            )
            if succ
            else NOT_RUN
        )
        return self.row(ev, measured, "n/a" if succ else NOT_RUN)


CLAIMS: tuple[Claim, ...] = (
    FullSuccess(),
    FullStepsVsEarly(),
    FullStepsVsGuide(),
    NoNormretLaterFirstCompletion(),
    NoNormretVolatile(),
    NoGuidanceFewCompletions("no-guidance"),
    # strict (epsilon 0, no anchor) against the variant that differs in guidance alone
    # (epsilon 0.5, no anchor): the paper's no-guidance runs keep the pure TD3 loss too
    NoGuidanceFewCompletions("no-guidance-strict", control="paper-actor-loss"),
    NoPretrainNoCompletion(),
    OwnAblation("uniform-replay", "uniform replay", "(no paper claim: pegrl's own ablation)"),
    OwnAblation(
        "paper-actor-loss",
        "paper's actor loss",
        "(no paper claim: pegrl's TD3+BC guide anchor removed)",
    ),
)
"""The claims that do not depend on which noise settings were evaluated, in table order."""


def claim_marks() -> dict[str, list[tuple[int, str]]]:
    """Figure key -> the `marks` of the `CLAIMS` drawn on it."""
    out: dict[str, list[tuple[int, str]]] = {}
    for c in CLAIMS:
        if c.marks and c.figure_key is not None:
            out.setdefault(c.figure_key, []).extend(c.marks)
    return out


def claims_for(ev: Evidence) -> list[Claim]:
    """Every claim of the table, in order: `CLAIMS`, then one per noise setting."""
    return [*CLAIMS, *noise_claims(ev.robustness)]


def claim_rows(ev: Evidence) -> list[ClaimRow]:
    """The claims table's rows, measured on `ev`."""
    return [c.measure(ev) for c in claims_for(ev)]
