# A TriFinger-style three-finger hand (3 DoF per finger) built from example-robot-data's finger_edu
# finger (robots/trifinger.urdf). Palm frame: the model root, at the centre of the workspace floor,
# z up; the fingers hang from their upper joints at radius 0.10 m, height 0.29 m, at 0°, 120°, 240°.
name: trifinger
urdf:
  source: robots                      # path relative to this folder
  path: trifinger.urdf
pad_radius: 0.0095                    # [m] rounded fingertip around finger<k>_tip_link
torque_limit: 0.36                    # [N·m] TriFinger-class motors
fingers:
  - name: finger0
    tip: finger0_tip_link
    joints: [finger0_base_to_upper_joint, finger0_upper_to_middle_joint, finger0_middle_to_lower_joint]
    q_default: [0.0, 0.9, -1.7]       # [rad] knee out (the TriFinger platform's rest pose)
    q_pregrasp: [0.0, 0.7, -1.4]      # [rad] knee out: the IK keeps this branch
  - name: finger120
    tip: finger120_tip_link
    joints: [finger120_base_to_upper_joint, finger120_upper_to_middle_joint, finger120_middle_to_lower_joint]
    q_default: [0.0, 0.9, -1.7]       # [rad] knee out (the TriFinger platform's rest pose)
    q_pregrasp: [0.0, 0.7, -1.4]      # [rad] knee out: the IK keeps this branch
  - name: finger240
    tip: finger240_tip_link
    joints: [finger240_base_to_upper_joint, finger240_upper_to_middle_joint, finger240_middle_to_lower_joint]
    q_default: [0.0, 0.9, -1.7]       # [rad] knee out (the TriFinger platform's rest pose)
    q_pregrasp: [0.0, 0.7, -1.4]      # [rad] knee out: the IK keeps this branch
# Suggested grasp (handctrl.placement.default_placement): a 6 cm cube held 2 cm above the floor,
# each finger on the face it looks at (rays from the centre towards the fingers at 0°, 120°, 240°).
grasp:
  shape: cube
  size: 0.06                          # [m] edge length
  position: [0.0, 0.0, 0.05]          # [m] cube centre in the palm frame
  rpy: [0.0, 0.0, 0.0]
  directions: [[1.0, 0.0, 0.0], [-0.5, 0.8660254037844386, 0.0], [-0.5, -0.8660254037844386, 0.0]]
