<!--
  Test bench for the TVDa axle (paper, section 2.3, Fig. 5 and Fig. 7).

  The axle case is fixed to the bench (the world). Each half shaft drives a
  load: a dynamometer rotor on its own hinge, joined to the shaft by a 1:1
  coupling (left_shaft_coupling, right_shaft_coupling). The generalized force
  of that coupling is what a torque sensor between shaft and load reads.

  Two bench set-ups (chosen by tvda_mj.model from params.rig.shaft_mode):
    speed  Fig. 5: the dynamometers hold commanded speeds (velocity servos).
    held   Fig. 7: the loads are locked (left_hold, right_hold active).
  This file is the "speed" set-up; both hold equalities start inactive.
  The axle is attached from axle.xml (MuJoCo's <attach>); tvda_mj.model does
  the same attachment with dm_control.mjcf. Loads on its own:
  python -m mujoco.viewer mjcf/rig.xml
-->
<mujoco model="tvda_rig">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" solver="Newton" iterations="100" tolerance="1e-10"/>

  <asset>
    <model name="axle" file="axle.xml"/>
  </asset>

  <default>
    <default class="rig">
      <joint type="hinge" axis="0 1 0"/>
      <equality solref="0.002 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
      <geom contype="0" conaffinity="0" group="1" density="0" rgba="0.55 0.25 0.20 1"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 0 2" dir="0 0 -1"/>
    <body name="bench" childclass="rig">
      <geom name="bench_plate" type="box" size="0.40 1.00 0.02" pos="0 0 -0.25" rgba="0.3 0.3 0.3 1"/>
      <!-- The axle case bolted to the bench; the axle's names get the prefix "axle/". -->
      <body name="axle_mount">
        <attach model="axle" body="axle_case" prefix="axle/"/>
      </body>
      <body name="left_load" pos="0 0.80 0">
        <joint name="left_load"/>
        <inertial pos="0 0 0" mass="40" diaginertia="0.12 0.2 0.12"/>
        <geom type="cylinder" size="0.15 0.10" euler="1.5708 0 0"/>
      </body>
      <body name="right_load" pos="0 -0.80 0">
        <joint name="right_load"/>
        <inertial pos="0 0 0" mass="40" diaginertia="0.12 0.2 0.12"/>
        <geom type="cylinder" size="0.15 0.10" euler="1.5708 0 0"/>
      </body>
    </body>
  </worldbody>

  <equality>
    <joint name="left_shaft_coupling" class="rig" joint1="left_load" joint2="axle/left_shaft" polycoef="0 1 0 0 0"/>
    <joint name="right_shaft_coupling" class="rig" joint1="right_load" joint2="axle/right_shaft" polycoef="0 1 0 0 0"/>
    <joint name="left_hold" class="rig" joint1="left_load" polycoef="0 0 0 0 0" active="false"/>
    <joint name="right_hold" class="rig" joint1="right_load" polycoef="0 0 0 0 0" active="false"/>
  </equality>

  <actuator>
    <!-- Dynamometer speed loops: torque = kv (commanded - actual speed). -->
    <velocity name="left_dyno" class="rig" joint="left_load" kv="2000"/>
    <velocity name="right_dyno" class="rig" joint="right_load" kv="2000"/>
  </actuator>

  <sensor>
    <jointvel name="left_load_speed" joint="left_load"/>
    <jointvel name="right_load_speed" joint="right_load"/>
  </sensor>
</mujoco>
