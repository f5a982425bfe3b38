<!-- Peg insertion: pick up the round peg and insert it into the square hole of the block. -->
<mujoco model="peg_insert">
  <include file="table.xml"/>
  <include file="panda.xml"/>
  <worldbody>
    <body name="peg" pos="0 -0.1 0.85">
      <freejoint name="peg"/>
      <geom name="peg" class="object" type="cylinder" size="0.013 0.05" rgba="0.2 0.45 0.85 1"/>
    </body>
    <!-- block 9 x 9 x 5 cm with a 4 x 4 cm hole through it, centred at (0, 0.12) -->
    <body name="block" pos="0 0.12 0.8">
      <geom class="fixture" type="box" size="0.045 0.0125 0.025" pos="0 0.0325 0.025"/>
      <geom class="fixture" type="box" size="0.045 0.0125 0.025" pos="0 -0.0325 0.025"/>
      <geom class="fixture" type="box" size="0.0125 0.02 0.025" pos="0.0325 0 0.025"/>
      <geom class="fixture" type="box" size="0.0125 0.02 0.025" pos="-0.0325 0 0.025"/>
    </body>
  </worldbody>
</mujoco>
