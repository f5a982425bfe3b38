<!--
  Franka-Panda-class arm with a parallel two-finger gripper.
  Kinematic chain from the manufacturer's DH parameters (d1 0.333, d3 0.316, a4 0.0825, a5 -0.0825,
  d5 0.384, a7 0.088, flange 0.107); joint limits are the Panda's. Link shapes are capsules (no meshes);
  masses are the published link masses, inertias follow from the shapes.
  Joints are driven by position servos whose setpoints come from the IK controller in controller.py;
  gravity compensation is done by MuJoCo (gravcomp). Fingers grasp by contact and friction only.
  Included by every task scene: the base sits at world (-0.56, 0, 0.8), at the table's edge.
-->
<mujoco model="panda">
  <default>
    <default class="panda">
      <joint type="hinge" axis="0 0 1" damping="2" armature="0.1" frictionloss="0.1"/>
      <position ctrllimited="true" forcelimited="true"/>
      <default class="panda/visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" rgba="0.95 0.95 0.95 1"/>
      </default>
      <default class="panda/collision">
        <!-- the hand and the fingers collide with the world (bit 1), not with each other -->
        <geom contype="2" conaffinity="1" group="3" condim="4" friction="1 0.005 0.0001" rgba="0.2 0.2 0.2 1"/>
      </default>
      <default class="panda/finger">
        <joint type="slide" axis="0 1 0" range="0 0.04" damping="20" armature="0.01" frictionloss="0"/>
        <!-- finger pads: high friction, torsional friction (condim 4) so held objects do not spin -->
        <geom type="box" size="0.009 0.005 0.022" contype="2" conaffinity="1" condim="4"
              friction="1.5 0.01 0.0001" solref="0.005 1" solimp="0.95 0.99 0.001" rgba="0.15 0.15 0.15 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="panda_pedestal" pos="-0.56 0 0">
      <geom type="cylinder" size="0.09 0.4" pos="0 0 0.4" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>
    </body>
    <body name="link0" childclass="panda" pos="-0.56 0 0.8">
      <geom class="panda/visual" type="cylinder" size="0.07 0.07" pos="0 0 0.07" mass="0.63"/>
      <body name="link1" pos="0 0 0.333" gravcomp="1">
        <joint name="joint1" range="-2.8973 2.8973"/>
        <geom class="panda/visual" fromto="0 0 -0.19 0 0 0" size="0.06" mass="4.97"/>
        <body name="link2" quat="1 -1 0 0" gravcomp="1">
          <joint name="joint2" range="-1.7628 1.7628"/>
          <geom class="panda/visual" fromto="0 0 0 0 -0.25 0" size="0.06" mass="0.65"/>
          <body name="link3" pos="0 -0.316 0" quat="1 1 0 0" gravcomp="1">
            <joint name="joint3" range="-2.8973 2.8973"/>
            <geom class="panda/visual" fromto="0 0 -0.12 0.0825 0 0" size="0.055" mass="3.23"/>
            <body name="link4" pos="0.0825 0 0" quat="1 1 0 0" gravcomp="1">
              <joint name="joint4" range="-3.0718 -0.0698"/>
              <geom class="panda/visual" fromto="0 0 0 -0.0825 0.384 0" size="0.055" mass="3.59"/>
              <body name="link5" pos="-0.0825 0.384 0" quat="1 -1 0 0" gravcomp="1">
                <joint name="joint5" range="-2.8973 2.8973"/>
                <geom class="panda/visual" fromto="0 0 -0.1 0 0 0" size="0.05" mass="1.23"/>
                <body name="link6" quat="1 1 0 0" gravcomp="1">
                  <joint name="joint6" range="-0.0175 3.7525"/>
                  <geom class="panda/visual" fromto="0 0 0 0.088 0 0" size="0.05" mass="1.67"/>
                  <body name="link7" pos="0.088 0 0" quat="1 1 0 0" gravcomp="1">
                    <joint name="joint7" range="-2.8973 2.8973"/>
                    <geom class="panda/visual" fromto="0 0 -0.02 0 0 0.09" size="0.045" mass="0.74"/>
                    <!-- flange + 45 degrees about z, as on the real arm -->
                    <body name="hand" pos="0 0 0.107" quat="0.9238795 0 0 -0.3826834" gravcomp="1">
                      <geom class="panda/collision" type="box" size="0.025 0.1 0.025" pos="0 0 0.03" mass="0.73"/>
                      <!-- grip site: between the fingertip pads; the end effector the primitives move -->
                      <site name="grip" pos="0 0 0.1034" size="0.006" rgba="1 0.3 0.3 0.6" group="4"/>
                      <body name="left_finger" pos="0 0 0.0584" gravcomp="1">
                        <joint name="finger_left" class="panda/finger"/>
                        <geom class="panda/visual" type="box" size="0.009 0.006 0.012" pos="0 0.006 0.012" mass="0.015"/>
                        <geom name="left_pad" class="panda/finger" pos="0 0.005 0.045" mass="0.005"/>
                      </body>
                      <body name="right_finger" pos="0 0 0.0584" gravcomp="1">
                        <joint name="finger_right" class="panda/finger" axis="0 -1 0"/>
                        <geom class="panda/visual" type="box" size="0.009 0.006 0.012" pos="0 -0.006 0.012" mass="0.015"/>
                        <geom name="right_pad" class="panda/finger" pos="0 -0.005 0.045" mass="0.005"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- Servo gains of the order of the real arm's impedance; torque limits 87 / 12 N m -->
    <position name="joint1" joint="joint1" class="panda" kp="4500" kv="150" ctrlrange="-2.8973 2.8973" forcerange="-87 87"/>
    <position name="joint2" joint="joint2" class="panda" kp="4500" kv="150" ctrlrange="-1.7628 1.7628" forcerange="-87 87"/>
    <position name="joint3" joint="joint3" class="panda" kp="3500" kv="120" ctrlrange="-2.8973 2.8973" forcerange="-87 87"/>
    <position name="joint4" joint="joint4" class="panda" kp="3500" kv="120" ctrlrange="-3.0718 -0.0698" forcerange="-87 87"/>
    <position name="joint5" joint="joint5" class="panda" kp="2000" kv="60" ctrlrange="-2.8973 2.8973" forcerange="-12 12"/>
    <position name="joint6" joint="joint6" class="panda" kp="2000" kv="60" ctrlrange="-0.0175 3.7525" forcerange="-12 12"/>
    <position name="joint7" joint="joint7" class="panda" kp="2000" kv="60" ctrlrange="-2.8973 2.8973" forcerange="-12 12"/>
    <!-- each finger: position servo, grip force limited to 40 N (closing on a 4 cm cube pushes ~20 N) -->
    <position name="finger_left" joint="finger_left" class="panda" kp="1000" kv="30" ctrlrange="0 0.04" forcerange="-40 40"/>
    <position name="finger_right" joint="finger_right" class="panda" kp="1000" kv="30" ctrlrange="0 0.04" forcerange="-40 40"/>
  </actuator>
</mujoco>
