# The paper's sphere (§7): a ball of radius a = 10 cm held by four fingers with μ = 0.2 and
# purely normal forces. A sphere's force distribution is always unstable (L < 0, §5); finger
# springs stabilize it for k_p > f_n/a (§6), and the contacts stay in their cones under a
# translation |Δx| = d while k_p d ≤ μ f_n/√(1+μ²) (the exact form of eq. 79). Both hold at
# once up to |Δx| < aμ/√(1+μ²) ≈ 1.96 cm (the paper's 1.67 cm is sufficient, 2.5 cm necessary).
name: paper_sphere_spatial
description: >-
  Svinin-Ueda-Kaneko §7: a 10 cm sphere, four contacts on the equator (Fig. 7 with m = 2,
  ψ = 45°), μ = 0.2, a 1 N grip, no gravity; stabilized by the fingers for a 1 cm disturbance.

object:
  shape: sphere
  radius: 0.1                # [m] a = 10 cm
  mass: 0.5                  # [kg] (irrelevant without gravity; used for the damping)

hand: null                   # a bare point-contact grasp; pose defaults to the identity

contacts:                    # rays from the centre of mass (object frame), one per contact
  directions:
    - [1.0, 1.0, 0.0]        # ψ = 45° on the equator: ρ_1
    - [-1.0, 1.0, 0.0]       # ρ_2 (ρ_1 mirrored about the y axis)
    - [-1.0, -1.0, 0.0]      # ρ_3 = -ρ_1
    - [1.0, -1.0, 0.0]       # ρ_4 = -ρ_2

friction: 0.2                # μ

gravity: [0.0, 0.0, 0.0]     # [m/s²] no gravity, as in the paper
planar: false                # the spatial analysis (L, S, V; eqs. 14-16)

forces:
  grip: 1.0                  # [N] each finger pushes 1 N along its normal: f_n = 1 N, f_t = 0
  f_min: 0.1                 # [N]

disturbance:
  translation: 0.01          # [m] |Δx| ≤ 1 cm: the gain window is (f_n/a, μ f_n/(d√(1+μ²)))
  rotation: 0.0              # [rad]
