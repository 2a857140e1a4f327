<!--
  The planar one-legged SLIP hopper of SlipHopper-v0 (spec: stance-models.md section 5).
  A string.Template: every dollar-brace placeholder is filled by slip_env/model.py from HopperConfig; nothing here
  is a physical parameter of its own except visual sizes and colours.
  Frames: x forward, z up, y out of the plane. Joint "leg" is the prismatic leg spring:
  qpos = compression (m, positive = shorter leg), springref 0 = rest length; its stiffness is
  written per hop into model.jnt_stiffness by the env.
-->
<mujoco model="slip_hopper">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="${timestep}" integrator="${integrator}" cone="${cone}" gravity="0 0 -${gravity}" impratio="${impratio}">
    <!-- No silent mj_resetData on a divergence: its clock rewind would stall the hop loop's period
         checks; the bad state stays and the next check ends the hop as "unstable". -->
    <flag autoreset="disable"/>
  </option>
  <visual>
    <global offwidth="1280" offheight="960"/>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.3 0.35" rgb2="0.35 0.4 0.45" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.6 0.7 0.8" rgb2="0.1 0.1 0.15" width="64" height="64"/>
  </asset>
  <default>
    <geom contype="0" conaffinity="0" density="0"/>
  </default>
  <worldbody>
    <light directional="true" pos="0 0 5" dir="0 0.3 -1"/>
    <geom name="floor" type="plane" size="0 0 0.1" material="grid" group="${floor_group}" contype="1" conaffinity="1" condim="3"
          friction="${friction} 0.005 0.0001" solref="${contact_timeconst} ${contact_dampratio}" solimp="${contact_impedance_min} 0.95 ${contact_impedance_width}"/>
    <!-- Rendering only (slip_env/scenery.py): the visual slabs of the landings; empty otherwise. -->
    ${scenery}
    <body name="torso" pos="0 0 0">
      <!-- Side view, 1.9 m out, pitched 5 degrees down (xyaxes: the image's x and y axes) so the
           ground's steps show their tops: a 1.0 m torso, a 0.6 m leg and a 0.7 m apex fill the frame.
           trackcom follows the robot in any MuJoCo viewer; the env also pins the camera's height
           (SlipHopperEnv._aim_camera) so the ground stays still in the frame and the hop is seen. -->
      <camera name="side_track" mode="trackcom" pos="0 -1.9 0" xyaxes="1 0 0 0 0.087 0.996"/>
      <joint name="rootx" type="slide" axis="1 0 0"/>
      <joint name="rootz" type="slide" axis="0 0 1"/>
      <joint name="rooty" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="${body_mass}" diaginertia="${body_inertia_side} ${body_pitch_inertia} ${body_inertia_side}"/>
      <geom name="torso_geom" type="box" size="0.5 0.08 0.08" rgba="0.8 0.5 0.2 1"/>
      <body name="thigh" pos="0 0 0">
        <joint name="hip" type="hinge" axis="0 1 0" damping="${hip_damping}"/>
        <inertial pos="0 0 -${thigh_com}" mass="${segment_mass}" diaginertia="${thigh_inertia} ${thigh_inertia} ${rod_axial_inertia}"/>
        <geom name="thigh_geom" type="capsule" fromto="0 0 0 0 0 -${thigh_length}" size="0.035" rgba="0.3 0.3 0.35 1"/>
        <body name="shank" pos="0 0 0">
          <joint name="leg" type="slide" axis="0 0 1" damping="${leg_damping}" stiffness="0" springref="0"
                 range="-${leg_extension_max} ${leg_compression_max}"/>
          <inertial pos="0 0 -${shank_com}" mass="${segment_mass}" diaginertia="${shank_inertia} ${shank_inertia} ${rod_axial_inertia}"/>
          <geom name="shank_geom" type="capsule" fromto="0 0 -${thigh_length} 0 0 -${foot_center}" size="0.02" rgba="0.6 0.6 0.65 1"/>
          <geom name="foot" type="sphere" pos="0 0 -${foot_center}" size="${foot_radius}" rgba="0.1 0.1 0.1 1"
                contype="1" conaffinity="1" condim="3" friction="${friction} 0.005 0.0001"
                solref="${contact_timeconst} ${contact_dampratio}" solimp="${contact_impedance_min} 0.95 ${contact_impedance_width}"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <!-- hip torque (N m), written by the controller every control period -->
    <motor name="hip_motor" joint="hip" gear="1"/>
    <!-- leg actuator (N along +compression): a position servo in flight, the rebound thrust in
         stance; the controller rewrites its gain and bias at phase changes -->
    <general name="leg_motor" joint="leg" gaintype="fixed" biastype="affine" gainprm="1" biasprm="0 0 0"/>
  </actuator>
  <sensor>
    <!-- contacts of the foot found in the step (the foot and the floor are the only colliding geoms, so
         this is d.ncon): an array the compiled hop loop reads, where d.ncon is a struct field -->
    <contact name="foot_contact" geom1="foot" data="found" num="1"/>
    <!-- the floor's force on the foot, world frame (x, y, z), summed over the foot's contacts: zero in
         flight; the ground reaction force of the hop measurements -->
    <contact name="foot_grf" geom1="floor" geom2="foot" data="force" reduce="netforce" num="1"/>
  </sensor>
</mujoco>
