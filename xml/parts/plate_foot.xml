<mujoco model="plate_foot">
  <compiler angle="radian"/>

  <option timestep="0.0025" impratio="10" cone="elliptic" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <visual>
    <global offwidth="960" offheight="720"/>
  </visual>

  <worldbody>
    <body name="part">
      <inertial pos="0 0 0" quat="0 0.707107 0 0.707107" mass="0.3" diaginertia="0.00125 0.0010025 0.0002525"/>
      <geom size="0.1 0.05 0.005" type="box" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
      <site name="input"/>
      <site name="part_foot_p0" pos="-0.1 -0.05 -0.005"/>
      <site name="part_foot_p1" pos="0.1 -0.05 -0.005"/>
      <site name="part_foot_p2" pos="-0.1 0.05 -0.005"/>
      <site name="part_foot_p3" pos="0.1 0.05 -0.005"/>
      <site name="part_foot_p4" pos="-0.1 -0.05 0.005"/>
      <site name="part_foot_p5" pos="0.1 -0.05 0.005"/>
      <site name="part_foot_p6" pos="-0.1 0.05 0.005"/>
      <site name="part_foot_p7" pos="0.1 0.05 0.005"/>
      <site name="output"/>
    </body>
  </worldbody>
</mujoco>
