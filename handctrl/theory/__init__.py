r"""The paper's §2–4 in numpy: contact geometry, friction cones, the stiffness tensor K and its
L-S-V invariants, the stability verdict, the gravity/internal decomposition and virtual springs.

May import: ``handctrl.errors``, ``handctrl._validation`` (and numpy). Nothing else.

Every equation has one home; everything else in handctrl calls it:

=============================  ===================================================================
equation                       function
=============================  ===================================================================
Ω(a) b = a × b (§2)            :func:`.spatial.skew`
contact frame [t1 t2 n]        :func:`.spatial.tangents` (checked: :func:`tangent_basis`,
                               :func:`contact_frames`)
G = B_o (eq. 20)               :func:`.spatial.grasp_matrix`
[G T], soft contacts' τ_i n_i  :func:`.spatial.torsion_matrix`
C_6 = Σ G_iᵀ W_i G_i (§6)      :func:`.spatial.grasp_stiffness`
rotations, one convention      :func:`.spatial.rotation_matrix` (Rodrigues),
                               :func:`.spatial.quaternion_to_matrix` (x, y, z, w),
                               :func:`.spatial.matrix_to_quaternion`, :func:`.spatial.rpy_to_matrix`
p_A = R p_B + t, v_A = R v_B   :func:`.spatial.transform_points`, :func:`.spatial.rotate_vectors`
Coulomb cone (eq. 46)          :func:`.friction.cone_distance` (checked: :func:`cone_margin`,
                               :func:`in_cone`); f_n, |f_t|: :func:`.friction.normal_parts`
|τ_i| <= γ_i f_n,i (soft)      :func:`.friction.torsion_distance`
inner pyramid                  :func:`.friction.pyramid_rows` (checked: :func:`friction_pyramid`)
M = Σ ρ_i f_iᵀ (eq. 3)         :func:`.stability.moment_matrix`
K (eq. 3), sym K               :func:`stiffness_tensor`, :func:`.stability.sym_stiffness`
L, S, V (eqs. 10–12)           :func:`.stability.invariants` (checked: :func:`lsv`)
(14–16) with tolerance         :func:`.stability.shifted_verdict`
σ = Σ|ρ_i||f_i|                :func:`.stability.stiffness_scale`
vᵀK(f)v linear in f            :func:`.stability.directional_stiffness_row`
ρ_s (eq. 66), ρ_d (eq. 64)     :func:`.stability.weighted_center` (checked: :func:`stiffness_center`)
f + k(ρ − ρ_s) (eqs. 67–68)    :func:`modified_forces`
eigen of a symmetric 3×3      :func:`.eigen.eigh3` (closed form; arrays: :func:`.eigen.sym3_eigen`)
report (eqs. 3, 10–18)         :func:`.stability.stability_report` (checked:
                               :func:`analyze_stability`; batches: :func:`analyze_batch`)
ρ_c (eq. 19), J_c (eq. 24)     :func:`geometric_center`, :func:`contact_tensor`
pinv(G) w (eqs. 22–23)         :func:`external_forces`, :func:`decompose_forces` (eq. 32)
gravity L-S-V (eqs. 25–27)     :func:`gravity_lsv_from_geometry`, :func:`gravity_lsv`
α, A_o, β (eqs. 33–38)         :func:`virtual_springs`, :func:`spring_matrix`, :func:`spring_pairs`
internal L-S-V (eqs. 39–42)    :func:`internal_lsv`
n of a triangle, S (43–45)     :func:`triangle_normal`, :func:`three_finger_S`
=============================  ===================================================================
"""

from handctrl.theory.batch import BatchStabilityReport, analyze_batch
from handctrl.theory.decomposition import (
    ForceDecomposition,
    contact_tensor,
    decompose_forces,
    external_forces,
    geometric_center,
    gravity_lsv,
    gravity_lsv_from_geometry,
)
from handctrl.theory.friction import cone_margin, friction_pyramid, in_cone, normal_tangential
from handctrl.theory.spatial import (
    contact_frames,
    grasp_matrix,
    grasp_stiffness,
    matrix_to_quaternion,
    quaternion_to_matrix,
    rotation_matrix,
    rpy_to_matrix,
    skew,
    tangent_basis,
)
from handctrl.theory.springs import (
    VirtualSprings,
    internal_lsv,
    spring_matrix,
    spring_pairs,
    three_finger_S,
    triangle_normal,
    virtual_springs,
)
from handctrl.theory.stability import (
    LSV,
    StabilityReport,
    analyze_stability,
    lsv,
    modified_forces,
    stiffness_center,
    stiffness_tensor,
)

__all__ = [
    "LSV",
    "BatchStabilityReport",
    "ForceDecomposition",
    "StabilityReport",
    "VirtualSprings",
    "analyze_batch",
    "analyze_stability",
    "cone_margin",
    "contact_frames",
    "contact_tensor",
    "decompose_forces",
    "external_forces",
    "friction_pyramid",
    "geometric_center",
    "grasp_matrix",
    "grasp_stiffness",
    "gravity_lsv",
    "gravity_lsv_from_geometry",
    "in_cone",
    "internal_lsv",
    "lsv",
    "matrix_to_quaternion",
    "modified_forces",
    "normal_tangential",
    "quaternion_to_matrix",
    "rotation_matrix",
    "rpy_to_matrix",
    "skew",
    "spring_matrix",
    "spring_pairs",
    "stiffness_center",
    "stiffness_tensor",
    "tangent_basis",
    "three_finger_S",
    "triangle_normal",
    "virtual_springs",
]
