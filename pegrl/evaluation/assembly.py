"""Hierarchical assembly (docs/method.md, section 2): hole search, then hole insert, in one
physics.

An assembly episode starts from the search start distribution, runs the search policy until
hand-over (search success), then runs the insert policy from exactly that physics state: no
reset, no re-placement; the arm, the peg, their velocities and the servo targets carry
over. The composer side is `pegrl.sim.assembly` (one task whose phase switches at the
hand-over), the per-phase composer faces are `pegrl.envs.assembly.PhaseView`s; here each
view is wrapped like any pegrl env (`ComposerEnv` plus the phase's transform chain from that
policy's recipe), so TorchRL rollouts (`rollout_episode`) drive both phases.

`Assembly` lives here rather than in `pegrl.envs` because it is built from two
`LoadedPolicy`s (`pegrl.policies.sources`, a layer above the envs).

The scene (`sim`) comes from the insert policy's recipe (the contact-rich phase), the
`search` section from the search policy's; a policy source of `guide` adopts the other
policy's recipe (or `--recipe`). A difference between the two policies' `sim` sections is
reported in the output (`notes`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from tensordict import TensorDictBase
from torchrl.envs import EnvBase
from torchrl.envs.transforms import Compose

from pegrl.config import RecipeConfig, load_recipe, to_dict, with_overrides
from pegrl.core.seeding import derive_seed, seed_range
from pegrl.envs.assembly import PhaseView
from pegrl.envs.composer_env import ComposerEnv
from pegrl.envs.factory import PegrlEnv
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import (
    EpisodeRecord,
    episode_record,
    rollout_episode,
    summarize,
    wilson_lower_bound,
)
from pegrl.policies.sources import GUIDE, LoadedPolicy, load_policy
from pegrl.sim.assembly import AssemblyEnvironment, make_assembly_composer_env
from pegrl.sim.phases import INSERT, SEARCH
from pegrl.sim.randomize import scene_of

PHASE_ORDER = (SEARCH.name, INSERT.name)
"""The phases of an assembly episode, in order."""

PhaseCallback = Callable[[str, EnvBase, TensorDictBase], None]
"""`callback(phase, env, td)` of `run_assembly_episode` (see `rollout_episode`)."""


def assembly_recipe(search: LoadedPolicy, insert: LoadedPolicy) -> tuple[RecipeConfig, list[str]]:
    """The scene recipe: the insert policy's, with the search policy's `search` section
    (phase: search, where every episode starts); plus notes on differences between the two
    policies' `sim` sections."""
    cfg = with_overrides(
        insert.cfg, {"search": to_dict(search.cfg)["search"], "phase": SEARCH.name}
    )
    notes = []
    if to_dict(search.cfg)["sim"] != to_dict(insert.cfg)["sim"]:
        notes.append(
            "the search and insert policies' sim sections differ; the scene uses the insert one"
        )
    return cfg, notes


class Assembly:
    """Search and insert policies over one shared two-phase environment.

    Attributes: `search_env`, `insert_env` (TorchRL envs, one per phase, each with its
    policy's transform chain), `composer_env` (the shared `AssemblyEnvironment`), `cfg`
    (the scene recipe, `assembly_recipe`), `notes`.
    """

    def __init__(
        self,
        search: LoadedPolicy,
        insert: LoadedPolicy,
        seed: int = 0,
        *,
        track_penetration: bool = False,
    ) -> None:
        if search.phase != SEARCH.name or insert.phase != INSERT.name:
            raise PegrlError("Assembly needs a search policy and an insert policy")
        self.search, self.insert = search, insert
        self.cfg, self.notes = assembly_recipe(search, insert)
        self.composer_env: AssemblyEnvironment = make_assembly_composer_env(self.cfg, seed)
        self.composer_env.task.track_penetration = track_penetration
        self.search_env = self._phase_env(search)
        self.insert_env = self._phase_env(insert)

    def _phase_env(self, policy: LoadedPolicy) -> PegrlEnv:
        view = PhaseView(self.composer_env, policy.phase)
        env = PegrlEnv(ComposerEnv(view, policy.phase), Compose(*policy.transforms()))
        env.recipe = policy.recipe  # type: ignore[attr-defined]
        return env

    @property
    def task(self) -> Any:
        return self.composer_env.task

    @property
    def physics(self) -> Any:
        """The shared physics (a weak proxy: fetch it anew after a reset)."""
        return self.composer_env.physics

    def seed(self, seed: int) -> None:
        """Seed episode `seed`: the start draw and both chains' noise streams."""
        self.insert_env.set_seed(derive_seed(seed, "assembly/insert"))
        self.search_env.set_seed(seed)

    def close(self) -> None:
        for env in (self.search_env, self.insert_env):
            if not env.is_closed:
                env.close(raise_if_closed=False)
        if getattr(self.composer_env, "_physics", None) is not None:
            self.composer_env.close()

    def __enter__(self) -> Assembly:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass
class AssemblyEpisode:
    """One assembly episode: search, then (after hand-over) insert."""

    seed: int
    success: bool
    search: EpisodeRecord
    insert: EpisodeRecord | None
    failure: str | None
    """None on success, else `<phase>:<ABORT_NAME>` or `<phase>:truncated`."""
    handover_time_s: float | None = None
    handover_position_mm: list[float] | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """The fields (each phase's record as `EpisodeRecord.as_dict`) plus `extra`, for
        JSON."""
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "extra"}
        out[SEARCH.name] = self.search.as_dict()
        out[INSERT.name] = None if self.insert is None else self.insert.as_dict()
        out.update(self.extra)
        return out


def _run_phase(
    asm: Assembly, env: EnvBase, policy: LoadedPolicy, callback: PhaseCallback | None
) -> TensorDictBase:
    """One phase of the current episode (the env was seeded by `Assembly.seed`)."""
    phase = policy.phase
    step_cb = None if callback is None else (lambda e, td: callback(phase, e, td))
    max_steps = asm.cfg.phase_config(phase).max_steps
    return rollout_episode(env, policy.module, None, max_steps, step_cb)


def run_assembly_episode(
    asm: Assembly, seed: int, callback: PhaseCallback | None = None
) -> AssemblyEpisode:
    """One episode from `asm.seed(seed)`: search until hand-over, then insert.

    `callback(phase, env, td)` (optional) runs after each phase's reset (the hand-over for
    insert) and after every step of either phase.
    """
    asm.seed(seed)
    td_s = _run_phase(asm, asm.search_env, asm.search, callback)
    t_hand = float(asm.physics.data.time)  # physics time restarts at 0 on reset
    search = episode_record(td_s, seed, asm.task, t_hand)
    if not search.success:
        return AssemblyEpisode(seed, False, search, None, f"{SEARCH.name}:{search.failure}")
    hand_pos = [round(float(v) * 1e3, 4) for v in td_s["next", "position"][-1]]
    td_i = _run_phase(asm, asm.insert_env, asm.insert, callback)
    insert = episode_record(td_i, None, asm.task, float(asm.physics.data.time) - t_hand)
    failure = None if insert.success else f"{INSERT.name}:{insert.failure}"
    return AssemblyEpisode(seed, insert.success, search, insert, failure, t_hand, hand_pos)


def _phase_summary(records: list[EpisodeRecord]) -> dict[str, Any]:
    """`summarize` of one phase's records; a phase no episode reached has only
    `episodes: 0` and None figures."""
    if records:
        return summarize(records)
    return {"episodes": 0, "success_rate": None, "mean_steps": None, "peak_force_n": None}


def summarize_assembly(episodes: list[AssemblyEpisode]) -> dict[str, Any]:
    """Overall and per-phase figures of a list of assembly episodes.

    Per phase (`search`, `insert`): `summarize` over the episodes that ran that phase (the
    insert phase's success rate is so the rate given a hand-over). Overall: success_rate,
    wilson_low, mean_total_steps (successful episodes), peak_force_n and
    peak_substep_force_n over both phases, failure_reasons (count per `<phase>:<reason>`).
    """
    n = len(episodes)
    wins = [e for e in episodes if e.success]
    inserts = [e.insert for e in episodes if e.insert is not None]
    searches = [e.search for e in episodes]
    failures: dict[str, int] = {}
    for e in episodes:
        if e.failure:
            failures[e.failure] = failures.get(e.failure, 0) + 1
    phases = searches + inserts
    totals = [e.search.steps + e.insert.steps for e in wins if e.insert is not None]
    return {
        "episodes": n,
        "success_rate": len(wins) / n if n else 0.0,
        "wilson_low": wilson_lower_bound(len(wins), n),
        SEARCH.name: _phase_summary(searches),
        INSERT.name: _phase_summary(inserts),
        "mean_total_steps": float(np.mean(totals)) if totals else None,
        "peak_force_n": max((r.peak_force_n for r in phases), default=None),
        "peak_substep_force_n": max(
            (r.peak_substep_force_n for r in phases if r.peak_substep_force_n is not None),
            default=None,
        ),
        "failure_reasons": failures,
    }


def load_pair(
    search_src: str, insert_src: str, recipe: str | None = None
) -> tuple[LoadedPolicy, LoadedPolicy]:
    """Load both policies; a `guide` adopts the other policy's recipe unless `recipe`."""
    base = load_recipe(recipe) if recipe else None
    loaded: dict[str, LoadedPolicy] = {}
    sources = {SEARCH.name: search_src, INSERT.name: insert_src}
    for phase in sorted(PHASE_ORDER, key=lambda p: sources[p] == GUIDE):
        if sources[phase] == GUIDE:
            other = [p for p in loaded.values() if p.kind != "guide"]
            guide_recipe = base if base is not None else (other[0].cfg if other else None)
            loaded[phase] = load_policy(GUIDE, phase, recipe=guide_recipe)
        else:
            loaded[phase] = load_policy(sources[phase], phase)
    return loaded[SEARCH.name], loaded[INSERT.name]


def evaluate_assembly(
    search: LoadedPolicy, insert: LoadedPolicy, episodes: int, seed: int
) -> dict[str, Any]:
    """Episodes `seed .. seed + episodes - 1` of the assembly, summarized, per episode."""
    if episodes < 1:
        raise PegrlError(f"episodes must be >= 1, got {episodes}")
    with Assembly(search, insert, seed) as asm:
        eps = [run_assembly_episode(asm, seed + i) for i in range(episodes)]
        notes = list(asm.notes)
    out = summarize_assembly(eps)
    out["seed"] = seed
    out["seed_range"] = seed_range(seed, episodes)  # docs/method.md, "Seed ranges"
    out["scene"] = scene_of(asm.cfg)  # what the episodes played (the search phase's start)
    out["policies"] = {"search": search.describe(), "insert": insert.describe()}
    out["notes"] = notes
    out["per_episode"] = [e.as_dict() for e in eps]
    return out
