"""Cartesian velocity control of the tool (method §1).

A tool twist (linear and angular velocity of the TCP, task/world frame) becomes joint
velocities through the damped-least-squares inverse of the TCP Jacobian; the UR5's
integrated-velocity servos track them, like a UR's speedl on top of speedj.
"""

from __future__ import annotations

import mujoco
import numpy as np


def travel_wall(v_xy: np.ndarray, travel_xy: np.ndarray, travel: float, step: float) -> np.ndarray:
    """The sideways speed (vx, vy), m/s, with a wall at +-travel on each axis of the tool's
    commanded travel since it began (`travel_xy`, m: the arm's set point): this step's
    move (`step`, s) ends on the wall at most. The servos follow the set point with a lag,
    so the tool passes the wall by up to 0.14 mm at full speed and then settles on it
    (tests/test_lateral_travel.py)."""
    room = np.array([-travel, travel])[:, None] - np.asarray(travel_xy, dtype=float)
    return np.clip(v_xy, *(room / step))


def dls_solve(jac: np.ndarray, twist: np.ndarray, damping: float) -> np.ndarray:
    """qdot = J^T (J J^T + lambda^2 I)^-1 twist (damped least squares)."""
    jjt = jac @ jac.T
    jjt[np.diag_indices_from(jjt)] += damping**2
    return jac.T @ np.linalg.solve(jjt, twist)


def site_jacobian(physics, site_id: int, dof_ids: np.ndarray) -> np.ndarray:
    """6 x n Jacobian [linear; angular] of a site, world frame, over the given dofs."""
    model, data = physics.model.ptr, physics.data.ptr
    jacp = np.zeros((3, model.nv))
    jacr = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jacp, jacr, site_id)
    return np.vstack([jacp[:, dof_ids], jacr[:, dof_ids]])


def rotation_error(r_current: np.ndarray, r_target: np.ndarray) -> np.ndarray:
    """Axis-angle vector (world frame) rotating r_current onto r_target."""
    err = r_target @ r_current.T
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, err.flatten())
    vel = np.zeros(3)
    mujoco.mju_quat2Vel(vel, quat, 1.0)
    return vel


class CartesianVelocityController:
    """Maps a commanded TCP twist to the arm's joint-velocity servo commands.

    `physics` is always passed in (composer style); the controller holds only indices.
    """

    def __init__(
        self,
        physics,
        tcp_site_id: int,
        dof_ids: np.ndarray,
        actuator_ids: np.ndarray,
        joint_qpos_ids: np.ndarray,
        joint_range: np.ndarray,
        damping: float,
    ) -> None:
        self.tcp_site_id = tcp_site_id
        self.dof_ids = np.asarray(dof_ids)
        self.actuator_ids = np.asarray(actuator_ids)
        self.joint_qpos_ids = np.asarray(joint_qpos_ids)
        self.joint_range = np.asarray(joint_range)
        self.damping = damping
        model = physics.model
        self.ctrl_range = model.actuator_ctrlrange[self.actuator_ids].copy()
        self.act_adr = model.actuator_actadr[self.actuator_ids].copy()
        # intvelocity servo: tau = kp (act - q) - kv qdot, so at a constant joint speed the
        # joint lags its target by (kv / kp) qdot, a different delay on every joint, which
        # bends the tool path (about 1 mm at 20 mm/s). Leading the target by that amount
        # (velocity feed-forward) makes the steady-state tracking exact.
        bias = model.actuator_biasprm[self.actuator_ids]
        self.lead = bias[:, 2] / bias[:, 1]
        self._qdot = np.zeros(len(self.actuator_ids))

    def joint_velocities(self, physics, twist: np.ndarray) -> np.ndarray:
        jac = site_jacobian(physics, self.tcp_site_id, self.dof_ids)
        qdot = dls_solve(jac, np.asarray(twist, dtype=float), self.damping)
        return np.clip(qdot, self.ctrl_range[:, 0], self.ctrl_range[:, 1])

    def apply(self, physics, twist: np.ndarray) -> None:
        """Command the servos to move the TCP with `twist` = [v (m/s), w (rad/s)]."""
        qdot = self.joint_velocities(physics, twist)
        physics.data.act[self.act_adr] += self.lead * (qdot - self._qdot)
        physics.data.ctrl[self.actuator_ids] = qdot
        self._qdot = qdot

    def stop(self, physics) -> None:
        """Zero command, no lead: the servos hold their current targets."""
        physics.data.ctrl[self.actuator_ids] = 0.0
        self._qdot = np.zeros(len(self.actuator_ids))

    def solve_ik(
        self,
        physics,
        position: np.ndarray,
        rotation: np.ndarray,
        q_init: np.ndarray,
        iterations: int = 100,
        tolerance: float = 1e-9,
    ) -> np.ndarray:
        """Joint angles placing the TCP at (position, rotation), world frame (DLS IK).

        Angles are wrapped into the joint ranges at every iteration (method §8: clipped servo
        targets otherwise throw the arm around). Leaves the result in physics.data.qpos.
        """
        model, data = physics.model.ptr, physics.data.ptr
        q = np.array(q_init, dtype=float)
        for _ in range(iterations):
            data.qpos[self.joint_qpos_ids] = q
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            xpos = data.site_xpos[self.tcp_site_id]
            xmat = data.site_xmat[self.tcp_site_id].reshape(3, 3)
            err = np.concatenate([position - xpos, rotation_error(xmat, rotation)])
            if float(err @ err) < tolerance**2:
                break
            jac = site_jacobian(physics, self.tcp_site_id, self.dof_ids)
            q = q + dls_solve(jac, err, 1e-4)
            lo, hi = self.joint_range[:, 0], self.joint_range[:, 1]
            span = hi - lo
            q = np.where(q > hi, q - 2 * np.pi, q)
            q = np.where(q < lo, q + 2 * np.pi, q)
            q = np.clip(q, lo + 1e-6 * span, hi - 1e-6 * span)
        data.qpos[self.joint_qpos_ids] = q
        return q
