<?xml version="1.0" ?>
<!-- A TriFinger-style hand: three copies of example-robot-data's finger_edu finger
     (robots/finger_edu_description/robots/finger_edu.urdf, 3 DoF each) at 0°, 120° and 240° about
     the vertical axis. Root frame (the palm frame of handctrl): at the centre of the workspace
     floor, z up. Each finger hangs from its upper joint at radius 0.1 m, height 0.29 m, its local
     x axis pointing at the centre (the knee and the distal joint swing the tip radially, the
     upper joint swings it sideways). finger<k>_tip_link is the centre of the rounded fingertip
     (a 9.5 mm pad). Meshes resolve through package_dirs = example-robot-data's share folder.
     Velocity limits 10 rad/s and efforts 0.36 N·m replace finger_edu's placeholders (1000). -->
<robot name="trifinger_edu">
  <material name="finger_material"><color rgba="0.6 0.6 0.6 1.0"/></material>
  <material name="tip_material"><color rgba="0.9 0.4 0.2 1.0"/></material>
  <link name="base_link">
    <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <!-- finger 0: at 0° -->
  <link name="finger0_base_link">
    <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="0.1"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="base_to_finger0" type="fixed"><parent link="base_link"/><child link="finger0_base_link"/>
    <origin rpy="0 0 3.141592653590" xyz="0.100000000000 0.000000000000 0.29"/></joint>
  <link name="finger0_upper_link">
    <visual><origin rpy="0 0 0" xyz="0.0195 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/upper_link.stl" scale="1 1 1"/></geometry><material name="finger_material"/></visual>
    <collision><origin rpy="0 0 0" xyz="0.0195 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/upper_link.stl" scale="1 1 1"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="-0.079 0 0"/><mass value="0.14854"/>
      <inertia ixx="0.00003" ixy="0.00005" ixz="0" iyy="0.00041" iyz="0" izz="0.00041"/></inertial>
  </link>
  <link name="finger0_middle_link">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/middle_link.stl" scale="1 1 1"/></geometry><material name="finger_material"/></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/middle_link.stl" scale="1 1 1"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 -0.019 -0.079"/><mass value="0.14854"/>
      <inertia ixx="0.00041" ixy="0" ixz="0" iyy="0.00041" iyz="0.00005" izz="0.00003"/></inertial>
  </link>
  <link name="finger0_lower_link">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/lower_link.stl" scale="1 1 1"/></geometry><material name="tip_material"/></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/lower_link.stl" scale="1 1 1"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 -0.009 -0.089"/><mass value="0.03070"/>
      <inertia ixx="0.00012" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.00001"/></inertial>
  </link>
  <link name="finger0_tip_link">
    <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="0.01"/>
      <inertia ixx="1.67e-07" ixy="0" ixz="0" iyy="1.67e-07" iyz="0" izz="1.67e-07"/></inertial>
  </link>
  <joint name="finger0_base_to_upper_joint" type="revolute"><parent link="finger0_base_link"/><child link="finger0_upper_link"/>
    <limit effort="0.36" lower="-1.57079632679" upper="1.57079632679" velocity="10"/>
    <axis xyz="-1 0 0"/><origin rpy="0 0 0" xyz="0 0 0"/></joint>
  <joint name="finger0_upper_to_middle_joint" type="revolute"><parent link="finger0_upper_link"/><child link="finger0_middle_link"/>
    <limit effort="0.36" lower="-1.57079632679" upper="1.57079632679" velocity="10"/>
    <axis xyz="0 1 0"/><origin rpy="0 0 0" xyz="0 -0.014 0"/></joint>
  <joint name="finger0_middle_to_lower_joint" type="revolute"><parent link="finger0_middle_link"/><child link="finger0_lower_link"/>
    <limit effort="0.36" lower="-3.14159265359" upper="3.14159265359" velocity="10"/>
    <axis xyz="0 1 0"/><origin rpy="0 0 0" xyz="0 -0.03745 -0.16"/></joint>
  <joint name="finger0_lower_to_tip_joint" type="fixed"><parent link="finger0_lower_link"/><child link="finger0_tip_link"/>
    <origin rpy="0 0 0" xyz="0 -0.008 -0.16"/></joint>
  <!-- finger 1: at 120° -->
  <link name="finger120_base_link">
    <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="0.1"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="base_to_finger120" type="fixed"><parent link="base_link"/><child link="finger120_base_link"/>
    <origin rpy="0 0 -1.047197551197" xyz="-0.050000000000 0.086602540378 0.29"/></joint>
  <link name="finger120_upper_link">
    <visual><origin rpy="0 0 0" xyz="0.0195 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/upper_link.stl" scale="1 1 1"/></geometry><material name="finger_material"/></visual>
    <collision><origin rpy="0 0 0" xyz="0.0195 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/upper_link.stl" scale="1 1 1"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="-0.079 0 0"/><mass value="0.14854"/>
      <inertia ixx="0.00003" ixy="0.00005" ixz="0" iyy="0.00041" iyz="0" izz="0.00041"/></inertial>
  </link>
  <link name="finger120_middle_link">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/middle_link.stl" scale="1 1 1"/></geometry><material name="finger_material"/></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/middle_link.stl" scale="1 1 1"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 -0.019 -0.079"/><mass value="0.14854"/>
      <inertia ixx="0.00041" ixy="0" ixz="0" iyy="0.00041" iyz="0.00005" izz="0.00003"/></inertial>
  </link>
  <link name="finger120_lower_link">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/lower_link.stl" scale="1 1 1"/></geometry><material name="tip_material"/></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/lower_link.stl" scale="1 1 1"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 -0.009 -0.089"/><mass value="0.03070"/>
      <inertia ixx="0.00012" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.00001"/></inertial>
  </link>
  <link name="finger120_tip_link">
    <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="0.01"/>
      <inertia ixx="1.67e-07" ixy="0" ixz="0" iyy="1.67e-07" iyz="0" izz="1.67e-07"/></inertial>
  </link>
  <joint name="finger120_base_to_upper_joint" type="revolute"><parent link="finger120_base_link"/><child link="finger120_upper_link"/>
    <limit effort="0.36" lower="-1.57079632679" upper="1.57079632679" velocity="10"/>
    <axis xyz="-1 0 0"/><origin rpy="0 0 0" xyz="0 0 0"/></joint>
  <joint name="finger120_upper_to_middle_joint" type="revolute"><parent link="finger120_upper_link"/><child link="finger120_middle_link"/>
    <limit effort="0.36" lower="-1.57079632679" upper="1.57079632679" velocity="10"/>
    <axis xyz="0 1 0"/><origin rpy="0 0 0" xyz="0 -0.014 0"/></joint>
  <joint name="finger120_middle_to_lower_joint" type="revolute"><parent link="finger120_middle_link"/><child link="finger120_lower_link"/>
    <limit effort="0.36" lower="-3.14159265359" upper="3.14159265359" velocity="10"/>
    <axis xyz="0 1 0"/><origin rpy="0 0 0" xyz="0 -0.03745 -0.16"/></joint>
  <joint name="finger120_lower_to_tip_joint" type="fixed"><parent link="finger120_lower_link"/><child link="finger120_tip_link"/>
    <origin rpy="0 0 0" xyz="0 -0.008 -0.16"/></joint>
  <!-- finger 2: at 240° -->
  <link name="finger240_base_link">
    <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="0.1"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="base_to_finger240" type="fixed"><parent link="base_link"/><child link="finger240_base_link"/>
    <origin rpy="0 0 1.047197551197" xyz="-0.050000000000 -0.086602540378 0.29"/></joint>
  <link name="finger240_upper_link">
    <visual><origin rpy="0 0 0" xyz="0.0195 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/upper_link.stl" scale="1 1 1"/></geometry><material name="finger_material"/></visual>
    <collision><origin rpy="0 0 0" xyz="0.0195 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/upper_link.stl" scale="1 1 1"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="-0.079 0 0"/><mass value="0.14854"/>
      <inertia ixx="0.00003" ixy="0.00005" ixz="0" iyy="0.00041" iyz="0" izz="0.00041"/></inertial>
  </link>
  <link name="finger240_middle_link">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/middle_link.stl" scale="1 1 1"/></geometry><material name="finger_material"/></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/middle_link.stl" scale="1 1 1"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 -0.019 -0.079"/><mass value="0.14854"/>
      <inertia ixx="0.00041" ixy="0" ixz="0" iyy="0.00041" iyz="0.00005" izz="0.00003"/></inertial>
  </link>
  <link name="finger240_lower_link">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/lower_link.stl" scale="1 1 1"/></geometry><material name="tip_material"/></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="package://example-robot-data/robots/finger_edu_description/meshes/lower_link.stl" scale="1 1 1"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 -0.009 -0.089"/><mass value="0.03070"/>
      <inertia ixx="0.00012" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.00001"/></inertial>
  </link>
  <link name="finger240_tip_link">
    <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="0.01"/>
      <inertia ixx="1.67e-07" ixy="0" ixz="0" iyy="1.67e-07" iyz="0" izz="1.67e-07"/></inertial>
  </link>
  <joint name="finger240_base_to_upper_joint" type="revolute"><parent link="finger240_base_link"/><child link="finger240_upper_link"/>
    <limit effort="0.36" lower="-1.57079632679" upper="1.57079632679" velocity="10"/>
    <axis xyz="-1 0 0"/><origin rpy="0 0 0" xyz="0 0 0"/></joint>
  <joint name="finger240_upper_to_middle_joint" type="revolute"><parent link="finger240_upper_link"/><child link="finger240_middle_link"/>
    <limit effort="0.36" lower="-1.57079632679" upper="1.57079632679" velocity="10"/>
    <axis xyz="0 1 0"/><origin rpy="0 0 0" xyz="0 -0.014 0"/></joint>
  <joint name="finger240_middle_to_lower_joint" type="revolute"><parent link="finger240_middle_link"/><child link="finger240_lower_link"/>
    <limit effort="0.36" lower="-3.14159265359" upper="3.14159265359" velocity="10"/>
    <axis xyz="0 1 0"/><origin rpy="0 0 0" xyz="0 -0.03745 -0.16"/></joint>
  <joint name="finger240_lower_to_tip_joint" type="fixed"><parent link="finger240_lower_link"/><child link="finger240_tip_link"/>
    <origin rpy="0 0 0" xyz="0 -0.008 -0.16"/></joint>
</robot>
