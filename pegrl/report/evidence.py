"""What a claim of the report reads and gives: the runs and results it is measured on
(`Evidence`), the row it adds to the claims table (`ClaimRow`) and the interface every claim
implements (`Claim`, `pegrl.report.claims`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass, field

from pegrl.report.data import RecipeBudget, RobustnessResult, Run
from pegrl.report.stats import (
    NOT_RUN,
    REDUCED,
    budget_text,
    shortfall,
)

HOLDS = "holds"

DOES_NOT_HOLD = "does not hold"

INCONCLUSIVE = "inconclusive"
"""The verdict of a claim whose runs are at the budget but whose measure cannot tell the
paper's statement from its alternative (an interval across the criterion's bound, or a
comparison that cannot isolate the cause): neither holds nor fails to hold."""

DECIDED = (HOLDS, DOES_NOT_HOLD, INCONCLUSIVE)
"""The verdicts measured on runs at their budget (anything else: not run, n/a, reduced)."""


@dataclass
class ClaimRow:
    """One row of the claims table."""

    experiment: str
    claim: str
    paper: str
    measured: str
    criterion: str
    holds: str
    figure: str
    budget: str = NOT_RUN
    """The runs behind the row: seeds, training frames, batch, evaluation episodes."""
    why: str = ""
    """Why the verdict is what it is, where the measured cell does not say (e.g. what an
    "inconclusive" could not tell apart); empty: nothing to add."""
    was: str | None = None
    """The verdict the claim's earlier criterion gave on the same runs, shown beside the
    new one where a criterion was replaced (None: unchanged criterion)."""

    @property
    def verdict_cell(self) -> str:
        """The verdict as the table shows it: `verdict: why (was: old verdict)`."""
        cell = f"{self.holds}: {self.why}" if self.why else self.holds
        return cell if self.was is None else f"{cell} (was: {self.was})"

    def markdown(self) -> str:
        cells = [self.experiment, self.claim, self.paper, self.measured, self.budget]
        return "| " + " | ".join([*cells, self.criterion, self.verdict_cell, self.figure]) + " |"


@dataclass(frozen=True)
class Evidence:
    """What the claims are measured on, all read from the run folders."""

    runs: dict[str, list[Run]]
    """Ablation variant -> its runs, by seed (every variant present, maybe empty)."""
    guide_steps: float | None
    """The guide's mean steps to complete: None not evaluated, NaN never completed."""
    robustness: list[RobustnessResult]
    """The full method's robustness results, by seed."""
    figures: dict[str, str]
    """Figure key (a variant, or `forces-<setting>`) -> markdown link, for those drawn."""
    recipes: dict[str, RecipeBudget | None] = field(default_factory=dict)
    """Variant -> the budget its recipe sets (None or absent: no recipe to check against)."""

    def shortfalls(self, variants: tuple[str, ...]) -> list[str]:
        """`run: why` for every run of `variants` below its recipe's budget."""
        return [
            f"{r.name}: {'; '.join(why)}"
            for v in variants
            for r in self.runs[v]
            if (why := shortfall(r.budget, self.recipes.get(v)))
        ]

    def finished(self, variant: str) -> list[Run]:
        """The runs of `variant` with a final evaluation."""
        return [r for r in self.runs[variant] if r.final]

    def figure(self, key: str | None) -> str:
        """The link to figure `key`, "not run" when it was not drawn."""
        return NOT_RUN if key is None else self.figures.get(key, NOT_RUN)


def verdict(ok: bool | None) -> str:
    """The verdict cell: None (nothing measured) is "not run"."""
    return NOT_RUN if ok is None else (HOLDS if ok else DOES_NOT_HOLD)


class Claim(ABC):
    """One claim of the paper (method §7) and how pegrl decides it."""

    id: str
    """A short stable name."""
    experiment: str
    claim: str
    paper: str
    """The paper's value and figure."""
    criterion: str
    """The criterion pegrl applies, as the table states it."""
    figure_key: str | None
    """The figure the row links (see `Evidence.figures`); None links none."""
    variants: tuple[str, ...]
    """The variants whose runs the claim reads (their budget decides whether it may hold)."""
    marks: tuple[tuple[int, str], ...] = ()
    """Training steps the paper's claim names, drawn on the figure `figure_key` as dotted
    lines (step, label)."""

    @abstractmethod
    def measure(self, ev: Evidence) -> ClaimRow:
        """The claim's row, measured on `ev`."""

    def row(
        self,
        ev: Evidence,
        measured: str,
        holds: str,
        short: Sequence[str] = (),
        *,
        why: str = "",
        was: str | None = None,
    ) -> ClaimRow:
        """The row with this claim's fixed cells and its runs' budget. A verdict measured on
        runs below their recipe's budget (or on `short`, the claim's own shortfalls)
        becomes "reduced budget": it can never hold, fail to hold or be inconclusive, and
        neither `why` nor the earlier criterion's verdict `was` (measured on the same runs,
        so reduced as well) is shown."""
        if holds in DECIDED and (list(short) or ev.shortfalls(self.variants)):
            holds, why, was = REDUCED, "", None
        budget = "; ".join(
            f"{v}: {budget_text(ev.runs[v])}" if len(self.variants) > 1 else budget_text(ev.runs[v])
            for v in self.variants
        )
        return ClaimRow(
            self.experiment,
            self.claim,
            self.paper,
            measured,
            self.criterion,
            holds,
            ev.figure(self.figure_key),
            budget or "-",
            why,
            was,
        )
