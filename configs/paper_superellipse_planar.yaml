# The paper's planar example (§5, Fig. 7): four fingers placed symmetrically on the astroid
# (x/a)^m + (y/b)^m = 1 with m = 2/3 (eq. 47), forces f_i = f_n n_i + f_t τ_i (eq. 52).
#
# For m = 2/3 and a = b the critical angle (eq. 55) is ψ = π/4; below it L > 0 (eqs. 54, 56) iff
# f_t/f_n > tan(2ψ)/2. At ψ = π/12 (15°) that threshold is 0.289, so f_t/f_n = 0.5 with μ = 0.6
# is both admissible (|f_t/f_n| ≤ μ, eq. 53) and stable: concave objects have stable grasping
# angles for any μ (Fig. 8).
name: paper_superellipse_planar
description: >-
  Svinin-Ueda-Kaneko §5: the astroid (m = 2/3, a = b = 5 cm) held by four fingers at ψ = 15°
  with f_n = 1 N, f_t = 0.5 N (stretching along x); the given forces are analysed, not planned.

object:
  shape: superellipse        # the planar plate of eq. 47 (needs planar: true)
  a: 0.05                    # [m] semi-axis along x
  b: 0.05                    # [m] semi-axis along y
  m: 0.6666666666666666      # exponent: m < 1 concave (2/3: the astroid), m = 2 an ellipse
  thickness: 0.005           # [m] plate thickness (only for drawing, volume and inertia)
  mass: 0.05                 # [kg] (or density: [kg/m³])
  pose:                      # the object frame in the world frame (no hand: palm = world)
    position: [0.0, 0.0, 0.0]   # [m]
    rpy: [0.0, 0.0, 0.0]        # [rad] roll, pitch, yaw

hand: null                   # a bare point-contact grasp

contacts:
  placement: superellipse    # the symmetric four-finger placement of eqs. 48-51
  psi: 0.2617993877991494    # [rad] grasping angle ψ = π/12, in [0, π/2]
  fn: 1.0                    # [N] normal force of eq. 52
  ft: 0.5                    # [N] tangential force of eq. 52 (> 0 stretches the object along x)
  forces: given              # analyse these forces (planned: let the planner choose them)

friction: 0.6                # μ, one number or one per contact

gravity: [0.0, 0.0, 0.0]     # [m/s²] the paper assumes no gravity (the plate lies on a table)
planar: true                 # in-plane problem: rotation about z, stability is L ≥ 0 (eq. 4)

forces:
  f_min: 0.1                 # [N] least normal force per contact

disturbance:
  translation: 0.001         # [m] the gains must keep every contact in its cone for |Δx| ≤ 1 mm
  rotation: 0.0              # [rad]
