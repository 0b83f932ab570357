"""An evaluation grid's result (`pegrl.evaluation.grid.run_grid`) as a markdown table and a
heat map (matplotlib Agg, PNG): rows are the conditions, columns the controllers; two
panels, the success rate and the peak step-mean |F|, with the numbers in the cells."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from pegrl.core.seeding import SEED_RANGES
from pegrl.errors import PegrlError
from pegrl.io import atomic_write_bytes, atomic_write_text

GRID_MD = "grid.md"
GRID_PNG = "grid.png"


def _overrides_text(overrides: list[str] | dict[str, Any]) -> str:
    items = [f"{k}={v}" for k, v in overrides.items()] if isinstance(overrides, dict) else overrides
    return ", ".join(f"`{o}`" for o in items) or "-"


def _cell(figures: dict[str, Any]) -> list[str]:
    """success [Wilson 95 %], mean steps, peak |F| mean / max, aborts, truncated."""
    rate = f"{100 * figures['success_rate']:.1f} % [{100 * figures['wilson_low']:.1f}, "
    rate += f"{100 * figures['wilson_high']:.1f}]"
    steps = "-" if figures["mean_steps"] is None else f"{figures['mean_steps']:.0f}"
    peak = f"{figures['peak_force_mean_n']:.1f} / {figures['peak_force_n']:.1f}"
    aborts = ", ".join(f"{k} {v}" for k, v in figures["aborts"].items()) or "-"
    return [rate, steps, peak, aborts, str(figures["truncated"])]


def seed_range_words(result: dict[str, Any]) -> str:
    """`, the screening range (every choice: ...)`: which named seed range the figures are
    on (`pegrl.core.seeding.SEED_RANGES`), so that a table built from a screening grid says
    so where it shows its figures; empty for a file written before ranges were recorded."""
    name = result.get("seed_range")
    if name is None:
        return ""
    use = {r.name: r.use for r in SEED_RANGES}.get(name)
    return f", the {name} range" + (f" ({use})" if use else "")


def grid_markdown(result: dict[str, Any]) -> str:
    """The grid's table: one row per condition and controller."""
    lines = [
        f"Grid `{result['grid']}`, source `{result['source']}` ({result['phase']}): "
        f"{result['episodes']} episodes per condition and controller, episode i from seed "
        f"{result['seed']} + i for every controller{seed_range_words(result)}.",
        "",
    ]
    if result.get("grid_overrides"):
        overrides = ", ".join(f"`{o}`" for o in result["grid_overrides"])
        lines += [f"Under every condition, the grid file's overrides: {overrides}.", ""]
    if result.get("command_overrides"):
        overrides = ", ".join(f"`{o}`" for o in result["command_overrides"])
        lines += [f"Every cell also ran the command line's overrides: {overrides}.", ""]
    if "sources" in result:  # merged grids (merge_grids): where each column came from
        lines += [f"- {label}: `{src}`" for label, src in result["sources"].items()] + [""]
    lines += [
        "| condition | controller | success [Wilson 95 %] | mean steps (successes) | "
        "peak step-mean \\|F\\| mean / max, N | aborts | truncated | overrides |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for condition in result["conditions"]:
        for controller in result["controllers"]:
            figures = condition["results"][controller]
            cells = [condition["name"], controller, *_cell(figures)]
            cells.append(_overrides_text(condition["overrides"]))
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def draw_grid_heatmap(result: dict[str, Any]) -> bytes:
    """The two-panel heat map as PNG bytes."""
    names = [c["name"] for c in result["conditions"]]
    controllers = result["controllers"]
    success = [[c["results"][k]["success_rate"] for k in controllers] for c in result["conditions"]]
    peak = [[c["results"][k]["peak_force_n"] for k in controllers] for c in result["conditions"]]
    mean_peak = [
        [c["results"][k]["peak_force_mean_n"] for k in controllers] for c in result["conditions"]
    ]
    fig = Figure(figsize=(3.2 + 1.6 * len(controllers), 1.2 + 0.42 * len(names)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 2, sharey=True)
    panels = (
        (
            "success rate",
            success,
            "RdYlGn",
            (0.0, 1.0),
            lambda i, j: f"{100 * success[i][j]:.0f} %",
        ),
        (
            "peak step-mean |F|, N (mean / max)",
            peak,
            "magma_r",
            (0.0, max(max(row) for row in peak) or 1.0),
            lambda i, j: f"{mean_peak[i][j]:.0f} / {peak[i][j]:.0f}",
        ),
    )
    for ax, (title, values, cmap, (vmin, vmax), text) in zip(axes, panels, strict=True):
        image = ax.imshow(values, cmap=cmap, vmin=vmin, vmax=vmax, aspect="auto")
        for i in range(len(names)):
            for j in range(len(controllers)):
                shade = (values[i][j] - vmin) / ((vmax - vmin) or 1.0)
                # white on the dark ends of each colour map
                dark = shade > 0.6 if cmap == "magma_r" else not 0.2 < shade < 0.85
                ax.text(j, i, text(i, j), ha="center", va="center", fontsize=8,
                        color="white" if dark else "black")  # fmt: skip
        long = max(len(c) for c in controllers) > 8  # merged grids: labelled columns
        ax.set_xticks(range(len(controllers)), controllers, rotation=35 if long else 0,
                      ha="right" if long else "center", fontsize=8)  # fmt: skip
        ax.set_yticks(range(len(names)), names)
        ax.set_title(title, fontsize=9)
        fig.colorbar(image, ax=ax, fraction=0.08, pad=0.03)
    fig.suptitle(f"{result['source']}: {result['episodes']} episodes per cell", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return buf.getvalue()


def write_grid_outputs(result: dict[str, Any], out_dir: str | Path) -> tuple[Path, Path]:
    """`grid.md` and `grid.png` of `result` into `out_dir`, atomically."""
    md, png = Path(out_dir) / GRID_MD, Path(out_dir) / GRID_PNG
    atomic_write_text(md, grid_markdown(result))
    atomic_write_bytes(png, draw_grid_heatmap(result))
    return md, png


def merge_grids(labelled: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Several grid results side by side, as one result `grid_markdown` and
    `draw_grid_heatmap` draw: its columns are each input's controllers, named by the
    input's label (`label`, or `label controller` where an input has several). Every input
    must have played the same episodes from the same seed, and a condition of one name the
    same overrides (else a one-line `PegrlError` naming the label); the merged conditions
    are those all inputs hold, in the first input's order. An ablation's grid (the policy
    alone, `--controllers policy`) beside its reference is the use."""
    if not labelled:
        raise PegrlError("merge_grids: no grid results given")
    (first_label, first), *rest = labelled.items()
    for label, result in rest:
        for key in ("episodes", "seed", "phase"):
            if result.get(key) != first.get(key):
                raise PegrlError(
                    f"grid {label!r} has {key} {result.get(key)!r}, grid {first_label!r} "
                    f"{first.get(key)!r}: grids compared side by side must match"
                )
    by_name = [{c["name"]: c for c in r["conditions"]} for r in labelled.values()]
    names = [c["name"] for c in first["conditions"] if all(c["name"] in d for d in by_name)]
    if not names:
        raise PegrlError("the grids given share no condition")
    columns: list[str] = []
    for label, result in labelled.items():
        keys = result["controllers"]
        columns += [label if len(keys) == 1 else f"{label} {k}" for k in keys]
    conditions = []
    for name in names:
        overrides = by_name[0][name]["overrides"]
        results: dict[str, Any] = {}
        for (label, result), table in zip(labelled.items(), by_name, strict=True):
            if table[name]["overrides"] != overrides:
                raise PegrlError(
                    f"grid {label!r}: condition {name!r} ran other overrides "
                    f"({table[name]['overrides']!r}) than grid {first_label!r} ({overrides!r})"
                )
            keys = result["controllers"]
            for k in keys:
                results[label if len(keys) == 1 else f"{label} {k}"] = table[name]["results"][k]
        conditions.append({"name": name, "overrides": overrides, "results": results})
    return {
        "grid": first["grid"],
        "source": " | ".join(labelled),  # the heat map's title: the labels, not the paths
        # where each column came from, with the command line's overrides it ran under
        "sources": {
            label: " ".join([r["source"], *r.get("command_overrides", [])])
            for label, r in labelled.items()
        },
        "phase": first["phase"],
        "grid_overrides": first.get("grid_overrides", []),
        "episodes": first["episodes"],
        "seed": first["seed"],
        "seed_range": first.get("seed_range"),
        "controllers": columns,
        "conditions": conditions,
    }
