<!-- Template of the JSL signer scene. sim/build.py loads it with mujoco.MjSpec and adds
     the humanoid (from anthropometric parameters) and the sensor camera. -->
<mujoco model="jsl_signer">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0333333"/>
  <!-- Clip planes scale with the extent: near = 0.01 * 10 = 0.1 m, far = 1.0 * 10 = 10 m. -->
  <statistic extent="10" center="0 0 1"/>
  <visual>
    <map znear="0.01" zfar="1.0"/>
    <!-- No multisampling: it would blend depths across silhouettes. Coarser tessellation
         (max. 0.4 mm chord error on a 2 cm capsule) renders faster. -->
    <quality shadowsize="0" offsamples="0" numslices="16" numstacks="8"/>
  </visual>

  <default>
    <default class="signer">
      <geom group="1" contype="0" conaffinity="0" rgba="0.85 0.7 0.6 1"/>
      <joint damping="1" armature="0.01" limited="true"/>
      <site group="4" size="0.01" rgba="1 0 0 1"/>
    </default>
    <default class="room">
      <geom group="0" contype="0" conaffinity="0" rgba="0.8 0.8 0.8 1"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" class="room" type="plane" size="8 8 0.1"/>
    <!-- Back wall 1.2 m behind the signer's nominal position (the signer faces +x). -->
    <geom name="back_wall" class="room" type="box" size="0.05 4 1.5" pos="-1.25 0 1.5"/>
  </worldbody>
</mujoco>
