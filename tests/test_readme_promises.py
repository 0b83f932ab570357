"""What the README promises about training, checked against the code: the recipe and seed
`make train-insert` trains against what `models/insert` was trained with, `make seeds`'
recipe and seeds against the Makefile, the smoke run's sample output and its recipe's
comment against the numbers of recipes/smoke.yaml, the train-insert times against the
timed run's metrics (results/seeds/insert/)."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from pegrl.config import load_recipe

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text()


def _make_variable(name: str) -> str:
    match = re.search(rf"^{name}\s*\?=\s*(.+)$", (REPO / "Makefile").read_text(), re.M)
    assert match, f"Makefile sets no {name}"
    return match.group(1).strip()


def _smoke_updates() -> tuple[int, int]:
    """(frames, updates) of a smoke run from its recipe's numbers: `updates_per_batch` for
    every batch that ends at or past `init_random_frames` (pegrl.train.loop)."""
    cc = load_recipe(REPO / "recipes" / "smoke.yaml").train.collector
    batches = range(1, cc.total_frames // cc.frames_per_batch + 1)
    learning = sum(1 for k in batches if k * cc.frames_per_batch >= cc.init_random_frames)
    return cc.total_frames, learning * cc.updates_per_batch


def test_train_insert_seed_is_said_as_it_is() -> None:
    said = re.search(
        r"at\s+the recipe's seed (\d+) \(the shipped actor is its seed (\d+), the median of"
        r"\s+five:\s+`make train-insert ARGS=seed=(\d+)`\)",
        README,
    )
    assert said, "README does not say which seed make train-insert trains"
    default, shipped, again = map(int, said.groups())
    assert default == load_recipe(REPO / _make_variable("INSERT_RECIPE")).seed == 0
    meta = yaml.safe_load((REPO / "models" / "insert" / "policy.yaml").read_text())
    assert shipped == again == meta["seed"] == 2


def test_make_seeds_row_names_its_recipe_and_seeds() -> None:
    row = next(line for line in README.splitlines() if line.startswith("| `make seeds` |"))
    assert _make_variable("SEED_RECIPE") == "$(INSERT_RECIPE)"
    assert f"`{_make_variable('INSERT_RECIPE')}`, on seeds {_make_variable('SEED_LIST')} " in row


def test_smoke_recipe_comment_and_sample_output_match_its_numbers() -> None:
    frames, updates = _smoke_updates()
    assert (frames, updates) == (1200, 570)
    comment = re.search(r"the run has (\d+) updates in all",
                        (REPO / "recipes" / "smoke.yaml").read_text())  # fmt: skip
    assert comment and int(comment.group(1)) == updates
    sample = re.search(r"```text\n(pretrain: .*?)```", README, re.S)
    assert sample, "README shows no sample of the smoke run's output"
    lines = sample.group(1).splitlines()
    assert [line.split(":")[0] for line in lines] == ["pretrain", "train", "eval", "pegrl"]
    assert lines[1].startswith(f"train: {frames}/{frames} frame, ")
    assert lines[1].endswith(f", updates {updates}")
    assert lines[3] == (
        f"pegrl: run runs/smoke complete: {frames} frames, {updates} updates, final success "
        "rate 0.000"
    )
    assert f"{frames:,}\nframes, 64-unit networks and 60-step insert episodes" in README
    cfg = load_recipe(REPO / "recipes" / "smoke.yaml")
    assert (cfg.train.network.actor_hidden, cfg.insert.max_steps) == ([64, 64], 60)


def test_train_insert_times_are_the_measured_ones() -> None:
    """The README's time alone is the timed run's (`make train-insert ARGS="seed=2
    name=equi-s2-timed"` with nothing else running, results/speed/): its training wall time
    plus its final evaluation; the range two at a time, the five seeds' own."""
    line = next(line for line in README.splitlines() if line.startswith("make train-insert "))
    said = int(re.search(r"; (\d+) min alone on 2 CPU cores\)", line).group(1))
    alone = float(re.search(r"time is the host's: (\d+\.\d) min alone", README).group(1))
    low, high = map(int, re.search(r"(\d+) to (\d+) min two at a time", README).groups())

    def minutes(folder: str) -> float:
        rows = (REPO / "results" / folder / "metrics.csv").read_text().splitlines()
        wall = {r.split(",")[4]: float(r.split(",")[5]) for r in rows[1:]}
        return (wall["time/wall_s"] + wall["time/final_eval_s"]) / 60

    assert alone == round(minutes("speed/equi-s2-timed"), 1) == 9.9
    assert said == round(alone)
    runs = [minutes(f"seeds/insert/equi-s{s}") for s in range(5)]
    assert (low, high) == (round(min(runs)), round(max(runs))) == (16, 23)
