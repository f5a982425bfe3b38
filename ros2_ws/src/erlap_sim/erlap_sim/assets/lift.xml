<!-- Lift: pick up the cube and raise it 4 cm above the table. Cube size and placement are randomized at reset. -->
<mujoco model="lift">
  <include file="table.xml"/>
  <include file="panda.xml"/>
  <worldbody>
    <body name="cube" pos="0 0 0.821">
      <freejoint name="cube"/>
      <geom name="cube" class="object" type="box" size="0.021 0.021 0.021" rgba="0.85 0.15 0.15 1"/>
    </body>
  </worldbody>
</mujoco>
