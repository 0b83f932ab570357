"""The mirror symmetries of a round peg in a round hole, as sign flips of the learner's
observations and actions (`train.replay.mirror`), and the half-turn average of an
equivariant actor (`train.network.equivariant`; docs/method.md, "a learner free to leave
its teacher").

Why: the scene is the same seen in a mirror through the hole's axis. A mirror that sends
y to -y flips the y component of every polar vector (position, force, linear velocity) and
the x and z components of every axial one (torque, angular velocity: T = r x F); the mirror
in x likewise; the two together are the half turn about the axis, which flips both lateral
components of everything and keeps z. The reward terms (|F|, |T|, pz), the aborts (|px|,
|py| and the tilt against their limits) and the teacher's gains (x and y the same) do not
change under any of the four, so a transition seen in a mirror is another transition of
the same task.

A learner that does not know it can be wrong in one direction only: the insert policy
trained without it moves its first steps, before any contact, the same way whatever the
offset (docs/journal/, "The lateral drift"). The teacher commands nothing lateral there.
Two uses: `MirrorDraw` replays each sampled slice through one of the four mirrors, drawn
per slice, so the critic and the actor see every transition in all four orientations
(the actor, the exported controller and the env unchanged); `HalfTurn` averages the actor
itself over the half turn, so that it commutes with it exactly.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import torch
from torch import nn

from pegrl.config.parts import PART_CHANNELS

if TYPE_CHECKING:
    from pegrl.collection.replay import LearnerBatch

MIRRORS: tuple[tuple[str, ...], ...] = ((), ("x",), ("y",), ("x", "y"))
"""The symmetry group: the identity, the mirror that flips x, the one that flips y, and
both (the half turn about the hole's axis)."""

_POLAR = {"p", "F", "v"}
"""Name prefixes of polar vectors (position, force, linear velocity)."""
_AXIAL = {"T", "w"}
"""Name prefixes of axial vectors (torque, angular velocity)."""


def mirror_sign(name: str, flipped: Sequence[str]) -> float:
    """The sign a mirror flipping the axes `flipped` (a subset of x, y) puts on the named
    component (`px`, `Fy`, `Tx`, `wy`, ...): -1 where it changes sign, else 1.

    A polar component changes sign under each mirror of its own axis; an axial component
    under each mirror of the other axes (for z: of x and of y). A part channel
    (`insert.observe_part`) is a scalar: 1 under every mirror."""
    if name in PART_CHANNELS:
        return 1.0
    kind, axis = name[:1], name[1:]
    if kind not in _POLAR | _AXIAL or axis not in ("x", "y", "z"):
        raise ValueError(f"no mirror rule for the component {name!r}")
    flips = sum((ax == axis) == (kind in _POLAR) for ax in flipped)
    return -1.0 if flips % 2 else 1.0


def mirror_signs(names: Sequence[str], repeat: int = 1) -> torch.Tensor:
    """[len(MIRRORS), repeat x len(names)]: each mirror's signs on a vector of the named
    components (`repeat` frames of them side by side, for stacked observations)."""
    rows = [[mirror_sign(n, m) for n in names] * repeat for m in MIRRORS]
    return torch.tensor(rows, dtype=torch.float32)


def observation_mirror_signs(names: Sequence[str], obs_dim: int) -> torch.Tensor:
    """`mirror_signs` of an observation `obs_dim` wide: whole frames of the named channels
    (`env.history` of them stacked), refused otherwise."""
    if obs_dim % len(names):
        raise ValueError(f"observation width {obs_dim} is not a multiple of {len(names)}")
    return mirror_signs(names, obs_dim // len(names))


class MirrorDraw:
    """Draws one mirror per sampled slice and applies it to a learner batch's observations
    and actions (`apply`). Its generator is seeded from the recipe, and its state travels
    with the learner's checkpoint (`state_dict`)."""

    def __init__(
        self, observation_names: Sequence[str], action_names: Sequence[str], obs_dim: int, seed: int
    ) -> None:
        self.obs_signs = observation_mirror_signs(observation_names, obs_dim)
        self.action_signs = mirror_signs(action_names)
        self.generator = torch.Generator().manual_seed(int(seed))

    def draw(self, n: int) -> torch.Tensor:
        """n mirror indices into `MIRRORS`, uniform."""
        return torch.randint(len(MIRRORS), (n,), generator=self.generator)

    def signs(self, index: torch.Tensor, like: torch.Tensor, table: torch.Tensor) -> torch.Tensor:
        """The rows `index` of `table`, shaped to broadcast over `like` ([B, D] or a slice
        batch's [B, L, D]) and on its device."""
        rows = table.index_select(0, index).to(like.device, like.dtype)
        return rows.unsqueeze(1) if like.dim() == 3 else rows

    def apply(self, batch: LearnerBatch) -> LearnerBatch:
        """`batch` with each slice (or transition) seen in its drawn mirror: observations,
        next observations and actions sign-flipped; reward, termination, priorities and
        the scene's friction (scalars) unchanged. A batch with privileged critic inputs is
        refused (their mirror is not defined here; the recipe check refuses the pair)."""
        if batch.privileged is not None:
            raise ValueError("a mirrored replay cannot carry privileged critic inputs")
        index = self.draw(batch.observation.shape[0])
        obs = self.signs(index, batch.observation, self.obs_signs)
        return batch._replace(
            observation=batch.observation * obs,
            next_observation=batch.next_observation * obs,
            action=batch.action * self.signs(index, batch.action, self.action_signs),
        )

    def state_dict(self) -> dict[str, torch.Tensor]:
        """The generator's state (a resumed run draws on where it stopped)."""
        return {"generator": self.generator.get_state()}

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        """Restore `state_dict`'s generator."""
        self.generator.set_state(state["generator"])


class HalfTurn(nn.Module):
    """The half turn about the hole's axis (the mirrors of x and of y together) as the
    averaging of an equivariant actor (`train.network.equivariant`):

        pi(s) = (f(s) + M_a f(M_s s)) / 2

    M_s, M_a: the half turn's signs on the observation and the action (-1 on every
    lateral component, x and y, of a polar or an axial vector). Then pi(M_s s) = M_a pi(s)
    for any network f, exactly: the actor cannot prefer a direction the scene does not
    give it, and where the observation is the same after the half turn (before any
    contact, or a peg on the hole's axis) its lateral action is 0.

    `pair(x)` stacks x and its half turn along a new first dimension (one forward of f for
    both, any batch shape); `combine(a)` averages f's two halves back. A window of observations
    [..., K, D + 1] (the observed flag last) is turned with the flag kept (`pair(window,
    flagged=True)`)."""

    def __init__(self, observation_names: Sequence[str], action_names: Sequence[str], obs_dim: int):
        super().__init__()
        turn = MIRRORS.index(("x", "y"))
        obs_sign = observation_mirror_signs(observation_names, obs_dim)[turn]
        self.register_buffer("obs_sign", obs_sign)
        self.register_buffer("action_sign", mirror_signs(action_names)[turn])
        # a window row is an observation and its observed flag, which the turn keeps;
        # derived from obs_sign, so not saved with the weights
        self.register_buffer("window_sign", torch.cat([obs_sign, obs_sign.new_ones(1)]), False)

    def pair(self, x: torch.Tensor, flagged: bool = False) -> torch.Tensor:
        """stack([x, M_s x]) (a new first dimension of 2); `flagged`: x's last column is a
        flag, left as it is."""
        return torch.stack([x, x * (self.window_sign if flagged else self.obs_sign)])

    def combine(self, action: torch.Tensor) -> torch.Tensor:
        """(a[0] + M_a a[1]) / 2 for a = f(pair(x))."""
        return 0.5 * (action[0] + action[1] * self.action_sign)


class HalfTurnAveraged(nn.Module):
    """A memoryless actor network made equivariant by `HalfTurn` (observation [..., D] in,
    action [..., A] out); `net` is the plain network (its state_dict keys under `net.`)."""

    def __init__(self, net: nn.Module, turn: HalfTurn) -> None:
        super().__init__()
        self.net = net
        self.turn = turn

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return self.turn.combine(self.net(self.turn.pair(observation)))
