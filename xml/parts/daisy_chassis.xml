<mujoco model="daisy_chassis">
  <compiler angle="radian"/>

  <option timestep="0.0025" impratio="10" cone="elliptic" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <visual>
    <global offwidth="960" offheight="720"/>
  </visual>

  <worldbody>
    <body name="part">
      <inertial pos="0.05 0 0.075" quat="0 0.707107 0 0.707107" mass="5" diaginertia="0.101667 0.076875 0.0315417"/>
      <geom size="0.21 0.13 0.045" pos="0 0 0.075" type="box" contype="0" conaffinity="3" rgba="0.25 0.25 0.3 1" mass="0"/>
      <site name="input"/>
      <site name="output"/>
    </body>
  </worldbody>
</mujoco>
