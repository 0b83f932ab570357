<!--
  Universal Robots UR5, written for pegrl from public data (no mesh, no download).

  Kinematics: the UR5 DH parameters published by Universal Robots
  ("Parameters for calculations of kinematics and dynamics", UR5):
    d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 (m),
    alpha = [pi/2, 0, 0, pi/2, -pi/2, 0].
  Written here in the joint-frame form of ROS-Industrial's ur_description ur5.urdf.xacro
  (shoulder offset 0.13585 and elbow offset -0.1197 with 0.13585 - 0.1197 + 0.093 = d4).

  Dynamics: link masses from the same UR table
    [3.7, 8.393, 2.275, 1.219, 1.219, 0.1879] kg,
  centres of mass and inertias from ur_description's cylinder approximation
  (radius 0.06 m; lengths 0.15, 0.56, 0.50, 0.12, 0.12, 0.0822 m):
    I_transverse = m (3 r^2 + h^2) / 12, I_axial = m r^2 / 2.
  The wrist values are recomputed from that formula (the xacro's wrist_1/2 inertias are a
  known typo).
  Joint torque limits: UR5 spec sheet, 150 N m (base, shoulder, elbow) and 28 N m (wrists).

  Actuators are integrated-velocity servos (MuJoCo `intvelocity`): the command is a joint
  velocity, the servo target is its integral, like a UR's speedj. Gains are set from the
  recipe by pegrl.sim.entities.UR5Arm. Collision geoms are off: only the peg touches the hole.
-->
<mujoco model="ur5">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="ur5">
      <joint axis="0 1 0" range="-6.283185 6.283185" armature="0.1" damping="0"/>
      <geom type="capsule" contype="0" conaffinity="0" group="1" rgba="0.7 0.7 0.7 1"/>
      <default class="ur5_blue">
        <geom rgba="0.25 0.45 0.75 1"/>
      </default>
      <intvelocity kp="3000" kv="100" ctrlrange="-3.14 3.14" forcerange="-150 150"/>
      <default class="ur5_wrist">
        <intvelocity forcerange="-28 28"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" childclass="ur5">
      <geom name="base_geom" type="cylinder" size="0.075 0.045" pos="0 0 0.045"/>
      <body name="shoulder_link" pos="0 0 0.089159">
        <inertial pos="0 0 0" mass="3.7" diaginertia="0.010268 0.010268 0.00666"/>
        <joint name="shoulder_pan" axis="0 0 1"/>
        <geom class="ur5_blue" size="0.06" fromto="0 0 -0.05 0 0 0.05"/>
        <geom size="0.06" fromto="0 0 0 0 0.13585 0"/>
        <body name="upper_arm_link" pos="0 0.13585 0" quat="0.7071068 0 0.7071068 0">
          <inertial pos="0 0 0.28" mass="8.393" diaginertia="0.226891 0.226891 0.0151074"/>
          <joint name="shoulder_lift"/>
          <geom class="ur5_blue" size="0.054" fromto="0 0 0 0 0 0.425"/>
          <body name="forearm_link" pos="0 -0.1197 0.425">
            <inertial pos="0 0 0.25" mass="2.275" diaginertia="0.049443 0.049443 0.004095"/>
            <joint name="elbow" range="-3.14159 3.14159"/>
            <geom size="0.045" fromto="0 0 0 0 0 0.39225"/>
            <body name="wrist_1_link" pos="0 0 0.39225" quat="0.7071068 0 0.7071068 0">
              <inertial pos="0 0 0" mass="1.219" diaginertia="0.002556 0.002556 0.0021942"/>
              <joint name="wrist_1"/>
              <geom class="ur5_blue" size="0.04" fromto="0 0 0 0 0.093 0"/>
              <body name="wrist_2_link" pos="0 0.093 0">
                <inertial pos="0 0 0" mass="1.219" diaginertia="0.002556 0.002556 0.0021942"/>
                <joint name="wrist_2" axis="0 0 1"/>
                <geom size="0.04" fromto="0 0 0 0 0 0.09465"/>
                <body name="wrist_3_link" pos="0 0 0.09465">
                  <inertial pos="0 0 0" mass="0.1879" diaginertia="0.000275 0.000275 0.000169"/>
                  <joint name="wrist_3"/>
                  <geom class="ur5_blue" type="cylinder" size="0.04 0.035" pos="0 0.0473 0"
                        quat="0.7071068 -0.7071068 0 0"/>
                  <!-- Tool flange: z out of the flange (DH d6 = 0.0823 along wrist_3's y). -->
                  <site name="flange" pos="0 0.0823 0" quat="0.7071068 -0.7071068 0 0"
                        size="0.005" group="4"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <intvelocity class="ur5" name="shoulder_pan" joint="shoulder_pan" actrange="-6.283185 6.283185"/>
    <intvelocity class="ur5" name="shoulder_lift" joint="shoulder_lift" actrange="-6.283185 6.283185"/>
    <intvelocity class="ur5" name="elbow" joint="elbow" actrange="-3.14159 3.14159"/>
    <intvelocity class="ur5_wrist" name="wrist_1" joint="wrist_1" actrange="-6.283185 6.283185"/>
    <intvelocity class="ur5_wrist" name="wrist_2" joint="wrist_2" actrange="-6.283185 6.283185"/>
    <intvelocity class="ur5_wrist" name="wrist_3" joint="wrist_3" actrange="-6.283185 6.283185"/>
  </actuator>
</mujoco>
