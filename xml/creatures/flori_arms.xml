<mujoco model="flori_arms">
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
    <body name="torso" pos="0 0 0.874793">
      <inertial pos="0 0 0.12" mass="5" diaginertia="0.104167 0.0773333 0.0481667"/>
      <joint name="root" type="free"/>
      <geom size="0.08 0.15 0.2" pos="0 0 0.2" type="box" contype="0" conaffinity="3" rgba="0.25 0.25 0.3 1" mass="0"/>
      <site name="torso" size="0.02"/>
      <light name="spot" pos="0 0 4" cutoff="30" mode="trackcom"/>
      <body name="l_hip_yaw_housing" pos="0 0.1 0" quat="0 1 0 0">
        <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.48" diaginertia="0.00046736 0.000391551 0.000230089"/>
        <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="l_hip_yaw_imu" size="0.01"/>
        <body name="l_hip_yaw_link" pos="0 0 0.045">
          <inertial pos="0.0169231 -0.00216783 0.0568706" quat="0.970879 0.0101182 0.179984 0.157787" mass="0.715" diaginertia="0.000902457 0.000823528 0.000352835"/>
          <joint name="l_hip_yaw" range="-0.6 0.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
          <geom size="0.02 0.0275" pos="0 0 0.0275" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
          <geom size="0.055 0.0365 0.0225" pos="0.0225 0 0.0735" quat="0.707107 0 0.707107 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="l_hip_roll_imu" size="0.01" pos="0 0 0.055" quat="0.707107 0 0.707107 0"/>
          <body name="l_hip_roll_link" pos="0.045 0 0.055" quat="0.707107 0 0.707107 0">
            <inertial pos="-0.0365909 -0.0169231 -0.0360664" quat="0.64599 0.24887 0.566119 0.447516" mass="0.715" diaginertia="0.000718729 0.000575799 0.000487521"/>
            <joint name="l_hip_roll" range="-0.5 0.5" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
            <geom size="0.02 0.0355317" pos="-0.0275 0 -0.0225" quat="0.42823 0 -0.90367 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
            <geom size="0.055 0.0365 0.0225" pos="-0.0365 -0.0225 -0.045" quat="0 0 -0.707107 0.707107" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
            <site name="l_hip_pitch_imu" size="0.01" pos="-0.055 0 -0.045" quat="0 0 -0.707107 0.707107"/>
            <body name="l_hip_pitch_link" pos="-0.055 -0.045 -0.045" quat="0 0 -0.707107 0.707107">
              <inertial pos="0.24454 -0.0017184 -0.0215577" quat="0.107492 0.718527 0.10103 0.679674" mass="0.902" diaginertia="0.00896513 0.00891792 0.000391989"/>
              <joint name="l_hip_pitch" range="-1.6 1.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
              <geom size="0.016 0.16405" pos="0.1625 0 -0.0225" quat="0 0.75404 0 0.656828" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
              <geom size="0.055 0.0365 0.0225" pos="0.3065 0 -0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
              <site name="l_knee_imu" size="0.01" pos="0.325 0 -0.045"/>
              <body name="l_knee_link" pos="0.325 0 0">
                <inertial pos="0.243044 -0.00168707 -0.0215748" quat="0.106564 0.718884 0.100152 0.679573" mass="0.882" diaginertia="0.00887642 0.00882893 0.000391614"/>
                <joint name="l_knee" range="-0.3 2.2" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
                <geom size="0.016 0.16405" pos="0.1625 0 -0.0225" quat="0 0.75404 0 0.656828" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
                <geom size="0.055 0.0365 0.0225" pos="0.3065 0 -0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
                <site name="l_ankle_pitch_imu" size="0.01" pos="0.325 0 -0.045"/>
                <body name="l_ankle_pitch_link" pos="0.325 0 0">
                  <inertial pos="0.0576897 -0.0200276 -0.0385552" quat="0.450608 0.669919 0.481582 0.340939" mass="0.58" diaginertia="0.000713854 0.000654495 0.000293546"/>
                  <joint name="l_ankle_pitch" range="-1 1" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
                  <geom size="0.02 0.0336341" pos="0.025 0 -0.0225" quat="0 0.9135 0 0.406839" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
                  <geom size="0.055 0.0365 0.0225" pos="0.0685 -0.0225 -0.045" quat="0 0 -0.707107 0.707107" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
                  <site name="l_ankle_roll_imu" size="0.01" pos="0.05 0 -0.045" quat="0 0 -0.707107 0.707107"/>
                  <body name="l_ankle_roll_link" pos="0.05 -0.045 -0.045" quat="0 0 -0.707107 0.707107">
                    <inertial pos="-0.035 0 -0.025" mass="0.3" diaginertia="0.00125 0.0010025 0.0002525"/>
                    <joint name="l_ankle_roll" range="-0.5 0.5" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
                    <geom size="0.1 0.05 0.005" pos="-0.035 0 -0.025" quat="0 0.707107 0 0.707107" type="box" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
                    <site name="l_foot_p0" pos="-0.04 0.05 -0.125"/>
                    <site name="l_foot_p1" pos="-0.04 0.05 0.075"/>
                    <site name="l_foot_p2" pos="-0.04 -0.05 -0.125"/>
                    <site name="l_foot_p3" pos="-0.04 -0.05 0.075"/>
                    <site name="l_foot_p4" pos="-0.03 0.05 -0.125"/>
                    <site name="l_foot_p5" pos="-0.03 0.05 0.075"/>
                    <site name="l_foot_p6" pos="-0.03 -0.05 -0.125"/>
                    <site name="l_foot_p7" pos="-0.03 -0.05 0.075"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="r_hip_yaw_housing" pos="0 -0.1 0" quat="0 1 0 0">
        <inertial pos="-0.0145 -0.0031 0.0242" quat="0.146254 0.741383 -0.0481434 0.653179" mass="0.48" diaginertia="0.00046736 0.000391551 0.000230089"/>
        <geom size="0.055 0.0365 0.0225" pos="-0.0185 0 0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="r_hip_yaw_imu" size="0.01"/>
        <body name="r_hip_yaw_link" pos="0 0 0.045">
          <inertial pos="0.0169231 -0.00216783 0.0568706" quat="0.970879 0.0101182 0.179984 0.157787" mass="0.715" diaginertia="0.000902457 0.000823528 0.000352835"/>
          <joint name="r_hip_yaw" range="-0.6 0.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
          <geom size="0.02 0.0275" pos="0 0 0.0275" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
          <geom size="0.055 0.0365 0.0225" pos="0.0225 0 0.0735" quat="0.707107 0 0.707107 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="r_hip_roll_imu" size="0.01" pos="0 0 0.055" quat="0.707107 0 0.707107 0"/>
          <body name="r_hip_roll_link" pos="0.045 0 0.055" quat="0.707107 0 0.707107 0">
            <inertial pos="-0.0365909 0.0169231 -0.0404021" quat="0.467114 0.423043 0.0862246 0.771624" mass="0.715" diaginertia="0.000785253 0.000651127 0.000429565"/>
            <joint name="r_hip_roll" range="-0.5 0.5" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
            <geom size="0.02 0.0355317" pos="-0.0275 0 -0.0225" quat="0.42823 0 -0.90367 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
            <geom size="0.055 0.0365 0.0225" pos="-0.0365 0.0225 -0.045" quat="0 0 0.707107 0.707107" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
            <site name="r_hip_pitch_imu" size="0.01" pos="-0.055 0 -0.045" quat="0 0 0.707107 0.707107"/>
            <body name="r_hip_pitch_link" pos="-0.055 0.045 -0.045" quat="0 0 0.707107 0.707107">
              <inertial pos="0.24454 -0.0017184 -0.0215577" quat="0.107492 0.718527 0.10103 0.679674" mass="0.902" diaginertia="0.00896513 0.00891792 0.000391989"/>
              <joint name="r_hip_pitch" range="-1.6 1.6" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
              <geom size="0.016 0.16405" pos="0.1625 0 -0.0225" quat="0 0.75404 0 0.656828" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
              <geom size="0.055 0.0365 0.0225" pos="0.3065 0 -0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
              <site name="r_knee_imu" size="0.01" pos="0.325 0 -0.045"/>
              <body name="r_knee_link" pos="0.325 0 0">
                <inertial pos="0.243044 -0.00168707 -0.0215748" quat="0.106564 0.718884 0.100152 0.679573" mass="0.882" diaginertia="0.00887642 0.00882893 0.000391614"/>
                <joint name="r_knee" range="-2.2 0.3" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
                <geom size="0.016 0.16405" pos="0.1625 0 -0.0225" quat="0 0.75404 0 0.656828" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
                <geom size="0.055 0.0365 0.0225" pos="0.3065 0 -0.0225" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
                <site name="r_ankle_pitch_imu" size="0.01" pos="0.325 0 -0.045"/>
                <body name="r_ankle_pitch_link" pos="0.325 0 0">
                  <inertial pos="0.0576897 0.0200276 -0.0436862" quat="0.282119 0.547976 0.564375 0.549192" mass="0.58" diaginertia="0.000748367 0.00061118 0.000348525"/>
                  <joint name="r_ankle_pitch" range="-1 1" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
                  <geom size="0.02 0.0336341" pos="0.025 0 -0.0225" quat="0 0.9135 0 0.406839" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1" mass="0"/>
                  <geom size="0.055 0.0365 0.0225" pos="0.0685 0.0225 -0.045" quat="0 0 0.707107 0.707107" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
                  <site name="r_ankle_roll_imu" size="0.01" pos="0.05 0 -0.045" quat="0 0 0.707107 0.707107"/>
                  <body name="r_ankle_roll_link" pos="0.05 0.045 -0.045" quat="0 0 0.707107 0.707107">
                    <inertial pos="-0.035 0 -0.025" mass="0.3" diaginertia="0.00125 0.0010025 0.0002525"/>
                    <joint name="r_ankle_roll" range="-0.5 0.5" armature="0.002" damping="0.5" frictionloss="0.5" limited="true"/>
                    <geom size="0.1 0.05 0.005" pos="-0.035 0 -0.025" quat="0 0.707107 0 0.707107" type="box" contype="0" conaffinity="3" rgba="0.1 0.1 0.1 1" mass="0"/>
                    <site name="r_foot_p0" pos="-0.04 0.05 -0.125"/>
                    <site name="r_foot_p1" pos="-0.04 0.05 0.075"/>
                    <site name="r_foot_p2" pos="-0.04 -0.05 -0.125"/>
                    <site name="r_foot_p3" pos="-0.04 -0.05 0.075"/>
                    <site name="r_foot_p4" pos="-0.03 0.05 -0.125"/>
                    <site name="r_foot_p5" pos="-0.03 0.05 0.075"/>
                    <site name="r_foot_p6" pos="-0.03 -0.05 -0.125"/>
                    <site name="r_foot_p7" pos="-0.03 -0.05 0.075"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="la_shoulder_housing" pos="0 0.15 0.34" quat="0.5 -0.5 0.5 0.5">
        <inertial pos="-0.0142 -0.0031 0.0165" quat="0.120011 0.720345 -0.0800729 0.678446" mass="0.36" diaginertia="0.000350898 0.000264745 0.000139357"/>
        <geom size="0.055 0.0365 0.0155" pos="-0.0185 0 0.0155" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="la_shoulder_imu" size="0.01"/>
        <body name="la_shoulder_link" pos="0 0 0.031">
          <inertial pos="0.177501 -0.00146888 0.0225566" quat="0.0198619 0.650466 0.0021709 0.759273" mass="0.707" diaginertia="0.0046034 0.00454235 0.000278376"/>
          <joint name="la_shoulder" range="-2 2" armature="0.002" damping="0.1" frictionloss="0.1" limited="true"/>
          <geom size="0.016 0.125399" pos="0.125 0 0.01" quat="0 0.678327 0 0.73476" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1" mass="0"/>
          <geom size="0.055 0.0365 0.0155" pos="0.2315 0 0.0355" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="la_elbow_imu" size="0.01" pos="0.25 0 0.02"/>
          <body name="la_elbow_link" pos="0.25 0 0.051">
            <inertial pos="0.1 0 0" quat="0.5 0.5 0.5 0.5" mass="0.352" diaginertia="0.00121839 0.00121839 9.0112e-05"/>
            <joint name="la_elbow" range="-2.2 0.6" armature="0.002" damping="0.1" frictionloss="0.1" limited="true"/>
            <geom size="0.016 0.1" pos="0.1 0 0" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
          </body>
        </body>
      </body>
      <body name="ra_shoulder_housing" pos="0 -0.15 0.34" quat="0.5 0.5 0.5 -0.5">
        <inertial pos="-0.0142 -0.0031 0.0165" quat="0.120011 0.720345 -0.0800729 0.678446" mass="0.36" diaginertia="0.000350898 0.000264745 0.000139357"/>
        <geom size="0.055 0.0365 0.0155" pos="-0.0185 0 0.0155" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
        <site name="ra_shoulder_imu" size="0.01"/>
        <body name="ra_shoulder_link" pos="0 0 0.031">
          <inertial pos="0.177501 -0.00146888 0.0225566" quat="0.0198619 0.650466 0.0021709 0.759273" mass="0.707" diaginertia="0.0046034 0.00454235 0.000278376"/>
          <joint name="ra_shoulder" range="-2 2" armature="0.002" damping="0.1" frictionloss="0.1" limited="true"/>
          <geom size="0.016 0.125399" pos="0.125 0 0.01" quat="0 0.678327 0 0.73476" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1" mass="0"/>
          <geom size="0.055 0.0365 0.0155" pos="0.2315 0 0.0355" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.15 0.1 1" mass="0"/>
          <site name="ra_elbow_imu" size="0.01" pos="0.25 0 0.02"/>
          <body name="ra_elbow_link" pos="0.25 0 0.051">
            <inertial pos="0.1 0 0" quat="0.5 0.5 0.5 0.5" mass="0.352" diaginertia="0.00121839 0.00121839 9.0112e-05"/>
            <joint name="ra_elbow" range="-0.6 2.2" armature="0.002" damping="0.1" frictionloss="0.1" limited="true"/>
            <geom size="0.016 0.1" pos="0.1 0 0" quat="0 0.707107 0 0.707107" type="capsule" contype="0" conaffinity="3" rgba="0.15 0.15 0.15 1" mass="0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="l_hip_yaw" joint="l_hip_yaw"/>
    <general name="l_hip_roll" joint="l_hip_roll"/>
    <general name="l_hip_pitch" joint="l_hip_pitch"/>
    <general name="l_knee" joint="l_knee"/>
    <general name="l_ankle_pitch" joint="l_ankle_pitch"/>
    <general name="l_ankle_roll" joint="l_ankle_roll"/>
    <general name="r_hip_yaw" joint="r_hip_yaw"/>
    <general name="r_hip_roll" joint="r_hip_roll"/>
    <general name="r_hip_pitch" joint="r_hip_pitch"/>
    <general name="r_knee" joint="r_knee"/>
    <general name="r_ankle_pitch" joint="r_ankle_pitch"/>
    <general name="r_ankle_roll" joint="r_ankle_roll"/>
    <general name="la_shoulder" joint="la_shoulder"/>
    <general name="la_elbow" joint="la_elbow"/>
    <general name="ra_shoulder" joint="ra_shoulder"/>
    <general name="ra_elbow" joint="ra_elbow"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.874793 1 0 0 0 0 0 -0.25 0.5 -0.25 0 0 0 0.25 -0.5 0.25 0 0 -0.3 0 0.3"/>
  </keyframe>
</mujoco>
