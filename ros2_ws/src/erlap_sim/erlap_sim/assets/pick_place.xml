<!-- Pick-and-place: carry the can into the bin on the right (+y) side of the table. -->
<mujoco model="pick_place">
  <include file="table.xml"/>
  <include file="panda.xml"/>
  <include file="bin.xml"/>
  <worldbody>
    <body name="can" pos="0 -0.12 0.835">
      <freejoint name="can"/>
      <geom name="can" class="object" type="cylinder" size="0.02 0.035" rgba="0.2 0.45 0.85 1"/>
    </body>
  </worldbody>
</mujoco>
