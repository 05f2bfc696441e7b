# The right Allegro hand pinches a box: index, middle and ring fingertips on the top face, the
# thumb on the bottom face. Opposing normal forces on parallel faces are unstable (L < 0); the
# fingertip springs stabilize the grasp.
name: allegro_box
description: >-
  Allegro right hand around a 5 x 8 x 4 cm, 150 g box: three fingers on top, the thumb below;
  μ = 0.8, a 1 N grip, gains sized for a 0.5 mm disturbance.

object:
  shape: box
  size: [0.05, 0.08, 0.04]   # [m] full edge lengths along x (depth), y (width), z (height)
  mass: 0.15                 # [kg]
  pose:
    position: [0.09, 0.0, 0.02]  # [m] box centre in the palm frame
    rpy: [0.0, 0.0, 0.0]         # [rad] the box's faces aligned with the palm axes

hand: allegro_right

contacts:                    # rays from the box centre (object frame), one per finger, in the
  directions:                # hand's finger order: index, middle, ring, thumb
    - [0.0, 1.0, 1.0]        # index: top face at y = +2 cm
    - [0.0, 0.0, 1.0]        # middle: centre of the top face
    - [0.0, -1.0, 1.0]       # ring: top face at y = -2 cm
    - [0.0, 0.2, -1.0]       # thumb: bottom face, slightly towards the index

friction: 0.8                # μ

gravity: [0.0, 0.0, -9.81]   # [m/s²] palm frame

forces:
  f_min: 0.1                 # [N]
  f_max: 5.0                 # [N]
  grip: 1.0                  # [N] reference grip along each normal

disturbance:
  translation: 0.0005        # [m]
  rotation: 0.0              # [rad]

controller:
  null_kp: 0.05              # [N·m/rad] posture stiffness in the fingers' null space
  null_kv: 0.002             # [N·m·s/rad]
  duration: 0.5              # [s]
