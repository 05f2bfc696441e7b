# A two-finger pinch with soft fingertips: a 200 g box held by its two large faces, the thumb and
# the index finger opposite each other on the x axis through its centre of mass. With point
# contacts (the paper's model) the springs at the two contact points do not resist a rotation
# about the grasp axis at all: the window's lower bound leaves that rotation neutral, free to
# spin (`handctrl gains pinch_box_soft --contact-model point` names it). Soft fingertips hold
# their spin on the box up to the torsional friction |τ_i| <= γ f_n,i (the soft-finger model of
# GraspIt! and Drake), so the fingers' rotational stiffness about the normals holds that
# rotation too: 2 k_p w_r about the axis.
name: pinch_box_soft
description: >-
  Two-finger pinch of a 4 x 8 x 12 cm, 200 g box on its x faces, μ = 0.8, soft fingertips
  (γ = 5 mm, rotational stiffness (12 mm)² per unit k_p); the point model leaves the spin
  about the grasp axis free, the soft model holds it.

object:
  shape: box
  size: [0.04, 0.08, 0.12]   # [m] full edge lengths: the pinched faces are 4 cm apart
  mass: 0.2                  # [kg]

hand: null                   # a bare grasp: the fingers are springs at the contact points

contacts:                    # rays from the centre of mass (object frame), one per finger
  directions:
    - [1.0, 0.0, 0.0]        # the index finger on the +x face
    - [-1.0, 0.0, 0.0]       # the thumb on the -x face

friction: 0.8                # μ
torsional_friction: 0.005    # [m] γ: each fingertip transmits a torsion |τ| <= γ f_n
rotational_stiffness: 1.44e-4  # [m²] each finger's rotational stiffness per unit k_p: (12 mm)²
contact_model: soft          # the gain window of soft point contacts (point: the paper's)

gravity: [0.0, 0.0, -9.81]   # [m/s²] the weight is carried by friction at the two faces

forces:
  grip: 2.0                  # [N] reference grip along each normal
  f_min: 0.5                 # [N]

disturbance:
  translation: 0.001         # [m] the gains keep the contacts in their cones for |Δx| <= 1 mm
  rotation: 0.01             # [rad] and a rotation of 0.01 rad about any axis through O
