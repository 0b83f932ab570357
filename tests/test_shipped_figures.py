"""The README's and docs/robustness.md's figures of the shipped insert policy are the
committed results of that policy (with its teacher, the paper guide and the feasibility
bound on the same seeds), read from results/reporting/ here: a figure that moves in results/
without the docs, or docs that name another run or another seed range, fail."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
REPORTING = REPO / "results" / "reporting"
"""The shipped policy and its companions on the reporting range (docs/method.md, "Seed
ranges"): the hard grid from 800000, nominal from 801000, the five seeds from 802000, the
assemblies from 803000."""
SHIPPED_RUN = yaml.safe_load((REPO / "models/insert/policy.yaml").read_text())["run"]
SEED_RUNS = [f"equi-s{seed}" for seed in range(5)]
OUT_OF_THE_BOX = {"friction 0.45": "friction-0.45", "tilt 4 deg": "tilt-4deg",
                  "clearance 0.005 mm": "clearance-5um"}  # fmt: skip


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


def _numbers(line: str) -> list[float]:
    return [float(x) for x in re.findall(r"\d+(?:\.\d+)?", line.split(":", 1)[1])]


def _grid(name: str, seed: int) -> dict:
    grid = json.loads((REPORTING / name / "grid.json").read_text())
    assert grid["seed"] == seed and grid["seed_range"] == "reporting", name
    return grid


def _cells(grid: dict, controller: str) -> dict[str, dict]:
    return {c["name"]: c["results"][controller] for c in grid["conditions"]}


def _wins(cell: dict) -> int:
    return round(cell["success_rate"] * cell["episodes"])


def _percent(cell: dict) -> int:
    return round(100 * cell["success_rate"])


@pytest.fixture(scope="module")
def hard() -> dict[str, dict[str, dict]]:
    """controller -> condition -> figures on the reporting hard grid."""
    ours = _grid("hard-800000", 800000)
    assert ours["policy"]["run"] == SHIPPED_RUN and ours["episodes"] == 100
    bound = _grid("hard-bound-800000", 800000)
    assert bound["episodes"] == 20
    return {
        "policy": _cells(ours, "policy"),
        "teacher": _cells(ours, "guide"),
        "paper": _cells(_grid("hard-paper-800000", 800000), "guide"),
        "bound": _cells(bound, "bound"),
    }


def test_nominal_steps_beside_the_paper_guide_and_the_teacher() -> None:
    ours = _grid("shipped-nominal200-801000", 801000)
    assert ours["policy"]["run"] == SHIPPED_RUN and ours["episodes"] == 200
    policy, teacher = (_cells(ours, c)["nominal"] for c in ("policy", "guide"))
    paper = _cells(_grid("paper-nominal200-801000", 801000), "guide")["nominal"]
    wins, episodes, steps, ratio, paper_steps, teacher_steps = _numbers(_bullet("nominal"))
    assert (wins, episodes) == (_wins(policy), 200)
    assert (steps, paper_steps, teacher_steps) == tuple(
        round(c["mean_steps"]) for c in (policy, paper, teacher)
    )
    assert ratio == round(policy["mean_steps"] / paper["mean_steps"], 2)
    peak, paper_peak = _numbers(_bullet("peak step-mean force"))
    assert (peak, paper_peak) == (round(policy["peak_force_n"], 1), round(paper["peak_force_n"], 1))


def test_the_hard_grid_totals(hard) -> None:
    shown = _numbers(_bullet("hard grid"))
    totals = [sum(_wins(c) for c in hard[k].values()) for k in ("policy", "teacher", "paper")]
    episodes = sum(c["episodes"] for c in hard["policy"].values())
    bound = sum(_wins(c) for c in hard["bound"].values())
    bound_episodes = sum(c["episodes"] for c in hard["bound"].values())
    assert shown == [totals[0], episodes, totals[1], totals[2], bound, bound_episodes]


def test_the_corners_of_the_training_box(hard) -> None:
    corners = [n for n in hard["policy"] if re.fullmatch(r"f[\d.]+-c\d+-t[\d.]+-l[\d.]+", n)]
    assert len(corners) == 16
    low, teacher_low = _numbers(_bullet("corners of the training box"))[-2:]
    assert low == min(_percent(hard["policy"][n]) for n in corners)
    assert teacher_low == min(_percent(hard["teacher"][n]) for n in corners)


@pytest.mark.parametrize(("label", "condition"), OUT_OF_THE_BOX.items())
def test_the_levels_out_of_the_box(hard, label: str, condition: str) -> None:
    line = _bullet("out of the box")
    match = re.search(rf"{re.escape(label)} (\d+) % \(teacher (\d+) %\)", line)
    assert match, (label, line)
    shown = tuple(map(int, match.groups()))
    assert shown == (_percent(hard["policy"][condition]), _percent(hard["teacher"][condition]))


def test_the_rigid_holder_beside_every_controller(hard) -> None:
    shown = _numbers(_bullet("rigid holder"))
    assert shown == [
        _percent(hard[k]["rigid-holder"]) for k in ("policy", "teacher", "paper", "bound")
    ]


def test_the_five_training_seeds() -> None:
    own, nominal = [], []
    for run in SEED_RUNS:
        cells = _cells(_grid(f"seeds/{run}", 802000), "policy")
        assert cells["own-scenes"]["episodes"] == cells["nominal"]["episodes"] == 200
        own.append(_wins(cells["own-scenes"]))
        nominal.append(_wins(cells["nominal"]))
    line = _bullet("five training seeds")

    def said(wins: list[int]) -> str:  # "a-b of 200", or "a of 200" where every seed has a
        return (
            f"{min(wins)} of 200" if min(wins) == max(wins) else f"{min(wins)}-{max(wins)} of 200"
        )

    assert f"{said(own)} of their own randomised scenes each, {said(nominal)} nominal" in line


def test_the_assemblies_with_the_shipped_search_policy() -> None:
    shown = _numbers(_bullet("assembly with `models/search`"))
    wins = []
    for name in ("nominal", "friction0.3-tilt3"):
        a = json.loads((REPORTING / f"assembly-{name}-803000.json").read_text())
        assert a["policies"]["insert"]["run"] == SHIPPED_RUN and a["episodes"] == 200
        assert a["policies"]["search"]["source"] == "models/search"
        assert a["seed"] == 803000 and a["seed_range"] == "reporting"
        wins.append(round(a["success_rate"] * 200))
    assert shown == [wins[0], 200, wins[1], 200, 0.3, 3]


def _robustness_rows() -> dict[str, list[str]]:
    """The table rows of docs/robustness.md's section "The shipped policy": first cell ->
    the other cells (the page's later sections hold older tables of the same rows)."""
    text = (REPO / "docs" / "robustness.md").read_text()
    match = re.search(r"^## The shipped policy .*?\n(.*?)(?=^## )", text, re.M | re.S)
    assert match, "docs/robustness.md has no section 'The shipped policy'"
    rows = {}
    for line in match.group(1).splitlines():
        if line.startswith("| ") and not line.startswith("|---"):
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
            rows[cells[0]] = cells[1:]
    return rows


def test_the_robustness_page_shows_the_reporting_hard_grid(hard) -> None:
    """Every hard-grid row of docs/robustness.md starts each controller's cell with that
    controller's success on the reporting seeds."""
    rows = _robustness_rows()
    for condition in hard["policy"]:
        assert condition in rows, f"docs/robustness.md has no row {condition!r}"
        shown = [int(re.match(r"\**(\d+) %", c).group(1)) for c in rows[condition][:4]]
        assert shown == [
            _percent(hard[k][condition]) for k in ("policy", "teacher", "paper", "bound")
        ]
