<!--
  Shared world of every task: physics options, defaults classes for objects and fixtures, floor, light,
  and the 0.8 x 0.8 m table whose top is at z = 0.8 m (as in robosuite's table-top tasks).
  Collision bits: 1 = world (table, objects, fixtures), 2 = gripper.
-->
<mujoco model="table">
  <!-- 2 ms physics; elliptic friction cones with a high impratio keep grasps from slipping -->
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <compiler angle="radian" autolimits="true"/>
  <size memory="8M"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="2048"/>
  </visual>

  <default>
    <default class="object">
      <!-- movable objects: collide with the world and the gripper -->
      <geom contype="1" conaffinity="3" condim="4" friction="1 0.005 0.0001" density="1000" solref="0.005 1"/>
    </default>
    <default class="fixture">
      <geom contype="1" conaffinity="3" condim="3" friction="1 0.005 0.0001" rgba="0.55 0.4 0.25 1"/>
    </default>
    <default class="marker">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.28 0.3" rgb2="0.3 0.33 0.36" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="table" rgba="0.78 0.7 0.58 1"/>
  </asset>

  <worldbody>
    <light pos="0 -1 2.5" dir="0 0.4 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor" contype="0" conaffinity="0"/>
    <body name="table" pos="0 0 0.775">
      <geom name="table_top" class="fixture" type="box" size="0.4 0.4 0.025" material="table"/>
      <geom class="marker" type="box" size="0.02 0.02 0.375" pos="0.36 0.36 -0.4" material="table"/>
      <geom class="marker" type="box" size="0.02 0.02 0.375" pos="-0.36 0.36 -0.4" material="table"/>
      <geom class="marker" type="box" size="0.02 0.02 0.375" pos="0.36 -0.36 -0.4" material="table"/>
      <geom class="marker" type="box" size="0.02 0.02 0.375" pos="-0.36 -0.36 -0.4" material="table"/>
    </body>
    <camera name="front" pos="1.1 0 1.45" xyaxes="0 1 0 -0.5 0 0.866"/>
    <camera name="side" pos="0 -1.2 1.4" xyaxes="1 0 0 0 0.5 0.866"/>
  </worldbody>
</mujoco>
