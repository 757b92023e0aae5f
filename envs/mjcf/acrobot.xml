<!-- Acrobot (double swing-up) of Zimmer et al., ESANN 2016: two 0.02 x 0.02 x 0.3 m box links,
     density 1062 (0.1274 kg each), passive top hinge, actuated middle hinge (action 1 = 0.125 N.m).
     qpos = 0 is hanging straight down. -->
<mujoco model="acrobot">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <default>
    <joint type="hinge" axis="0 1 0" damping="0" frictionloss="0" armature="0" limited="false"/>
    <geom type="box" size="0.01 0.01 0.15" density="1062" contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <body name="link1" pos="0 0 1">
      <joint name="shoulder"/>
      <geom name="link1" pos="0 0 -0.15"/>
      <body name="link2" pos="0 0 -0.3">
        <joint name="elbow"/>
        <geom name="link2" pos="0 0 -0.15"/>
        <site name="tip" pos="0 0 -0.3" size="0.005"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="elbow" joint="elbow" gear="0.125" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
