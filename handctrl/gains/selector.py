r"""The gain selector: finger stiffness between the Liapunov and the contact-stability bounds.

**Lower bound** (paper §6, :mod:`handctrl.gains.liapunov`): the least k_p for which the finger
springs :math:`k_{pi} = k_p w_i` make :math:`\operatorname{sym}K + k_p C \succeq 0` (eqs. 65–66),
cross-checked by the L-S-V conditions of the modified forces (eqs. 67–68).

**Upper bound** (§7, :mod:`handctrl.gains.contact`): the largest k_p for which every corrected
force stays in its turning friction cone under one simultaneous disturbance (|Δx| ≤
``disturbance``, rotation ≤ ``rotation``). The paper's translational bounds (79) (sufficient, with
1 + μ) and (80) (necessary, with 1 − μ) are reported beside it.

**Selection** (documented policy): inside a finite window the geometric mean √(lower·upper) (the
same ratio of safety to both bounds); the lower bound times :data:`SAFETY` when the window is
unbounded above; upper / :data:`SAFETY` when the forces are already stable (lower = 0); the
grasp's natural gain Σ|f_i| / (n R) (the paper's f_n/a) when both are unconstrained.

**Contact models** (``contact_model``, :mod:`handctrl.gains.models`): ``"point"`` is the paper's
(the numbers above); ``"rolling"`` rigid pads rolling on the curved surface with the full 6×6
fingertip stiffness (:mod:`handctrl.gains.rolling`); ``"soft"`` point contacts with torsional
friction. Each gives the same window, limiting contact and neutral directions. The reported upper
bound is the static one (object pinned, the paper's §7) or, with ``upper_bound="dynamic"``, the
force step a free object sees when the targets move (:mod:`handctrl.gains.dynamic`), or, with
``upper_bound="pinned"``, the pinned experiment itself under the rolling model: the object held,
the fingers' targets stepped by |δ| <= d under a Cartesian law k_p I, from the forces that law
settles to (:func:`~handctrl.gains.rolling_bounds.pinned_step_limits`; for the point model the same
numbers as ``"static"``, where a target step is the object moving the other way).

The bounds are computed when :func:`gain_bounds` is called; the expensive extras (the largest
disturbance under a rotation, the damping suggestion, the L-S-V cross-check) are computed from the
inputs the :class:`GainBounds` holds, on first access.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from handctrl import files
from handctrl._validation import (
    FloatArray,
    as_bool,
    as_choice,
    as_float_array,
    as_per_contact,
    as_scalar,
    as_vectors,
    same_shape,
)
from handctrl.errors import GraspError
from handctrl.gains.contact import max_disturbance
from handctrl.gains.damping import modal_damping, object_matrices
from handctrl.gains.dynamic import dynamic_contact_limits
from handctrl.gains.liapunov import (
    LowerBound,
    centre_lower_bound,
    critical_rotation,
    modified_forces_report,
    relaxed_rotation_report,
    twist_name,
)
from handctrl.gains.models import (
    CONTACT_MODELS,
    ModelBounds,
    model_bounds,
    model_weights,
    paper_bounds,
)
from handctrl.gains.pads import Pads
from handctrl.gains.rolling_bounds import (
    RollingGrasp,
    pinned_step_limits,
    rolling_max_disturbance,
)
from handctrl.planning.grasp import Grasp
from handctrl.planning.options import use_compiled
from handctrl.theory.friction import cone_distance, normal_parts
from handctrl.theory.stability import (
    StabilityReport,
    check_planar,
    moment_matrix,
    stability_report,
    sym_stiffness,
)

__all__ = ["SAFETY", "GainBounds", "gain_bounds"]

#: Factor between the selected gain and a one-sided bound (see the module policy).
SAFETY = 2.0
#: Forces below this [N] are round-off (a numerically zero plan): at every cone's apex.
_FORCE_FLOOR = 1e-12


@dataclass(frozen=True, eq=False)
class GainBounds:
    r"""The gain window of a grasp and the selected gains.

    Attributes
    ----------
    lower
        Least stabilizing k_p [N/m] (eqs. 65–68; under the contact model); 0 if the forces are
        already stable; inf if no gain stabilizes some direction (see ``message`` and
        ``lower_direction``).
    upper
        Largest contact-stable k_p [N/m] for the disturbance: ``static_upper`` or
        ``dynamic_upper`` (``upper_bound`` says which); inf if no disturbance is given.
    feasible
        Whether a compatible gain exists: max(lower, contact_lower) < upper.
    kp
        The selected gain [N/m] (module policy), strictly inside the window; ``nan`` if empty.
    contact_lower
        Least contact-stable k_p [N/m]: 0 without rotation; with a rotation a contact may need
        stiffness, since at zero gain its cone turns away from the constant force (inf if no gain
        holds some contact). The window is (max(lower, contact_lower), upper).
    lower_per_contact, upper_per_contact
        Contact-stable interval of each contact (n,), (n,) [N/m] (static).
    limiting_contact
        Index of the contact that sets ``upper`` — the one that leaves its cone first (None if
        upper is inf).
    upper_method
        How the static upper bound was found: ``"none"`` (no disturbance), ``"exact"``
        (translations: closed form for scalar weights, exact minimisation over the cone's
        generators for matrices), ``"certified"`` (rotations, scalar weights: a sound lower bound
        of the true limit), ``"sampled"`` (rotations with stiffness matrices: sampled rotations,
        may exceed the true limit by the sampling resolution) or ``"linearised"`` (the rolling and
        soft models: the first-order cone test of :mod:`handctrl.gains.rolling_bounds`, exact in
        the generator angle for translations).
    upper_translation
        Upper bound for the translation alone [N/m] (inf without a translation).
    upper_bound
        Which bound ``upper`` is: ``"static"`` (object pinned, targets stepped: the paper's §7;
        under the pad models the object displaced with the pads in equilibrium), ``"dynamic"``
        (the initial force step on a free object, :mod:`handctrl.gains.dynamic`) or ``"pinned"``
        (the rolling model's pinned target step from the settled forces of a force-only law at
        the control points, :func:`~handctrl.gains.rolling_bounds.pinned_step_limits`).
    static_upper, dynamic_upper
        Both bounds [N/m]; ``dynamic_upper`` is nan unless ``upper_bound="dynamic"``.
    paper_sufficient_upper, paper_necessary_upper
        The paper's bounds for the translation alone [N/m]: (79), sufficient (below it every
        contact holds), and (80), necessary (above it some contact slips); inf without a
        translation, (80) inf for μ ≥ 1 (:func:`~handctrl.gains.contact.paper_bounds_79_80`).
        For stiffness matrices (79) uses the largest eigenvalue of each W_i and (80) the least,
        so that both keep their meaning (|W_i Δx| lies between them times |Δx|); they are the
        point model's, whatever ``contact_model``.
    contact_model
        ``"point"`` (the paper), ``"rolling"`` or ``"soft"`` (:mod:`handctrl.gains.models`).
    asymmetry
        |K − Kᵀ| / |K| of the object's stiffness at the lower bound (scaled coordinates): 0 for a
        conservative grasp; the rolling model's is not symmetric under tangential forces, then the
        lower bound is the energy criterion and ``dynamics_stable`` checks the eigenvalues.
    stiffness_center
        ρ_s (eq. 66) [m].
    neutral, neutral_directions
        Names of the object displacements that no finger stiffness stiffens and the forces do
        not load (e.g. "rotation about axis (1, 0, 0) through (0, 0, 0) m" for a two-finger
        pinch with point contacts), and the displacements q = (Δx, θ) (k, 6), scaled to
        |(Δx/R, θ)| = 1. They are left out of the lower bound: neutral, not stabilized.
    weights
        The stiffness weights the model used: w_i (n,), W_i (n, 3, 3) (the point model; a 6×6
        given to it is relaxed to its translational stiffness) or (n, 6, 6) (the pad models):
        K_i = k_p W_i (+ the pads' base stiffness).
    disturbance, rotation, planar
        The disturbance [m], [rad] and whether the problem is in-plane.
    policy, message
        How ``kp`` was chosen, and a human sentence.
    grasp, forces
        The problem and the planned forces (n, 3) [N].
    report
        L-S-V report of the planned forces (:class:`~handctrl.StabilityReport`).
    natural_gain
        Σ|f_i| / (n R) [N/m]: the grasp's force-per-length scale (the paper's f_n/a).
    model
        The rolling/soft model's data (:class:`~handctrl.gains.rolling_bounds.RollingGrasp`),
        None for the point model.
    torsions
        The planned torsions (n,) [N·m] of soft contacts that were given (their couples are part
        of the equilibrium check of ``report``), or None.
    max_disturbance, kv, damping_ratio, lower_check, in_equilibrium, dynamics_stable,
    lower_direction
        Properties, see each (computed on first access).
    """

    lower: float
    upper: float
    feasible: bool
    kp: float
    contact_lower: float
    lower_per_contact: FloatArray
    upper_per_contact: FloatArray
    limiting_contact: int | None
    upper_translation: float
    upper_method: str
    upper_bound: str
    static_upper: float
    dynamic_upper: float
    contact_model: str
    asymmetry: float
    stiffness_center: FloatArray
    neutral: tuple[str, ...]
    neutral_directions: FloatArray
    weights: FloatArray
    disturbance: float
    rotation: float
    planar: bool
    policy: str
    grasp: Grasp = field(repr=False)
    forces: FloatArray = field(repr=False)
    natural_gain: float = field(repr=False)
    model: RollingGrasp | None = field(repr=False, default=None)
    critical: FloatArray | None = field(repr=False, default=None)
    torsions: FloatArray | None = field(repr=False, default=None)

    @cached_property
    def lower_direction(self) -> FloatArray:
        """(6,) the displacement q = (Δx, θ) that sets ``lower`` (the last to become stable), or,
        when ``lower`` is inf, the one that no gain stabilizes; zero when already stable.
        """
        if self.critical is not None:
            return self.critical
        p = self.grasp.points
        sym_k = sym_stiffness(moment_matrix(p, self.forces))
        return critical_rotation(p, sym_k, self.weights, self.lower, self.stiffness_center)

    @property
    def in_equilibrium(self) -> bool:
        """Whether the planned forces balance the grasp's wrench (the bounds assume it)."""
        return self.report.in_equilibrium

    @cached_property
    def report(self) -> StabilityReport:
        """L-S-V report of the planned forces (:class:`~handctrl.StabilityReport`), with the
        equilibrium check against the grasp's wrench (computed on first access).
        """
        p, f = self.grasp.points, self.forces
        M = moment_matrix(p, f)
        return stability_report(p, f, planar=self.planar, M=M, wrench=self._loads)

    @property
    def _loads(self) -> FloatArray:
        """The wrench besides the forces: the grasp's, plus the couples T τ of given torsions."""
        if self.torsions is None:
            return self.grasp.wrench
        return self.grasp.wrench + self.grasp.torsion_matrix @ self.torsions

    @cached_property
    def _paper(self) -> tuple[float, float]:
        g = self.grasp
        return paper_bounds(self.forces, g.normals, g.mu, self.weights, self.disturbance)

    @property
    def paper_sufficient_upper(self) -> float:
        """The paper's (79) for the translation alone [N/m] (sufficient: below it every contact
        holds; inf without a translation; see the class doc).
        """
        return self._paper[0]

    @property
    def paper_necessary_upper(self) -> float:
        """The paper's (80) for the translation alone [N/m] (necessary: above it some contact
        slips; inf without a translation or for μ ≥ 1; see the class doc).
        """
        return self._paper[1]

    @cached_property
    def message(self) -> str:
        """One human sentence: the window, the selected gain, the limiting contact, the neutral
        and unstabilizable directions, the equilibrium warning (computed on first access).
        """
        floor = max(self.lower, self.contact_lower)
        text = _message(
            floor, self.upper, self.feasible, self.kp, self.limiting_contact, self.grasp,
            self.report, self.neutral, self.lower_direction,
        )  # fmt: skip
        if self.contact_lower > self.lower and np.isfinite(self.contact_lower):
            text += (
                f"; under this rotation the contacts also need k_p ≥ {self.contact_lower:.4g} N/m "
                "(at zero stiffness the cones turn away from the forces)"
            )
        if self.contact_model != "point" or self.upper_bound != "static":
            text += f" [{self.contact_model} contacts, {self.upper_bound} upper bound]"
        return text

    @cached_property
    def max_disturbance(self) -> float:
        """Largest translation radius [m] for which a gain k_p >= lower holds every contact
        (with the given rotation; statically); inf if any size is tolerated, 0 if no gain
        stabilizes. Computed on first access (with a rotation, or under the pad models, a search
        over gains: :func:`~handctrl.gains.contact.max_disturbance`,
        :func:`~handctrl.gains.rolling_bounds.rolling_max_disturbance`).
        """
        g = self.grasp
        if not np.isfinite(self.lower):
            return 0.0
        if self.model is not None:
            return rolling_max_disturbance(
                self.model, self.rotation, self.lower, self.natural_gain
            )[0]
        radius, _ = max_disturbance(
            self.forces,
            g.points,
            g.normals,
            g.mu,
            self.weights,
            self.rotation,
            self.planar,
            self.lower,
            self.natural_gain,
        )
        return radius

    def object_stiffness(self, kp: float) -> FloatArray:
        r"""The object's 6×6 stiffness at gain ``kp`` [N/m] under the contact model:
        :math:`\operatorname{diag}(0, \operatorname{sym}K) + k_p C_6` (point) or
        :math:`K_{roll}(k_p)` (pads, not symmetrised).
        """
        if self.model is not None:
            out: FloatArray = self.model.response(kp).stiffness
            return out
        p = self.grasp.points
        _, _, K_o = object_matrices(
            self.grasp, p, sym_stiffness(moment_matrix(p, self.forces)), self.weights, kp
        )
        return K_o

    def _translational_weights(self) -> FloatArray:
        """The weights' translational part (n,) or (n, 3, 3) (for the damping's C_6)."""
        return self.weights[:, :3, :3] if self.weights.ndim == 3 else self.weights

    def _mass_and_damping(self) -> tuple[FloatArray, FloatArray]:
        """The object's mass matrix M (6, 6) and damping pattern C_6 (6, 6) per unit k_v
        (eqs. 62–64), with a soft model's locked spin: the finger's rotational damping
        k_v n_iᵀW_rr,i n_i about the normal turns the object as its rotational stiffness does
        (point contacts, r = 0).
        """
        g = self.grasp
        M, C6, _ = object_matrices(
            g, g.points, np.zeros((3, 3)), self._translational_weights(), 0.0
        )
        if self.model is not None and self.model.kin.soft:
            nrm = g.normals
            spin = np.einsum("ia,iab,ib->i", nrm, self.weights[:, 3:, 3:], nrm)
            C6 = C6.copy()
            C6[3:, 3:] += np.einsum("i,ia,ib->ab", spin, nrm, nrm)
        return M, C6

    @cached_property
    def _damping(self) -> tuple[float, float]:
        """(k_v, least damping ratio) at ``kp`` (nan without mass and inertia or a window)."""
        g = self.grasp
        if not self.feasible or g.mass is None or g.inertia is None:
            return np.nan, np.nan
        M, C6 = self._mass_and_damping()
        K = self.object_stiffness(self.kp)
        return modal_damping(M, C6, 0.5 * (K + K.T))

    @property
    def kv(self) -> float:
        """Suggested damping gain [N·s/m] (eq. 62–64): the least-damped mode of the object
        critically damped at ``kp``; nan without the grasp's mass and inertia or without a
        compatible gain. Computed on first access.
        """
        return self._damping[0]

    @property
    def damping_ratio(self) -> float:
        """The least damping ratio of the object's modes at (kp, kv)."""
        return self._damping[1]

    @cached_property
    def dynamics_stable(self) -> bool | None:
        r"""Whether the linearised dynamics :math:`M\ddot q + k_vC_6\dot q + K(k_p)q = 0` at the
        selected (kp, kv) has every eigenvalue in the closed left half-plane (outside the neutral
        directions): the stability test that counts when the stiffness is not symmetric. None
        without mass and inertia or without a window.
        """
        if not np.isfinite(self.kv):
            return None
        M, C6 = self._mass_and_damping()
        K = self.object_stiffness(self.kp)
        n = 6
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ (self.kv * C6)]])
        lam = np.linalg.eigvals(A)
        size = max(float(np.abs(lam).max()), 1e-300)
        return bool(np.all(lam.real <= 1e-9 * size))

    @cached_property
    def lower_check(self) -> StabilityReport:
        """The independent L-S-V cross-check of the eigenvalue bound at k_p = lower·(1 + 1e-6)
        (stable by L-S-V just above it): for scalar weights the report of the modified forces
        (eq. 68); for stiffness matrices and the pad models that of the rotational stiffness with
        the translations relaxed, from the 6×6 object stiffness written out (point) or from the
        pads' elimination (:func:`~handctrl.gains.liapunov.relaxed_rotation_report`). The planned
        forces' report when no gain stabilizes (lower = inf).
        """
        if not np.isfinite(self.lower):
            return self.report
        k_check = self.lower * (1.0 + 1e-6) + 1e-12
        p = self.grasp.points
        if self.weights.ndim != 1:
            K6 = self.object_stiffness(k_check)
            return relaxed_rotation_report(p, self.forces, K6, self.planar, self._loads)
        return modified_forces_report(p, self.forces, k_check * self.weights, self.planar)

    @property
    def window(self) -> tuple[float, float]:
        """(max(lower, contact_lower), upper) [N/m]: the compatible gains."""
        return (max(self.lower, self.contact_lower), self.upper)

    @property
    def kp_per_contact(self) -> FloatArray:
        """k_pi = kp·w_i (n,), (n, 3, 3) or (n, 6, 6) [N/m]."""
        w = self.weights
        return self.kp * w

    def recomputed(self) -> GainBounds | None:
        """The window re-computed by :func:`gain_bounds` from this one's grasp, forces,
        disturbance, weights and plane: how a loaded GainBounds is re-checked. None for the pad
        models and the dynamic bound, whose pads and fingertip inertia it does not hold.
        """
        if self.contact_model != "point" or self.upper_bound != "static":
            return None
        return gain_bounds(
            self.grasp,
            self.forces,
            disturbance=self.disturbance,
            rotation=self.rotation,
            weights=self.weights,
            planar=self.planar,
            torsions=self.torsions,
        )

    # -- files (handctrl.files: JSON or npz, schema-versioned, object frame) --------------------
    def to_dict(self) -> dict[str, Any]:
        """The JSON document of this GainBounds (:func:`handctrl.files.to_dict`)."""
        return files.to_dict(self)

    @classmethod
    def from_dict(cls, document: Mapping[str, Any]) -> GainBounds:
        """A GainBounds from its document (:func:`handctrl.files.from_dict`): re-validated and
        re-checked (:meth:`recomputed` agrees with it).
        """
        return files.from_dict(cls, document)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write this GainBounds to a ``.json`` or ``.npz`` file (:func:`handctrl.files.save`)."""
        return files.save(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> GainBounds:
        """Read a GainBounds written by :meth:`save` (:func:`handctrl.files.load`): re-validated and
        re-checked (:meth:`recomputed` agrees with it).
        """
        return files.load(path, cls)


def _forces(grasp: Any, forces: Any) -> FloatArray:
    """The forces (n, 3) [N] of a grasp (or a plan's ``.forces``), validated."""
    if not isinstance(grasp, Grasp):
        raise GraspError("grasp", "a handctrl.Grasp", type(grasp).__name__)
    if hasattr(forces, "forces") and hasattr(forces, "status"):
        forces = forces.forces
    f = as_vectors("forces", forces)
    same_shape("points", grasp.points, "forces", f)
    return f


def _check_cones(grasp: Grasp, f: FloatArray, cone_margins: FloatArray) -> None:
    """The forces must lie inside their friction cones (cone margins (n,) [N], the distances to
    the cones' surfaces), relative to the loads: a numerically zero plan (|f| ~ 1e-15 N) is at the
    cones' apex.
    """
    w = grasp.wrench
    fmax = max(float(np.abs(f).max()), float(np.abs(w[:3]).max()), 1e-300)
    if np.any(cone_margins < -1e-9 * fmax - _FORCE_FLOOR):
        i = int(np.argmin(cone_margins))
        raise GraspError(
            "forces",
            "forces inside their friction cones",
            f"cone margin {cone_margins[i]:.3g} N at contact {i}",
            detail=f"contact {i} is outside its friction cone by {-cone_margins[i]:.3g} N: "
            "the grasp already slips, no gain can hold it",
        )


def _window(
    grasp: Grasp, f: FloatArray, w: FloatArray, compiled: bool
) -> tuple[FloatArray, FloatArray, float, float, float, LowerBound | None]:
    """(cone margins (n,), sym K, L_0, σ, natural gain, Liapunov bound or None)
    of the planned forces: compiled in one call (:mod:`handctrl.gains.compiled_point`, the point
    model with scalar weights in space), else from the numpy homes.
    """
    p = grasp.points
    if compiled:
        from handctrl.gains.compiled_point import point_window

        win = point_window(p, grasp.normals, grasp.mu, f, w)
        lower = centre_lower_bound(win.top, win.center) if win.pivots_ok else None
        return win.cone_margins, win.sym_k, win.L0, win.sigma, win.natural_gain, lower
    parts = normal_parts(f, grasp.normals)
    cone_margins = cone_distance(*parts, grasp.mu)
    M = moment_matrix(p, f)
    norm_p = np.sqrt(np.einsum("ij,ij->i", p, p))
    norm_f = np.sqrt(parts[0] * parts[0] + parts[1] * parts[1])
    sigma = float(norm_p @ norm_f)  # Σ|ρ_i||f_i|, the scale of K (eq. 3) [N·m]
    k_nat = max(float(norm_f.sum()) / (len(p) * max(float(norm_p.max()), 1e-12)), 1e-12)
    L0 = float(M[0, 0] + M[1, 1] + M[2, 2])
    return cone_margins, sym_stiffness(M), L0, sigma, k_nat, None


def _select(floor: float, upper: float, natural_gain: float) -> tuple[float, str]:
    """The selected gain and the policy that chose it (module doc), for the window (floor, upper)."""
    if not floor < upper:
        return float("nan"), "empty window: no gain is both Liapunov and contact stable"
    if floor > 0 and np.isfinite(upper):
        return float(np.sqrt(floor * upper)), "geometric mean of the window"
    if floor > 0:
        return SAFETY * floor, f"{SAFETY:g} × lower (no upper bound)"
    if np.isfinite(upper):
        return upper / SAFETY, f"upper / {SAFETY:g} (forces already stable)"
    return natural_gain, "natural gain Σ|f|/(nR) (forces stable, no disturbance given)"


def gain_bounds(
    grasp: Grasp,
    forces: Any,
    *,
    disturbance: float = 0.0,
    rotation: float = 0.0,
    weights: Any = None,
    planar: bool = False,
    contact_model: str = "point",
    pads: Any = None,
    torsions: Any = None,
    upper_bound: str = "static",
    fingertip_inertia: Any = None,
) -> GainBounds:
    r"""Window of finger stiffness k_p between the Liapunov and the contact-stability bounds.

    Parameters
    ----------
    grasp
        Contact points, inward normals, μ (and mass/inertia for the damping suggestion and the
        dynamic bound).
    forces
        Planned forces (n, 3) [N] (or a :class:`~handctrl.ForcePlan`), inside their cones.
    disturbance
        Radius of the translational disturbance |Δx| ≤ d [m] (>= 0).
    rotation
        Largest rotation of the disturbance about any axis through O [rad] (planar: about z),
        simultaneous with the translation; in [0, π).
    weights
        ``None`` (k_pi = k_p), a scalar or (n,) scalars > 0 (k_pi = k_p w_i), one (3, 3) or
        (n, 3, 3) symmetric PSD Cartesian stiffness shapes (K_i = k_p W_i, e.g. from
        :func:`handctrl.hand.stiffness.cartesian_stiffness`), or one (6, 6) or (n, 6, 6)
        symmetric PSD fingertip stiffness shapes at the pads' control points ([translation;
        rotation], world axes; what the pad models need).
    planar
        In-plane problem: rotation about z, translations in the xy plane.
    contact_model
        ``"point"`` (the paper), ``"rolling"`` (pads rolling on the curved surface) or
        ``"soft"`` (point contacts with torsional friction) (:mod:`handctrl.gains.models`).
    pads
        The :class:`~handctrl.gains.Pads` of the pad models (radii, the object's curvature at the
        contacts, the control point, the fixed part of the fingertip stiffness, the torsional
        friction); e.g. ``shape.pads(grasp.points, radius=0.012)``. Not used by ``"point"``.
    torsions
        Planned torsions τ_i about the normals (n,) [N·m] of soft contacts (default 0), e.g.
        :attr:`~handctrl.ForcePlan.torsions`. The point model takes them only for a grasp with
        ``torsional_friction``, for the equilibrium check alone (constant couples fixed in space
        add nothing to its stiffness: :mod:`handctrl.planning.planner`).
    upper_bound
        ``"static"`` (object pinned, the paper's §7), ``"dynamic"`` (the force step on a free
        object when the targets move, needs ``fingertip_inertia`` and the grasp's mass and
        inertia; translations only) or ``"pinned"`` (the object held and the fingers' targets
        stepped by |δ| <= ``disturbance`` under a Cartesian law k_p I at the control points,
        from the forces that law settles to: the rolling model with hard contacts, translations
        only, not planar; the point model gives its static numbers): which one ``upper`` is.
        ``static_upper`` is recorded beside it.
    fingertip_inertia
        Λ_i = (J_i M(q)⁻¹ J_iᵀ)⁻¹ (n, 3, 3) [kg]: the fingertips' apparent inertia.

    Returns
    -------
    GainBounds
        ``lower``, ``upper``, ``feasible``, ``kp``, ``kv``, ``max_disturbance`` and the details.
    """
    f = _forces(grasp, forces)
    d = as_scalar("disturbance", disturbance, minimum=0.0)
    theta = as_scalar("rotation", rotation, minimum=0.0)
    if theta >= np.pi:
        raise GraspError("rotation", "an angle in [0, π) rad", f"{theta:g}")
    model = as_choice("contact_model", contact_model, CONTACT_MODELS)
    which = as_choice("upper_bound", upper_bound, ("static", "dynamic", "pinned"))
    planar = as_bool("planar", planar)
    if fingertip_inertia is not None:
        _inertia(fingertip_inertia, grasp.n)
    if pads is not None and not isinstance(pads, Pads):
        raise GraspError("pads", "a handctrl.gains.Pads or None", type(pads).__name__)
    if planar:
        check_planar(grasp.points, 1e-9)
    w = model_weights(weights, grasp.n, model)
    compiled = model == "point" and w.ndim == 1 and not planar and use_compiled()
    cone_margins, sym_k, L0, sigma, k_nat, lower_bound = _window(grasp, f, w, compiled)
    _check_cones(grasp, f, cone_margins)
    mb = model_bounds(
        model, grasp, f, w, pads, torsions, sym_k, L0, sigma,
        d, theta, planar, k_nat, cone_margins, lower_bound,
    )  # fmt: skip
    static = float(mb.contact_upper.min())
    dynamic = _dynamic_upper(grasp, f, mb, which, fingertip_inertia, d, theta, planar)
    c_hi = {"static": mb.contact_upper, "dynamic": dynamic}.get(which)
    if c_hi is None:
        c_hi = _pinned_upper(mb, d, theta, planar)
    upper = float(c_hi.min())
    lower = mb.lower.gain
    contact_lower = float(mb.contact_lower.max())
    floor = max(lower, contact_lower)
    kp, policy = _select(floor, upper, k_nat)
    return GainBounds(
        lower=lower,
        upper=upper,
        feasible=bool(floor < upper),
        kp=kp,
        contact_lower=contact_lower,
        lower_per_contact=mb.contact_lower,
        upper_per_contact=c_hi,
        limiting_contact=None if not np.isfinite(upper) else int(np.argmin(c_hi)),
        upper_translation=float(mb.translation.min()),
        upper_method=mb.method,
        upper_bound=which,
        static_upper=static,
        dynamic_upper=float(dynamic.min()) if which == "dynamic" else float("nan"),
        contact_model=model,
        asymmetry=mb.asymmetry,
        stiffness_center=mb.lower.center,
        neutral=mb.lower.neutral_names,
        neutral_directions=mb.lower.neutral,
        weights=mb.weights,
        disturbance=d,
        rotation=theta,
        planar=planar,
        policy=policy,
        grasp=grasp,
        forces=f,
        natural_gain=k_nat,
        model=mb.model,
        critical=mb.lower.critical,
        torsions=_given_torsions(grasp, model, torsions),
    )


def _given_torsions(grasp: Grasp, model: str, torsions: Any) -> FloatArray | None:
    """The torsions (n,) a window was given (validated by its model), or None."""
    if torsions is None:
        return None
    if model == "point":
        return grasp.checked_torsions(torsions)
    return as_per_contact("torsions", torsions, grasp.n, minimum=None)


def _inertia(inertia: Any, n: int) -> FloatArray:
    """The fingertips' apparent inertias (n, 3, 3) [kg], symmetric PSD."""
    lam = as_float_array("fingertip_inertia", inertia)
    if lam.shape == (3, 3):
        lam = np.broadcast_to(lam, (n, 3, 3))
    if lam.shape != (n, 3, 3):
        raise GraspError("fingertip_inertia", f"shape (3, 3) or ({n}, 3, 3)", f"shape {lam.shape}")
    scale = 1.0 + float(np.abs(lam).max())
    sym = np.allclose(lam, np.swapaxes(lam, 1, 2), atol=1e-9 * scale)
    if not sym or np.linalg.eigvalsh(lam)[:, 0].min() < -1e-9 * scale:
        raise GraspError("fingertip_inertia", "symmetric PSD (3, 3) inertias [kg]", "otherwise")
    return np.array(lam)


def _dynamic_upper(
    grasp: Grasp,
    f: FloatArray,
    mb: ModelBounds,
    which: str,
    inertia: Any,
    d: float,
    theta: float,
    planar: bool,
) -> FloatArray:
    """The per-contact dynamic limits (n,) [N/m] when asked for (:mod:`handctrl.gains.dynamic`);
    the static ones otherwise (unused).
    """
    if which != "dynamic":
        return mb.contact_upper
    n = grasp.n
    if inertia is None:
        raise GraspError(
            "fingertip_inertia",
            f"the fingertips' apparent inertia Λ_i (({n}, 3, 3) [kg]) for upper_bound='dynamic'",
            "None",
        )
    lam = _inertia(inertia, n)
    if grasp.mass is None or grasp.inertia is None:
        raise GraspError(
            "grasp", "a grasp with mass and inertia for upper_bound='dynamic'", "none given"
        )
    if theta > 0.0:
        raise GraspError(
            "rotation",
            "0 with upper_bound='dynamic' (the dynamic bound is for a translation step of the "
            "targets)",
            f"{theta:g}",
        )
    w = mb.weights
    W = w[:, None, None] * np.eye(3) if w.ndim == 1 else w[:, :3, :3]
    K0 = (
        np.zeros((n, 3, 3))
        if mb.model is None
        else np.asarray(mb.model.kin.base_stiffness)[:, :3, :3]
    )
    return dynamic_contact_limits(
        f, grasp.normals, grasp.mu, grasp.points, W, K0, lam, float(grasp.mass),
        np.asarray(grasp.inertia), d, planar,
    )  # fmt: skip


def _pinned_upper(mb: ModelBounds, d: float, theta: float, planar: bool) -> FloatArray:
    """The per-contact limits (n,) [N/m] of ``upper_bound="pinned"`` (module doc)."""
    if mb.model is None:
        return mb.contact_upper
    if theta > 0.0 or planar:
        name, got = ("rotation", f"{theta:g}") if theta > 0.0 else ("planar", "True")
        raise GraspError(
            name,
            "a spatial translation step (rotation 0, planar False) with upper_bound='pinned'",
            got,
        )
    out: FloatArray = pinned_step_limits(mb.model, d)
    return out


def _message(
    lower: float,
    upper: float,
    feasible: bool,
    kp: float,
    limiting: int | None,
    grasp: Grasp,
    report: StabilityReport,
    neutral: tuple[str, ...],
    critical: FloatArray,
) -> str:
    """The human sentence of :class:`GainBounds` (window, selected gain, limiting contact,
    neutral and unstabilizable directions).
    """
    name = (
        ""
        if limiting is None
        else (
            f" (contact {limiting}{'' if grasp.labels is None else ' ' + grasp.labels[limiting]})"
        )
    )
    if not np.isfinite(lower):
        text = (
            "no compatible gain: no finger stiffness stabilizes the "
            f"{twist_name(critical)} (the springs cannot stiffen it and the forces make it "
            "unstable)"
        )
    elif feasible:
        text = f"k_p in ({lower:.4g}, {upper:.4g}) N/m{name}: selected {kp:.4g} N/m"
    else:
        text = (
            f"no compatible gain: stability needs k_p > {lower:.4g} N/m but the contacts slip "
            f"above {upper:.4g} N/m{name} (see max_disturbance for the largest disturbance a "
            "compatible gain survives)"
        )
    if neutral:
        text += "; neutral (no stiffness for any k_p, not loaded either): " + "; ".join(neutral)
    if not report.in_equilibrium:
        text += f"; WARNING: {report.equilibrium_message} (the bounds assume equilibrium)"
    return text
