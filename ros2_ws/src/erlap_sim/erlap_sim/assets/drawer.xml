<!-- Put into drawer: a cabinet on the +y side of the table with a drawer on a slide joint, pulled out
     towards the robot's workspace by a seed-dependent amount; put the cube into the open drawer. -->
<mujoco model="put_into_drawer">
  <include file="table.xml"/>
  <include file="panda.xml"/>
  <default>
    <default class="drawer">
      <geom contype="1" conaffinity="3" condim="3" friction="1 0.005 0.0001" rgba="0.35 0.5 0.35 1"/>
    </default>
  </default>
  <worldbody>
    <body name="cube" pos="0 -0.1 0.821">
      <freejoint name="cube"/>
      <geom name="cube" class="object" type="box" size="0.02 0.02 0.02" rgba="0.85 0.15 0.15 1"/>
    </body>
    <!-- housing: open towards -y, inner 0.16 (x) x 0.16 (y) x 0.09 (z), from y = 0.17 to 0.33 -->
    <body name="cabinet" pos="0 0.25 0.8">
      <geom class="fixture" type="box" size="0.09 0.08 0.005" pos="0 0 0.095"/>
      <geom class="fixture" type="box" size="0.005 0.08 0.05" pos="0.085 0 0.05"/>
      <geom class="fixture" type="box" size="0.005 0.08 0.05" pos="-0.085 0 0.05"/>
      <geom class="fixture" type="box" size="0.09 0.005 0.05" pos="0 0.08 0.05"/>
      <!-- the drawer: inner 0.14 x 0.14 m, walls 5 cm; closed when its joint is at 0, open at negative values -->
      <body name="drawer" pos="0 0 0.006">
        <joint name="drawer" type="slide" axis="0 1 0" range="-0.14 0" damping="20" armature="0.1"/>
        <geom class="drawer" type="box" size="0.075 0.075 0.004" pos="0 0 0.004" mass="0.4"/>
        <geom class="drawer" type="box" size="0.075 0.004 0.025" pos="0 -0.071 0.029" mass="0.1"/>
        <geom class="drawer" type="box" size="0.075 0.004 0.025" pos="0 0.071 0.029" mass="0.1"/>
        <geom class="drawer" type="box" size="0.004 0.075 0.025" pos="0.071 0 0.029" mass="0.1"/>
        <geom class="drawer" type="box" size="0.004 0.075 0.025" pos="-0.071 0 0.029" mass="0.1"/>
        <geom class="drawer" type="box" size="0.03 0.01 0.008" pos="0 -0.085 0.03" mass="0.05"/>
      </body>
    </body>
  </worldbody>
</mujoco>
