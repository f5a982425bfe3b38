<!-- Clean-up: put both cubes lying on the table into the bin on the right (+y) side. -->
<mujoco model="cleanup">
  <include file="table.xml"/>
  <include file="panda.xml"/>
  <worldbody>
    <body name="cube_a" pos="0.05 -0.1 0.82">
      <freejoint name="cube_a"/>
      <geom name="cube_a" class="object" type="box" size="0.02 0.02 0.02" rgba="0.85 0.15 0.15 1"/>
    </body>
    <body name="cube_b" pos="-0.05 -0.1 0.82">
      <freejoint name="cube_b"/>
      <geom name="cube_b" class="object" type="box" size="0.02 0.02 0.02" rgba="0.9 0.75 0.1 1"/>
    </body>
    <!-- bin: inner area 0.16 x 0.14 m centred at (0, 0.15), walls 5 cm high -->
    <body name="bin" pos="0 0.15 0.8">
      <geom class="fixture" type="box" size="0.09 0.005 0.025" pos="0 0.075 0.025"/>
      <geom class="fixture" type="box" size="0.09 0.005 0.025" pos="0 -0.075 0.025"/>
      <geom class="fixture" type="box" size="0.005 0.075 0.025" pos="0.085 0 0.025"/>
      <geom class="fixture" type="box" size="0.005 0.075 0.025" pos="-0.085 0 0.025"/>
    </body>
  </worldbody>
</mujoco>
