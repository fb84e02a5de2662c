<!--
  3D tail robot in flight (the hopping-robot document, sec. 10-11; DH tables of figs. 18/20,
  eq. (157)): a box body on a free joint with a 2-DOF tail (pitch, then yaw) and a tail
  extension slide. Parameters and their sources: README.md.

  Body frame b (eq. (157)): the tail at rest points along +z_b, the box's long axis.
    tail_pitch  hinge about -y_b through the pivot (0, 0, d5)     theta_4 of the DH table
    tail_yaw    hinge about -x of the pitched frame               theta_6 of the DH table
    tail_ext    slide along the tail, d7 (0 = retracted)          d_7 of the DH table
  The tail mass m2 sits at l2 + d7 from the pivot: r_b = d5 z_b + (l2 + d7) u with
  u = (-sin th4 cos th6, sin th6, cos th4 cos th6), eq. (157).
-->
<mujoco model="tail3d">
  <compiler angle="radian" autolimits="true"/>

  <!-- Free flight: no contacts (the flight never reaches the ground); gravity acts on the
       centre of mass only, so it cannot change the attitude (README, "Flight"). -->
  <option timestep="0.0005" integrator="RK4">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="tail3d">
      <geom contype="0" conaffinity="0" density="0" rgba="0.7 0.7 0.75 1"/>
      <default class="tail_hinge">
        <joint type="hinge" damping="0.01" range="-2.4 2.4"/>
        <!-- servo: kp, kv give ~70 rad/s bandwidth, near critical damping, on the
             extended tail (README) -->
        <position kp="300" kv="3" ctrlrange="-2.4 2.4" forcerange="-40 40"/>
      </default>
      <default class="tail_ext">
        <joint type="slide" damping="0.5" range="0 0.15"/>
        <position kp="2000" kv="50" ctrlrange="0 0.15" forcerange="-100 100"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="body" pos="0 0 1.5" childclass="tail3d">
      <freejoint name="root"/>
      <!-- m1 = 2.0 kg box, 0.12 x 0.12 x 0.24 m: I = diag(0.012, 0.012, 0.0048) kg m^2 -->
      <geom name="body" type="box" size="0.06 0.06 0.12" mass="2.0" rgba="0.55 0.6 0.7 1"/>
      <geom name="nose" type="sphere" pos="0 0 -0.12" size="0.02" rgba="0.9 0.3 0.2 1"/>
      <site name="body" size="0.01"/>
      <!-- follows the robot's centre of mass, world-aligned -->
      <camera name="track" pos="1.0 -1.0 0.3" xyaxes="1 1 0 -0.15 0.15 1" mode="trackcom"/>
      <!-- the tail pivot on the body's axis at d5 from its centre of mass (eq. (157)) -->
      <body name="tail" pos="0 0 0">
        <joint name="tail_pitch" class="tail_hinge" axis="0 -1 0"/>
        <joint name="tail_yaw" class="tail_hinge" axis="-1 0 0"/>
        <joint name="tail_ext" class="tail_ext" axis="0 0 1"/>
        <geom name="tail_rod" type="capsule" fromto="0 0 -0.15 0 0 0.30" size="0.006"
              rgba="0.3 0.3 0.3 1"/>
        <!-- m2 = 0.35 kg at l2 = 0.30 m (the planar hopper's tail); its own isotropic
             inertia 0.001 kg m^2 (radius of gyration 53 mm: the mass with its housing)
             keeps the pitch joint's inertia finite at yaw = +-pi/2 (README) -->
        <inertial pos="0 0 0.30" mass="0.35" diaginertia="0.001 0.001 0.001"/>
        <geom name="tail_mass" type="sphere" pos="0 0 0.30" size="0.03"
              rgba="0.85 0.55 0.2 1"/>
        <site name="tail_tip" pos="0 0 0.30" size="0.01"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="tail_pitch" joint="tail_pitch" class="tail_hinge"/>
    <position name="tail_yaw" joint="tail_yaw" class="tail_hinge"/>
    <position name="tail_ext" joint="tail_ext" class="tail_ext"/>
  </actuator>

  <sensor>
    <framequat name="body_quat" objtype="site" objname="body"/>
    <gyro name="body_gyro" site="body"/>
    <subtreeangmom name="angular_momentum" body="body"/>
  </sensor>

  <keyframe>
    <key name="flight" qpos="0 0 1.5 1 0 0 0 0 0 0"/>
    <!-- rotated by pi about x_b: the attitude where Euler angles would wrap -->
    <key name="upside_down" qpos="0 0 1.5 0 1 0 0 0 0 0"/>
  </keyframe>
</mujoco>
