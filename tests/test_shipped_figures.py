"""The README's figures of the shipped insert policy are the committed results of that
policy (and of the paper guide on the same seeds), read from results/ here: a figure that
moves in results/ without the README, or a README that names another run, fails."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "results"
SHIPPED_RUN = yaml.safe_load((REPO / "models/insert/policy.yaml").read_text())["run"]


def _section(title: str) -> str:
    text = (REPO / "README.md").read_text()
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## )", text, re.M | re.S)
    assert match, f"README.md has no section {title!r}"
    return match.group(1)


def _bullet(label: str) -> str:
    lines = [line for line in _section("Shipped policies").splitlines() if line.startswith("- ")]
    found = [line for line in lines if line.startswith(f"- {label}:")]
    assert len(found) == 1, f"README's shipped policies list no single '{label}:' figure"
    return found[0]


def _grid(name: str) -> dict:
    return json.loads((RESULTS / "grids" / name / "grid.json").read_text())


def _cell(grid: dict, condition: str, controller: str) -> dict:
    (cond,) = [c for c in grid["conditions"] if c["name"] == condition]
    return cond["results"][controller]


def _numbers(line: str) -> list[float]:
    return [float(x) for x in re.findall(r"\d+(?:\.\d+)?", line.split(":", 1)[1])]


def _percent(rate: float) -> int:
    return round(100 * rate)


REPORTING = RESULTS / "reporting"
"""The shipped policy, its teacher and the paper guide on the reporting range (seeds
810000+ for the grids, 820000+ for the assemblies; docs/method.md, "Seed ranges")."""


def _reporting(name: str) -> dict:
    return json.loads((REPORTING / name / "grid.json").read_text())


@pytest.fixture(scope="module")
def shipped_grids() -> tuple[dict, dict]:
    """(the nominal grid of 200 episodes, the scene grid of 100 per row) of the shipped run
    and its teacher, on the reporting range."""
    nominal, rows = _reporting("shipped-nominal200-810000"), _reporting("shipped-scene-810000")
    for grid in (nominal, rows):
        assert grid["policy"]["run"] == SHIPPED_RUN and grid["seed"] == 810000
        assert grid["seed_range"] == "reporting"
    return nominal, rows


def test_nominal_steps_and_their_ratio_to_the_paper_guide(shipped_grids) -> None:
    nominal, _ = shipped_grids
    policy = _cell(nominal, "nominal", "policy")
    guide = _cell(_reporting("paper-nominal200-810000"), "nominal", "guide")
    assert nominal["episodes"] == 200
    wins, episodes, steps, ratio, guide_steps = _numbers(_bullet("nominal"))
    assert (wins, episodes) == (round(policy["success_rate"] * 200), 200)
    assert steps == round(policy["mean_steps"])
    assert guide_steps == round(guide["mean_steps"])
    assert ratio == round(policy["mean_steps"] / guide["mean_steps"], 2)


@pytest.mark.parametrize(
    ("label", "condition"),
    [("friction 0.3", "friction-0.3"), ("tilt 3 deg", "tilt-3deg"),
     ("clearance 0.0125 mm", "clearance-0.0125mm")],
)  # fmt: skip
def test_hard_rows_beside_the_teacher_and_the_paper_guide(
    shipped_grids, label: str, condition: str
) -> None:
    _, rows = shipped_grids
    shown_policy, shown_teacher, shown_guide = _numbers(_bullet(label))[-3:]
    assert shown_policy == _percent(_cell(rows, condition, "policy")["success_rate"])
    assert shown_teacher == _percent(_cell(rows, condition, "guide")["success_rate"])
    paper = _reporting("paper-scene-810000")
    assert shown_guide == _percent(_cell(paper, condition, "guide")["success_rate"])


def test_the_assembly_with_the_shipped_search_policy() -> None:
    ours = [
        json.loads((REPORTING / f"assembly-{name}-820000.json").read_text())
        for name in ("nominal", "friction0.3")
    ]
    for a in ours:
        assert a["policies"]["insert"]["run"] == SHIPPED_RUN
        assert a["policies"]["search"]["source"] == "models/search" and a["episodes"] == 200
        assert a["seed"] == 820000 and a["seed_range"] == "reporting"
    wins, episodes, _ = _numbers(_bullet("assembly with `models/search`"))
    assert (wins, episodes) == (200, 200)
    assert all(round(a["success_rate"] * 200) == 200 for a in ours)


def test_the_nominal_peak_force_beside_the_paper_guide(shipped_grids) -> None:
    nominal, _ = shipped_grids
    ours, guide = _numbers(_bullet("peak step-mean force"))
    assert ours == round(_cell(nominal, "nominal", "policy")["peak_force_n"], 1)
    paper = _reporting("paper-nominal200-810000")
    assert guide == round(_cell(paper, "nominal", "guide")["peak_force_n"], 1)


@pytest.fixture(scope="module")
def spent_grids() -> tuple[dict, dict]:
    """The same grids on seeds 500000+, where the recipe and the seed were chosen: the
    figures of docs/robustness.md's bar table, kept beside the reporting ones."""
    nominal, rows = _grid("tool75-a015-s1-nominal200"), _grid("tool75-a015-s1")
    for grid in (nominal, rows):
        assert grid["policy"]["run"] == SHIPPED_RUN and grid["seed"] == 500000
    return nominal, rows


@pytest.mark.parametrize(
    ("row", "condition"),
    [("nominal (200)", "nominal"), ("friction 0.3 (100)", "friction-0.3"),
     ("tilt 3 deg (100)", "tilt-3deg"), ("clearance 0.0125 mm (100)", "clearance-0.0125mm")],
)  # fmt: skip
def test_the_robustness_page_shows_the_reporting_range(shipped_grids, row, condition) -> None:
    """docs/robustness.md's re-measured table: the shipped policy and its teacher as their
    reporting-range grids have them."""
    nominal, rows = shipped_grids
    grid = nominal if condition == "nominal" else rows
    cells = _robustness_rows()[row]
    policy, teacher = (_cell(grid, condition, c)["success_rate"] for c in ("policy", "guide"))
    assert cells[0].startswith(f"**{_percent(policy)} %"), cells[0]
    assert cells[1].startswith(f"{_percent(teacher)} %"), cells[1]


def _robustness_rows() -> dict[str, list[str]]:
    """docs/robustness.md's bar table: first cell -> the other cells."""
    text = (REPO / "docs" / "robustness.md").read_text()
    rows = {}
    for line in text.splitlines():
        if line.startswith("| ") and not line.startswith("|---"):
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
            rows[cells[0]] = cells[1:]
    return rows


def _interval(cell: dict) -> str:
    def pct(x: float) -> str:
        return "100" if x == 1.0 else f"{100 * x:.1f}"

    return f"[{pct(cell['wilson_low'])}, {pct(cell['wilson_high'])}]"


@pytest.mark.parametrize(
    ("row", "grid", "condition", "with_interval"),
    [
        ("nominal, 200 episodes: >= 99 %, Wilson low >= 97 %", "tool75-a015-s1-nominal200",
         "nominal", True),
        ("friction 0.2 (100 episodes): >= 95 %", "tool75-a015-s1", "friction-0.2", False),
        ("friction 0.3: >= 95 %", "tool75-a015-s1", "friction-0.3", True),
        ("tilt 3 deg: >= 95 %", "tool75-a015-s1", "tilt-3deg", True),
        ("lateral 1.5 mm: >= 95 %", "tool75-a015-s1", "lateral-1.5mm", False),
        ("clearance 0.0125 mm: >= 95 %", "tool75-a015-s1", "clearance-0.0125mm", True),
    ],
)  # fmt: skip
def test_the_robustness_page_shows_the_shipped_policys_grid(
    spent_grids, row: str, grid: str, condition: str, with_interval: bool
) -> None:
    """The shipped policy's column of docs/robustness.md's bar table (success, and its
    Wilson interval where shown) is its committed grid's."""
    rows = _robustness_rows()
    assert row in rows, f"docs/robustness.md has no row {row!r}"
    cell = _cell(_grid(grid), condition, "policy")
    shown = f"**{_percent(cell['success_rate'])} %"
    if with_interval:
        shown += f" {_interval(cell)}"
    assert rows[row][0].startswith(shown + "**"), (rows[row][0], shown)


def test_the_robustness_page_shows_the_shipped_policys_nominal_steps_and_force(
    spent_grids,
) -> None:
    nominal, _ = spent_grids
    rows = _robustness_rows()
    policy = _cell(nominal, "nominal", "policy")
    guide = _cell(_grid("guide-paper-nominal200"), "nominal", "guide")
    ratio = policy["mean_steps"] / guide["mean_steps"]
    steps_row = rows["nominal: mean steps <= 0.6x the guide's (127)"]
    assert steps_row[0] == f"**{round(policy['mean_steps'])} ({ratio:.2f}x)**"
    assert steps_row[3] == f"{round(guide['mean_steps'])}"
    force_row = rows["nominal: peak step-mean \\|F\\| <= the guide's"]
    assert force_row[0].startswith(f"max **{policy['peak_force_n']:.1f} N**")
