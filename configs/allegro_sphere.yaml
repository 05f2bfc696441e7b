# The default scenario of `handctrl demo`: the right Allegro hand holds a 4 cm, 200 g ball with
# its index, middle and ring fingers on top and the thumb underneath. Normal forces on a sphere
# are never stable (L < 0): the fingertip springs stabilize the grasp (§6) inside the window
# between the Liapunov bound and the contact-stability bound (§7).
name: allegro_sphere
description: >-
  Allegro right hand around a 4 cm, 200 g ball (the hand's default placement), μ = 1,
  a ~2 N grip, gains sized for a 0.5 mm disturbance.

object:
  shape: sphere
  radius: 0.04               # [m]
  mass: 0.2                  # [kg]
  pose:                      # the ball's centre in the palm frame (the hand's root frame)
    position: [0.09, 0.0, 0.02]  # [m]
    rpy: [0.0, 0.0, 0.0]         # [rad]

hand: allegro_right          # registry name (robots/allegro_right.yaml)

contacts: default            # the registry's grasp hint: one ray per finger (index, middle,
                             # ring, thumb), solved by the hand's inverse kinematics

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
