<!-- The bin of pick_place and cleanup: inner area 0.16 x 0.14 m centred at (0, 0.15), walls 5 cm high
     (tasks.py: BIN_CENTER, BIN_INNER_HALF, BIN_WALL_TOP). -->
<mujoco model="bin">
  <worldbody>
    <body name="bin" pos="0 0.15 0.8">
      <geom class="fixture" type="box" size="0.09 0.005 0.025" pos="0 0.075 0.025"/>
      <geom class="fixture" type="box" size="0.09 0.005 0.025" pos="0 -0.075 0.025"/>
      <geom class="fixture" type="box" size="0.005 0.075 0.025" pos="0.085 0 0.025"/>
      <geom class="fixture" type="box" size="0.005 0.075 0.025" pos="-0.085 0 0.025"/>
    </body>
  </worldbody>
</mujoco>
