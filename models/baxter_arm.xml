<!--
  Rethink Baxter, right arm (7 DoF) on a fixed pedestal and torso, primitive geoms only.
  Kinematics from Rethink's baxter_arm.urdf (BSD), numbers in /work/shared/ROBOTS.md and
  models/README_baxter.md: every joint origin below is the URDF origin xyz / rpy
  (eulerseq="XYZ" = URDF roll-pitch-yaw about fixed axes), every joint rotates about its
  local z axis, limits / efforts / child-link masses as published. Link inertias are those
  of the primitive shapes scaled to the published masses (the URDF's full inertia tensors
  are not used).

  World frame: floor at z = 0; the robot's base/torso frame sits on the pedestal at
  z = 0.93 m (as in Rethink's simulator), x pointing forward, z up.

  Actuation: one position servo per joint (kp, kv) plus gravity compensation of the arm
  routed through the actuators (body gravcomp + joint actuatorgravcomp), so the total joint
  torque (servo + gravity compensation) is clamped to the published effort limit by
  actuatorfrcrange. qfrc_actuator is what the series-elastic joints measure.

  Tool: a closed electric parallel gripper below the hand: the closed fingers form a block
  4 cm wide (hand x), 2 cm thick (hand y, the opening direction) and 11 cm long (hand z).
  It pushes with its side: the 4 cm x 11 cm face whose outward normal is the hand +y axis.
  Sites: "right_ft_sensor" at the hand frame (the wrist flange, between right_wrist and
  right_hand: the force/torque sensors measure what the wrist exerts on hand + gripper);
  "right_ee" on the tool axis 9.5 cm below the flange (4 cm above the finger tips, the
  pushing point); "right_push_face" at the centre of the pushing face.
  Only the gripper collides (contype 1, conaffinity 1); the arm links are visual.
-->
<mujoco model="baxter_right_arm">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="baxter">
      <joint axis="0 0 1" armature="0.05" damping="0.0" actuatorgravcomp="true"/>
      <geom contype="0" conaffinity="0" group="2" density="0" rgba="0.55 0.1 0.1 1"/>
      <default class="baxter_link">
        <geom type="capsule" rgba="0.6 0.12 0.12 1"/>
      </default>
      <default class="baxter_gripper">
        <geom contype="1" conaffinity="1" group="3" condim="3" friction="1.0 0.005 0.0001"
              solref="0.005 1" solimp="0.95 0.99 0.0005 0.5 2" rgba="0.25 0.25 0.28 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="pedestal" pos="0 0 0">
      <geom name="pedestal_geom" type="cylinder" size="0.2 0.4" pos="0 0 0.4" contype="0"
            conaffinity="0" group="2" rgba="0.3 0.3 0.3 1"/>
      <body name="torso" pos="0 0 0.93">
        <geom name="torso_geom" type="box" size="0.12 0.16 0.3" pos="-0.06 0 0.2" contype="0"
              conaffinity="0" group="2" rgba="0.2 0.2 0.2 1"/>
        <body name="right_arm_mount" pos="0.024645 -0.219645 0.118588" euler="0 0 -0.7853981633974483">
          <body name="right_upper_shoulder" pos="0.055695 0 0.011038" childclass="baxter" gravcomp="1">
            <joint name="right_s0" range="-1.70168 1.70168" actuatorfrcrange="-50 50"/>
            <geom name="right_upper_shoulder_geom" type="cylinder" size="0.065 0.135"
                  pos="0 0 0.135" mass="5.70044"/>
            <geom class="baxter_link" size="0.06" fromto="0 0 0.27035 0.069 0 0.27035"/>
            <body name="right_lower_shoulder" gravcomp="1" pos="0.069 0 0.27035" euler="-1.5707963267948966 0 0">
              <joint name="right_s1" range="-2.147 1.047" actuatorfrcrange="-100 100"/>
              <geom name="right_lower_shoulder_geom" class="baxter_link" size="0.06"
                    fromto="0 0 0 0.102 0 0" mass="3.22698"/>
              <body name="right_upper_elbow" gravcomp="1" pos="0.102 0 0" euler="1.5707963267948966 0 1.5707963267948966">
                <joint name="right_e0" range="-3.05418 3.05418" actuatorfrcrange="-50 50"/>
                <geom name="right_upper_elbow_geom" class="baxter_link" size="0.055"
                      fromto="0 0 0 0 0 0.26242" mass="4.31272"/>
                <geom class="baxter_link" size="0.05" fromto="0 0 0.26242 0.069 0 0.26242"/>
                <body name="right_lower_elbow" gravcomp="1" pos="0.069 0 0.26242" euler="-1.5707963267948966 -1.5707963267948966 0">
                  <joint name="right_e1" range="-0.05 2.618" actuatorfrcrange="-50 50"/>
                  <geom name="right_lower_elbow_geom" class="baxter_link" size="0.05"
                        fromto="0 0 0 0.10359 0 0" mass="2.07206"/>
                  <body name="right_upper_forearm" gravcomp="1" pos="0.10359 0 0" euler="1.5707963267948966 0 1.5707963267948966">
                    <joint name="right_w0" range="-3.059 3.059" actuatorfrcrange="-15 15" armature="0.02"/>
                    <geom name="right_upper_forearm_geom" class="baxter_link" size="0.045"
                          fromto="0 0 0 0 0 0.2707" mass="2.24665"/>
                    <body name="right_lower_forearm" gravcomp="1" pos="0.01 0 0.2707" euler="-1.5707963267948966 -1.5707963267948966 0">
                      <joint name="right_w1" range="-1.5708 2.094" actuatorfrcrange="-15 15" armature="0.02"/>
                      <geom name="right_lower_forearm_geom" class="baxter_link" size="0.04"
                            fromto="0 0 0 0.115975 0 0" mass="1.60979"/>
                      <body name="right_wrist" gravcomp="1" pos="0.115975 0 0" euler="1.5707963267948966 0 1.5707963267948966">
                        <joint name="right_w2" range="-3.059 3.059" actuatorfrcrange="-15 15" armature="0.02"/>
                        <geom name="right_wrist_geom" type="cylinder" size="0.04 0.045"
                              pos="0 0 0.055" mass="0.35093"/>
                        <body name="right_hand" gravcomp="1" pos="0 0 0.11355">
                          <!-- hand (URDF mass 0.191 kg) + electric gripper (estimated 0.3 kg) -->
                          <geom name="right_hand_geom" type="cylinder" size="0.04 0.005"
                                pos="0 0 -0.005" mass="0.191"/>
                          <geom name="right_gripper_base" class="baxter_gripper" type="box"
                                size="0.025 0.045 0.0125" pos="0 0 0.0125" mass="0.2"/>
                          <geom name="right_gripper_fingers" class="baxter_gripper" type="box"
                                size="0.02 0.01 0.055" pos="0 0 0.08" mass="0.1"/>
                          <site name="right_ft_sensor" pos="0 0 0" size="0.01" rgba="0 0.8 0 1"/>
                          <site name="right_ee" pos="0 0 0.095" size="0.006" rgba="0 0 1 1"/>
                          <site name="right_push_face" pos="0 0.01 0.095" size="0.004" rgba="1 1 0 1"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="right_s0_servo" joint="right_s0" kp="3000" kv="150"/>
    <position name="right_s1_servo" joint="right_s1" kp="3000" kv="150"/>
    <position name="right_e0_servo" joint="right_e0" kp="1500" kv="70"/>
    <position name="right_e1_servo" joint="right_e1" kp="1500" kv="60"/>
    <position name="right_w0_servo" joint="right_w0" kp="300" kv="6"/>
    <position name="right_w1_servo" joint="right_w1" kp="300" kv="8"/>
    <position name="right_w2_servo" joint="right_w2" kp="120" kv="3"/>
  </actuator>

  <sensor>
    <force name="right_wrist_force" site="right_ft_sensor"/>
    <torque name="right_wrist_torque" site="right_ft_sensor"/>
    <jointactuatorfrc name="right_s0_torque" joint="right_s0"/>
    <jointactuatorfrc name="right_s1_torque" joint="right_s1"/>
    <jointactuatorfrc name="right_e0_torque" joint="right_e0"/>
    <jointactuatorfrc name="right_e1_torque" joint="right_e1"/>
    <jointactuatorfrc name="right_w0_torque" joint="right_w0"/>
    <jointactuatorfrc name="right_w1_torque" joint="right_w1"/>
    <jointactuatorfrc name="right_w2_torque" joint="right_w2"/>
  </sensor>
</mujoco>
