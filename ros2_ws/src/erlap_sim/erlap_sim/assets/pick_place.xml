<!-- Pick-and-place: carry the can into the bin on the right (+y) side of the table. -->
<mujoco model="pick_place">
  <include file="table.xml"/>
  <include file="panda.xml"/>
  <worldbody>
    <body name="can" pos="0 -0.12 0.835">
      <freejoint name="can"/>
      <geom name="can" class="object" type="cylinder" size="0.02 0.035" rgba="0.2 0.45 0.85 1"/>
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
