"""The part family (`sim.geometry.shape`, `pegrl.config.parts`): every shape's hole is
exact in the compiled model (each face at the hole's half size, a peg pushed 5 um past
the clearance towards a face penetrates it by 5 um, and 1 um short of it touches
nothing), the round part is the shipped model bit for bit, bad shapes are one-line
errors, and `--part` / a grid's `part:` play the catalogue's numbers."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from pegrl.config import load_recipe
from pegrl.config.parts import CHAMFER_WIDTH, PARTS, get_part
from pegrl.errors import PegrlError, PegrlWarning
from pegrl.sim.entities import edge_capsules, hole_boxes
from pegrl.sim.sections import hole_section
from pegrl.sim.tasks import make_composer_env

# one training part of each shape, and the held-out rectangle (another size and clearance)
SHAPED = ["round-15", "square-20", "rectangle-24x12", "hexagon-14", "rectangle-30x15"]
DEPTH = 0.010  # the peg's tip 10 mm into the straight bore


def _env(part: str, *extra: str):
    cfg = load_recipe(None, [*get_part(part).overrides(), *extra])
    env = make_composer_env(cfg, "insert", 0)
    env.reset()
    return cfg, env


def _deepest(env, offset: np.ndarray) -> float | None:
    task, physics = env.task, env.physics
    task.place_peg(physics, np.array([offset[0], offset[1], DEPTH]), 0.0, 0.0)
    data = physics.data
    return float((-data.contact.dist[: data.ncon]).max()) if data.ncon else None


def test_the_catalogue_is_the_issue_family() -> None:
    training = [p for p in PARTS if not p.held_out]
    held_out = [p for p in PARTS if p.held_out]
    assert len({p.name for p in PARTS}) == len(PARTS) == 12
    # 4 shapes x 2 sizes between 10 and 40 mm, clearances 0.01-0.05 mm
    assert sorted({p.shape for p in training}) == ["hexagon", "rectangle", "round", "square"]
    assert all(sum(p.shape == s for p in training) == 2 for s in {p.shape for p in training})
    assert all(0.010 <= p.size <= 0.040 and 10e-6 <= p.clearance <= 50e-6 for p in PARTS)
    assert {p.shape for p in held_out} == {p.shape for p in training}
    assert not {(p.shape, p.size) for p in held_out} & {(p.shape, p.size) for p in training}


def test_round_25_is_the_shipped_part() -> None:
    shipped = load_recipe("recipes/insert.yaml", []).sim.geometry
    # the part fixes its clearance: the recipe's clearance draw is off, with a warning
    with pytest.warns(PegrlWarning, match="sim.randomize.clearance"):
        cfg = load_recipe("recipes/insert.yaml", get_part("round-25").overrides())
    part = cfg.sim.geometry
    assert part == shipped
    assert hole_boxes(part) == hole_boxes(shipped)
    # the chamfer: (40 - 25) / 2 = 7.5 mm wide for every part
    assert pytest.approx(0.5 * (0.040 - 0.025), abs=1e-15) == CHAMFER_WIDTH


@pytest.mark.parametrize("name", [p.name for p in PARTS])
def test_every_part_compiles_with_its_sizes(name: str) -> None:
    part = get_part(name)
    cfg = load_recipe(None, part.overrides())
    g = cfg.sim.geometry
    assert g.radial_clearance == pytest.approx(part.clearance, abs=1e-12)
    assert g.hole_diameter == part.size
    env = make_composer_env(cfg, "insert", 0)
    env.reset()
    # the peg centred in the bore touches nothing
    assert _deepest(env, np.zeros(2)) is None


@pytest.mark.parametrize("name", SHAPED)
def test_every_bore_face_is_at_the_holes_half_size(name: str) -> None:
    cfg, env = _env(name)
    g, part = cfg.sim.geometry, get_part(name)
    task, physics = env.task, env.physics
    bores = [geom for geom in task.hole.geoms if geom.name.startswith("bore_")]
    n = len(bores)
    assert n == {"round": 32, "square": 4, "rectangle": 4, "hexagon": 6}[part.shape]
    long_half, short_half = part.size / 2, part.aspect * part.size / 2
    for i, geom in enumerate(bores):
        bound = physics.bind(geom)
        theta = 2 * math.pi * i / n
        normal = np.array([math.cos(theta), math.sin(theta), 0.0])
        centre = bound.xpos - task.origin
        inner = float(centre @ normal - bound.size[0])
        expected = short_half if part.shape == "rectangle" and i % 2 else long_half
        assert inner == pytest.approx(expected, abs=1e-12)
    assert g.radial_clearance == pytest.approx(part.clearance, abs=1e-12)


@pytest.mark.parametrize("name", SHAPED)
def test_a_peg_pushed_past_the_clearance_penetrates_by_exactly_the_excess(name: str) -> None:
    # Towards the face at +x and towards face 1 (+y for a rectangle, 60 deg for a hexagon,
    # 11.25 deg for the round's 32 faces): 5 um past the clearance is a 5 um penetration,
    # 1 um short of it no contact at all.
    cfg, env = _env(name)
    c = cfg.sim.geometry.radial_clearance
    n = hole_section(cfg.sim.geometry).n
    for theta in (0.0, 2 * math.pi / n):
        normal = np.array([math.cos(theta), math.sin(theta)])
        assert _deepest(env, (c - 1e-6) * normal) is None
        assert _deepest(env, (c + 5e-6) * normal) == pytest.approx(5e-6, abs=2e-8)


def test_the_hexagon_is_three_boxes_with_flats_at_plus_x() -> None:
    cfg, env = _env("hexagon-14")
    physics, task = env.physics, env.task
    types = [physics.model.geom_type[physics.bind(g).element_id] for g in task.peg.geoms]
    assert types == [6] * 3  # mjGEOM_BOX
    # every box corner (the compiled size and turn) lies on the circle of radius
    # apothem / cos 30 deg, and together they are the hexagon's six, at 30 + 60 k deg
    apothem = cfg.sim.geometry.peg_diameter / 2
    angles = set()
    for geom in task.peg.geoms:
        bound = physics.bind(geom)
        half_x, half_y = bound.size[:2]
        w, _, _, z = physics.model.geom_quat[bound.element_id]
        turn = 2 * math.atan2(z, w)
        for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
            x, y = sx * half_x, sy * half_y
            assert math.hypot(x, y) == pytest.approx(apothem / math.cos(math.pi / 6), rel=1e-12)
            angles.add(round(math.degrees(math.atan2(y, x) + turn)) % 360)
    assert angles == {30, 90, 150, 210, 270, 330}
    # pushed along y (between two flats at 60 and 120 deg) by d, it penetrates by
    # d sin 60 - c: a corner does not face +y
    c = cfg.sim.geometry.radial_clearance
    d = c + 5e-6
    deepest = _deepest(env, np.array([0.0, d]))
    assert deepest == pytest.approx(d * math.sin(math.pi / 3) - c, abs=2e-8)


def test_the_rectangles_walls_close_its_corners() -> None:
    # Each bore box reaches its neighbours' outer faces: the wall along x (faces 0 and 2,
    # at 12 mm) spans y up to the short faces' 6 mm + the wall thickness, and vice versa.
    g = load_recipe(None, get_part("rectangle-24x12").overrides()).sim.geometry
    boxes = {b["name"]: b for b in hole_boxes(g)}
    t = g.wall_thickness
    assert boxes["bore_0"]["size"][1] == pytest.approx(0.006 + t, rel=1e-12)
    assert boxes["bore_1"]["size"][1] == pytest.approx(0.012 + t, rel=1e-12)
    assert len(edge_capsules(g)) == 4


def test_randomized_clearance_moves_a_square_holes_faces() -> None:
    cfg, env = _env("square-20", "sim.randomize.clearance=[1.0e-5, 1.0e-4]")
    task, physics = env.task, env.physics
    for c in (1.0e-5, 1.0e-4):
        task._randomizer.apply(physics, {"clearance": c})
        for normal in (np.array([1.0, 0.0]), np.array([0.0, -1.0])):
            assert _deepest(env, (c + 5e-6) * normal) == pytest.approx(5e-6, abs=2e-8)
            assert _deepest(env, (c - 1e-6) * normal) is None


@pytest.mark.parametrize(
    ("overrides", "named"),
    [
        (["sim.geometry.shape=star"], "sim.geometry.shape"),
        (["sim.geometry.aspect=0.5"], "rectangle"),
        (["sim.geometry.shape=rectangle", "sim.geometry.aspect=1.5"], "aspect"),
        (["sim.geometry.shape=rectangle", "sim.geometry.aspect=0.001"], "short side"),
    ],
)
def test_an_impossible_part_is_a_one_line_error(overrides: list[str], named: str) -> None:
    with pytest.raises(PegrlError, match=named) as info:
        load_recipe(None, overrides)
    assert "\n" not in str(info.value)


def test_part_flag_and_grid_condition_play_the_catalogue() -> None:
    from pegrl.commands._args import overrides_of
    from pegrl.evaluation.grid import load_grid

    args = type("Args", (), {"part": "hexagon-18", "overrides": ["seed=3"], "set": None})()
    assert overrides_of(args) == [*get_part("hexagon-18").overrides(), "seed=3"]
    grid = load_grid("recipes/grids/parts.yaml")
    assert [c.name for c in grid.conditions] == [p.name for p in PARTS]
    by_name = {c.name: dict(c.overrides) for c in grid.conditions}
    assert by_name["rectangle-30x15"]["sim.geometry.aspect"] == 0.5
    assert by_name["rectangle-30x15"]["sim.geometry.peg_diameter"] == pytest.approx(0.02995)
    with pytest.raises(PegrlError, match="unknown part 'nope'"):
        get_part("nope")


def test_pegrl_parts_lists_the_family_and_an_unknown_part_exits_2() -> None:
    run = [sys.executable, "-m", "pegrl.cli"]
    out = subprocess.run([*run, "parts"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0
    lines = [line.split()[0] for line in out.stdout.splitlines()[1:-1]]
    assert lines == [p.name for p in PARTS]
    bad = subprocess.run(
        [*run, "eval", "guide", "--phase", "insert", "--part", "nope", "--episodes", "1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2
    assert bad.stderr.strip().count("\n") == 0 and "unknown part 'nope'" in bad.stderr
