"""Knowledge-driven guide controllers (method §5, paper eqs. 5 and 10, and the insert
guide's `rim` law beyond the paper).

Pure numpy laws on observation vectors in physical units (method §2 order), broadcasting
over leading dimensions; they return *normalised* actions in [-1, 1] (velocity divided by
the recipe's maximum tool speed), the same space the actor acts in, so that guided
collection and actor pretraining (method §6) can use them directly.

Sign convention (docs/architecture.md): F and T are what the environment exerts on the
peg, task frame. Moving along F complies with the contact, so force gains are > 0;
position gains are < 0 (drive p to 0) and b1, b2 < 0 (descend).

The insert guide has two laws (`insert.guide.law`): `paper`, eq. 10, and `rim`, eq. 10
with a lateral correction from the torque while the rim rests on the chamfer, a slow bore
entry and a faster rotational compliance (docs/journal/, "The best scripted
controller", measures why and how well). `insert_guide_action` is the one entry point;
given the episode's contact friction (a scene fact, not an observation) it is also the
privileged teacher of `insert.guide.low_friction_below`: the rim law with a second gain
set where the friction is low.
"""

from __future__ import annotations

import numpy as np

from pegrl.config import ControlConfig, InsertGuideConfig, RimGuideConfig, SearchGuideConfig
from pegrl.config.validation import INSERT_GUIDE_LAWS
from pegrl.errors import PegrlError


def search_guide_action(
    observation: np.ndarray, gains: SearchGuideConfig, control: ControlConfig
) -> np.ndarray:
    """Eq. 5, translational part: [vx, vy, vz] from [px, py, pz, Fx, Fy, Fz].

    The rotational part of eq. 5 is the search phase's inner orientation loop
    (`search_orientation_hold`), applied to the agent's actions too (eq. 4).
    """
    obs = np.asarray(observation, dtype=float)
    px, py, fx, fy = obs[..., 0], obs[..., 1], obs[..., 3], obs[..., 4]
    v = np.stack(
        [
            gains.kx1 * px + gains.kx2 * fx,
            gains.ky1 * py + gains.ky2 * fy,
            np.full_like(px, gains.b1),
        ],
        axis=-1,
    )
    return np.clip(v / control.max_linear_speed, -1.0, 1.0)


def search_orientation_hold(
    orientation: np.ndarray, torque: np.ndarray, gains: SearchGuideConfig
) -> np.ndarray:
    """Eq. 5, rotational part: [wx, wy] = [kx3 alpha + kx4 Tx, ky3 beta + ky4 Ty] (rad/s)."""
    alpha, beta = orientation[..., 0], orientation[..., 1]
    return np.stack(
        [
            gains.kx3 * alpha + gains.kx4 * torque[..., 0],
            gains.ky3 * beta + gains.ky4 * torque[..., 1],
        ],
        axis=-1,
    )


def insert_guide_action(
    observation: np.ndarray,
    gains: InsertGuideConfig,
    control: ControlConfig,
    friction: np.ndarray | None = None,
) -> np.ndarray:
    """The insert guide's action from [pz, Fx, Fy, Fz, Tx, Ty] (and Tz, which only the
    rim law's turn_torque reads) by the law `gains.law`
    selects (`INSERT_GUIDE_LAWS`): the one entry point of guided collection, pretraining
    and every evaluation of the guide (method §5).

    `friction` (..., 1): the episode's contact friction, read only by the privileged
    teacher (`gains.low_friction_below` set): rows at or below it act with
    `gains.low_friction_rim`, the others with `gains.rim`; None (no scene, as in
    pretraining's drawn states): `gains.rim` for every row."""
    if gains.law == "paper":
        return paper_insert_action(observation, gains, control)
    if gains.law == "rim":
        action = rim_insert_action(observation, gains, control)
        if not gains.privileged or friction is None:
            return action
        # in float32, the env's dtype: 0.15 arrives as 0.15000000596, above float64 0.15
        low = np.float32(friction) <= np.float32(gains.low_friction_below)
        if not low.any():
            return action
        fast = rim_insert_action(observation, gains, control, gains.low_friction_rim)
        return np.where(low, fast, action)
    raise PegrlError(
        f"insert.guide.law must be one of {', '.join(INSERT_GUIDE_LAWS)}, got {gains.law!r}"
    )


def yaw_compliance(
    torque_z: np.ndarray, gains: InsertGuideConfig, control: ControlConfig
) -> np.ndarray:
    """The insert guide's yaw rate (..., 1) from Tz (..., 1) under insert.yaw_control:
    wz = yaw_gain x Tz, normalised by max_angular_speed and clipped to [-1, 1]. The hole's
    faces push a turned peg's corners back towards alignment, and complying with that
    torque turns it there (docs/parts.md)."""
    return np.clip(gains.yaw_gain * torque_z / control.max_angular_speed, -1.0, 1.0)


def _normalised(v: np.ndarray, w: np.ndarray, control: ControlConfig) -> np.ndarray:
    """[v / max_linear_speed, w / max_angular_speed] clipped to [-1, 1]."""
    action = np.concatenate([v / control.max_linear_speed, w / control.max_angular_speed], axis=-1)
    return np.clip(action, -1.0, 1.0)


def paper_insert_action(
    observation: np.ndarray, gains: InsertGuideConfig, control: ControlConfig
) -> np.ndarray:
    """Eq. 10: [vx, vy, vz, wx, wy] from [pz, Fx, Fy, Fz, Tx, Ty].

    `vz = b2 + kz5 Fz`: with kz5 = 0 this is eq. 10 as printed; kz5 > 0 slows the push as
    the axial force rises (it settles at Fz = -b2 / kz5), see docs/results.md for why.
    """
    obs = np.asarray(observation, dtype=float)
    fx, fy, fz, tx, ty = obs[..., 1], obs[..., 2], obs[..., 3], obs[..., 4], obs[..., 5]
    vz = gains.b2 + gains.kz5 * fz
    v = np.stack([gains.kx5 * fx, gains.ky5 * fy, vz], axis=-1)
    w = np.stack([gains.kx6 * tx, gains.ky6 * ty], axis=-1)
    return _normalised(v, w, control)


def rim_contact_offset(observation: np.ndarray, min_force: float) -> tuple[np.ndarray, np.ndarray]:
    """Where the contact sits relative to the tip centre, (cx, cy) in m, from the torque.

    With the rim resting on the chamfer the contact force is nearly axial, F ~ (0, 0, Fz),
    and applied at r = (cx, cy, 0) from the tip, so T = r x F = (cy Fz, -cx Fz, 0): hence
    c = (-Ty, Tx) / Fz, the centroid of the rim's contact points. Zero where Fz <=
    min_force (no contact to locate).
    """
    obs = np.asarray(observation, dtype=float)
    fz, tx, ty = obs[..., 3], obs[..., 4], obs[..., 5]
    touching = fz > min_force
    fz_safe = np.where(touching, fz, 1.0)
    return np.where(touching, -ty / fz_safe, 0.0), np.where(touching, tx / fz_safe, 0.0)


def rim_insert_action(
    observation: np.ndarray,
    gains: InsertGuideConfig,
    control: ControlConfig,
    rim: RimGuideConfig | None = None,
) -> np.ndarray:
    """Eq. 10 with changes by tip height pz (gains `gains.rim`, docs/robustness.md):

    - on the chamfer (pz > rim_z): `v_xy = k5 F_xy - lateral_gain c`, c the contact
      offset from the torque (`rim_contact_offset`), at most lateral_speed (None: no
      cap): the peg moves away from the side it rests on, which eq. 10 cannot do once
      friction holds the rim (F_xy ~ 0 in the friction cone); no rotation (there the
      torque locates the contact, not a tilt); before the first contact (Fz <=
      min_force) vz descends at approach_descent (None: b2), in free space, and at b2
      again below approach_slow_z (None: no slow-down);
    - in the bore entry (entry_z < pz <= rim_z): `vz = entry_descent + entry_force_gain Fz`
      (None: kz5), a slow push, so that the rotation rights the peg before a two-point
      contact wedges it (or a fast one that slows as the peg resists);
    - below entry_z: `vz = d + bore_force_gain Fz` (None: kz5), d = bore_descent below
      bore_fast_z (None: entry_z) and eq. 10's b2 above it, b2 also for an unset
      bore_descent: a fast descent only where the peg no longer sticks and slips;
    - below rim_z: `w = angular_gain T` instead of eq. 10's kx6, ky6;
    - on the chamfer with Tz observed (a 7th column, insert.yaw_control) and turn_torque
      set: the push is turn_descent where |Tz| > turn_torque, so that a turned peg is
      pushed lightly while its hole's faces turn it (docs/turning.md, "A turning push").
    - with Tz observed and lateral_hold_tz set: no chamfer correction where |Tz| >
      lateral_hold_tz (the turning corner, not an offset, places the contact there).

    Elsewhere (and for vz on the chamfer once the rim touches it) it is eq. 10. `rim`: the
    rim gains to act with (None: `gains.rim`; the privileged teacher passes
    `gains.low_friction_rim`); eq. 10's gains are `gains`' in both cases.
    """
    obs = np.asarray(observation, dtype=float)
    rim = gains.rim if rim is None else rim
    pz, fx, fy, fz = obs[..., 0], obs[..., 1], obs[..., 2], obs[..., 3]
    torque = obs[..., 4:6]
    on_chamfer = pz > rim.rim_z
    cx, cy = rim_contact_offset(obs, rim.min_force)
    lateral = np.where(on_chamfer, rim.lateral_gain, 0.0)
    if rim.lateral_speed is not None:  # at most lateral_speed, c's direction kept
        reach = np.hypot(cx, cy) * rim.lateral_gain
        lateral = lateral * np.minimum(1.0, rim.lateral_speed / np.maximum(reach, 1e-12))
    entering = ~on_chamfer & (pz > rim.entry_z)
    in_bore = pz <= rim.entry_z
    bore = gains.b2 if rim.bore_descent is None else rim.bore_descent
    bore_kz = gains.kz5 if rim.bore_force_gain is None else rim.bore_force_gain
    fast_z = rim.entry_z if rim.bore_fast_z is None else rim.bore_fast_z  # <= entry_z
    approach = gains.b2 if rim.approach_descent is None else rim.approach_descent
    if rim.approach_slow_z is not None:  # slow again before the highest first contact
        approach = np.where(pz > rim.approach_slow_z, approach, gains.b2)
    tz = np.abs(obs[..., 6]) if obs.shape[-1] > 6 else None  # Tz, with insert.yaw_control
    if rim.lateral_hold_tz is not None and tz is not None:  # turn first, then centre
        lateral = np.where(tz > rim.lateral_hold_tz, 0.0, lateral)
    push = gains.b2
    if rim.turn_torque is not None and tz is not None:
        push = np.where(tz > rim.turn_torque, rim.turn_descent, gains.b2)
    chamfer = np.where(fz > rim.min_force, push, approach)
    descent = np.select(
        [on_chamfer, entering, pz <= fast_z], [chamfer, rim.entry_descent, bore], gains.b2
    )
    entry_kz = gains.kz5 if rim.entry_force_gain is None else rim.entry_force_gain
    kz = np.select([in_bore, entering], [bore_kz, entry_kz], gains.kz5)
    v = np.stack(
        [gains.kx5 * fx - lateral * cx, gains.ky5 * fy - lateral * cy, descent + kz * fz],
        axis=-1,
    )
    w = np.where(on_chamfer[..., None], 0.0, rim.angular_gain * torque)
    return _normalised(v, w, control)
