<!-- Clean-up: put both cubes lying on the table into the bin on the right (+y) side. -->
<mujoco model="cleanup">
  <include file="table.xml"/>
  <include file="panda.xml"/>
  <include file="bin.xml"/>
  <worldbody>
    <body name="cube_a" pos="0.05 -0.1 0.82">
      <freejoint name="cube_a"/>
      <geom name="cube_a" class="object" type="box" size="0.02 0.02 0.02" rgba="0.85 0.15 0.15 1"/>
    </body>
    <body name="cube_b" pos="-0.05 -0.1 0.82">
      <freejoint name="cube_b"/>
      <geom name="cube_b" class="object" type="box" size="0.02 0.02 0.02" rgba="0.9 0.75 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
