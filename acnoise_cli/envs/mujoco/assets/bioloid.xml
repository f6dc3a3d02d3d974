<!-- A Bioloid-sized humanoid (the paper's Sec. V-D robot): 18 hinge joints, one servo each, as
     the Bioloid Premium's 18 Dynamixel AX-12A. Link lengths and masses are round figures of
     that class (about 0.37 m, 1.7 kg), not a measured copy of the kit; servo constants, and
     what is assumed: acnoise_cli/envs/mujoco/servo.py and docs/tasks.md.
     x forward, y left, z up. Positive hip_y swings a leg back, positive knee bends it. -->
<mujoco model="bioloid">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0025" integrator="implicitfast"/>
  <default>
    <!-- armature: the AX-12A's rotor seen through its 254:1 gearbox (estimate, docs/tasks.md) -->
    <joint type="hinge" armature="0.005" damping="0.01"/>
    <!-- no self-contact, except foot against foot (contype 3 below) -->
    <geom contype="1" conaffinity="0" condim="3" friction="1 0.02 0.01" rgba="0.75 0.75 0.8 1"/>
    <motor gear="1.5"/>  <!-- the AX-12A's stall torque [N·m], at 12 V -->
    <default class="foot">
      <geom contype="3" conaffinity="2" rgba="0.3 0.3 0.35 1"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 0 2" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="0 0 0.05" contype="0" conaffinity="1" rgba="0.4 0.5 0.4 1"/>
    <body name="torso" pos="0 0 0.3">
      <freejoint name="root"/>
      <!-- controller, battery and the shoulder servos' frame -->
      <geom name="torso" type="box" size="0.03 0.06 0.05" mass="0.5"/>
      <geom name="head" type="box" pos="0 0 0.075" size="0.025 0.025 0.025" mass="0.05"/>
      <body name="right_upper_arm" pos="0 -0.075 0.035">
        <joint name="right_shoulder_y" axis="0 1 0" range="-3 3"/>
        <joint name="right_shoulder_x" axis="1 0 0" range="-1.6 1.6"/>
        <geom type="box" pos="0 0 -0.035" size="0.015 0.015 0.035" mass="0.1"/>
        <body name="right_forearm" pos="0 0 -0.07">
          <joint name="right_elbow" axis="0 1 0" range="-2.5 0.1"/>
          <geom type="box" pos="0 0 -0.04" size="0.012 0.012 0.04" mass="0.08"/>
        </body>
      </body>
      <body name="left_upper_arm" pos="0 0.075 0.035">
        <joint name="left_shoulder_y" axis="0 1 0" range="-3 3"/>
        <joint name="left_shoulder_x" axis="1 0 0" range="-1.6 1.6"/>
        <geom type="box" pos="0 0 -0.035" size="0.015 0.015 0.035" mass="0.1"/>
        <body name="left_forearm" pos="0 0 -0.07">
          <joint name="left_elbow" axis="0 1 0" range="-2.5 0.1"/>
          <geom type="box" pos="0 0 -0.04" size="0.012 0.012 0.04" mass="0.08"/>
        </body>
      </body>
      <body name="right_hip" pos="0 -0.035 -0.06">
        <joint name="right_hip_z" axis="0 0 1" range="-0.8 0.8"/>
        <geom type="box" size="0.015 0.015 0.01" mass="0.06"/>
        <body name="right_pelvis" pos="0 0 -0.02">
          <joint name="right_hip_x" axis="1 0 0" range="-0.8 0.8"/>
          <geom type="box" size="0.018 0.018 0.01" mass="0.06"/>
          <body name="right_thigh" pos="0 0 -0.01">
            <joint name="right_hip_y" axis="0 1 0" range="-1.6 1.6"/>
            <geom type="box" pos="0 0 -0.0375" size="0.018 0.02 0.0375" mass="0.08"/>
            <body name="right_shin" pos="0 0 -0.075">
              <joint name="right_knee" axis="0 1 0" range="-0.1 2.4"/>
              <geom type="box" pos="0 0 -0.0375" size="0.018 0.02 0.0375" mass="0.08"/>
              <body name="right_ankle" pos="0 0 -0.075">
                <joint name="right_ankle_y" axis="0 1 0" range="-1.2 1.2"/>
                <geom type="box" size="0.015 0.018 0.01" mass="0.06"/>
                <body name="right_foot" pos="0 0 -0.01">
                  <joint name="right_ankle_x" axis="1 0 0" range="-0.8 0.8"/>
                  <geom name="right_foot" class="foot" type="box" pos="0.01 -0.005 -0.025"
                        size="0.05 0.033 0.005" mass="0.06"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="left_hip" pos="0 0.035 -0.06">
        <joint name="left_hip_z" axis="0 0 1" range="-0.8 0.8"/>
        <geom type="box" size="0.015 0.015 0.01" mass="0.06"/>
        <body name="left_pelvis" pos="0 0 -0.02">
          <joint name="left_hip_x" axis="1 0 0" range="-0.8 0.8"/>
          <geom type="box" size="0.018 0.018 0.01" mass="0.06"/>
          <body name="left_thigh" pos="0 0 -0.01">
            <joint name="left_hip_y" axis="0 1 0" range="-1.6 1.6"/>
            <geom type="box" pos="0 0 -0.0375" size="0.018 0.02 0.0375" mass="0.08"/>
            <body name="left_shin" pos="0 0 -0.075">
              <joint name="left_knee" axis="0 1 0" range="-0.1 2.4"/>
              <geom type="box" pos="0 0 -0.0375" size="0.018 0.02 0.0375" mass="0.08"/>
              <body name="left_ankle" pos="0 0 -0.075">
                <joint name="left_ankle_y" axis="0 1 0" range="-1.2 1.2"/>
                <geom type="box" size="0.015 0.018 0.01" mass="0.06"/>
                <body name="left_foot" pos="0 0 -0.01">
                  <joint name="left_ankle_x" axis="1 0 0" range="-0.8 0.8"/>
                  <geom name="left_foot" class="foot" type="box" pos="0.01 0.005 -0.025"
                        size="0.05 0.033 0.005" mass="0.06"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="right_hip_z" joint="right_hip_z"/>
    <motor name="right_hip_x" joint="right_hip_x"/>
    <motor name="right_hip_y" joint="right_hip_y"/>
    <motor name="right_knee" joint="right_knee"/>
    <motor name="right_ankle_y" joint="right_ankle_y"/>
    <motor name="right_ankle_x" joint="right_ankle_x"/>
    <motor name="left_hip_z" joint="left_hip_z"/>
    <motor name="left_hip_x" joint="left_hip_x"/>
    <motor name="left_hip_y" joint="left_hip_y"/>
    <motor name="left_knee" joint="left_knee"/>
    <motor name="left_ankle_y" joint="left_ankle_y"/>
    <motor name="left_ankle_x" joint="left_ankle_x"/>
    <motor name="right_shoulder_y" joint="right_shoulder_y"/>
    <motor name="right_shoulder_x" joint="right_shoulder_x"/>
    <motor name="right_elbow" joint="right_elbow"/>
    <motor name="left_shoulder_y" joint="left_shoulder_y"/>
    <motor name="left_shoulder_x" joint="left_shoulder_x"/>
    <motor name="left_elbow" joint="left_elbow"/>
  </actuator>
  <sensor>
    <subtreelinvel name="torso_subtreelinvel" body="torso"/>
  </sensor>
</mujoco>
