<!-- Acrobot (double swing-up) of Zimmer et al., ESANN 2016: two 0.02 x 0.02 x 0.3 m box links,
     density 1062 (0.1274 kg each), passive top hinge, actuated middle hinge (action 1 = 0.125 N.m).
     qpos = 0 is hanging straight down.
     Everything under <visual>, <asset>, the lights, the camera and the floor is for rendering only:
     the floor belongs to the world body and cannot collide (contype 0, contacts disabled). -->
<mujoco model="acrobot">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.4 0.4 0.4" specular="0.1 0.1 0.1"/>
    <global offwidth="640" offheight="480"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.35 0.5 0.7" rgb2="0.05 0.1 0.2"
             width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.22 0.25 0.3" rgb2="0.28 0.31 0.36"
             width="300" height="300" mark="edge" markrgb="0.4 0.45 0.5"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0.15"/>
    <material name="link" rgba="0.9 0.55 0.15 1" specular="0.4"/>
    <material name="tip" rgba="0.85 0.15 0.15 1"/>
    <material name="pivot" rgba="0.7 0.7 0.75 1"/>
  </asset>
  <default>
    <joint type="hinge" axis="0 1 0" damping="0" frictionloss="0" armature="0" limited="false"/>
    <geom type="box" size="0.01 0.01 0.15" density="1062" contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <light name="key" pos="0.5 -2 3" dir="-0.2 0.6 -1" diffuse="0.7 0.7 0.7"/>
    <camera name="side" pos="0 -2.1 1" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <geom name="floor" type="plane" size="2 2 0.05" material="floor" mass="0"/>
    <site name="pivot" pos="0 0 1" size="0.02" material="pivot"/>
    <body name="link1" pos="0 0 1">
      <joint name="shoulder"/>
      <geom name="link1" pos="0 0 -0.15" material="link"/>
      <body name="link2" pos="0 0 -0.3">
        <joint name="elbow"/>
        <geom name="link2" pos="0 0 -0.15" material="link"/>
        <site name="tip" pos="0 0 -0.3" size="0.015" material="tip"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="elbow" joint="elbow" gear="0.125" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
