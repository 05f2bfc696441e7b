r"""The result of force planning, :class:`ForcePlan`, which carries and re-checks its certificate.

A plan is built the same way for forces the planner found (:func:`make_plan`, the planner's hot
path) and for forces a user gives (:func:`evaluate_forces`): the equilibrium residual
:math:`G f + w` (soft contacts: :math:`G f + T\tau + w`, with the torsions τ) and its relative
size (:func:`relative_residual`), the signed distances to the **true** Coulomb cones (eq. 46)
and, for soft contacts, the margins to the torsion limits :math:`|\tau_i| \le \gamma_i
f_{n,i}`, the normal and tangential parts, and the L-S-V report (eqs. 3, 10–18).
:meth:`ForcePlan.check` recomputes all of it from scratch.

Words: ``margin`` is always the least stiffness eigenvalue λ_min(sym K) [N·m/rad];
``cone_margin`` the distance of a force to the surface of its friction cone [N].
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

import numpy as np

from handctrl import files
from handctrl._validation import FloatArray, as_vectors, same_shape
from handctrl.errors import GraspError, InfeasibleGraspError
from handctrl.planning.diagnosis import Diagnosis, diagnose
from handctrl.planning.grasp import Grasp, grasp_reach, wrench_scale
from handctrl.planning.options import PlanOptions
from handctrl.theory.friction import cone_distance, normal_parts, torsion_distance
from handctrl.theory.stability import StabilityReport, check_planar, stability_report

__all__ = [
    "EQUILIBRIUM_TOL",
    "ForcePlan",
    "PlanCheck",
    "PlanStatus",
    "assemble_plan",
    "evaluate_forces",
    "make_plan",
    "new_report",
    "relative_residual",
]

PlanStatus = Literal["stable", "unstable", "infeasible"]
#: Largest relative equilibrium residual (:func:`relative_residual`) of admissible given forces.
EQUILIBRIUM_TOL = 1e-6


@dataclass(frozen=True)
class PlanCheck:
    """The outcome of :meth:`ForcePlan.check`: each property re-computed from scratch."""

    ok: bool
    residual: float  #: relative equilibrium residual |G f + w| / scale
    min_cone_margin: float  #: least signed distance to a true cone [N] (>= 0 inside)
    stable: bool  #: L-S-V verdict of the forces (and margin met)
    problems: tuple[str, ...]  #: human sentences, empty when ok

    def __bool__(self) -> bool:
        return self.ok


@dataclass(frozen=True, eq=False)
class ForcePlan:
    r"""Contact forces for a grasp, with their certificate.

    Attributes
    ----------
    forces
        (n, 3) forces applied by the fingers on the object [N] (for ``"infeasible"``: the forces
        of the least-violating relaxation, for inspection only).
    status
        ``"stable"``: equilibrium, true cones and sym K ⪰ margin·I all hold;
        ``"unstable"``: admissible forces exist but none is stable inside the cones and bounds —
        stabilisation must come from the finger gains (:func:`handctrl.gain_bounds`);
        ``"infeasible"``: no equilibrium inside the cones and bounds (see ``binding``).
        "No stable distribution" and "infeasible" are verdicts for the **true** Coulomb cones:
        the planner confirms them with outer pyramids (``certified``).
    message
        One human sentence explaining the status (for ``"infeasible"`` plans of the planner it
        comes from :attr:`diagnosis`, computed on first access).
    report
        :class:`~handctrl.StabilityReport` of the forces (L, S, V, eigenvalues, margin).
    residual
        Equilibrium residual ``G f + w`` (6,) [N, N·m] (soft contacts: ``G f + T τ + w``, the
        torsions' couples included).
    residual_norm
        ``|G f + w|`` relative to the scale of the forces and wrench (dimensionless, see
        :func:`relative_residual`).
    cone_margins
        Signed distance of each force to its **true** Coulomb cone (n,) [N].
    normal_forces, tangential_forces
        f_i·n_i and |f_i − (f_i·n_i) n_i| (n,) [N].
    iterations
        QP solves (the cut loop's iterations, plus the fall-back and confirming solves).
    cuts
        Cut rounds of this call (each adds up to four cut rows; rows kept from earlier calls are
        not counted).
    solve_time
        Wall time of the call [s].
    solver
        The QP backend's name (``"numba"``: the compiled kernel of :mod:`~handctrl.planning.compiled`;
        ``"given"`` for :func:`evaluate_forces`).
    margin_target
        The requested stability margin [N·m/rad].
    binding
        For ``"infeasible"``: which limits bind, among ``"friction"``, ``"torsion"`` (the
        torsion limit of soft contacts), ``"f_max"``, ``"f_min"``, ``"cone_margin"``,
        ``"wrench"`` (from :attr:`diagnosis` for planned forces).
    converged
        ``False`` when the cut loop hit its iteration cap before certifying stability.
    grasp
        The problem that was solved.
    planar
        Whether the stability verdict is the planar one.
    cone_margin_target
        The requested least cone margin (n,) [N], or ``None``.
    required_mu
        For an infeasible plan whose friction binds: the least μ (at every contact) with which
        equilibrium exists inside the true cones and the bounds; else ``None``.
    required_f_max
        For an infeasible plan whose f_max binds: the least largest f_max [N] (every finite
        bound scaled alike) with which equilibrium exists; else ``None``.
    facets
        Facets N of the planner's inner pyramids (what the diagnosis starts from).
    certified
        Whether a negative verdict ("infeasible", or "unstable" because no stable distribution
        exists) was confirmed in the true cones (outer pyramids); ``False`` only when the
        refinement ran out of rounds at the boundary (the message says so).
    margin_bound
        For ``objective="margin"``: an upper bound on λ_min(sym K) over every admissible
        distribution in the true cones [N·m/rad] (the forces reach ``report.margin``); else None.
    pyramid_facets
        Facets of the (possibly refined) inner pyramids the forces satisfy, per contact.
    torsions
        Soft contacts (a grasp with ``torsional_friction``): the torsions τ_i (n,) [N·m] the
        fingers apply about the inward normals, couples τ_i n_i on the object (for
        :func:`~handctrl.gain_bounds` with ``contact_model="soft", torsions=plan.torsions``);
        ``None`` for hard contacts.
    torsion_margins
        Soft contacts: γ_i f_n,i − |τ_i| (n,) [N·m], >= 0 inside the torsion limits; else None.
    """

    forces: FloatArray
    status: PlanStatus
    note: str  #: the verdict sentence (``message`` of every plan but a planned infeasible one)
    report: StabilityReport
    residual: FloatArray
    residual_norm: float
    cone_margins: FloatArray
    normal_forces: FloatArray
    tangential_forces: FloatArray
    iterations: int
    cuts: int
    solve_time: float
    solver: str
    margin_target: float
    converged: bool
    grasp: Grasp
    planar: bool = False
    cone_margin_target: FloatArray | None = None
    given_binding: tuple[str, ...] = ()  #: the limits given forces violate (evaluate_forces)
    facets: int = 8
    certified: bool = True
    margin_bound: float | None = None
    pyramid_facets: tuple[int, ...] = ()
    torsions: FloatArray | None = None
    torsion_margins: FloatArray | None = None

    @cached_property
    def diagnosis(self) -> Diagnosis | None:
        """Why a planned grasp is infeasible (which limits bind, the μ and f_max it needs, in
        the true cones), computed on first access from the stored problem; ``None`` for
        admissible or given forces.
        """
        if self.status != "infeasible" or self.solver == "given":
            return None
        return diagnose(self.grasp, self.facets, self.cone_margin_target, self.certified)

    @property
    def message(self) -> str:
        """One human sentence explaining the status."""
        d = self.diagnosis
        return self.note if d is None else d.message

    @property
    def binding(self) -> tuple[str, ...]:
        """For ``"infeasible"``: the limits that bind (see the class docstring)."""
        d = self.diagnosis
        return self.given_binding if d is None else d.binding

    @property
    def required_mu(self) -> float | None:
        """The least μ at every contact that admits equilibrium (friction binds), else None."""
        d = self.diagnosis
        return None if d is None else d.required_mu

    @property
    def required_torsional_friction(self) -> float | None:
        """The least γ [m] at every soft contact that admits equilibrium (the torsion limit
        binds), else None.
        """
        d = self.diagnosis
        return None if d is None else d.required_torsional_friction

    @property
    def required_f_max(self) -> float | None:
        """The least largest f_max that admits equilibrium (f_max binds), else None."""
        d = self.diagnosis
        return None if d is None else d.required_f_max

    @property
    def stable(self) -> bool:
        """Whether the status is ``"stable"``."""
        return self.status == "stable"

    @property
    def feasible(self) -> bool:
        """Whether the forces are admissible (status ``"stable"`` or ``"unstable"``)."""
        return self.status != "infeasible"

    def check(self, *, residual_tol: float = 1e-8, cone_tol: float = 1e-9) -> PlanCheck:
        """Re-verify equilibrium, true-cone membership and the stability claim from scratch.

        Parameters
        ----------
        residual_tol
            Largest accepted relative equilibrium residual.
        cone_tol
            Largest accepted cone violation, relative to the largest force [N/N].
        """
        g = self.grasp
        f = np.asarray(self.forces, dtype=np.float64)
        tau = g.checked_torsions(self.torsions)
        rel = relative_residual(g, f, g.equilibrium_residual(f, tau), tau)
        fn, ft = normal_parts(f, g.normals)
        margins = cone_distance(fn, ft, g.mu)
        fmax = max(float(np.abs(f).max(initial=0.0)), 1e-300)
        report = stability_report(
            g.points, f, planar=self.planar, tol=self.report.tol, wrench=_loads(g, tau)
        )
        problems: list[str] = []
        if self.status == "infeasible":
            problems.append("the plan is infeasible: no admissible forces to check")
        else:
            if rel > residual_tol:
                problems.append(f"equilibrium residual {rel:.3g} > {residual_tol:g}")
            want = 0.0 if self.cone_margin_target is None else self.cone_margin_target
            short = margins - want
            if short.min() < -cone_tol * fmax:
                i = int(np.argmin(short))
                problems.append(
                    f"contact {i} is {-short[i]:.3g} N short of its cone margin "
                    f"(margin {margins[i]:.3g} N, asked {np.broadcast_to(want, short.shape)[i]:.3g} N)"
                )
            bound_tol = cone_tol * fmax
            if np.any(fn < g.f_min - bound_tol) or np.any(fn > g.f_max + bound_tol):
                problems.append("a normal force violates f_min <= f·n <= f_max")
            if tau is not None and g.torsional_friction is not None:
                t_margin = torsion_distance(fn, tau, g.torsional_friction)
                reach = grasp_reach(g.points)
                if t_margin.min() < -cone_tol * fmax * reach:
                    i = int(np.argmin(t_margin))
                    problems.append(
                        f"contact {i} exceeds its torsion limit by {-t_margin[i]:.3g} N·m "
                        "(|τ_i| <= γ_i f_n,i)"
                    )
        target_met = report.margin >= self.margin_target - report.tol * report.scale
        stable = bool(report.stable and target_met)
        if self.status == "stable" and not stable:
            problems.append(
                f"claimed stable but λ_min = {report.margin:.6g} < target {self.margin_target:.6g}"
            )
        return PlanCheck(
            ok=not problems,
            residual=rel,
            min_cone_margin=float(margins.min()),
            stable=stable,
            problems=tuple(problems),
        )

    def __str__(self) -> str:
        return f"ForcePlan({self.status}: {self.message})"

    # -- files (handctrl.files: JSON or npz, schema-versioned, object frame) --------------------
    def to_dict(self) -> dict[str, Any]:
        """The JSON document of this ForcePlan (:func:`handctrl.files.to_dict`)."""
        return files.to_dict(self)

    @classmethod
    def from_dict(cls, document: Mapping[str, Any]) -> ForcePlan:
        """A ForcePlan from its document (:func:`handctrl.files.from_dict`): re-validated and
        re-checked (its :meth:`check` passes).
        """
        return files.from_dict(cls, document)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write this ForcePlan to a ``.json`` or ``.npz`` file (:func:`handctrl.files.save`)."""
        return files.save(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> ForcePlan:
        """Read a ForcePlan written by :meth:`save` (:func:`handctrl.files.load`): re-validated and
        re-checked (its :meth:`check` passes).
        """
        return files.load(path, cls)


def _residual_ratio(residual: FloatArray, force_sum: float, w_scale: float, reach: float) -> float:
    r"""The one residual formula: :math:`\| [r_f, r_m / R] \| / (\sum|f_i| + |w_f| + |w_m|/R)`
    for r = G f + w (6,), Σ|f_i| = ``force_sum`` [N], |w_f| + |w_m|/R = ``w_scale`` [N] (soft
    contacts: r = G f + T τ + w, and Σ|τ_i|/R is part of ``force_sum``).
    """
    r = residual.tolist()
    rf = r[0] ** 2 + r[1] ** 2 + r[2] ** 2
    rm = (r[3] ** 2 + r[4] ** 2 + r[5] ** 2) / reach**2
    return float((rf + rm) ** 0.5 / max(force_sum + w_scale, 1e-12))


def relative_residual(
    g: Grasp, f: FloatArray, residual: FloatArray, torsions: FloatArray | None = None
) -> float:
    r"""|G f + w| relative to the loads, moments divided by the grasp's reach R = max|ρ_i|.

    :math:`\| [r_f, r_m / R] \| / (\sum|f_i| + \sum|\tau_i|/R + |w_f| + |w_m|/R)`
    (dimensionless) for the forces f (n, 3) [N], the torsions τ (n,) [N·m] of soft contacts
    (default none) and their residual r = G f + T τ + w (6,).
    """
    reach = grasp_reach(g.points)
    force_sum = float(np.sqrt(np.einsum("ij,ij->i", f, f)).sum())
    if torsions is not None:
        force_sum += float(np.abs(torsions).sum()) / reach
    return _residual_ratio(residual, force_sum, wrench_scale(g.wrench, reach), reach)


def _loads(g: Grasp, torsions: FloatArray | None) -> FloatArray:
    """The wrench besides the forces: w, plus the couples T τ of soft contacts' torsions."""
    if torsions is None:
        return g.wrench
    return g.wrench + g.torsion_matrix @ torsions


def _measured(
    g: Grasp,
    forces: FloatArray,
    residual: FloatArray,
    reach: float,
    w_scale: float,
    torsions: FloatArray | None = None,
) -> dict[str, Any]:
    """The measured fields of a :class:`ForcePlan` of ``forces`` (n, 3) (and the ``torsions``
    (n,) of soft contacts) with residual G f + T τ + w: the relative residual (for the grasp's
    ``reach`` and the wrench's ``w_scale``), the true-cone margins, the torsion margins and the
    normal/tangential parts.
    """
    fn, ft = normal_parts(forces, g.normals)
    force_sum = float(np.sqrt(fn * fn + ft * ft).sum())  # Σ|f_i| [N]
    out = {
        "forces": forces,
        "residual": residual,
        "residual_norm": _residual_ratio(residual, force_sum, w_scale, reach),
        "cone_margins": cone_distance(fn, ft, g.mu),
        "normal_forces": fn,
        "tangential_forces": ft,
        "grasp": g,
    }
    if torsions is not None and g.torsional_friction is not None:
        force_sum += float(np.abs(torsions).sum()) / reach
        out["residual_norm"] = _residual_ratio(residual, force_sum, w_scale, reach)
        out["torsions"] = torsions
        out["torsion_margins"] = torsion_distance(fn, torsions, g.torsional_friction)
    return out


def make_plan(
    g: Grasp,
    reach: float,
    w_scale: float,
    forces: FloatArray,
    report: StabilityReport,
    **outcome: Any,
) -> ForcePlan:
    """Assemble a ForcePlan from the solver's ``forces`` (n, 3) and their ``report`` (made with
    the grasp's wrench: its net force and moment are the residual G f + w), with the grasp's
    ``reach`` R and wrench scale |w_f| + |w_m|/R precomputed (the planner's hot path);
    ``outcome`` holds the remaining fields of :class:`ForcePlan` (status, note, iterations, …;
    ``torsions`` (n,) of soft contacts, whose couples the report's wrench includes).
    """
    residual = np.concatenate([report.net_force, report.net_moment])
    measured = _measured(g, forces, residual, reach, w_scale, outcome.pop("torsions", None))
    return ForcePlan(report=report, **measured, **outcome)


#: The fields of a ForcePlan with a default, and their defaults (what :func:`assemble_plan` fills).
_PLAN_DEFAULTS = {
    f.name: f.default for f in dataclasses.fields(ForcePlan) if f.default is not dataclasses.MISSING
}


def new_report(fields: dict[str, Any]) -> StabilityReport:
    """The :class:`~handctrl.StabilityReport` of every one of its ``fields``, computed and
    checked by the caller (the compiled certificate), built without ``__init__``'s per-field
    frozen assignments (the planner's hot path).
    """
    report: StabilityReport = object.__new__(StabilityReport)
    report.__dict__.update(fields)
    return report


def assemble_plan(
    report: StabilityReport,
    measured: dict[str, Any],
    shared: Mapping[str, Any] | None = None,
    **outcome: Any,
) -> ForcePlan:
    """A ForcePlan of a ``report``, the ``measured`` fields (forces, residual, residual_norm,
    cone_margins, normal_forces, tangential_forces) and the remaining fields in ``shared``
    (fields many plans share, e.g. the solver's name) and ``outcome`` (those not given take
    their defaults), built without ``__init__`` (the hot path of :func:`make_plan`'s compiled
    twin; the same fields, computed by :mod:`~handctrl.planning.compiled_report`).
    """
    plan: ForcePlan = object.__new__(ForcePlan)
    d = plan.__dict__
    d.update(_PLAN_DEFAULTS)
    if shared is not None:
        d.update(shared)
    d.update(measured)
    d.update(outcome)
    d["report"] = report
    return plan


def evaluate_forces(
    grasp: Grasp,
    forces: Any,
    options: PlanOptions | None = None,
    *,
    torsions: Any = None,
    **overrides: Any,
) -> ForcePlan:
    r"""The certified :class:`ForcePlan` of GIVEN forces: analysed, not planned.

    Parameters
    ----------
    grasp
        The problem: points, normals, μ, wrench, normal-force bounds.
    forces
        (n, 3) forces applied by the fingers on the object [N].
    options, overrides
        A :class:`~handctrl.PlanOptions` and fields replacing some of it. Used: ``margin`` (the
        stability target), ``cone_margin`` (the least distance to the true cones), ``f_max``
        (replacing the grasp's), ``planar``, ``tol`` and ``strict``.
    torsions
        The torsions τ (n,) [N·m] about the normals of soft contacts (a grasp with
        ``torsional_friction``; default zero); hard contacts take none
        (:class:`~handctrl.GraspError`).

    Returns
    -------
    ForcePlan
        ``"infeasible"`` when the forces violate a limit — the true friction cone
        (``"friction"``), the torsion limit of soft contacts (``"torsion"``), the asked
        ``"cone_margin"``, ``"f_min"``, ``"f_max"``, or equilibrium
        (``"wrench"``: relative residual above :data:`EQUILIBRIUM_TOL`) — named in ``binding``;
        else ``"stable"`` when the L-S-V conditions hold with λ_min >= margin, ``"unstable"``
        otherwise. ``solver`` is ``"given"``, with no iterations or cuts.
    """
    t0 = time.perf_counter()
    opts = PlanOptions.resolve(options, overrides)
    if not isinstance(grasp, Grasp):
        raise GraspError("grasp", "a handctrl.Grasp", type(grasp).__name__)
    f = as_vectors("forces", forces)
    same_shape("points", grasp.points, "forces", f)
    if opts.planar:
        check_planar(grasp.points, opts.tol)
    tau = grasp.checked_torsions(torsions)
    if opts.f_max is not None:
        grasp = grasp.replace(f_max=opts.per_contact("f_max", grasp.n))
    delta = opts.per_contact("cone_margin", grasp.n)
    reach = grasp_reach(grasp.points)
    residual = grasp.equilibrium_residual(f, tau)
    measured = _measured(grasp, f, residual, reach, wrench_scale(grasp.wrench, reach), tau)
    report = stability_report(
        grasp.points, f, planar=opts.planar, tol=opts.tol, wrench=_loads(grasp, tau)
    )
    binding = _violated(grasp, measured, delta)
    status: PlanStatus
    if binding:
        status = "infeasible"
        found = f"least cone margin {measured['cone_margins'].min():.4g} N"
        if "wrench" in binding:
            found += f", relative equilibrium residual {measured['residual_norm']:.3g}"
        message = (
            f"the given forces are not admissible: they violate {', '.join(binding)} ({found})"
        )
    elif report.stable and report.margin >= opts.margin - report.tol * report.scale:
        status, message = "stable", f"the given forces are stable: {report.message}"
    else:
        status, message = "unstable", f"the given forces are {report.message}"
    plan = ForcePlan(
        report=report,
        **measured,
        status=status,
        note=message,
        iterations=0,
        cuts=0,
        solve_time=time.perf_counter() - t0,
        solver="given",
        margin_target=opts.margin,
        given_binding=binding,
        converged=True,
        planar=opts.planar,
        cone_margin_target=delta if np.any(delta > 0) else None,
    )
    if opts.strict and status == "infeasible":
        raise InfeasibleGraspError(message, problem=grasp, plan=plan, binding=binding)
    return plan


def _violated(grasp: Grasp, measured: dict[str, Any], delta: FloatArray) -> tuple[str, ...]:
    """The limits given forces violate (within 1e-9 of the largest force component): the true
    cone, the asked cone margin δ (n,) [N], f_min, f_max, equilibrium (:data:`EQUILIBRIUM_TOL`).
    """
    margins, fn = measured["cone_margins"], measured["normal_forces"]
    tol = 1e-9 * max(float(np.abs(measured["forces"]).max(initial=0.0)), 1e-300)
    t_margins = measured.get("torsion_margins")
    t_tol = tol * grasp_reach(grasp.points)
    return tuple(
        name
        for name, bad in (
            ("friction", np.any(margins < -tol)),
            ("torsion", t_margins is not None and np.any(t_margins < -t_tol)),
            ("cone_margin", np.any(delta > 0) and np.any(margins < delta - tol)),
            ("f_min", np.any(fn < grasp.f_min - tol)),
            ("f_max", np.any(fn > grasp.f_max + tol)),
            ("wrench", measured["residual_norm"] > EQUILIBRIUM_TOL),
        )
        if bad
    )
