<!--
  RABBIT: planar 5-link biped with point feet (torso, two femurs, two tibias; hips and
  knees actuated). Parameters and their sources: README.md.

  Joints (all in the x-z plane, hinges about +y; positive rotation turns a downward link
  backwards, i.e. moves a foot towards -x, and tilts the torso forward):
    rootx, rootz   hip position (slide), floating base
    rooty          torso pitch, absolute; 0 = upright, positive = leaning forward
    hip1, hip2     femur relative to the torso; 0 = femur along the torso axis, downwards
    knee1, knee2   tibia relative to the femur; 0 = straight, positive = bent (foot back)
-->
<mujoco model="rabbit">
  <compiler angle="radian" autolimits="true"/>

  <!-- 1 ms step: halving it changes the HZD baseline's walking speed by at most 0.01 m/s
       (README, "Contact and time step"). -->
  <option timestep="0.001" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="rabbit">
      <geom contype="0" conaffinity="0" density="0" rgba="0.7 0.7 0.75 1"/>
      <!-- armature: gear-reflected rotor inertia, N^2 J_rotor = 50^2 x 3.32e-4 kg m^2 -->
      <joint type="hinge" axis="0 1 0" damping="0" armature="0.83" range="-2.6 2.6"/>
      <motor ctrlrange="-150 150"/>
      <default class="knee">
        <joint range="-0.3 2.6"/>
      </default>
      <default class="foot">
        <geom type="sphere" size="0.01" contype="1" conaffinity="1" condim="3"
              friction="0.9 0.005 0.0001" solref="0.005 1" rgba="0.9 0.3 0.2 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="torso" childclass="rabbit">
      <camera name="side" pos="0 -3.0 0.1" xyaxes="1 0 0 0 0 1" mode="trackcom"/>
      <joint name="rootx" type="slide" axis="1 0 0" armature="0" limited="false"/>
      <joint name="rootz" type="slide" axis="0 0 1" armature="0" limited="false"/>
      <joint name="rooty" type="hinge" axis="0 1 0" armature="0" limited="false"/>
      <!-- torso: 12 kg, 1.33 kg m^2 about its COM, COM 0.24 m above the hip, 0.63 m long -->
      <inertial pos="0 0 0.24" mass="12" diaginertia="1.33 1.33 0.01"/>
      <geom name="torso" type="capsule" fromto="0 0 0 0 0 0.63" size="0.04"
            rgba="0.55 0.6 0.7 1"/>
      <site name="torso_com" pos="0 0 0.24" size="0.02"/>
      <body name="femur1">
        <joint name="hip1"/>
        <!-- femur: 6.8 kg, 0.47 kg m^2 about its COM, COM 0.11 m below the hip, 0.4 m -->
        <inertial pos="0 0 -0.11" mass="6.8" diaginertia="0.47 0.47 0.01"/>
        <geom name="femur1" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.03"
              rgba="0.35 0.5 0.8 1"/>
        <body name="tibia1" pos="0 0 -0.4">
          <joint name="knee1" class="knee"/>
          <!-- tibia: 3.2 kg, 0.20 kg m^2 about its COM, COM 0.24 m below the knee, 0.4 m -->
          <inertial pos="0 0 -0.24" mass="3.2" diaginertia="0.2 0.2 0.01"/>
          <geom name="tibia1" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.025"
                rgba="0.35 0.5 0.8 1"/>
          <geom name="foot1" class="foot" pos="0 0 -0.4"/>
          <site name="foot1" pos="0 0 -0.4" size="0.012" rgba="0 0 0 0"/>
        </body>
      </body>
      <body name="femur2">
        <joint name="hip2"/>
        <inertial pos="0 0 -0.11" mass="6.8" diaginertia="0.47 0.47 0.01"/>
        <geom name="femur2" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.03"
              rgba="0.8 0.5 0.35 1"/>
        <body name="tibia2" pos="0 0 -0.4">
          <joint name="knee2" class="knee"/>
          <inertial pos="0 0 -0.24" mass="3.2" diaginertia="0.2 0.2 0.01"/>
          <geom name="tibia2" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.025"
                rgba="0.8 0.5 0.35 1"/>
          <geom name="foot2" class="foot" pos="0 0 -0.4"/>
          <site name="foot2" pos="0 0 -0.4" size="0.012" rgba="0 0 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- the feet pass each other in the sagittal plane -->
    <exclude body1="tibia1" body2="tibia2"/>
  </contact>

  <actuator>
    <motor name="hip1" joint="hip1" class="rabbit"/>
    <motor name="knee1" joint="knee1" class="rabbit"/>
    <motor name="hip2" joint="hip2" class="rabbit"/>
    <motor name="knee2" joint="knee2" class="rabbit"/>
  </actuator>

  <sensor>
    <touch name="foot1_touch" site="foot1"/>
    <touch name="foot2_touch" site="foot2"/>
  </sensor>

  <keyframe>
    <!-- qpos order: rootx rootz rooty hip1 knee1 hip2 knee2. stand: legs straight, feet
         (sphere radius 0.01 m) on the floor. Tasks start from a gait's state instead. -->
    <key name="stand" qpos="0 0.81 0 0 0 0 0"/>
    <!-- gait_start: the post-impact state of the designed 0.8 m/s gait's Poincare fixed point
         (baselines/hzd/gaits/walk_0.80.json), leg 1 in stance with its foot at x = 0;
         tests/test_biped.py pins it to the stored gait. -->
    <key name="gait_start" qpos="-0.221663 0.757249 0.289912 -0.805526 0.454490 0.008288 0.123841"
         qvel="0.896582 0.292821 0.417917 0.934600 -0.285745 0.137387 1.358579"/>
  </keyframe>
</mujoco>
