<mujoco model="tube">
  <compiler angle="radian"/>

  <option timestep="0.0025" impratio="10" cone="elliptic" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <visual>
    <global offwidth="960" offheight="720"/>
  </visual>

  <worldbody>
    <body name="part">
      <inertial pos="0.1625 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.402" diaginertia="0.00427329 0.00427329 0.000102912"/>
      <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
      <site name="input"/>
      <site name="output" pos="0.325 0 0" quat="0 1 0 0"/>
    </body>
  </worldbody>
</mujoco>
