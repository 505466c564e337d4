<mujoco model="dog">
  <compiler angle="radian"/>

  <option timestep="0.0025" impratio="10" cone="elliptic" iterations="4" ls_iterations="8">
    <flag eulerdamp="disable"/>
  </option>

  <size nkey="1"/>

  <visual>
    <global offwidth="960" offheight="720"/>
  </visual>

  <asset>
    <texture type="2d" colorspace="auto" name="grid" builtin="checker" rgb1="0.55 0.6 0.65" rgb2="0.45 0.5 0.55" width="256" height="256"/>
    <material name="grid" texture="grid" texuniform="true"/>
  </asset>

  <worldbody>
    <geom name="floor" size="50 50 0.1" type="plane" conaffinity="0" material="grid"/>
    <light name="sun" castshadow="false" pos="0 0 6" type="directional"/>
    <body name="torso" pos="0 0 0.36792">
      <inertial pos="0.05 0 0.075" quat="0 0.707107 0 0.707107" mass="5" diaginertia="0.101667 0.076875 0.0315417"/>
      <joint name="root" type="free"/>
      <geom size="0.21 0.13 0.045" pos="0 0 0.075" type="box" contype="0" conaffinity="3" rgba="0.25 0.25 0.3 1" mass="0"/>
      <site name="torso" size="0.02"/>
      <light name="spot" pos="0 0 4" cutoff="30" mode="trackcom"/>
      <body name="lf_abduct_housing" pos="0.106 0.11875 0" quat="0.707107 0 0.707107 0">
        <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.48" diaginertia="0.00046736 0.000391551 0.000230089"/>
        <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="lf_abduct_imu" size="0.01"/>
        <body name="lf_abduct_link" pos="0 0 0.045">
          <inertial pos="-0.0101399 0.048785 0.0488986" quat="0.100754 0.581602 -0.665562 0.456743" mass="0.715" diaginertia="0.00101469 0.000818785 0.000542005"/>
          <joint name="lf_abduct" range="-0.6 0.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
          <geom size="0.02 0.0332838" pos="0 0.01875 0.0275" quat="0.67569 -0.20843 -0.20843 -0.67569" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
          <geom size="0.055 0.0365 0.0225" pos="-0.0185 0.06 0.055" quat="0.707107 -0.707107 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="lf_hip_imu" size="0.01" pos="0 0.0375 0.055" quat="0.707107 -0.707107 0 0"/>
          <body name="lf_hip_link" pos="0 0.0825 0.055" quat="0.707107 -0.707107 0 0">
            <inertial pos="0.224587 0.00170642 -0.00433027" quat="0.431427 0.558823 0.520723 0.480037" mass="0.872" diaginertia="0.00837429 0.00824772 0.0005533"/>
            <joint name="lf_hip" range="-1.6 1.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
            <geom size="0.016 0.15" pos="0.15 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1" mass="0"/>
            <geom size="0.055 0.0365 0.0225" pos="0.2815 0 -0.0225" quat="0 1 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
            <site name="lf_knee_imu" size="0.01" pos="0.3 0 0" quat="0 1 0 0"/>
            <body name="lf_knee_link" pos="0.3 0 -0.045" quat="0 1 0 0">
              <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00566151 0.00566151 0.000112512"/>
              <joint name="lf_knee" range="-0.5 2.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
              <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
              <geom size="0.02" pos="0.325 0 0.02" quat="0.5 -0.5 -0.5 0.5" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
              <site name="lf_foot_p0" pos="0.325 0 0.02"/>
            </body>
          </body>
        </body>
      </body>
      <body name="rf_abduct_housing" pos="0.106 -0.11875 0" quat="0.707107 0 0.707107 0">
        <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.48" diaginertia="0.00046736 0.000391551 0.000230089"/>
        <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="rf_abduct_imu" size="0.01"/>
        <body name="rf_abduct_link" pos="0 0 0.045">
          <inertial pos="-0.0101399 -0.048785 0.0445629" quat="0.720399 0.150703 -0.477883 0.479524" mass="0.715" diaginertia="0.000928389 0.000841292 0.000503266"/>
          <joint name="rf_abduct" range="-0.6 0.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
          <geom size="0.02 0.0332838" pos="0 -0.01875 0.0275" quat="0.67569 0.20843 -0.20843 0.67569" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
          <geom size="0.055 0.0365 0.0225" pos="-0.0185 -0.06 0.055" quat="0.707107 0.707107 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="rf_hip_imu" size="0.01" pos="0 -0.0375 0.055" quat="0.707107 0.707107 0 0"/>
          <body name="rf_hip_link" pos="0 -0.0825 0.055" quat="0.707107 0.707107 0 0">
            <inertial pos="0.224587 0.00170642 -0.00433027" quat="0.431427 0.558823 0.520723 0.480037" mass="0.872" diaginertia="0.00837429 0.00824772 0.0005533"/>
            <joint name="rf_hip" range="-1.6 1.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
            <geom size="0.016 0.15" pos="0.15 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1" mass="0"/>
            <geom size="0.055 0.0365 0.0225" pos="0.2815 0 -0.0225" quat="0 1 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
            <site name="rf_knee_imu" size="0.01" pos="0.3 0 0" quat="0 1 0 0"/>
            <body name="rf_knee_link" pos="0.3 0 -0.045" quat="0 1 0 0">
              <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00566151 0.00566151 0.000112512"/>
              <joint name="rf_knee" range="-2.6 0.5" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
              <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
              <geom size="0.02" pos="0.325 0 0.02" quat="0.5 0.5 -0.5 -0.5" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
              <site name="rf_foot_p0" pos="0.325 0 0.02"/>
            </body>
          </body>
        </body>
      </body>
      <body name="lb_abduct_housing" pos="-0.306 0.11875 0" quat="0.707107 0 0.707107 0">
        <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.48" diaginertia="0.00046736 0.000391551 0.000230089"/>
        <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="lb_abduct_imu" size="0.01"/>
        <body name="lb_abduct_link" pos="0 0 0.045">
          <inertial pos="-0.0101399 0.048785 0.0488986" quat="0.100754 0.581602 -0.665562 0.456743" mass="0.715" diaginertia="0.00101469 0.000818785 0.000542005"/>
          <joint name="lb_abduct" range="-0.6 0.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
          <geom size="0.02 0.0332838" pos="0 0.01875 0.0275" quat="0.67569 -0.20843 -0.20843 -0.67569" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
          <geom size="0.055 0.0365 0.0225" pos="-0.0185 0.06 0.055" quat="0.707107 -0.707107 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="lb_hip_imu" size="0.01" pos="0 0.0375 0.055" quat="0.707107 -0.707107 0 0"/>
          <body name="lb_hip_link" pos="0 0.0825 0.055" quat="0.707107 -0.707107 0 0">
            <inertial pos="0.224587 0.00170642 -0.00433027" quat="0.431427 0.558823 0.520723 0.480037" mass="0.872" diaginertia="0.00837429 0.00824772 0.0005533"/>
            <joint name="lb_hip" range="-1.6 1.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
            <geom size="0.016 0.15" pos="0.15 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1" mass="0"/>
            <geom size="0.055 0.0365 0.0225" pos="0.2815 0 -0.0225" quat="0 1 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
            <site name="lb_knee_imu" size="0.01" pos="0.3 0 0" quat="0 1 0 0"/>
            <body name="lb_knee_link" pos="0.3 0 -0.045" quat="0 1 0 0">
              <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00566151 0.00566151 0.000112512"/>
              <joint name="lb_knee" range="-2.6 0.5" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
              <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
              <geom size="0.02" pos="0.325 0 0.02" quat="0.5 -0.5 -0.5 0.5" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
              <site name="lb_foot_p0" pos="0.325 0 0.02"/>
            </body>
          </body>
        </body>
      </body>
      <body name="rb_abduct_housing" pos="-0.306 -0.11875 0" quat="0.707107 0 0.707107 0">
        <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.48" diaginertia="0.00046736 0.000391551 0.000230089"/>
        <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="rb_abduct_imu" size="0.01"/>
        <body name="rb_abduct_link" pos="0 0 0.045">
          <inertial pos="-0.0101399 -0.048785 0.0445629" quat="0.720399 0.150703 -0.477883 0.479524" mass="0.715" diaginertia="0.000928389 0.000841292 0.000503266"/>
          <joint name="rb_abduct" range="-0.6 0.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
          <geom size="0.02 0.0332838" pos="0 -0.01875 0.0275" quat="0.67569 0.20843 -0.20843 0.67569" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
          <geom size="0.055 0.0365 0.0225" pos="-0.0185 -0.06 0.055" quat="0.707107 0.707107 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="rb_hip_imu" size="0.01" pos="0 -0.0375 0.055" quat="0.707107 0.707107 0 0"/>
          <body name="rb_hip_link" pos="0 -0.0825 0.055" quat="0.707107 0.707107 0 0">
            <inertial pos="0.224587 0.00170642 -0.00433027" quat="0.431427 0.558823 0.520723 0.480037" mass="0.872" diaginertia="0.00837429 0.00824772 0.0005533"/>
            <joint name="rb_hip" range="-1.6 1.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
            <geom size="0.016 0.15" pos="0.15 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1" mass="0"/>
            <geom size="0.055 0.0365 0.0225" pos="0.2815 0 -0.0225" quat="0 1 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
            <site name="rb_knee_imu" size="0.01" pos="0.3 0 0" quat="0 1 0 0"/>
            <body name="rb_knee_link" pos="0.3 0 -0.045" quat="0 1 0 0">
              <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00566151 0.00566151 0.000112512"/>
              <joint name="rb_knee" range="-0.5 2.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
              <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
              <geom size="0.02" pos="0.325 0 0.02" quat="0.5 0.5 -0.5 -0.5" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
              <site name="rb_foot_p0" pos="0.325 0 0.02"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="lf_abduct" joint="lf_abduct"/>
    <general name="lf_hip" joint="lf_hip"/>
    <general name="lf_knee" joint="lf_knee"/>
    <general name="rf_abduct" joint="rf_abduct"/>
    <general name="rf_hip" joint="rf_hip"/>
    <general name="rf_knee" joint="rf_knee"/>
    <general name="lb_abduct" joint="lb_abduct"/>
    <general name="lb_hip" joint="lb_hip"/>
    <general name="lb_knee" joint="lb_knee"/>
    <general name="rb_abduct" joint="rb_abduct"/>
    <general name="rb_hip" joint="rb_hip"/>
    <general name="rb_knee" joint="rb_knee"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.36792 1 0 0 0 0.25 0.95 1.9 -0.25 -0.95 -1.9 0.25 -0.95 -1.9 -0.25 0.95 1.9"/>
  </keyframe>
</mujoco>
