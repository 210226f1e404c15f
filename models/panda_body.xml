<!--
  Franka Emika Panda arm with a parallel-jaw hand whose fingers are held open, written for kdrrf.

  Kinematics: the modified (Craig) Denavit-Hartenberg parameters published by Franka Emika in the
  "Robot and interface specifications" of the Franka Control Interface documentation:
      joint  a_{i-1}   d_i     alpha_{i-1}
        1    0         0.333   0
        2    0         0       -pi/2
        3    0         0.316   pi/2
        4    0.0825    0       pi/2
        5   -0.0825    0.384   -pi/2
        6    0         0       pi/2
        7    0.088     0       pi/2
     flange  0         0.107   0
  A frame with parameters (a, d, alpha) sits at pos = (a, -sin(alpha) d, cos(alpha) d) with
  quat = RotX(alpha) in its parent, and its joint turns about its own z axis.
  Joint position limits are the same document's; velocity limits (rad/s) are 2.175 for joints 1-4
  and 2.61 for joints 5-7 and are enforced by the Jacobian projection, not by MuJoCo.
  Masses are those identified by Gaz et al. (RA-L 2019, "Dynamic identification of the Franka Emika
  Panda robot"), rounded; inertias are those of solid cylinders of the link's size.
  The hand is mounted at -45 deg about the flange axis, as on the real robot; its fingertip centre
  (the tool centre point, site "tcp") is 0.1034 m beyond the flange.

  Collision geometry: capsules that cover each link, boxes for the palm and fingers.
  contype=1 / conaffinity=15: the robot collides with itself (1), objects (2), obstacles (4) and the
  table (8); see model/mjcf_builder.cpp for the other bits.
  armature=5 makes the arm very heavy in joint space: contact forces from pushed objects barely
  move it, as with a stiff position-controlled industrial arm, while the transition function
  commands joint velocities directly (world/transition.cpp).
-->
<body name="link0">
  <inertial pos="-0.04 0 0.06" mass="0.63" diaginertia="0.004 0.004 0.003"/>
  <geom name="link0_base" type="capsule" fromto="-0.04 0 0.05 -0.04 0 0.17" size="0.085" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
  <body name="link1" pos="0 0 0.333">
    <joint name="joint1" type="hinge" axis="0 0 1" limited="true" range="-2.8973 2.8973" armature="5"/>
    <inertial pos="0 -0.03 -0.12" mass="4.97" diaginertia="0.030 0.030 0.009"/>
    <geom name="link1_c0" type="capsule" fromto="0 0 -0.19 0 0 0" size="0.06" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
    <body name="link2" quat="0.70710678 -0.70710678 0 0">
      <joint name="joint2" type="hinge" axis="0 0 1" limited="true" range="-1.7628 1.7628" armature="5"/>
      <inertial pos="0 -0.07 0.03" mass="0.646" diaginertia="0.004 0.001 0.004"/>
      <geom name="link2_c0" type="capsule" fromto="0 0 -0.06 0 0 0.06" size="0.06" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
      <geom name="link2_c1" type="capsule" fromto="0 0 0 0 -0.22 0" size="0.06" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
      <body name="link3" pos="0 -0.316 0" quat="0.70710678 0.70710678 0 0">
        <joint name="joint3" type="hinge" axis="0 0 1" limited="true" range="-2.8973 2.8973" armature="5"/>
        <inertial pos="0.04 0.03 -0.07" mass="3.23" diaginertia="0.016 0.016 0.006"/>
        <geom name="link3_c0" type="capsule" fromto="0 0 -0.16 0 0 -0.03" size="0.06" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
        <geom name="link3_c1" type="capsule" fromto="0 0 0 0.0825 0 0" size="0.055" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
        <body name="link4" pos="0.0825 0 0" quat="0.70710678 0.70710678 0 0">
          <joint name="joint4" type="hinge" axis="0 0 1" limited="true" range="-3.0718 -0.0698" armature="5"/>
          <inertial pos="-0.05 0.1 0.03" mass="3.59" diaginertia="0.018 0.006 0.018"/>
          <geom name="link4_c0" type="capsule" fromto="0 0 -0.055 0 0 0.055" size="0.055" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
          <geom name="link4_c1" type="capsule" fromto="0 0 0 -0.0825 0.1 0" size="0.055" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
          <body name="link5" pos="-0.0825 0.384 0" quat="0.70710678 -0.70710678 0 0">
            <joint name="joint5" type="hinge" axis="0 0 1" limited="true" range="-2.8973 2.8973" armature="5"/>
            <inertial pos="0 0.04 -0.11" mass="1.23" diaginertia="0.010 0.009 0.002"/>
            <geom name="link5_c0" type="capsule" fromto="0 0 -0.26 0 0 -0.05" size="0.05" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
            <body name="link6" quat="0.70710678 0.70710678 0 0">
              <joint name="joint6" type="hinge" axis="0 0 1" limited="true" range="-0.0175 3.7525" armature="5"/>
              <inertial pos="0.06 -0.01 0.01" mass="1.67" diaginertia="0.002 0.004 0.004"/>
              <geom name="link6_c0" type="capsule" fromto="0 0 -0.05 0 0 0.03" size="0.055" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
              <geom name="link6_c1" type="capsule" fromto="0 0 0 0.088 0 0" size="0.045" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
              <body name="link7" pos="0.088 0 0" quat="0.70710678 0.70710678 0 0">
                <joint name="joint7" type="hinge" axis="0 0 1" limited="true" range="-2.8973 2.8973" armature="5"/>
                <inertial pos="0 0 0.08" mass="0.735" diaginertia="0.001 0.001 0.001"/>
                <geom name="link7_c0" type="capsule" fromto="0 0 -0.03 0 0 0.08" size="0.045" contype="1" conaffinity="15" rgba="0.35 0.35 0.38 1"/>
                <site name="flange" pos="0 0 0.107" size="0.005"/>
                <body name="hand" pos="0 0 0.107" quat="0.92387953 0 0 -0.38268343">
                  <inertial pos="0 0 0.04" mass="0.73" diaginertia="0.002 0.0005 0.002"/>
                  <geom name="hand_palm" type="box" size="0.02 0.095 0.028" pos="0 0 0.03" contype="1" conaffinity="15" rgba="0.92 0.92 0.92 1"/>
                  <geom name="finger_left" type="box" size="0.009 0.011 0.0225" pos="0 0.051 0.0809" contype="1" conaffinity="15" rgba="0.2 0.2 0.22 1"/>
                  <geom name="finger_right" type="box" size="0.009 0.011 0.0225" pos="0 -0.051 0.0809" contype="1" conaffinity="15" rgba="0.2 0.2 0.22 1"/>
                  <site name="tcp" pos="0 0 0.1034" size="0.006" rgba="1 0.3 0.1 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </body>
</body>
