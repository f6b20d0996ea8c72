<mujoco model="jsl_signer_haruto">
  <compiler angle="radian"/>

  <option timestep="0.0333333"/>

  <statistic extent="10" center="0 0 1"/>

  <visual>
    <quality shadowsize="0" offsamples="0" numslices="16" numstacks="8"/>
    <map zfar="1"/>
  </visual>

  <default>
    <default class="signer">
      <joint armature="0.01" damping="1" limited="true"/>
      <geom contype="0" conaffinity="0" group="1" rgba="0.85 0.7 0.6 1"/>
      <site size="0.01 0.005 0.005" group="4" rgba="1 0 0 1"/>
    </default>
    <default class="room">
      <geom contype="0" conaffinity="0" rgba="0.8 0.8 0.8 1"/>
    </default>
  </default>

  <worldbody>
    <geom name="floor" class="room" size="8 8 0.1" type="plane"/>
    <geom name="back_wall" class="room" size="0.05 4 1.5" pos="-1.25 0 1.5" type="box"/>
    <camera name="kinect" quat="0.5 0.5 0.5 0.5" pos="3 0 1" fovy="45.5769"/>
    <light name="top" pos="0 0 3" type="directional"/>
    <body name="pelvis" pos="0 0 0.9328">
      <joint name="root" type="free"/>
      <geom name="pelvis" size="0.11 0.1936 0.1056" pos="0 0 0.0352" type="ellipsoid" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
      <site name="HIP_CENTER" size="0.01" pos="0 0 0.0528" group="4"/>
      <body name="l_leg" pos="0 0.1496 0">
        <geom name="l_thigh" size="0.0704 0.2056" pos="0 0 -0.2256" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
        <geom name="l_shank" size="0.04928 0.21648" pos="0 0 -0.64768" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
        <geom name="l_foot" size="0.132 0.0528 0.0352" pos="0.0968 0 -0.8978" type="ellipsoid" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.2 1"/>
        <site name="HIP_LEFT" size="0.01" group="4"/>
        <site name="KNEE_LEFT" size="0.01" pos="0 0 -0.4312" group="4"/>
        <site name="ANKLE_LEFT" size="0.01" pos="0 0 -0.86416" group="4"/>
        <site name="FOOT_LEFT" size="0.01" pos="0.176 0 -0.9228" group="4"/>
      </body>
      <body name="r_leg" pos="0 -0.1496 0">
        <geom name="r_thigh" size="0.0704 0.2056" pos="0 0 -0.2256" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
        <geom name="r_shank" size="0.04928 0.21648" pos="0 0 -0.64768" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
        <geom name="r_foot" size="0.132 0.0528 0.0352" pos="0.0968 0 -0.8978" type="ellipsoid" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.2 1"/>
        <site name="HIP_RIGHT" size="0.01" group="4"/>
        <site name="KNEE_RIGHT" size="0.01" pos="0 0 -0.4312" group="4"/>
        <site name="ANKLE_RIGHT" size="0.01" pos="0 0 -0.86416" group="4"/>
        <site name="FOOT_RIGHT" size="0.01" pos="0.176 0 -0.9228" group="4"/>
      </body>
      <body name="torso" pos="0 0 0.1056">
        <joint name="spine_bend" range="-0.349066 0.523599" axis="0 1 0" limited="true"/>
        <joint name="spine_side" range="-0.261799 0.261799" axis="1 0 0" limited="true"/>
        <joint name="spine_twist" range="-0.523599 0.523599" limited="true"/>
        <geom name="abdomen" size="0.11 0.170016 0.176" pos="0 0 0.1232" type="ellipsoid" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
        <geom name="chest" size="0.121 0.2024 0.1936" pos="0 0 0.24288" type="ellipsoid" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
        <geom name="shoulders" size="0.0616 0.18216" pos="0 0 0.37488" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
        <site name="SPINE" size="0.01" pos="0 0 0.20064" group="4"/>
        <site name="SHOULDER_CENTER" size="0.01" pos="0 0 0.41888" group="4"/>
        <body name="l_upper_arm" pos="0 0.2024 0.40128">
          <joint name="l_shoulder_flex" range="-1.0472 3.14159" axis="0 -1 0" limited="true"/>
          <joint name="l_shoulder_abd" range="-0.785398 2.96706" axis="1 0 0" limited="true"/>
          <joint name="l_shoulder_rot" range="-1.65806 1.65806" limited="true"/>
          <geom name="l_deltoid" size="0.052624 0.052624 0.064064" pos="0 0 -0.016368" type="ellipsoid" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
          <geom name="l_upper_arm" size="0.04576 0.147312" pos="0 0 -0.16368" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
          <site name="SHOULDER_LEFT" size="0.01" group="4"/>
          <body name="l_forearm" pos="0 0 -0.32736">
            <joint name="l_elbow" range="0 2.61799" axis="0 -1 0" limited="true"/>
            <joint name="l_forearm_pro" range="-1.65806 1.65806" limited="true"/>
            <geom name="l_forearm" size="0.03344 0.119486" pos="0 0 -0.119486" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
            <geom name="l_wrist" size="0.018392 0.025696" pos="0 0 -0.231264" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
            <site name="ELBOW_LEFT" size="0.01" group="4"/>
            <body name="l_hand" pos="0 0 -0.25696">
              <joint name="l_wrist_flex" range="-1.309 1.39626" axis="-1 0 0" limited="true"/>
              <joint name="l_wrist_dev" range="-0.523599 0.698132" axis="0 -1 0" limited="true"/>
              <geom name="l_palm" size="0.04048 0.012144 0.0470448" pos="0 0 -0.042768" type="ellipsoid" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
              <site name="l_palm" size="0.01" pos="0 0 -0.042768" quat="0 -0.707107 0 0.707107" group="4"/>
              <site name="WRIST_LEFT" size="0.01" group="4"/>
              <site name="HAND_LEFT" size="0.01" pos="0 0 -0.042768" group="4"/>
              <body name="l_index_1" pos="0.03036 0 -0.085536">
                <joint name="l_index_mcp" range="-0.349066 1.65806" axis="-1 0 0" limited="true"/>
                <joint name="l_index_abd" range="-0.436332 0.436332" axis="0 -1 0" limited="true"/>
                <geom name="l_index_1" size="0.0085008 0.0221111" pos="0 0 -0.0221111" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                <body name="l_index_2" pos="0 0 -0.0442221">
                  <joint name="l_index_pip" range="0 1.91986" axis="-1 0 0" limited="true"/>
                  <geom name="l_index_2" size="0.00782074 0.0147407" pos="0 0 -0.0147407" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  <body name="l_index_3" pos="0 0 -0.0294814">
                    <joint name="l_index_dip" range="0 1.91986" axis="-1 0 0" limited="true"/>
                    <geom name="l_index_3" size="0.00714067 0.0122839" pos="0 0 -0.0122839" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  </body>
                </body>
              </body>
              <body name="l_middle_1" pos="0.01012 0 -0.085536">
                <joint name="l_middle_mcp" range="-0.349066 1.65806" axis="-1 0 0" limited="true"/>
                <joint name="l_middle_abd" range="-0.436332 0.436332" axis="0 -1 0" limited="true"/>
                <geom name="l_middle_1" size="0.0085008 0.0235224" pos="0 0 -0.0235224" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                <body name="l_middle_2" pos="0 0 -0.0470448">
                  <joint name="l_middle_pip" range="0 1.91986" axis="-1 0 0" limited="true"/>
                  <geom name="l_middle_2" size="0.00782074 0.0156816" pos="0 0 -0.0156816" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  <body name="l_middle_3" pos="0 0 -0.0313632">
                    <joint name="l_middle_dip" range="0 1.91986" axis="-1 0 0" limited="true"/>
                    <geom name="l_middle_3" size="0.00714067 0.013068" pos="0 0 -0.013068" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  </body>
                </body>
              </body>
              <body name="l_ring_1" pos="-0.01012 0 -0.085536">
                <joint name="l_ring_mcp" range="-0.349066 1.65806" axis="-1 0 0" limited="true"/>
                <joint name="l_ring_abd" range="-0.436332 0.436332" axis="0 -1 0" limited="true"/>
                <geom name="l_ring_1" size="0.0085008 0.0223463" pos="0 0 -0.0223463" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                <body name="l_ring_2" pos="0 0 -0.0446926">
                  <joint name="l_ring_pip" range="0 1.91986" axis="-1 0 0" limited="true"/>
                  <geom name="l_ring_2" size="0.00782074 0.0148975" pos="0 0 -0.0148975" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  <body name="l_ring_3" pos="0 0 -0.029795">
                    <joint name="l_ring_dip" range="0 1.91986" axis="-1 0 0" limited="true"/>
                    <geom name="l_ring_3" size="0.00714067 0.0124146" pos="0 0 -0.0124146" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  </body>
                </body>
              </body>
              <body name="l_little_1" pos="-0.03036 0 -0.085536">
                <joint name="l_little_mcp" range="-0.349066 1.65806" axis="-1 0 0" limited="true"/>
                <joint name="l_little_abd" range="-0.436332 0.436332" axis="0 -1 0" limited="true"/>
                <geom name="l_little_1" size="0.0085008 0.0183475" pos="0 0 -0.0183475" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                <body name="l_little_2" pos="0 0 -0.0366949">
                  <joint name="l_little_pip" range="0 1.91986" axis="-1 0 0" limited="true"/>
                  <geom name="l_little_2" size="0.00782074 0.0122316" pos="0 0 -0.0122316" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  <body name="l_little_3" pos="0 0 -0.0244633">
                    <joint name="l_little_dip" range="0 1.91986" axis="-1 0 0" limited="true"/>
                    <geom name="l_little_3" size="0.00714067 0.010193" pos="0 0 -0.010193" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  </body>
                </body>
              </body>
              <body name="l_thumb_1" pos="0.0307648 -0.0036432 -0.0102643">
                <joint name="l_thumb_cmc_abd" range="-0.523599 1.65806" axis="0 -1 0" limited="true"/>
                <joint name="l_thumb_cmc_opp" range="-0.174533 1.65806" axis="-0.939693 0 -0.34202" limited="true"/>
                <geom name="l_thumb_1" size="0.010626 0.02376" pos="0.0081264 0 -0.0223271" quat="0.984808 0 -0.173648 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                <body name="l_thumb_2" pos="0.0162528 0 -0.0446542">
                  <joint name="l_thumb_mcp" range="-0.174533 1.5708" axis="-0.939693 0 -0.34202" limited="true"/>
                  <geom name="l_thumb_2" size="0.00892584 0.0161568" pos="0.00552595 0 -0.0151824" quat="0.984808 0 -0.173648 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  <body name="l_thumb_3" pos="0.0110519 0 -0.0303649">
                    <joint name="l_thumb_ip" range="-0.174533 1.74533" axis="-0.939693 0 -0.34202" limited="true"/>
                    <geom name="l_thumb_3" size="0.00807576 0.0133056" pos="0.00455078 0 -0.0125032" quat="0.984808 0 -0.173648 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="r_upper_arm" pos="0 -0.2024 0.40128">
          <joint name="r_shoulder_flex" range="-1.0472 3.14159" axis="0 -1 0" limited="true"/>
          <joint name="r_shoulder_abd" range="-0.785398 2.96706" axis="-1 0 0" limited="true"/>
          <joint name="r_shoulder_rot" range="-1.65806 1.65806" axis="0 0 -1" limited="true"/>
          <geom name="r_deltoid" size="0.052624 0.052624 0.064064" pos="0 0 -0.016368" type="ellipsoid" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
          <geom name="r_upper_arm" size="0.04576 0.147312" pos="0 0 -0.16368" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
          <site name="SHOULDER_RIGHT" size="0.01" group="4"/>
          <body name="r_forearm" pos="0 0 -0.32736">
            <joint name="r_elbow" range="0 2.61799" axis="0 -1 0" limited="true"/>
            <joint name="r_forearm_pro" range="-1.65806 1.65806" axis="0 0 -1" limited="true"/>
            <geom name="r_forearm" size="0.03344 0.119486" pos="0 0 -0.119486" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.25 0.35 0.55 1"/>
            <geom name="r_wrist" size="0.018392 0.025696" pos="0 0 -0.231264" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
            <site name="ELBOW_RIGHT" size="0.01" group="4"/>
            <body name="r_hand" pos="0 0 -0.25696">
              <joint name="r_wrist_flex" range="-1.309 1.39626" axis="1 0 0" limited="true"/>
              <joint name="r_wrist_dev" range="-0.523599 0.698132" axis="0 1 0" limited="true"/>
              <geom name="r_palm" size="0.04048 0.012144 0.0470448" pos="0 0 -0.042768" type="ellipsoid" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
              <site name="r_palm" size="0.01" pos="0 0 -0.042768" quat="0.707107 0 0.707107 0" group="4"/>
              <site name="WRIST_RIGHT" size="0.01" group="4"/>
              <site name="HAND_RIGHT" size="0.01" pos="0 0 -0.042768" group="4"/>
              <body name="r_index_1" pos="0.03036 0 -0.085536">
                <joint name="r_index_mcp" range="-0.349066 1.65806" axis="1 0 0" limited="true"/>
                <joint name="r_index_abd" range="-0.436332 0.436332" axis="0 1 0" limited="true"/>
                <geom name="r_index_1" size="0.0085008 0.0221111" pos="0 0 -0.0221111" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                <body name="r_index_2" pos="0 0 -0.0442221">
                  <joint name="r_index_pip" range="0 1.91986" axis="1 0 0" limited="true"/>
                  <geom name="r_index_2" size="0.00782074 0.0147407" pos="0 0 -0.0147407" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  <body name="r_index_3" pos="0 0 -0.0294814">
                    <joint name="r_index_dip" range="0 1.91986" axis="1 0 0" limited="true"/>
                    <geom name="r_index_3" size="0.00714067 0.0122839" pos="0 0 -0.0122839" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  </body>
                </body>
              </body>
              <body name="r_middle_1" pos="0.01012 0 -0.085536">
                <joint name="r_middle_mcp" range="-0.349066 1.65806" axis="1 0 0" limited="true"/>
                <joint name="r_middle_abd" range="-0.436332 0.436332" axis="0 1 0" limited="true"/>
                <geom name="r_middle_1" size="0.0085008 0.0235224" pos="0 0 -0.0235224" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                <body name="r_middle_2" pos="0 0 -0.0470448">
                  <joint name="r_middle_pip" range="0 1.91986" axis="1 0 0" limited="true"/>
                  <geom name="r_middle_2" size="0.00782074 0.0156816" pos="0 0 -0.0156816" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  <body name="r_middle_3" pos="0 0 -0.0313632">
                    <joint name="r_middle_dip" range="0 1.91986" axis="1 0 0" limited="true"/>
                    <geom name="r_middle_3" size="0.00714067 0.013068" pos="0 0 -0.013068" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  </body>
                </body>
              </body>
              <body name="r_ring_1" pos="-0.01012 0 -0.085536">
                <joint name="r_ring_mcp" range="-0.349066 1.65806" axis="1 0 0" limited="true"/>
                <joint name="r_ring_abd" range="-0.436332 0.436332" axis="0 1 0" limited="true"/>
                <geom name="r_ring_1" size="0.0085008 0.0223463" pos="0 0 -0.0223463" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                <body name="r_ring_2" pos="0 0 -0.0446926">
                  <joint name="r_ring_pip" range="0 1.91986" axis="1 0 0" limited="true"/>
                  <geom name="r_ring_2" size="0.00782074 0.0148975" pos="0 0 -0.0148975" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  <body name="r_ring_3" pos="0 0 -0.029795">
                    <joint name="r_ring_dip" range="0 1.91986" axis="1 0 0" limited="true"/>
                    <geom name="r_ring_3" size="0.00714067 0.0124146" pos="0 0 -0.0124146" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  </body>
                </body>
              </body>
              <body name="r_little_1" pos="-0.03036 0 -0.085536">
                <joint name="r_little_mcp" range="-0.349066 1.65806" axis="1 0 0" limited="true"/>
                <joint name="r_little_abd" range="-0.436332 0.436332" axis="0 1 0" limited="true"/>
                <geom name="r_little_1" size="0.0085008 0.0183475" pos="0 0 -0.0183475" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                <body name="r_little_2" pos="0 0 -0.0366949">
                  <joint name="r_little_pip" range="0 1.91986" axis="1 0 0" limited="true"/>
                  <geom name="r_little_2" size="0.00782074 0.0122316" pos="0 0 -0.0122316" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  <body name="r_little_3" pos="0 0 -0.0244633">
                    <joint name="r_little_dip" range="0 1.91986" axis="1 0 0" limited="true"/>
                    <geom name="r_little_3" size="0.00714067 0.010193" pos="0 0 -0.010193" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  </body>
                </body>
              </body>
              <body name="r_thumb_1" pos="0.0307648 0.0036432 -0.0102643">
                <joint name="r_thumb_cmc_abd" range="-0.523599 1.65806" axis="0 -1 0" limited="true"/>
                <joint name="r_thumb_cmc_opp" range="-0.174533 1.65806" axis="0.939693 0 0.34202" limited="true"/>
                <geom name="r_thumb_1" size="0.010626 0.02376" pos="0.0081264 0 -0.0223271" quat="0.984808 0 -0.173648 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                <body name="r_thumb_2" pos="0.0162528 0 -0.0446542">
                  <joint name="r_thumb_mcp" range="-0.174533 1.5708" axis="0.939693 0 0.34202" limited="true"/>
                  <geom name="r_thumb_2" size="0.00892584 0.0161568" pos="0.00552595 0 -0.0151824" quat="0.984808 0 -0.173648 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  <body name="r_thumb_3" pos="0.0110519 0 -0.0303649">
                    <joint name="r_thumb_ip" range="-0.174533 1.74533" axis="0.939693 0 0.34202" limited="true"/>
                    <geom name="r_thumb_3" size="0.00807576 0.0133056" pos="0.00455078 0 -0.0125032" quat="0.984808 0 -0.173648 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="neck" pos="0 0 0.41888">
          <joint name="neck_nod" range="-0.523599 0.698132" axis="0 1 0" limited="true"/>
          <joint name="neck_turn" range="-1.0472 1.0472" limited="true"/>
          <geom name="neck" size="0.0528 0.0535283" pos="0.0088 0 0.0528" quat="0.0824805 0 -0.996593 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
          <geom name="head" size="0.0858 0.075504 0.1144" pos="0.02112 0 0.22" type="ellipsoid" contype="0" conaffinity="0" group="1" rgba="0.87 0.72 0.62 1"/>
          <site name="HEAD" size="0.01" pos="0.02112 0 0.22" group="4"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
