<!-- Stack: put the red cube A (half-size 2 cm) on the green cube B (2.5 cm). Placement is randomized at reset. -->
<mujoco model="stack">
  <include file="table.xml"/>
  <include file="panda.xml"/>
  <worldbody>
    <body name="cube_a" pos="0.05 0 0.82">
      <freejoint name="cube_a"/>
      <geom name="cube_a" class="object" type="box" size="0.02 0.02 0.02" rgba="0.85 0.15 0.15 1"/>
    </body>
    <body name="cube_b" pos="-0.05 0 0.825">
      <freejoint name="cube_b"/>
      <geom name="cube_b" class="object" type="box" size="0.025 0.025 0.025" rgba="0.15 0.7 0.2 1"/>
    </body>
  </worldbody>
</mujoco>
