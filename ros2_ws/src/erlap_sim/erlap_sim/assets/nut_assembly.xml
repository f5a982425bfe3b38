<!-- Nut assembly: pick the square nut by its handle and fit it over the round peg. -->
<mujoco model="nut_assembly">
  <include file="table.xml"/>
  <include file="panda.xml"/>
  <worldbody>
    <!-- nut: a square ring (hole 4 x 4 cm, 1.6 cm high) with a handle along its +x side; the body origin
         is the ring's centre -->
    <body name="nut" pos="-0.02 -0.1 0.809">
      <freejoint name="nut"/>
      <geom name="nut_side_px" class="object" type="box" size="0.008 0.028 0.008" pos="0.028 0 0" rgba="0.7 0.6 0.2 1"/>
      <geom name="nut_side_nx" class="object" type="box" size="0.008 0.028 0.008" pos="-0.028 0 0" rgba="0.7 0.6 0.2 1"/>
      <geom name="nut_side_py" class="object" type="box" size="0.02 0.008 0.008" pos="0 0.028 0" rgba="0.7 0.6 0.2 1"/>
      <geom name="nut_side_ny" class="object" type="box" size="0.02 0.008 0.008" pos="0 -0.028 0" rgba="0.7 0.6 0.2 1"/>
      <geom name="nut_handle" class="object" type="box" size="0.03 0.01 0.008" pos="0.066 0 0" rgba="0.7 0.6 0.2 1"/>
    </body>
    <!-- the peg, fixed to the table -->
    <body name="peg" pos="0.0 0.12 0.8">
      <geom class="fixture" type="cylinder" size="0.012 0.05" pos="0 0 0.05" rgba="0.5 0.5 0.55 1"/>
    </body>
  </worldbody>
</mujoco>
