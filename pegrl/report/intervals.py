"""Intervals and comparisons that decide a claim only where the data can: a bootstrap
interval of a ratio of means, the verdict of an interval against a band, and whether one
group of seeds lies clearly above another.

Every function here is deterministic: the bootstrap draws from a fixed seed, so two builds
of the report from the same results give the same verdict.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pegrl.report.evidence import DOES_NOT_HOLD, HOLDS, INCONCLUSIVE

CI_LEVEL = 0.95
"""The confidence level of the report's intervals."""
BOOTSTRAP_DRAWS = 10_000
"""Bootstrap resamples per interval. On the committed results' three traced episodes a
side the bounds move by up to 0.05 between draw seeds (0-4), and no peak verdict changes
over seeds 0-19; the fixed `BOOTSTRAP_SEED` makes each build give the same bounds."""
BOOTSTRAP_SEED = 0
"""The seed of the bootstrap's generator: fixed, so the report is reproducible."""
SEPARATION_ALPHA = 0.05
"""The largest chance, with no difference between two groups of seeds, of every value of
one lying above every value of the other that `separated_above` accepts."""


@dataclass(frozen=True)
class RatioInterval:
    """A ratio of two means and its bootstrap interval."""

    ratio: float
    """mean(numerator values) / mean(denominator values)."""
    low: float
    high: float
    n_num: int
    n_den: int
    level: float = CI_LEVEL

    def text(self, fmt: str = ".2f") -> str:
        """`x1.05 (95% CI 0.80-1.40)`."""
        return (
            f"x{self.ratio:{fmt}} ({100 * self.level:.0f}% CI {self.low:{fmt}}-{self.high:{fmt}})"
        )


def bootstrap_ratio_ci(
    num: Sequence[float],
    den: Sequence[float],
    level: float = CI_LEVEL,
    draws: int = BOOTSTRAP_DRAWS,
    seed: int = BOOTSTRAP_SEED,
) -> RatioInterval:
    """The ratio of means mean(num) / mean(den) and its percentile bootstrap interval.

    Each draw resamples `num` and `den` independently with replacement (each to its own
    size: the two groups are separate episodes, not pairs) and takes the ratio of the
    resampled means; the interval is the (1 - level) / 2 and (1 + level) / 2 quantiles of
    the `draws` ratios. Every resampled mean lies between its sample's minimum and maximum,
    so the interval lies within [min(num) / max(den), max(num) / min(den)]. Raises
    ValueError without values or with a denominator value <= 0 (a resampled mean of 0)."""
    a, b = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
    if a.size == 0 or b.size == 0:
        raise ValueError("a ratio of means needs values on both sides")
    if not (np.isfinite(a).all() and np.isfinite(b).all()) or b.min() <= 0:
        raise ValueError("a ratio of means needs finite values and a positive denominator")
    rng = np.random.default_rng(seed)
    ma = a[rng.integers(0, a.size, size=(draws, a.size))].mean(axis=1)
    mb = b[rng.integers(0, b.size, size=(draws, b.size))].mean(axis=1)
    low, high = np.quantile(ma / mb, [(1 - level) / 2, (1 + level) / 2])
    return RatioInterval(float(a.mean() / b.mean()), float(low), float(high), a.size, b.size, level)


def band_verdict(low: float, high: float, tol: float, centre: float = 1.0) -> str:
    """The verdict of an interval [low, high] on "the value is within centre ± tol":
    "holds" if the whole interval lies in the band (bounds included), "does not hold" if
    the whole interval lies outside it (above or below), "inconclusive" otherwise."""
    lo_band, hi_band = centre - tol, centre + tol
    if lo_band <= low and high <= hi_band:
        return HOLDS
    if high < lo_band or low > hi_band:
        return DOES_NOT_HOLD
    return INCONCLUSIVE


def can_separate(m: int, n: int, alpha: float = SEPARATION_ALPHA) -> bool:
    """Whether m values against n can be told apart by `separated_above` at all: complete
    separation's chance 1 / C(m + n, m) with no difference is at most `alpha`."""
    return m > 0 and n > 0 and 1 / math.comb(m + n, m) <= alpha


def separated_above(
    high: Sequence[float], low: Sequence[float], alpha: float = SEPARATION_ALPHA
) -> bool:
    """Whether the values `high` lie clearly above the values `low`: every value of `high`
    above every value of `low`, with enough of each that this is unlikely by chance. With
    no difference between the groups (exchangeable values, no ties) every split of the
    m + n values is equally likely, so complete separation has chance 1 / C(m + n, m) (a
    one-sided exact rank test at its most extreme); it must be at most `alpha`: 3 seeds
    against 3 give 1/20 = 0.05, 2 against 3 only 1/10."""
    return can_separate(len(high), len(low), alpha) and min(high) > max(low)
