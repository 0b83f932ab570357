"""The seed protocol (`pegrl.core.seeding.SEED_RANGES`, docs/method.md "Seed ranges"):
named ranges that do not overlap, each figure's range recorded, the reporting range played
only with `--report`."""

from __future__ import annotations

import json

import pytest

from pegrl.cli import main
from pegrl.config import RecipeConfig
from pegrl.core.seeding import SEED_RANGES, check_reporting, seed_range
from pegrl.errors import PegrlError


def test_the_ranges_are_disjoint_and_hold_the_recipe_defaults() -> None:
    spans = sorted((r.first, r.stop) for r in SEED_RANGES)
    assert all(a[1] <= b[0] for a, b in zip(spans, spans[1:], strict=False))
    cfg = RecipeConfig()
    eval_, select = cfg.train.eval, cfg.train.selection
    assert seed_range(eval_.seed, eval_.episodes) == "final-eval"
    assert seed_range(select.seed, select.episodes) == "selection"
    assert seed_range(cfg.seed, 1) == "training"


@pytest.mark.parametrize(
    ("first", "episodes", "name"),
    [
        (0, 100, "training"),
        (9_999, 1, "training"),
        (9_990, 20, "mixed"),  # 9990..10009: across training | final-eval
        (500_000, 200, "spent"),
        (700_000, 20, "screening"),
        (799_999, 2, "mixed"),
        (800_000, 100, "reporting"),
        (61_000, 20, "unnamed"),
        (0, 1_000_000, "mixed"),  # spans several
    ],
)
def test_seed_range_by_hand(first: int, episodes: int, name: str) -> None:
    assert seed_range(first, episodes) == name


def test_the_reporting_range_needs_report_and_report_needs_it() -> None:
    assert check_reporting(800_000, 100, report=True) == "reporting"
    with pytest.raises(PegrlError, match=r"seeds 800000\.\.800099 are in the reporting range"):
        check_reporting(800_000, 100, report=False)
    with pytest.raises(PegrlError, match="reporting range"):  # one seed across the border
        check_reporting(799_990, 20, report=False)
    with pytest.raises(PegrlError, match="they are screening"):
        check_reporting(700_000, 20, report=True)
    assert check_reporting(700_000, 20, report=False) == "screening"


def test_grid_run_on_reporting_seeds_without_report_is_one_line(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    code = main(["grid", "run", "models/insert", "recipes/grids/hard.yaml", "--seed", "800000",
                 "--out", str(out)])  # fmt: skip
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "reporting range" in err and "--report" in err
    assert not out.exists()


def test_eval_records_its_range(capsys) -> None:
    code = main(["eval", "guide", "--phase", "insert", "--episodes", "1", "--seed", "700000",
                 "--json"])  # fmt: skip
    assert code == 0
    assert json.loads(capsys.readouterr().out)["seed_range"] == "screening"
    assert main(["eval", "guide", "--phase", "insert", "--episodes", "1", "--seed", "800000"]) == 2
    assert "reporting range" in capsys.readouterr().err


def test_a_grid_table_names_its_range(tmp_path) -> None:
    from pegrl.report.grid import grid_markdown

    result = {"grid": "g.yaml", "source": "models/insert", "phase": "insert", "episodes": 20,
              "seed": 700000, "seed_range": "screening", "controllers": [],
              "conditions": []}  # fmt: skip
    first = grid_markdown(result).splitlines()[0]
    assert first.endswith(
        "episode i from seed 700000 + i for every controller, the screening range (every "
        "choice: a recipe value, a seed, a checkpoint)."
    )
