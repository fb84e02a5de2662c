<mujoco model="tail3d scene">
  <include file="tail3d.xml"/>

  <statistic center="0 0 1.5" extent="1.0"/>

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
    <light name="top" pos="0 0 4" dir="0 0 -1" directional="true"/>
    <camera name="fixed" pos="0 -2.5 1.6" xyaxes="1 0 0 0 0 1"/>
    <!-- visual floor only: contacts are disabled in the model -->
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="0"
          conaffinity="0"/>
  </worldbody>
</mujoco>
