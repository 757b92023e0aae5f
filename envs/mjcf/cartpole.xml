<!-- Cartpole (balance) of Zimmer et al., ESANN 2016: a 0.1 x 0.04 x 0.02 m cart of 0.085 kg on a
     +-0.5 m rail (action 1 = 5 N), and a 0.01333 x 0.01333 x 0.2 m pole of 0.038 kg hinged at its
     bottom end at the cart's centre, 0.02 m above the ground. qpos = 0 is centred and upright.
     Everything under <visual>, <asset>, the lights, the camera, the floor, the rail and its stops
     is for rendering only: they belong to the world body and cannot collide (contype 0,
     contacts disabled). -->
<mujoco model="cartpole">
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
    <material name="floor" texture="grid" texrepeat="10 10" reflectance="0.15"/>
    <material name="cart" rgba="0.2 0.45 0.85 1" specular="0.4"/>
    <material name="pole" rgba="0.9 0.55 0.15 1" specular="0.4"/>
    <material name="rail" rgba="0.6 0.6 0.65 1"/>
    <material name="stop" rgba="0.8 0.2 0.2 1"/>
    <material name="tip" rgba="0.85 0.15 0.15 1"/>
  </asset>
  <default>
    <joint damping="0" frictionloss="0" armature="0"/>
    <geom type="box" contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <light name="key" pos="0.3 -1.5 2" dir="-0.1 0.6 -1" diffuse="0.7 0.7 0.7"/>
    <camera name="side" pos="0 -1.1 0.35" xyaxes="1 0 0 0 0.25 1" fovy="45"/>
    <geom name="floor" type="plane" size="2 2 0.05" material="floor" mass="0"/>
    <geom name="rail" pos="0 0 0.002" size="0.55 0.004 0.002" material="rail" mass="0"/>
    <geom name="stop_left" pos="-0.55 0 0.015" size="0.005 0.01 0.015" material="stop" mass="0"/>
    <geom name="stop_right" pos="0.55 0 0.015" size="0.005 0.01 0.015" material="stop" mass="0"/>
    <body name="cart" pos="0 0 0.02">
      <joint name="slider" type="slide" axis="1 0 0" limited="true" range="-0.5 0.5"/>
      <geom name="cart" size="0.05 0.02 0.01" mass="0.085" material="cart"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" limited="false"/>
        <geom name="pole" pos="0 0 0.1" size="0.006665 0.006665 0.1" mass="0.038" material="pole"/>
        <site name="tip" pos="0 0 0.2" size="0.01" material="tip"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slider" joint="slider" gear="5" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
