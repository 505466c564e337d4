<mujoco model="X5HeavyRightOutside">
  <compiler angle="radian"/>

  <option timestep="0.0025" impratio="10" cone="elliptic" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <visual>
    <global offwidth="960" offheight="720"/>
  </visual>

  <worldbody>
    <body name="part">
      <inertial pos="0 -0.01875 0.0275" mass="0.215" diaginertia="0.000129 0.000129 0.000129"/>
      <geom size="0.02 0.0332838" pos="0 -0.01875 0.0275" quat="0.67569 0.20843 -0.20843 0.67569" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
      <site name="input"/>
      <site name="output" pos="0 -0.0375 0.055" quat="0.707107 0.707107 0 0"/>
    </body>
  </worldbody>
</mujoco>
