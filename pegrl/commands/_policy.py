"""Policy sources on the command line: the one rule for `--recipe` and `key=value`.

- A learned policy (a run folder, a policy folder, `pretrained`) carries the recipe it was
  trained with; overrides apply to it: the scene follows them, while its network and its
  observation scaling stay the trained ones (`LoadedPolicy.with_overrides`).
- The guide's recipe is `--recipe FILE` if given, else (`assemble`, `render --phase
  assemble`) the other policy's recipe, else the defaults; overrides apply on top.
- `--recipe` with no guide among the policies is an error: it would be ignored.
"""

from __future__ import annotations

from typing import Any

from pegrl.core.resources import locate
from pegrl.errors import PegrlError

PHASE_FREE = ("guide", "pretrained")
"""Sources that name no phase of their own (`pegrl.policies.sources.GUIDE`, `SHIPPED_NAMES`)."""


def needs_phase(src: str, phase: str | None, recipe: str | None = None) -> str | None:
    """The phase of `src` (None: a folder says its own); a guide without `--phase` takes
    the `--recipe`'s phase. A phase-free source without one is a one-line error."""
    if phase is not None or src not in PHASE_FREE:
        return phase
    if src == "guide" and recipe is not None:
        from pegrl.config import load_recipe

        return load_recipe(recipe).phase
    raise PegrlError(f"policy source {src!r} needs --phase search|insert")


def check_recipe_use(sources: list[str], recipe: str | None) -> None:
    """`--recipe` sets a guide's recipe; with no guide it would be silently ignored."""
    if recipe is not None and "guide" not in sources:
        raise PegrlError(
            f"--recipe {recipe}: sets the recipe of a guide, and no policy here is 'guide' (a "
            "learned policy carries its own recipe; change it with key=value overrides)"
        )
    if recipe is not None and not locate(recipe).is_file():
        raise PegrlError(f"recipe file not found: {recipe}")


def load_one(src: str, phase: str | None, recipe: str | None, overrides: list[str]) -> Any:
    """The `LoadedPolicy` of `src` with the command line's recipe and overrides."""
    check_recipe_use([src], recipe)
    phase = needs_phase(src, phase, recipe)
    if src == "guide":
        # The guide's whole recipe is known here: bad input fails in one line before the
        # policy machinery (torch, TorchRL, MuJoCo) is imported, as `assemble` checks its
        # sources first.
        from pegrl.config import load_recipe

        load_recipe(recipe, [*overrides, *([f"phase={phase}"] if phase else [])])
    from pegrl.policies.sources import GUIDE, load_policy

    policy = load_policy(src, phase, recipe=recipe if src == GUIDE else None)
    return policy.with_overrides(overrides)


def load_pair_with(
    search_src: str, insert_src: str, recipe: str | None, overrides: list[str]
) -> tuple[Any, Any]:
    """Search and insert `LoadedPolicy`s (`pegrl.evaluation.assembly.load_pair`: a guide
    adopts the other policy's recipe unless `--recipe`), each with the overrides."""
    from pegrl.evaluation.assembly import load_pair

    check_recipe_use([search_src, insert_src], recipe)
    search, insert = load_pair(search_src, insert_src, recipe)
    return search.with_overrides(overrides), insert.with_overrides(overrides)
