<mujoco model="X5LightLeft">
  <compiler angle="radian"/>

  <option timestep="0.0025" impratio="10" cone="elliptic" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <visual>
    <global offwidth="960" offheight="720"/>
  </visual>

  <worldbody>
    <body name="part">
      <inertial pos="0 0.0215 0.02" mass="0.1" diaginertia="6e-05 6e-05 6e-05"/>
      <geom size="0.02 0.0293641" pos="0 0.0215 0.02" quat="0.648287 -0.282354 -0.282354 -0.648287" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
      <site name="input"/>
      <site name="output" pos="0 0.043 0.04" quat="0.707107 -0.707107 0 0"/>
    </body>
  </worldbody>
</mujoco>
