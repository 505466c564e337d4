<mujoco model="X8-16">
  <compiler angle="radian"/>

  <option timestep="0.0025" impratio="10" cone="elliptic" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <visual>
    <global offwidth="960" offheight="720"/>
  </visual>

  <worldbody>
    <body name="part">
      <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.5" diaginertia="0.00046736 0.000391551 0.000230089"/>
      <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
      <site name="input"/>
      <site name="X8-16_imu" size="0.01"/>
      <site name="output" pos="0 0 0.045"/>
    </body>
  </worldbody>
</mujoco>
