<!-- Reach: bring the gripper's grip point within 3 cm of a target marker. The smallest task of the suite,
     used by the learner's learning test. The marker is placed at reset and does not collide. -->
<mujoco model="reach">
  <include file="table.xml"/>
  <include file="panda.xml"/>
  <worldbody>
    <site name="target" pos="0 0 0.9" size="0.02" rgba="0.1 0.8 0.2 0.5"/>
  </worldbody>
</mujoco>
