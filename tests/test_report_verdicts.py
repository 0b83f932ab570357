"""The verdicts that must tell a claim from its alternative (issue 35, item 6): strict
no-guidance against the variant that differs from it in guidance alone, and the noise
claim's peak decided on a bootstrap interval of per-episode peaks. Every expected number
is worked out by hand in the comments."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from pegrl.experiments.ablations import VARIANTS
from pegrl.report.claims import CLAIMS, NoGuidanceFewCompletions
from pegrl.report.data import (
    COMPLETIONS_KEY,
    CURVES,
    TRACE_COLUMNS,
    Budget,
    RecipeBudget,
    RobustnessResult,
    Run,
)
from pegrl.report.evidence import DOES_NOT_HOLD, HOLDS, INCONCLUSIVE, Evidence
from pegrl.report.intervals import (
    band_verdict,
    bootstrap_ratio_ci,
    can_separate,
    separated_above,
)
from pegrl.report.noise import NoiseClaim, trace_peak

RECIPE = RecipeBudget(36_000, 1024)
AT_BUDGET = Budget(frames=36_000, total_frames=36_000, batch_size=1024, eval_episodes=100)
TEST_STEPS = (5_000, 10_000, 15_000, 20_000, 25_000, 36_000)
"""Five annealing tests in the 25,000-step window, one after it."""


def _run(variant: str, seed: int, rates: list[float]) -> Run:
    """A run at the recipe's budget whose tests at `TEST_STEPS` complete `rates` of their
    10 episodes."""
    x = np.array(TEST_STEPS, dtype=float)
    y = np.array(rates, dtype=float)
    curves = {key: (x, y) for key, _ in CURVES.values()}
    curves[COMPLETIONS_KEY] = (x, 10 * y)
    final = {"success_rate": 0.0, "frames": 36_000, "episodes": 100}
    return Run(variant, seed, Path(f"abl-{variant}-s{seed}"), curves, final, 36_000, AT_BUDGET)


def _evidence(runs: dict[str, list[Run]], robustness: list[RobustnessResult] = ()) -> Evidence:
    every = {v: runs.get(v, []) for v in VARIANTS}
    return Evidence(every, None, list(robustness), {}, dict.fromkeys(VARIANTS, RECIPE))


def _rates(window_rate: float) -> list[float]:
    """Test rates whose window mean (5 tests <= 25,000) is `window_rate`: the first test
    carries it all (the pretrained actor), the test after the window completes nothing."""
    return [5 * window_rate, 0.0, 0.0, 0.0, 0.0, 0.0]


STRICT = NoGuidanceFewCompletions("no-guidance-strict", control="paper-actor-loss")


def _strict_row(strict: list[float], control: list[float]):
    runs = {
        "no-guidance-strict": [
            _run("no-guidance-strict", s, _rates(r)) for s, r in enumerate(strict)
        ],
        "paper-actor-loss": [
            _run("paper-actor-loss", s, [r] * len(TEST_STEPS)) for s, r in enumerate(control)
        ],
    }
    return STRICT.measure(_evidence(runs))


# ---- (a) strict no-guidance against the variant with guidance, otherwise the same ----------


def test_no_guidance_is_inconclusive_when_the_variant_with_guidance_scores_the_same():
    # strict: 0.1 at the first of 5 window tests -> 2.0 % a seed; with guidance: 2.0, 2.0
    # and 3.0 % (as abl-paper-actor-loss's 2.1 / 2.1 / 2.8 %): also under 10 %, so "only a
    # few" is what the two share (no anchor), not what guidance removes
    row = _strict_row([0.02, 0.02, 0.02], [0.02, 0.02, 0.03])
    assert row.holds == INCONCLUSIVE and row.was == HOLDS
    assert row.measured.startswith("2.0 ± 0.0 % (n=3) of test episodes")
    assert "(2.0 / 2.0 / 2.0 %)" in row.measured
    assert "(`paper-actor-loss`): 2.0 / 2.0 / 3.0 %" in row.measured
    assert row.why == (
        "the same without the anchor with guidance (`paper-actor-loss`: 2.0 / 2.0 / 3.0 %, "
        "also < 10%); this budget cannot isolate guidance"
    )
    assert row.markdown().count("| inconclusive: the same without the anchor") == 1
    assert row.markdown().endswith("(was: holds) | not run |")
    assert (
        row.budget.startswith("no-guidance-strict: 3 seed(s)")
        and "paper-actor-loss: 3" in row.budget
    )


def test_no_guidance_holds_when_the_variant_with_guidance_is_clearly_higher():
    # 50 / 60 / 70 % against 2 / 2 / 2 %: mean 60 % >= 10 %, every seed above every seed
    # (by chance 1 in C(6, 3) = 20 with no difference)
    row = _strict_row([0.02, 0.02, 0.02], [0.5, 0.6, 0.7])
    assert row.holds == HOLDS and row.was == HOLDS and row.why == ""
    assert "(`paper-actor-loss`): 50.0 / 60.0 / 70.0 %" in row.measured


@pytest.mark.parametrize(
    ("control", "why"),
    [
        # mean (1 + 50 + 60) / 3 = 37 % >= 10 %, but its 1 % seed is below the 2 % here
        ([0.01, 0.5, 0.6], "not clearly higher: not every seed above every seed here"),
        # two seeds against three separate by chance 1 in C(5, 2) = 10 > 0.05
        ([0.5, 0.6], "not clearly higher: 2 against 3 seed(s), too few to tell apart"),
        ([], "`paper-actor-loss` not run: guidance cannot be isolated"),
    ],
)
def test_no_guidance_is_inconclusive_unless_the_comparison_separates(control, why):
    row = _strict_row([0.02, 0.02, 0.02], control)
    assert row.holds == INCONCLUSIVE and row.was == HOLDS and why in row.why


def test_no_guidance_that_completes_often_does_not_hold_whatever_the_comparison():
    # 30 % a seed >= 10 %: "only a few" is refuted without looking at the other variant
    row = _strict_row([0.3, 0.3, 0.3], [0.5, 0.6, 0.7])
    assert row.holds == DOES_NOT_HOLD and row.was == DOES_NOT_HOLD


def test_the_strict_row_compares_the_variant_that_differs_in_guidance_alone():
    strict = next(c for c in CLAIMS if c.id == "no-guidance-strict-few")
    assert strict.variants == ("no-guidance-strict", "paper-actor-loss")
    # the two recipes differ in epsilon alone (0 against the paper recipe's)
    recipes = Path(__file__).resolve().parents[1] / "recipes" / "ablations"
    assert "guide_bc: false" in (recipes / "paper-actor-loss.yaml").read_text()
    text = (recipes / "no-guidance-strict.yaml").read_text()
    assert "guide_bc: false" in text and "epsilon: 0.0" in text


# ---- (b) the bootstrap interval and the band verdict --------------------------------------


def test_bootstrap_interval_of_a_two_value_sample_by_hand():
    # den is constant (mean 2); num [1, 3] resamples to the means 1, 2, 2, 3 with chance
    # 1/4, 1/2, 1/4: the ratio is 0.5, 1 or 1.5, and the 2.5 % and 97.5 % quantiles of
    # 10,000 draws (about 2,500 at each end) are 0.5 and 1.5 exactly
    ci = bootstrap_ratio_ci([1.0, 3.0], [2.0, 2.0])
    assert (ci.ratio, ci.low, ci.high) == (1.0, 0.5, 1.5)
    assert (ci.n_num, ci.n_den, ci.level) == (2, 2, 0.95)
    assert ci.text() == "x1.00 (95% CI 0.50-1.50)"
    assert band_verdict(ci.low, ci.high, 0.25) == INCONCLUSIVE


def test_bootstrap_interval_of_three_values_is_their_range():
    # num [1, 2, 3] over a constant 2: the resampled mean is 1 (all three draws the 1) with
    # chance 1/27 = 3.7 % > 2.5 %, and 3 likewise, so the interval is [1/2, 3/2] exactly:
    # three episodes a side give an interval as wide as their spread
    ci = bootstrap_ratio_ci([1.0, 2.0, 3.0], [2.0, 2.0, 2.0])
    assert (ci.ratio, ci.low, ci.high) == (1.0, 0.5, 1.5)


def test_bootstrap_is_deterministic_and_bounded_by_the_extremes():
    num, den = [10.0, 11.0, 14.0, 9.0], [12.0, 10.0, 11.0]
    a, b = bootstrap_ratio_ci(num, den), bootstrap_ratio_ci(num, den)
    assert a == b  # seeded: the same interval every build
    assert a.ratio == pytest.approx(11.0 / 11.0)
    # every resampled mean lies in [min, max] of its sample
    assert 9.0 / 12.0 <= a.low < a.ratio < a.high <= 14.0 / 10.0
    c = bootstrap_ratio_ci(num, den, seed=1)
    assert abs(c.low - a.low) < 0.02 and abs(c.high - a.high) < 0.02
    with pytest.raises(ValueError):
        bootstrap_ratio_ci([1.0], [])
    with pytest.raises(ValueError):
        bootstrap_ratio_ci([1.0], [0.0, 1.0])


@pytest.mark.parametrize(
    ("num", "den", "verdict"),
    [
        # each resampled ratio lies in [0.9, 1.1], inside 1 ± 0.25
        ([1.0, 1.1, 0.9, 1.0], [1.0, 1.0, 1.0, 1.0], HOLDS),
        # in [1.8, 2.2]: wholly above 1.25
        ([2.0, 2.2, 1.8], [1.0, 1.0, 1.0], DOES_NOT_HOLD),
        # in [0.5, 0.6]: wholly below 0.75
        ([0.5, 0.6, 0.55], [1.0, 1.0, 1.0], DOES_NOT_HOLD),
        # [0.5, 1.5] (above): across both bounds
        ([1.0, 3.0], [2.0, 2.0], INCONCLUSIVE),
    ],
)
def test_peak_ratio_verdict_from_per_episode_values(num, den, verdict):
    ci = bootstrap_ratio_ci(num, den)
    assert band_verdict(ci.low, ci.high, 0.25) == verdict


def test_band_verdict_bounds():
    assert band_verdict(0.75, 1.25, 0.25) == HOLDS  # the band's bounds count as inside
    assert band_verdict(1.25, 2.0, 0.25) == INCONCLUSIVE  # touches the band
    assert band_verdict(1.26, 2.0, 0.25) == DOES_NOT_HOLD
    assert band_verdict(0.1, 0.74, 0.25) == DOES_NOT_HOLD
    assert band_verdict(0.7, 1.1, 0.25) == INCONCLUSIVE


def test_separation_needs_enough_seeds_and_no_overlap():
    assert can_separate(3, 3) and not can_separate(2, 3) and can_separate(1, 19)
    assert separated_above([0.5, 0.6, 0.7], [0.02, 0.02, 0.02])
    assert not separated_above([0.5, 0.6], [0.02, 0.02, 0.02])  # 1/10 > 0.05
    assert not separated_above([0.02, 0.6, 0.7], [0.02, 0.02, 0.02])  # a tie is no separation
    assert not separated_above([], [0.1])


# ---- the noise claim end to end, on force traces ------------------------------------------


def _trace(path: Path, peak: float) -> None:
    """A two-step force trace whose largest |F| is `peak` (a 3-4-5 triangle at the peak)."""
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(TRACE_COLUMNS)
        w.writerow([1, 0.005, 0.0, 0.0, peak / 2, 28.0])
        w.writerow([2, 0.01, 0.6 * peak, 0.0, 0.8 * peak, 27.9])


def _robustness(tmp_path: Path, quiet: list[float], noisy: list[float], success: float = 1.0):
    """One robustness result per seed: `none` and `gaussian-ft-1` with traced peaks `quiet`
    and `noisy`, maxima 40 and 42 N (the earlier criterion's 1.05), fluctuation x1.5."""
    out = []
    for seed, (q, n) in enumerate(zip(quiet, noisy, strict=True)):
        folder = tmp_path / f"s{seed}"
        folder.mkdir()
        _trace(folder / "actor-none.csv", q)
        _trace(folder / "actor-noisy.csv", n)
        common = {"episodes": 20, "trace_success": True}
        settings = [
            {"setting": "none", "success_rate": 1.0, "peak_force_n": 40.0,
             "force_fluctuation_n": 2.0, "trace": "actor-none.csv", **common},
            {"setting": "gaussian-ft-1", "success_rate": success, "peak_force_n": 42.0,
             "force_fluctuation_n": 3.0, "trace": "actor-noisy.csv", **common},
        ]  # fmt: skip
        out.append(RobustnessResult(seed, folder, {"settings": settings}))
    return out


def _noise_row(tmp_path: Path, quiet, noisy, success: float = 1.0):
    full = [_run("full", s, [1.0] * len(TEST_STEPS)) for s in range(len(quiet))]
    ev = _evidence({"full": full}, _robustness(tmp_path, quiet, noisy, success))
    return NoiseClaim("gaussian-ft-1").measure(ev)


def test_trace_peak_is_the_largest_force_norm(tmp_path: Path):
    _trace(tmp_path / "t.csv", 25.0)  # |(15, 0, 20)| = 25 > |(0, 0, 12.5)|
    assert trace_peak(tmp_path / "t.csv") == pytest.approx(25.0)
    assert trace_peak(tmp_path / "missing.csv") is None


@pytest.mark.parametrize(
    ("noisy", "verdict", "ci"),
    [
        # 10, 11, 9 over 10, 10, 10: ratio 1.00, every resampled mean in [9, 11]
        ([10.0, 11.0, 9.0], HOLDS, None),
        # 20, 22, 18: in [1.8, 2.2], wholly above 1.25
        ([20.0, 22.0, 18.0], DOES_NOT_HOLD, None),
        # 5, 10, 15: the range [0.5, 1.5] (see the three-value test above)
        ([5.0, 10.0, 15.0], INCONCLUSIVE, "x1.00 (95% CI 0.50-1.50) over 3 / 3 traced"),
    ],
)
def test_noise_claim_decides_the_peak_on_the_traced_episodes(tmp_path, noisy, verdict, ci):
    row = _noise_row(tmp_path, [10.0, 10.0, 10.0], noisy)
    assert row.holds == verdict
    # the earlier criterion: the maxima's ratio 42 / 40 = 1.05 in every seed, within 1 ± 0.25
    assert row.was == HOLDS and "peak of the maxima x1.05 ± 0.00 (n=3)" in row.measured
    assert "fluctuation x1.50 ± 0.00 (n=3)" in row.measured
    if ci is not None:
        assert ci in row.measured
        assert row.why == "the peak ratio's CI 0.50-1.50 crosses 0.75 or 1.25"
    assert f"| {verdict}" in row.markdown() and "(was: holds)" in row.markdown()


def test_noise_claim_fails_on_success_whatever_the_peak(tmp_path: Path):
    # the peak would hold (as above), but 80 % success < 90 %
    row = _noise_row(tmp_path, [10.0, 10.0, 10.0], [10.0, 11.0, 9.0], success=0.8)
    assert row.holds == DOES_NOT_HOLD and row.why == "success < 90%" and row.was == DOES_NOT_HOLD


def test_noise_claim_without_traces_is_inconclusive(tmp_path: Path):
    results = _robustness(tmp_path, [10.0, 10.0, 10.0], [10.0, 11.0, 9.0])
    for r in results:
        for s in r.settings:
            del s["trace"]
    full = [_run("full", s, [1.0] * len(TEST_STEPS)) for s in range(3)]
    row = NoiseClaim("gaussian-ft-1").measure(_evidence({"full": full}, results))
    assert row.holds == INCONCLUSIVE and row.why == "fewer than 3 per-episode peaks a side"
    assert "peak: 0 / 0 traced episodes (< 3), no interval" in row.measured


def test_stored_per_episode_peaks_win_over_the_traces(tmp_path: Path):
    """Evaluations since 2026-12-24 store every episode's peak: the interval is built on
    all of them (here 2 seeds x 3 episodes a side), not on the one traced episode each."""
    results = _robustness(tmp_path, [99.0, 99.0], [1.0, 1.0])  # traces that would say x0.01
    for r, (quiet, noisy) in zip(results, [([10.0, 10.0, 10.0], [10.0, 11.0, 9.0])] * 2,
                                 strict=True):  # fmt: skip
        by = {s["setting"]: s for s in r.settings}
        by["none"]["episode_peak_force_n"] = quiet
        by["gaussian-ft-1"]["episode_peak_force_n"] = noisy
    full = [_run("full", s, [1.0] * len(TEST_STEPS)) for s in range(2)]
    row = NoiseClaim("gaussian-ft-1").measure(_evidence({"full": full}, results))
    # 6 values a side, every resampled noisy mean in [9, 11] over a quiet mean of 10
    assert row.holds == HOLDS
    assert "over 6 / 6 episodes (noise / none)" in row.measured
