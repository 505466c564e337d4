<mujoco model="sphere_foot">
  <compiler angle="radian"/>

  <option timestep="0.0025" impratio="10" cone="elliptic" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <visual>
    <global offwidth="960" offheight="720"/>
  </visual>

  <worldbody>
    <body name="part">
      <inertial pos="0 0 0" mass="0.06" diaginertia="9.6e-06 9.6e-06 9.6e-06"/>
      <geom size="0.02" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
      <site name="input"/>
      <site name="part_foot_p0"/>
      <site name="output"/>
    </body>
  </worldbody>
</mujoco>
