<mujoco model="skate_foot">
  <compiler angle="radian"/>

  <option timestep="0.0025" impratio="10" cone="elliptic" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <visual>
    <global offwidth="960" offheight="720"/>
  </visual>

  <worldbody>
    <body name="part">
      <inertial pos="0 0 0" quat="0 0.707107 0 0.707107" mass="0.2" diaginertia="0.000341667 0.000333333 2.1667e-05"/>
      <geom size="0.07 0.015 0.01" type="box" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
      <site name="input"/>
      <site name="output"/>
      <body name="part_wheel_front" pos="0.07 0 -0.045">
        <inertial pos="0 0 0" mass="0.05" diaginertia="2.45e-05 2.45e-05 2.45e-05"/>
        <joint name="part_wheel_front" damping="0.001" axis="0 1 0"/>
        <geom size="0.035" contype="0" conaffinity="3" rgba="0.9 0.75 0.1 1" mass="0"/>
        <site name="part_foot_p0" pos="0.035 0 0"/>
        <site name="part_foot_p1" pos="0 0 0.035"/>
        <site name="part_foot_p2" pos="-0.035 0 0"/>
        <site name="part_foot_p3" pos="0 0 -0.035"/>
      </body>
      <body name="part_wheel_back" pos="-0.07 0 -0.045">
        <inertial pos="0 0 0" mass="0.05" diaginertia="2.45e-05 2.45e-05 2.45e-05"/>
        <joint name="part_wheel_back" damping="0.001" axis="0 1 0"/>
        <geom size="0.035" contype="0" conaffinity="3" rgba="0.9 0.75 0.1 1" mass="0"/>
        <site name="part_foot_p4" pos="0.035 0 0"/>
        <site name="part_foot_p5" pos="0 0 0.035"/>
        <site name="part_foot_p6" pos="-0.035 0 0"/>
        <site name="part_foot_p7" pos="0 0 -0.035"/>
      </body>
    </body>
  </worldbody>
</mujoco>
