<!-- Cartpole (balance) of Zimmer et al., ESANN 2016: a 0.1 x 0.04 x 0.02 m cart of 0.085 kg on a
     +-0.5 m rail (action 1 = 5 N), and a 0.01333 x 0.01333 x 0.2 m pole of 0.038 kg hinged at its
     bottom end at the cart's centre, 0.02 m above the ground. qpos = 0 is centred and upright. -->
<mujoco model="cartpole">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <default>
    <joint damping="0" frictionloss="0" armature="0"/>
    <geom type="box" contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <body name="cart" pos="0 0 0.02">
      <joint name="slider" type="slide" axis="1 0 0" limited="true" range="-0.5 0.5"/>
      <geom name="cart" size="0.05 0.02 0.01" mass="0.085"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" limited="false"/>
        <geom name="pole" pos="0 0 0.1" size="0.006665 0.006665 0.1" mass="0.038"/>
        <site name="tip" pos="0 0 0.2" size="0.005"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slider" joint="slider" gear="5" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
