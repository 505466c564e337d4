<mujoco model="X5-4">
  <compiler angle="radian"/>

  <option timestep="0.0025" impratio="10" cone="elliptic" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <visual>
    <global offwidth="960" offheight="720"/>
  </visual>

  <worldbody>
    <body name="part">
      <inertial pos="-0.0142 -0.0031 0.0165" quat="0.120011 0.720345 -0.0800729 0.678446" mass="0.335" diaginertia="0.000350898 0.000264745 0.000139357"/>
      <geom size="0.055 0.0365 0.0155" pos="-0.0185 0 0.0155" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
      <site name="input"/>
      <site name="X5-4_imu" size="0.01"/>
      <site name="output" pos="0 0 0.031"/>
    </body>
  </worldbody>
</mujoco>
