<!--
  The vehicle on flat ground (the road: plane z = 0). Road adhesion (mu, and
  the mu-split of section 5.2) is not a MuJoCo property here: the ground is
  frictionless for MuJoCo and the tyre model (tvda_mj/physics/tire.py) takes its lambda
  from params.road.
  Loads on its own in the viewer (python -m mujoco.viewer, then open this file).
-->
<mujoco model="tvda_scene">
  <!-- The car (model file), included as menagerie scenes include their robot: its names
       stay unprefixed, and its compiler, option and defaults are the model's (the include
       puts vehicle.xml's elements here, so they are not repeated). -->
  <include file="vehicle.xml"/>

  <!-- Adds one flag to the model's option (the other attributes stay vehicle.xml's): the car
       is one constraint island, so finding islands each step costs time and buys nothing.
       The energies of tvda_mj/physics/energy.py are computed when needed (mj_energyPos/Vel
       at the start and the end), not every step. -->
  <option>
    <flag island="disable"/>
  </option>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-20"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.32 0.32 0.34" rgb2="0.38 0.38 0.40"
             width="512" height="512" mark="edge" markrgb="0.8 0.8 0.8"/>
    <material name="road" texture="grid" texrepeat="200 200" reflectance="0"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 50" dir="0 0 -1" directional="true"/>
    <geom name="road" type="plane" size="1000 1000 0.1" material="road" contype="0" conaffinity="1"
          condim="1" friction="0 0 0"/>
  </worldbody>
</mujoco>
