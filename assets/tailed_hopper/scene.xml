<mujoco model="tailed_hopper scene">
  <include file="tailed_hopper.xml"/>

  <statistic center="0 0 0.2" extent="1.0"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global offwidth="640" offheight="480"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.45 0.6 0.8" rgb2="0.1 0.15 0.25"
             width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="top" pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <camera name="fixed" pos="0 -2.0 0.5" xyaxes="1 0 0 0 0 1"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1"
          conaffinity="1" condim="3" friction="1 0.005 0.0001" solref="0.002 1"/>
  </worldbody>

  <sensor>
    <!-- the number of torso-floor contacts (a fall), readable from a batch's sensordata -->
    <contact name="torso_floor" geom1="torso_collision" geom2="floor" data="found"/>
  </sensor>
</mujoco>
