# The three-finger hand (robots/trifinger.urdf, 3 joints per finger) around a 6 cm cube: one
# finger on each of three vertical faces (the registry's rays, 120° apart, hit the +x, +y and
# -y faces), the cube's weight carried by friction.
name: trifinger_cube
description: >-
  Three-finger hand around a 6 cm, 100 g cube, one fingertip on each of three side faces;
  μ = 0.8, a 0.5 N grip, gains sized for a 0.5 mm disturbance.

object:
  shape: box
  size: [0.06, 0.06, 0.06]   # [m] full edge lengths x, y, z
  mass: 0.1                  # [kg]
  pose:
    position: [0.0, 0.0, 0.05]   # [m] cube centre in the palm frame
    rpy: [0.0, 0.0, 0.0]         # [rad]

hand: trifinger

contacts:                    # rays from the cube's centre (object frame), one per finger
  directions:
    - [1.0, 0.0, 0.0]        # finger0: the +x face
    - [-0.5, 0.8660254037844386, 0.0]    # finger120: hits the +y face
    - [-0.5, -0.8660254037844386, 0.0]   # finger240: hits the -y face

friction: 0.8                # μ

gravity: [0.0, 0.0, -9.81]   # [m/s²] palm frame

forces:
  f_min: 0.1                 # [N]
  f_max: 5.0                 # [N]
  grip: 0.5                  # [N] a light grip: with the fingers' own weight the upper joints
                             # stay below their 0.36 N·m torque limit

disturbance:
  translation: 0.0005        # [m]
  rotation: 0.0              # [rad]

controller:
  duration: 0.5              # [s]
