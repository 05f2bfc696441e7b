# Wonik Allegro hand (left), from example-robot-data. Registry entry read by Hand.from_registry.
# Frames: the palm frame is the model root (palm_link); fingers extend along +z, the palm faces +x,
# the index finger is at -y. Pinocchio orders the joints index, thumb, middle, ring. The left hand
# is the right one mirrored in y with the abduction joints (joint_0.0, joint_4.0, joint_8.0) negated.
name: allegro_left
urdf:
  source: example-robot-data          # path relative to example-robot-data's robots/ folder
  path: allegro_hand_description/urdf/allegro_left_hand.urdf
pad_radius: 0.012                     # [m] the tip frames are the centres of 12 mm pad spheres
torque_limit: 0.7                     # [N·m] realistic actuator range (the URDF says 15)
# The Allegro driver (allegro_hand_ros, the Wonik SDK) publishes and expects joint_0.0 … joint_15.0
# in this order: index 0–3, middle 4–7, ring 8–11, thumb 12–15. Pinocchio's q is index, thumb,
# middle, ring; hand.joint_order() maps one to the other (HandController(..., joint_order=...)).
driver_joints: [joint_0.0, joint_1.0, joint_2.0, joint_3.0, joint_4.0, joint_5.0, joint_6.0, joint_7.0,
                joint_8.0, joint_9.0, joint_10.0, joint_11.0, joint_12.0, joint_13.0, joint_14.0, joint_15.0]
fingers:
  - name: index
    tip: link_3.0_tip
    joints: [joint_0.0, joint_1.0, joint_2.0, joint_3.0]
    q_default: [0.0, 0.2, 0.2, 0.2]
    q_pregrasp: [0.2, 0.4, 0.4, 0.4]
  - name: middle
    tip: link_7.0_tip
    joints: [joint_4.0, joint_5.0, joint_6.0, joint_7.0]
    q_default: [0.0, 0.2, 0.2, 0.2]
    q_pregrasp: [0.0, 0.4, 0.4, 0.4]
  - name: ring
    tip: link_11.0_tip
    joints: [joint_8.0, joint_9.0, joint_10.0, joint_11.0]
    q_default: [0.0, 0.2, 0.2, 0.2]
    q_pregrasp: [-0.2, 0.4, 0.4, 0.4]
  - name: thumb
    tip: link_15.0_tip
    joints: [joint_12.0, joint_13.0, joint_14.0, joint_15.0]
    q_default: [0.5, 0.2, 0.2, 0.2]
    q_pregrasp: [1.1, 0.6, 0.3, 0.9]
# Suggested grasp (handctrl.placement.default_placement): a ball of radius 4 cm in front of the
# fingers, the thumb under it opposing the three fingers on top (no common palm-ward component of
# the normals, so internal forces can balance). Directions are rays from the ball's centre, one
# per finger in the order above (object frame = palm frame rotated by rpy).
grasp:
  shape: sphere
  size: 0.04                          # [m] radius
  position: [0.09, 0.0, 0.02]         # [m] ball centre in the palm frame
  rpy: [0.0, 0.0, 0.0]
  directions: [[0.0, -0.5, 0.85], [0.0, 0.0, 1.0], [0.0, 0.5, 0.85], [0.0, -0.3, -1.0]]
