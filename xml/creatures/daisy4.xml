<mujoco model="daisy4">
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
    <body name="torso" pos="0 0 0.148817">
      <inertial pos="0.05 0 0.075" quat="0 0.707107 0 0.707107" mass="5" diaginertia="0.101667 0.076875 0.0315417"/>
      <joint name="root" type="free"/>
      <geom size="0.21 0.13 0.045" pos="0 0 0.075" type="box" contype="0" conaffinity="3" rgba="0.25 0.25 0.3 1" mass="0"/>
      <site name="torso" size="0.02"/>
      <light name="spot" pos="0 0 4" cutoff="30" mode="trackcom"/>
      <body name="lf_base_housing" pos="0.205681 0.11875 0" quat="0.965926 0 0 0.258819">
        <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.48" diaginertia="0.00046736 0.000391551 0.000230089"/>
        <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="lf_base_imu" size="0.01"/>
        <body name="lf_base_link" pos="0 0 0.045">
          <inertial pos="-0.0101399 -0.00219406 0.0488986" quat="0.417516 0.646855 0.606566 0.198334" mass="0.715" diaginertia="0.000791871 0.000576612 0.000502728"/>
          <joint name="lf_base" range="-0.8 0.8" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
          <geom size="0.02 0.0297122" pos="0 -0.01125 0.0275" quat="0.98121 0.192942 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
          <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.055" quat="0.707107 -0.707107 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="lf_shoulder_imu" size="0.01" pos="0 -0.0225 0.055" quat="0.707107 -0.707107 0 0"/>
          <body name="lf_shoulder_link" pos="0 0.0225 0.055" quat="0.707107 -0.707107 0 0">
            <inertial pos="0.243044 0.00168707 -0.00405442" quat="0.434009 0.557476 0.516288 0.484049" mass="0.882" diaginertia="0.00987615 0.0097493 0.000556182"/>
            <joint name="lf_shoulder" range="-1.6 1.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
            <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1" mass="0"/>
            <geom size="0.055 0.0365 0.0225" pos="0.3065 0 -0.0225" quat="0 1 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
            <site name="lf_elbow_imu" size="0.01" pos="0.325 0 0" quat="0 1 0 0"/>
            <body name="lf_elbow_link" pos="0.325 0 -0.045" quat="0 1 0 0">
              <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00566151 0.00566151 0.000112512"/>
              <joint name="lf_elbow" range="-2.6 0.5" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
              <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
              <geom size="0.02" pos="0.325 0 0.02" quat="0.683013 -0.683013 -0.183013 -0.183013" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
              <site name="lf_foot_p0" pos="0.325 0 0.02"/>
            </body>
          </body>
        </body>
      </body>
      <body name="rf_base_housing" pos="0.205681 -0.11875 0" quat="0.965926 0 0 -0.258819">
        <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.48" diaginertia="0.00046736 0.000391551 0.000230089"/>
        <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="rf_base_imu" size="0.01"/>
        <body name="rf_base_link" pos="0 0 0.045">
          <inertial pos="-0.0101399 0.00219406 0.0445629" quat="0.247048 0.600912 0.644926 0.402421" mass="0.715" diaginertia="0.000729224 0.000632303 0.000407147"/>
          <joint name="rf_base" range="-0.8 0.8" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
          <geom size="0.02 0.0297122" pos="0 0.01125 0.0275" quat="0.98121 -0.192942 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
          <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.055" quat="0.707107 0.707107 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="rf_shoulder_imu" size="0.01" pos="0 0.0225 0.055" quat="0.707107 0.707107 0 0"/>
          <body name="rf_shoulder_link" pos="0 -0.0225 0.055" quat="0.707107 0.707107 0 0">
            <inertial pos="0.243044 0.00168707 -0.00405442" quat="0.434009 0.557476 0.516288 0.484049" mass="0.882" diaginertia="0.00987615 0.0097493 0.000556182"/>
            <joint name="rf_shoulder" range="-1.6 1.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
            <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1" mass="0"/>
            <geom size="0.055 0.0365 0.0225" pos="0.3065 0 -0.0225" quat="0 1 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
            <site name="rf_elbow_imu" size="0.01" pos="0.325 0 0" quat="0 1 0 0"/>
            <body name="rf_elbow_link" pos="0.325 0 -0.045" quat="0 1 0 0">
              <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00566151 0.00566151 0.000112512"/>
              <joint name="rf_elbow" range="-0.5 2.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
              <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
              <geom size="0.02" pos="0.325 0 0.02" quat="0.683013 0.683013 -0.183013 0.183013" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
              <site name="rf_foot_p0" pos="0.325 0 0.02"/>
            </body>
          </body>
        </body>
      </body>
      <body name="lb_base_housing" pos="-0.205681 0.11875 0" quat="0.258819 0 0 0.965926">
        <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.48" diaginertia="0.00046736 0.000391551 0.000230089"/>
        <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="lb_base_imu" size="0.01"/>
        <body name="lb_base_link" pos="0 0 0.045">
          <inertial pos="-0.0101399 -0.00219406 0.0488986" quat="0.417516 0.646855 0.606566 0.198334" mass="0.715" diaginertia="0.000791871 0.000576612 0.000502728"/>
          <joint name="lb_base" range="-0.8 0.8" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
          <geom size="0.02 0.0297122" pos="0 -0.01125 0.0275" quat="0.98121 0.192942 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
          <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.055" quat="0.707107 -0.707107 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="lb_shoulder_imu" size="0.01" pos="0 -0.0225 0.055" quat="0.707107 -0.707107 0 0"/>
          <body name="lb_shoulder_link" pos="0 0.0225 0.055" quat="0.707107 -0.707107 0 0">
            <inertial pos="0.243044 0.00168707 -0.00405442" quat="0.434009 0.557476 0.516288 0.484049" mass="0.882" diaginertia="0.00987615 0.0097493 0.000556182"/>
            <joint name="lb_shoulder" range="-1.6 1.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
            <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1" mass="0"/>
            <geom size="0.055 0.0365 0.0225" pos="0.3065 0 -0.0225" quat="0 1 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
            <site name="lb_elbow_imu" size="0.01" pos="0.325 0 0" quat="0 1 0 0"/>
            <body name="lb_elbow_link" pos="0.325 0 -0.045" quat="0 1 0 0">
              <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00566151 0.00566151 0.000112512"/>
              <joint name="lb_elbow" range="-2.6 0.5" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
              <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
              <geom size="0.02" pos="0.325 0 0.02" quat="0.183013 -0.183013 -0.683013 -0.683013" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
              <site name="lb_foot_p0" pos="0.325 0 0.02"/>
            </body>
          </body>
        </body>
      </body>
      <body name="rb_base_housing" pos="-0.205681 -0.11875 0" quat="0.258819 0 0 -0.965926">
        <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.48" diaginertia="0.00046736 0.000391551 0.000230089"/>
        <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="rb_base_imu" size="0.01"/>
        <body name="rb_base_link" pos="0 0 0.045">
          <inertial pos="-0.0101399 0.00219406 0.0445629" quat="0.247048 0.600912 0.644926 0.402421" mass="0.715" diaginertia="0.000729224 0.000632303 0.000407147"/>
          <joint name="rb_base" range="-0.8 0.8" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
          <geom size="0.02 0.0297122" pos="0 0.01125 0.0275" quat="0.98121 -0.192942 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
          <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.055" quat="0.707107 0.707107 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="rb_shoulder_imu" size="0.01" pos="0 0.0225 0.055" quat="0.707107 0.707107 0 0"/>
          <body name="rb_shoulder_link" pos="0 -0.0225 0.055" quat="0.707107 0.707107 0 0">
            <inertial pos="0.243044 0.00168707 -0.00405442" quat="0.434009 0.557476 0.516288 0.484049" mass="0.882" diaginertia="0.00987615 0.0097493 0.000556182"/>
            <joint name="rb_shoulder" range="-1.6 1.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
            <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1" mass="0"/>
            <geom size="0.055 0.0365 0.0225" pos="0.3065 0 -0.0225" quat="0 1 0 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
            <site name="rb_elbow_imu" size="0.01" pos="0.325 0 0" quat="0 1 0 0"/>
            <body name="rb_elbow_link" pos="0.325 0 -0.045" quat="0 1 0 0">
              <inertial pos="0.183604 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.462" diaginertia="0.00566151 0.00566151 0.000112512"/>
              <joint name="rb_elbow" range="-0.5 2.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
              <geom size="0.016 0.1625" pos="0.1625 0 0.02" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
              <geom size="0.02" pos="0.325 0 0.02" quat="0.183013 0.183013 -0.683013 0.683013" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
              <site name="rb_foot_p0" pos="0.325 0 0.02"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="lf_base" joint="lf_base"/>
    <general name="lf_shoulder" joint="lf_shoulder"/>
    <general name="lf_elbow" joint="lf_elbow"/>
    <general name="rf_base" joint="rf_base"/>
    <general name="rf_shoulder" joint="rf_shoulder"/>
    <general name="rf_elbow" joint="rf_elbow"/>
    <general name="lb_base" joint="lb_base"/>
    <general name="lb_shoulder" joint="lb_shoulder"/>
    <general name="lb_elbow" joint="lb_elbow"/>
    <general name="rb_base" joint="rb_base"/>
    <general name="rb_shoulder" joint="rb_shoulder"/>
    <general name="rb_elbow" joint="rb_elbow"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.148817 1 0 0 0 0 -0.3 -1.9 0 0.3 1.9 0 -0.3 -1.9 0 0.3 1.9"/>
  </keyframe>
</mujoco>
