# Three fingers of the four: the right Allegro hand holds the 4 cm, 200 g ball with its thumb,
# index and middle fingers; the ring finger is idle (placed clear of the ball, held by the
# controller's joint-space posture law with zero contact force).
name: allegro_sphere_three
description: >-
  Allegro right hand, thumb, index and middle fingers around a 4 cm, 200 g ball (ring finger
  idle), μ = 1, a ~2 N grip, gains sized for a 0.5 mm disturbance.

object:
  shape: sphere
  radius: 0.04               # [m]
  mass: 0.2                  # [kg]
  pose:                      # the ball's centre in the palm frame (the hand's root frame)
    position: [0.09, 0.0, 0.02]  # [m]
    rpy: [0.0, 0.0, 0.0]         # [rad]

hand: allegro_right          # registry name (robots/allegro_right.yaml)
fingers: [thumb, index, middle]  # the contact fingers, in contact order; the others are idle

contacts: default            # the registry's grasp hint: the rays of the contact fingers,
                             # solved by the hand's inverse kinematics

friction: 1.0                # μ (rubber pads)

gravity: [0.0, 0.0, -9.81]   # [m/s²] in the palm frame; the planner sees it in the object frame

forces:
  f_min: 0.1                 # [N] least normal force per finger
  f_max: 5.0                 # [N] largest normal force per finger
  grip: 2.0                  # [N] reference grip along each normal (the plan stays close to it)
  margin: 0.0                # [N·m/rad] least stiffness eigenvalue asked of the forces
  objective: norm            # norm: closest to the grip; margin: most stable (needs f_max)

disturbance:
  translation: 0.0005        # [m] the gains keep the contacts in their cones for |Δx| ≤ 0.5 mm
  rotation: 0.0              # [rad]

controller:                  # the demo's closed-loop run
  kp: null                   # [N/m] fingertip stiffness; null: the planned gain
  kv: null                   # [N·s/m] damping; null: critically damp the object's slowest mode
  null_kp: 0.05              # [N·m/rad] posture stiffness in the fingers' null space
  null_kv: 0.002             # [N·m·s/rad]
  mode: cartesian            # cartesian (fingertip springs) or joint (linearised at q)
  duration: 0.5              # [s]
  dt: 0.001                  # [s] control period
