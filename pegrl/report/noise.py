"""The noise claims (method §7, the paper's Figs. 9, 10), one per noise setting of the full
method's robustness results.

"Peak force about unchanged" is decided on an interval, not on a mean of per-seed ratios:
the ratio of the mean per-episode peak |F| under noise to that without noise, pooled over
the seeds, with a seeded percentile bootstrap interval (`pegrl.report.intervals`). It holds
if the whole interval lies within 1 ± `NoiseClaim.peak_ratio_tol`, does not hold if the
whole interval lies outside, and is inconclusive otherwise. The robustness JSON stores each
setting's maximum over its episodes and, since 2026-12-24, each episode's peak
(`episode_peak_force_n`), which the interval uses where stored; in older files each
setting's force trace (`pegrl eval --noise` writes one episode's: the first successful
one, else the first) is an episode's step-mean contact force, so its largest |F| is that
episode's peak (`EpisodeRecord.peak_force_n`), one per seed and setting. The earlier
criterion (the mean over seeds of the ratio of the two settings' maxima within 1 ± 0.25)
is kept as the row's "was" verdict.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pegrl.report.data import MIN_EVAL_EPISODES, RobustnessResult, read_trace
from pegrl.report.evidence import DOES_NOT_HOLD, INCONCLUSIVE, Claim, ClaimRow, Evidence, verdict
from pegrl.report.intervals import RatioInterval, band_verdict, bootstrap_ratio_ci
from pegrl.report.stats import NOT_RUN, fmt_mean_sd, mean_sd

NOISE_CLAIM = "forces fluctuate more, peak about unchanged, task still completed"

BIAS_CLAIM = "(no paper claim: a constant bias, pegrl's own test)"

PAPER_NOISE_KINDS = ("gaussian", "uniform")
"""The noise kinds of the paper's noise claim (method §7: Gaussian and uniform)."""

MIN_PEAKS = 3
"""Fewest per-episode peaks on each side (with noise, without) for a peak-ratio interval:
with fewer a bootstrap interval says next to nothing about the spread."""


def paper_noise_setting(setting: str) -> bool:
    """Whether a noise setting's label (`kind-target-level`, several joined by `+`, as
    `pegrl eval --noise` names them) is one the paper's noise claim covers: every part
    Gaussian or uniform."""
    return all(part.split("-", 1)[0] in PAPER_NOISE_KINDS for part in setting.split("+"))


def trace_peak(path: Path) -> float | None:
    """The largest |F| (N) of a force-trace CSV: its episode's peak step-mean contact force;
    None without the file or without rows."""
    if not path.is_file():
        return None
    t = read_trace(path)
    if not all(k in t for k in ("fx_n", "fy_n", "fz_n")) or t["fx_n"].size == 0:
        return None
    norm = np.sqrt(t["fx_n"] ** 2 + t["fy_n"] ** 2 + t["fz_n"] ** 2)
    return float(norm.max()) if np.isfinite(norm).all() else None


def episode_peaks(result: RobustnessResult, setting: dict[str, Any]) -> list[float]:
    """The per-episode peak |F| (N) stored for one setting of one robustness result: every
    episode's (`episode_peak_force_n`, written by evaluations since 2026-12-24), else the
    peak of its force trace (one episode); [] without either."""
    stored = setting.get("episode_peak_force_n")
    if isinstance(stored, list) and stored:
        return [float(v) for v in stored]
    name = setting.get("trace")
    peak = None if not name else trace_peak(result.folder / str(name))
    return [] if peak is None else [peak]


def peak_interval(with_noise: list[float], without: list[float]) -> RatioInterval | None:
    """The ratio of the mean per-episode peak with noise to that without, and its bootstrap
    interval; None with fewer than `MIN_PEAKS` peaks on either side."""
    if min(len(with_noise), len(without)) < MIN_PEAKS:
        return None
    return bootstrap_ratio_ci(with_noise, without)


class NoiseClaim(Claim):
    """Figs. 9, 10: under noise on the control or the F/T readings the contact forces
    fluctuate more, their peak stays about the same and the task is still completed; one
    claim per noise setting, against the same runs' noise-free evaluation. Fluctuation and
    success: means over seeds of the per-seed ratio and rate; the peak: `peak_interval`
    against the band 1 ± `peak_ratio_tol` (`band_verdict`)."""

    peak_ratio_tol = 0.25  # "peak force about unchanged": within +-25%
    min_success = 0.9
    claim = NOISE_CLAIM
    paper = "Fig. 10 vs Fig. 9"
    criterion = (
        f"fluctuation ratio > 1, success >= {100 * min_success:.0f}%, 95% CI of the peak "
        f"ratio (mean per-episode peak force, noise / none) within 1 ± {peak_ratio_tol} "
        f"(wholly outside: does not hold; across 1 ± {peak_ratio_tol}: inconclusive)"
    )

    def __init__(self, setting: str) -> None:
        self.setting = setting
        self.id = f"noise-{setting}"
        self.experiment = f"noise {setting}"
        self.figure_key = f"forces-{setting}"
        self.variants = ("full",)
        self.in_paper = paper_noise_setting(setting)
        if not self.in_paper:
            # the paper's noise tests (method §7) are Gaussian and uniform; a constant bias
            # is pegrl's own test: its figures are reported, nothing is decided
            self.claim = BIAS_CLAIM
            self.paper = "-"
            self.criterion = "-"

    def old_verdict(self, fl: list[float], pk: list[float], sc: list[float]) -> str:
        """The earlier criterion's verdict: the mean over seeds of the ratio of the two
        settings' maxima within 1 ± `peak_ratio_tol`, as a point (no interval)."""
        if not (fl and pk and sc):
            return verdict(None)
        return verdict(
            mean_sd(fl)[0] > 1
            and abs(mean_sd(pk)[0] - 1) <= self.peak_ratio_tol
            and mean_sd(sc)[0] >= self.min_success
        )

    def measure(self, ev: Evidence) -> ClaimRow:
        fl, pk, sc, short, counts = [], [], [], [], []
        noisy, quiet = [], []
        stored = True  # every episode's peak stored (else the traces' one episode each)
        for result in ev.robustness:
            by = {s["setting"]: s for s in result.settings}
            if self.setting in by and "none" in by:
                base, s = by["none"], by[self.setting]
                episodes = min(base.get("episodes") or 0, s.get("episodes") or 0)
                counts.append(episodes)
                if episodes < MIN_EVAL_EPISODES:
                    short.append(f"seed {result.seed}: {episodes} < {MIN_EVAL_EPISODES} episodes")
                if base["force_fluctuation_n"] > 0:
                    fl.append(s["force_fluctuation_n"] / base["force_fluctuation_n"])
                if base["peak_force_n"] > 0:
                    pk.append(s["peak_force_n"] / base["peak_force_n"])
                sc.append(s["success_rate"])
                noisy += episode_peaks(result, s)
                quiet += episode_peaks(result, base)
                stored &= all("episode_peak_force_n" in x for x in (s, base))
        interval = peak_interval(noisy, quiet)
        which = "episodes" if stored and counts else "traced episodes"
        peak_txt = (
            f"peak {interval.text()} over {interval.n_num} / {interval.n_den} {which} "
            "(noise / none)"
            if interval is not None
            else f"peak: {len(noisy)} / {len(quiet)} {which} (< {MIN_PEAKS}), no interval"
        )
        measured = (
            f"fluctuation x{fmt_mean_sd(fl, '.2f')}, success "
            f"{fmt_mean_sd([100 * x for x in sc], '.1f', '%')}; {peak_txt}; earlier measure: "
            f"peak of the maxima x{fmt_mean_sd(pk, '.2f')}"
        )
        if counts:
            measured += f"; {min(counts)}-{max(counts)} episodes per setting"
        if not self.in_paper:
            return self.row(ev, measured, "n/a" if sc else NOT_RUN)
        holds, why = NOT_RUN, ""
        if fl and sc:
            failed = []
            if mean_sd(fl)[0] <= 1:
                failed.append("fluctuation ratio <= 1")
            if mean_sd(sc)[0] < self.min_success:
                failed.append(f"success < {100 * self.min_success:.0f}%")
            if failed:
                # a part other than the peak fails: the claim fails whatever the peak does
                holds, why = DOES_NOT_HOLD, ", ".join(failed)
            elif interval is None:
                holds, why = INCONCLUSIVE, f"fewer than {MIN_PEAKS} per-episode peaks a side"
            else:
                holds = band_verdict(interval.low, interval.high, self.peak_ratio_tol)
                if holds == INCONCLUSIVE:
                    lo, hi = 1 - self.peak_ratio_tol, 1 + self.peak_ratio_tol
                    why = (
                        f"the peak ratio's CI {interval.low:.2f}-{interval.high:.2f} crosses "
                        f"{lo:g} or {hi:g}"
                    )
        return self.row(ev, measured, holds, short, why=why, was=self.old_verdict(fl, pk, sc))


class NoiseNotRun(Claim):
    """The noise claims (Figs. 9, 10) while no robustness result exists."""

    id = "noise"
    experiment = "noise on control or F/T"
    claim = NOISE_CLAIM
    paper = "Figs. 9, 10"
    criterion = "-"
    figure_key = None
    variants = ("full",)

    def measure(self, ev: Evidence) -> ClaimRow:
        return self.row(ev, NOT_RUN, NOT_RUN)


def noise_settings(robustness: list[RobustnessResult]) -> list[str]:
    """The noise settings (all but `none`) of the robustness results, first seen first."""
    labels: list[str] = []
    for result in robustness:
        for s in result.settings:
            if s["setting"] != "none" and s["setting"] not in labels:
                labels.append(s["setting"])
    return labels


def noise_claims(robustness: list[RobustnessResult]) -> list[Claim]:
    """One `NoiseClaim` per noise setting, or `NoiseNotRun` without any."""
    claims: list[Claim] = [NoiseClaim(s) for s in noise_settings(robustness)]
    return claims or [NoiseNotRun()]
