"""The feasibility bound of a scene (docs/robustness.md, "Where the teacher fails"): a
privileged insert controller that reads what no sensor gives, the peg's true pose from the
simulator, and servoes it onto the hole's axis before it lets the peg descend.

    bound = PrivilegedServo.from_env(env)                # env = pegrl.envs.factory.make_env
    record = run_episode(env, bound, seed, max_steps)    # or `--controllers bound` in a grid

The learned insert policy and its teacher see pz and the wrist's force and torque only;
this controller sees the true tip position p and tilt (roll, pitch) in the task frame
(`PegTask.state`, free of the sensor's bias, noise and deadband) and acts with the same
action, speeds and step as they do. Its law, in SI units (`ServoGains`):

- always: v_xy = -k_p p_xy and w_xy = -k_w (roll, pitch); with yaw control
  (`insert.yaw_control`, a non-round part) also w_z = -k_y psi, psi the peg's yaw off its
  nearest fit (`GeometryConfig.yaw_misalignment`), and both gates below also need |psi|
  small (coarse: `approach_yaw_deg`; fine: `entry_yaw_clearances` c / (D / 2), the turn
  at which a corner at D / 2 from the axis moves by that many clearances); without it the
  yaw is held by the phase, as for every insert controller;
- above the bore (pz > h = bore_z + entry_margin): descend towards h at
  min(`approach_speed`, `height_gain` (pz - h)), never below `entry_speed`, once the peg
  is within `approach_lateral` of the axis and `approach_tilt` of vertical, else hold
  height; so the peg slows before h, above the bore, and passes it finely aligned only;
- at the bore entry (bore_z - entry_depth < pz <= h): descend at `entry_speed` only while
  within the fine tolerances, relative to the radial clearance c (a peg tilted by theta
  spans D sin(theta) more than its diameter: it wedges once that exceeds 2 c, theta ~ 2 c /
  D, 0.11 deg at the nominal 25 um); out of them, hold height above the bore's top and
  rise at `retreat_speed` below it (a peg caught at the entry is freed, not pushed);
- in the bore: descend at `bore_speed`;
- everywhere the pushing force is capped: above `force_limit` (|Fz| pressing down) vz
  backs off by `force_gain` per newton.

Where it fails, a scene is out of reach of any controller that acts through this action
and step with what pegrl simulates (the jamming and wedging geometry, or the friction
holding a rim on the chamfer), not of what the sensors tell.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pegrl.config import RecipeConfig
from pegrl.errors import PegrlError
from pegrl.evaluation.episodes import composer_env_of
from pegrl.sim.phases import INSERT, PegState, get_phase


@dataclass(frozen=True)
class ServoGains:
    """The privileged servo's gains and gates (SI units; tolerances relative to the
    geometry where the geometry sets them)."""

    lateral_gain: float = 10.0
    """k_p, 1/s: v_xy = -k_p p_xy."""
    tilt_gain: float = 10.0
    """k_w, 1/s: w_xy = -k_w (roll, pitch)."""
    approach_speed: float = 0.04
    """m/s of descent above the bore once coarsely aligned."""
    approach_lateral: float = 2e-4
    """m: the coarse alignment's lateral tolerance."""
    approach_tilt_deg: float = 0.3
    """deg: the coarse alignment's tilt tolerance."""
    height_gain: float = 20.0
    """1/s: the approach slows in proportion to the height left above the fine gate."""
    entry_margin: float = 3e-4
    """m above the bore's top where the fine gate starts."""
    retreat_speed: float = 0.002
    """m/s of rise where the fine gate is closed inside the bore's top."""
    entry_depth: float = 2e-3
    """m below the bore's top where the fine gate ends."""
    entry_speed: float = 0.015
    """m/s of descent through the entry while finely aligned."""
    entry_lateral_clearances: float = 0.5
    """The fine lateral tolerance in radial clearances c."""
    entry_tilt_wedge: float = 0.5
    """The fine tilt tolerance in wedging angles 2 c / D."""
    bore_speed: float = 0.075
    """m/s of descent in the bore."""
    force_limit: float = 15.0
    """N of pushing force (Fz > 0 presses the peg down on what it touches) above which the
    descent backs off."""
    force_gain: float = 0.002
    """m/s per N above `force_limit`."""
    yaw_gain: float = 10.0
    """k_y, 1/s: w_z = -k_y psi (with yaw control)."""
    approach_yaw_deg: float = 0.3
    """deg: the coarse alignment's yaw tolerance."""
    entry_yaw_clearances: float = 0.5
    """The fine yaw tolerance in clearances c at the corner, c / (D / 2) rad each."""


def servo_action(
    state: PegState, cfg: RecipeConfig, gains: ServoGains = ServoGains()
) -> np.ndarray:
    """The servo's insert action [vx, vy, vz, wx, wy] (and wz with yaw control) in
    [-1, 1] from the true `state`."""
    geometry, control = cfg.sim.geometry, cfg.control("insert")
    c = geometry.radial_clearance
    bore_z = cfg.insert.start_z - geometry.chamfer_depth
    p, (roll, pitch) = state.position, state.orientation[:2]
    lateral = float(np.hypot(p[0], p[1]))
    tilt = math.hypot(roll, pitch)
    wedge = 2.0 * c / geometry.peg_diameter
    yaw_control = cfg.insert.yaw_control
    psi = geometry.yaw_misalignment(float(state.orientation[2])) if yaw_control else 0.0
    pz = float(p[2])
    gate = bore_z + gains.entry_margin
    if pz > gate:
        aligned = (
            lateral < gains.approach_lateral
            and tilt < math.radians(gains.approach_tilt_deg)
            and abs(psi) < math.radians(gains.approach_yaw_deg)
        )
        slowed = min(gains.approach_speed, gains.height_gain * (pz - gate))
        vz = -max(slowed, gains.entry_speed) if aligned else 0.0
    elif pz > bore_z - gains.entry_depth:
        aligned = (
            lateral < gains.entry_lateral_clearances * c
            and tilt < gains.entry_tilt_wedge * wedge
            and abs(psi) < gains.entry_yaw_clearances * c / (0.5 * geometry.peg_diameter)
        )
        retreat = gains.retreat_speed if pz < bore_z else 0.0
        vz = -gains.entry_speed if aligned else retreat
    else:
        vz = -gains.bore_speed
    push = float(state.force[2]) - gains.force_limit
    if push > 0:
        vz += gains.force_gain * push
    v = np.array([-gains.lateral_gain * p[0], -gains.lateral_gain * p[1], vz])
    w = -gains.tilt_gain * np.array([roll, pitch])
    if yaw_control:
        w = np.append(w, -gains.yaw_gain * psi)
    action = np.concatenate([v / control.max_linear_speed, w / control.max_angular_speed])
    return np.clip(action, -1.0, 1.0)


class PrivilegedServo(TensorDictModuleBase):
    """`servo_action` as a TorchRL policy module on a pegrl insert env: it reads the true
    state from the env's composer task at every call and writes `action` (the observation
    is there for the interface only)."""

    def __init__(self, composer_env, cfg: RecipeConfig, gains: ServoGains = ServoGains()):
        super().__init__()
        self.in_keys = ["observation"]
        self.out_keys = ["action"]
        self.composer_env, self.cfg, self.gains = composer_env, cfg, gains

    @classmethod
    def from_env(cls, env) -> PrivilegedServo:
        """The servo of an insert env built by `make_env` (a one-line `PegrlError` for
        another phase or env)."""
        composer = composer_env_of(env)
        if composer is None or get_phase(env.base_env.phase) is not INSERT:
            raise PegrlError("the feasibility bound acts on an insert env of pegrl (make_env)")
        return cls(composer, env.recipe)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        task, physics = self.composer_env.task, self.composer_env.physics
        action = servo_action(task.state(physics), self.cfg, self.gains)
        obs = tensordict.get("observation")
        tensordict.set("action", torch.as_tensor(action, dtype=torch.float32, device=obs.device))
        return tensordict
