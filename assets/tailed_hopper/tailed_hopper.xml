<!--
  Planar tailed hopper in the style of the Penn Jerboa: the "advanced model" of the
  hopping-robot development document, sec. 3. Parameters and their sources: README.md.

  Joints (all planar, in the x-z plane):
    rootx, rootz, rooty  body x, z (slide) and pitch (hinge about +y, positive = nose down)
    hip                  leg angle relative to the body (hinge about +y)
    leg                  spring deflection l1 - l01 (slide along the leg, negative = compressed)
    tail                 tail angle relative to the body (hinge about +y, positive = tail up)
    tail_slide           tail retraction (slide towards the pivot, 0 = fully extended)
  Tasks that need fewer degrees of freedom remove joints at load time
  (hopper_envs._assets.load_model(locked_joints=...)); a removed joint is welded at 0.
-->
<mujoco model="tailed_hopper">
  <compiler angle="radian" autolimits="true"/>

  <!-- 0.25 ms: the 6 g foot on the 6000 N/m spring rings at ~1000 rad/s; rebound heights
       agree with a 0.125 ms step to 0.3 % (README, "Time step"). -->
  <option timestep="0.00025" integrator="implicitfast"/>

  <default>
    <default class="tailed_hopper">
      <geom contype="0" conaffinity="0" density="0" rgba="0.7 0.7 0.75 1"/>
      <joint damping="0" armature="0"/>
      <default class="leg">
        <!-- k = 6000 N/m: the seed's total leg stiffness (two legs of 3000 N/m, sec. 6). -->
        <joint type="slide" axis="0 0 -1" stiffness="6000" springref="0" damping="12"
               range="-0.04 0.02"/>
        <geom type="capsule" size="0.008" rgba="0.85 0.85 0.9 1"/>
      </default>
      <default class="hip">
        <!-- armature: gear-reflected rotor inertia of the hip motor (design choice, README) -->
        <joint type="hinge" axis="0 1 0" damping="0.01" armature="0.004" range="-1.0 1.0"/>
        <!-- 20 N m peak: sized for the front flip's thrust torque, eq. (81)/(109) (README,
             "Flip sizing"); the hopping tasks use a 10 N m task limit of it. -->
        <motor ctrlrange="-20 20"/>
      </default>
      <default class="tail">
        <joint type="hinge" axis="0 1 0" damping="0.01" range="-0.6 1.5"/>
        <motor ctrlrange="-10 10"/>
        <geom type="capsule" size="0.006" rgba="0.3 0.3 0.3 1"/>
      </default>
      <default class="tail_slide">
        <!-- 0.20 m of travel: the tail mass moves from 0.30 m to 0.10 m from the pivot,
             I_flight / I_stance = 0.52 (README, "Flip sizing") -->
        <!-- a stiff end stop (4 ms): the 60 N motor would push the default one 8 mm past -->
        <joint type="slide" axis="1 0 0" damping="1" range="0 0.2" solreflimit="0.004 1"/>
        <motor ctrlrange="-60 60"/>
      </default>
      <default class="collision">
        <geom contype="1" conaffinity="1" condim="3" friction="1 0.005 0.0001"
              solref="0.002 1" rgba="0.8 0.3 0.2 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="torso" pos="0 0 0.2" childclass="tailed_hopper">
      <camera name="side" pos="0 -1.1 0.05" xyaxes="1 0 0 0 0 1" mode="trackcom"/>
      <joint name="rootx" type="slide" axis="1 0 0"/>
      <joint name="rootz" type="slide" axis="0 0 1"/>
      <joint name="rooty" type="hinge" axis="0 1 0"/>
      <!-- m1 = 2.0 kg, I1 = 0.0167 kg m^2 about y: a 0.30 x 0.10 x 0.10 m box. -->
      <geom name="torso" type="box" size="0.15 0.05 0.05" mass="2.0" rgba="0.55 0.6 0.7 1"/>
      <geom name="torso_collision" class="collision" type="box" size="0.15 0.05 0.05"
            rgba="0 0 0 0"/>
      <site name="torso" size="0.01"/>
      <body name="leg">
        <joint name="hip" class="hip"/>
        <!-- Rigid upper leg (the seed's non-spring length d), 0.01 kg. -->
        <geom name="thigh" class="leg" fromto="0 0 0 0 0 -0.12" mass="0.01"/>
        <body name="foot" pos="0 0 -0.12">
          <joint name="leg" class="leg"/>
          <geom name="shin" class="leg" fromto="0 0 0 0 0 -0.07" size="0.005" mass="0.001"/>
          <!-- Unsprung foot mass 0.005 kg: small, as MuJoCo needs some mass on the slide. -->
          <geom name="foot" class="collision" type="sphere" pos="0 0 -0.07" size="0.01"
                mass="0.005" rgba="0.9 0.3 0.2 1"/>
          <site name="foot" pos="0 0 -0.07" size="0.012" rgba="0 0 0 0"/>
        </body>
      </body>
      <!-- The tail pivots on the hip axis, at the body's centre of mass, as in the advanced
           model's eq. (33): leg and tail forces then pass through the body's COM. -->
      <body name="tail" pos="0 0 0">
        <joint name="tail" class="tail"/>
        <geom name="tail_rod" class="tail" fromto="0 0 0 -0.32 0 0" mass="0.01"/>
        <body name="tail_mass">
          <joint name="tail_slide" class="tail_slide"/>
          <!-- m2 = 0.35 kg at l2 = 0.30 m: tail inertia 190 % of the body's (Jerboa: > 50 %). -->
          <geom name="tail_mass" type="sphere" pos="-0.3 0 0" size="0.03" mass="0.35"
                rgba="0.85 0.55 0.2 1"/>
          <site name="tail_tip" pos="-0.3 0 0" size="0.01"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="hip" joint="hip" class="hip"/>
    <motor name="tail" joint="tail" class="tail"/>
    <motor name="tail_slide" joint="tail_slide" class="tail_slide"/>
  </actuator>

  <sensor>
    <touch name="foot_touch" site="foot"/>
    <subtreelinvel name="torso_subtreelinvel" body="torso"/>
    <framepos name="foot_pos" objtype="site" objname="foot"/>
  </sensor>

  <keyframe>
    <!-- qpos order: rootx rootz rooty hip leg tail tail_slide. stand: settled at rest,
         spring compressed by m g / k = 3.9 mm and the foot 0.44 mm into the soft contact. -->
    <key name="stand" qpos="0 -0.0043 0 0 -0.0039 0 0"/>
    <key name="drop" qpos="0 0.08 0 0 0 0 0"/>
    <!-- hop: hopping in place, falling through 0.03 m above touchdown at the speed of a
         0.08 m hop (start of FrontFlip-v0) -->
    <key name="hop" qpos="0 0.03 0 0 0 0 0" qvel="0 -0.99 0 0 0 0 0"/>
  </keyframe>
</mujoco>
