r"""Force planning: contact forces in the friction cones under the L-S-V stability conditions.

The forces f (n, 3) solve, for ``objective="norm"``,

.. math:: \min_f \tfrac12 \|f - f_{ref}\|^2 \quad\text{s.t.}\quad G f + w = 0,\quad
   t_k\cdot f_i \le \mu_i\cos(\pi/N)\, n_i\cdot f_i,\quad f_{min,i} \le n_i\cdot f_i \le f_{max,i},
   \quad \operatorname{sym} K(f) \succeq \epsilon I,

and for ``objective="margin"`` the most stable admissible forces, :math:`\max t` subject to the
same constraints with :math:`\operatorname{sym} K(f) \succeq t I`. An inner N-facet friction
pyramid keeps every answer inside the true Coulomb cone (eq. 46), and the stability condition is
a linear matrix inequality: K(f) (eq. 3) is linear in f, so :math:`K \succeq \epsilon I`
(equivalent to eqs. 14–16) is convex. Both objectives enforce it by the same cut loop
(Kelley's cutting planes, :mod:`~handctrl.planning.kernel`): after each solve the unit
eigenvector v of the least eigenvalue of sym K gives the linear cut
:math:`v^T K(f) v \ge \epsilon + t` (with a fan of three more in the plane of the two least
eigenvectors; :func:`~handctrl.theory.stability.directional_stiffness_row`; for ``"norm"`` aimed
slightly above ε so that the final certificate holds exactly), and the paper's condition (14) —
:math:`2L \ge 3(\epsilon + t)`, the trace of the LMI — is a permanent row. What differs between
the objectives — the variables, the cut row and the stopping test :math:`\lambda_{min} \ge
\epsilon + t` — is data of the :class:`~handctrl.planning.qp.Layout`. Cuts depend on the contact
points only, so a :class:`ForcePlanner` keeps them across calls while the points do not move
(re-planning for a new wrench, μ, reference or bounds starts warm). ``planar=True`` replaces the
LMI by the single row :math:`L \ge \epsilon + t` (in-plane rotation, eq. 4). "Infeasible" and
"no stable distribution" are verdicts for the true Coulomb cones (confirmed with outer
pyramids); the diagnosis of an infeasible grasp is computed on demand
(:attr:`~handctrl.ForcePlan.diagnosis`).

**Soft contacts** (a :class:`~handctrl.Grasp` with ``torsional_friction`` γ_i: the soft-finger
model of GraspIt! and Drake). Each contact also transmits a torsion τ_i [N·m] about its inward
normal, a couple τ_i n_i on the object. The QP gains the variables τ (n,), equilibrium becomes
:math:`G f + T\tau + w = 0` with the torsion columns :math:`T = [0;\ n_1 \dots n_n]`
(:func:`~handctrl.theory.spatial.torsion_matrix`), and the limits
:math:`|\tau_i| \le \gamma_i\, n_i\cdot f_i` are the two exact linear rows
:math:`\pm\tau_i - \gamma_i\, n_i\cdot f_i \le 0` (no pyramid); ``"norm"`` minimises
:math:`\tfrac12(|f - f_{ref}|^2 + |\tau|^2/R^2)` (:mod:`~handctrl.planning.qp`). A two-finger
pinch, which hard contacts leave free to spin about its axis (no moment about the line through
the contacts), resists such a moment with the torsions. The plan carries
:attr:`~handctrl.ForcePlan.torsions` and :attr:`~handctrl.ForcePlan.torsion_margins`, its
residual includes the couples, and the diagnosis names a binding ``"torsion"`` limit with the
least γ that admits equilibrium.

The stability cuts stay those of the paper's point model (forces fixed in space), and a
constant couple fixed in space adds nothing to the stiffness. With the object turned by the
small rotation vector θ, :math:`R(\theta) = I + \Omega(\theta) + \tfrac12\Omega(\theta)^2 +
O(\theta^3)`, the potential of the forces fixed in space and of the couples
:math:`c = T\tau` (whose work is c·θ) is

.. math:: U(\theta) = -\sum_i f_i\cdot(R(\theta)\rho_i - \rho_i) - c\cdot\theta
   = -\theta\cdot\Big(\sum_i \rho_i\times f_i + c\Big)
     - \tfrac12\sum_i \big[(f_i\cdot\theta)(\rho_i\cdot\theta)
       - (f_i\cdot\rho_i)|\theta|^2\big] + O(\theta^3),

using :math:`f\cdot\Omega(\theta)^2\rho = (f\cdot\theta)(\rho\cdot\theta) - (f\cdot\rho)
|\theta|^2`. The gradient at θ = 0 is the moment balance (zero at equilibrium, couples
included), and the Hessian is :math:`\sum_i (\rho_i^T f_i) I - \operatorname{sym}(\rho_i
f_i^T) = \operatorname{sym} K(f)` (eq. 3): the term c·θ is linear in θ. The couples enter the
L-S-V report as the external moment w_m does (its equilibrium check), never its stiffness. So
the cuts, the trace row and the certificate are unchanged, and a soft plan's λ_min is that of
its forces alone. The finger-side effect of locked spins (the fingers' rotational stiffness
about the normals) is the gains' ``contact_model="soft"``
(:func:`~handctrl.gain_bounds` with ``torsions=plan.torsions``).

:func:`plan_forces` plans a new grasp with the compiled kernel when
:attr:`~handctrl.PlanOptions.kernel` says so (:mod:`~handctrl.planning.compiled`: Numba
installed, ``objective="norm"``, ``solver="daqp"``, not planar), which decides it as the code
below does — or leaves it to it (pyramids to refine); the kernel plans hard contacts only, so a
grasp with torsional friction goes to the numpy path on either ``backend`` (its plan's
``solver`` is the QP backend's, never ``"numba"``). Otherwise it keeps one planner per thread
and problem size and loads each new grasp into it in place
(:meth:`~handctrl.planning.qp.Layout.load`). Either way the grasp is solved from a cold start,
so that its answer does not depend on what was planned before.

A :class:`ForcePlanner` whose call takes the kernel (hard contacts) re-plans in one compiled
call on rows of its own (:func:`~handctrl.planning.compiled.replan_one`: the kept cuts, the QP
warm-started from its last active set when only bounds changed) and builds the plan from the
compiled certificate, as :func:`plan_forces` does; the numpy path keeps its
:class:`~handctrl.planning.qp.Layout`. The cuts are handed over when a planner switches between
them (per-call options, soft contacts, a verdict the kernel leaves to the numpy path,
:meth:`ForcePlanner.problem`), so both give the same answers (``tests/planning/test_compiled.py``).
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from functools import cache
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from handctrl._validation import MAGNITUDE, FloatArray, as_wrench
from handctrl.errors import GraspError, InfeasibleGraspError, SolverError
from handctrl.planning.backends import make_backend, qp_problem
from handctrl.planning.diagnosis import least_violating_loads
from handctrl.planning.grasp import Grasp
from handctrl.planning.kernel import (
    Known,
    Outcome,
    WarmQP,
    compiled_stiffness,
    compiled_twin,
    onto_cones,
    onto_normal_bounds,
    plan_qp,
    refined_outcome,
    stiffness_data,
)
from handctrl.planning.options import Objective, PlanOptions
from handctrl.planning.qp import Layout, PlanGeometry
from handctrl.planning.result import (
    ForcePlan,
    PlanStatus,
    assemble_plan,
    make_plan,
    new_report,
)
from handctrl.theory.stability import StabilityReport, check_planar, stability_report

if TYPE_CHECKING:
    import qpsolvers

__all__ = ["ForcePlanner", "plan_forces"]


class ForcePlanner:
    r"""A force-planning QP held warm for one grasp geometry; re-solve cheaply for new data.

    Parameters
    ----------
    grasp
        The :class:`~handctrl.Grasp` (points, normals, μ, wrench, bounds).
    options
        A :class:`~handctrl.PlanOptions`: the defaults of every :meth:`solve`. Its ``facets``,
        ``solver``, ``planar`` and ``cut_capacity`` shape the QP and are fixed for this planner.
        ``cut_aim`` trades exactness for speed: cuts aim at margin + cut_aim·σ (σ = Σ|ρ_i||f_i|)
        and at least 100× the solver's primal tolerance above it, so the certificate
        λ_min >= margin holds exactly (the trade-off table is in benchmarks/bench_planner.py).
    **overrides
        Fields of :class:`~handctrl.PlanOptions` replacing those of ``options``.

    Notes
    -----
    A new grasp of the same number of contacts is loaded into the same arrays and solver model
    (the cuts are kept while the points do not move); another number of contacts builds a new
    QP. Every per-contact option (``cone_margin``, ``f_max``, ``reference``) is applied to the
    grasp of each call, or refused with a :class:`~handctrl.GraspError` if its length differs.
    """

    def __init__(self, grasp: Grasp, options: PlanOptions | None = None, **overrides: Any) -> None:
        self.options = PlanOptions.resolve(options, overrides)
        #: The QP backend's name.
        self.solver = self.options.solver
        self._qps: dict[Objective, WarmQP] = {}
        #: The compiled kernel's rows of the re-plans (made on the first that takes it).
        self._kernel: _KernelRows | None = None
        #: Whether the kernel's rows hold the newest cuts of ``"norm"`` (else its layout does).
        self._kernel_ahead = False
        self._grasp = self._checked(grasp)
        self._current = self._load(None, None, self.options, cold=False)

    # -- problem data ---------------------------------------------------------------------
    @property
    def grasp(self) -> Grasp:
        """The grasp of the last call (with the options' ``f_max`` and the call's wrench)."""
        return self._grasp

    @property
    def cuts(self) -> int:
        """Number of stability cut rows the QP of the last call keeps."""
        if self._kernel_ahead and self._kernel is not None:
            return self._kernel.cut_count()
        return self._current.layout.n_cuts

    def reset_cuts(self) -> None:
        """Forget the stability cuts (they are rebuilt on the next call)."""
        self._kernel_ahead = False  # the kernel's rows take the layout's cuts: none
        for qp in self._qps.values():
            qp.layout.clear_cuts()
            if qp.pending is not None:
                qp.pending = ("A",)

    def problem(
        self,
        grasp: Grasp | None = None,
        *,
        wrench: Any = None,
        options: PlanOptions | None = None,
        **overrides: Any,
    ) -> qpsolvers.Problem:
        r"""The QP that :meth:`solve` with the same arguments starts from, as a
        :class:`qpsolvers.Problem` (P, q, G, h, A, b; no box bounds), with the kept cuts.

        Its variable is x = f.ravel() (3n) [N] for ``objective="norm"`` (objective ½|x − f_ref|²),
        and x = [f.ravel(), t] (3n + 1) for ``"margin"`` (t the stiffness target [N·m/rad]);
        soft contacts insert their torsions τ (n) [N·m] after the forces (x = [f.ravel(), τ]
        and [f.ravel(), τ, t]; ``"norm"``'s objective ½(|f − f_ref|² + |τ|²/R²)).
        When no further cut is needed, its minimiser is the plan's forces; else :meth:`solve`
        adds cuts until the stability certificate holds.
        """
        opts = self._call_options(options, overrides)
        qp = self._prepare(grasp, wrench, opts, cold=False)
        layout = qp.layout
        weight = 1.0 if layout.margin_variable else layout.force_unit**2
        return qp_problem(layout, layout.scale, weight, layout.force_unit)

    def _checked(self, grasp: Any) -> Grasp:
        if not isinstance(grasp, Grasp):
            raise GraspError("grasp", "a handctrl.Grasp", type(grasp).__name__)
        return grasp

    def _call_options(self, options: PlanOptions | None, overrides: dict[str, Any]) -> PlanOptions:
        """The options of one call; the fields that shape the QP must be the planner's."""
        if options is None and not overrides:
            return self.options
        opts = PlanOptions.resolve(self.options if options is None else options, overrides)
        if opts.build != self.options.build:
            raise GraspError(
                "options",
                f"the planner's (facets, solver, planar, cut_capacity) = {self.options.build}: "
                "they shape the QP, build another ForcePlanner to change them",
                f"{opts.build}",
            )
        return opts

    def _prepare(
        self,
        grasp: Grasp | None,
        wrench: Any,
        opts: PlanOptions,
        cold: bool,
        kernel: bool | None = None,
    ) -> WarmQP:
        """Load the call's grasp, wrench and options into the warm QP of its objective
        (``kernel``: the options' :attr:`~handctrl.PlanOptions.kernel`, if known).
        """
        qp = self._load(grasp, wrench, opts, cold)
        kernel = opts.kernel if kernel is None else kernel
        if kernel and qp.grasp.torsional_friction is not None:
            kernel = False  # soft contacts: the numpy path (module docstring)
        qp.stiffness = compiled_stiffness(kernel)
        layout = qp.layout
        layout.refresher = compiled_twin(kernel)
        layout.set_cone_margin(_cone_margins(opts, layout.n))
        layout.objective(opts.grasp_reference(qp.grasp))
        qp.activate(_target(opts))
        qp.push()
        return qp

    def _load(self, grasp: Grasp | None, wrench: Any, opts: PlanOptions, cold: bool) -> WarmQP:
        """Make the warm QP of the options' objective hold the call's grasp (the planner's if
        None), with the call's ``wrench`` and the options' ``f_max``. A bad argument changes
        nothing (the planner keeps its last good problem).
        """
        g = _call_grasp(self._grasp if grasp is None else self._checked(grasp), wrench, opts)
        qp = self._warm(opts.objective, g, cold)
        self._grasp, self._current = g, qp
        return qp

    def _warm(self, objective: Objective, g: Grasp, cold: bool) -> WarmQP:
        """The QP of ``objective`` holding ``g``: bounds updated if only they changed, the rows
        reloaded in place for a grasp of the same shape (keeping the cuts while the points stay),
        else rebuilt. ``cold``: no cut kept, the solver started as if new.
        """
        if self._kernel_ahead and objective == "norm":
            self._kernel_ahead = False
            if not cold:  # the kernel's rows hold the newest cuts: the layout takes them
                self._take_kernel_cuts()
        qp = self._qps.get(objective)
        opts = self.options
        if qp is not None and not cold and _same_geometry(qp.grasp, g):
            if qp.grasp is not g:
                qp.layout.set_bounds(g)
                qp.grasp = g
            return qp
        if opts.planar:
            check_planar(g.points, opts.tol)
        if qp is not None and qp.layout.fits(g):
            layout = qp.layout
            keep = not cold and np.array_equal(layout.points, g.points)
            if layout.load(g, keep_cuts=keep):
                layout.set_bounds(g)
                qp.grasp = g
                if qp.pending is not None:
                    qp.pending = ("A",)
                    if cold:
                        qp.backend.cold()
                return qp
        capacity = 0 if opts.planar else opts.cut_capacity
        layout = Layout(g, opts.facets, opts.planar, capacity, objective)
        qp = self._qps[objective] = WarmQP(layout, make_backend(opts.solver), g)
        return qp

    def _take_kernel_cuts(self) -> None:
        """Make the ``"norm"`` QP hold the grasp of the kernel's rows with their cuts (the
        numpy path continues from where the compiled re-plans left).
        """
        twin = self._kernel
        assert twin is not None and twin.grasp is not None
        held, opts = twin.grasp, self.options
        qp = self._qps.get("norm")
        layout = qp.layout if qp is not None and qp.layout.fits(held) else None
        if (
            qp is not None
            and layout is not None
            and not _same_geometry(qp.grasp, held)
            and not layout.load(held)
        ):
            layout = None
        if qp is None or layout is None:
            layout = Layout(held, opts.facets, False, opts.cut_capacity, "norm")
            qp = self._qps["norm"] = WarmQP(layout, make_backend(opts.solver), held)
        else:
            layout.set_bounds(held)
            qp.grasp = held
            if qp.pending is not None:
                qp.pending = ("A",)
                qp.backend.cold()
        layout.restore_cuts(*twin.module.kept_cuts(twin.space.ws))

    # -- solving --------------------------------------------------------------------------
    def solve(
        self,
        grasp: Grasp | None = None,
        *,
        wrench: Any = None,
        options: PlanOptions | None = None,
        **overrides: Any,
    ) -> ForcePlan:
        r"""Plan the forces (see :func:`plan_forces` for the parameters).

        ``grasp`` replaces the problem (same number of contacts: the QP is updated, not rebuilt;
        same points: the cuts are kept); ``wrench`` (6,) replaces just that field; ``options``
        (default: the planner's) and ``overrides`` are the :class:`~handctrl.PlanOptions` of
        this call.
        """
        t0 = time.perf_counter()
        opts = self._call_options(options, overrides)
        if opts.kernel:
            plan = self._solve_kernel(grasp, wrench, opts, t0)
            if plan is not None:
                return plan
        return self._solve(grasp, wrench, opts, t0, cold=False)

    def _solve_kernel(
        self, grasp: Grasp | None, wrench: Any, opts: PlanOptions, t0: float
    ) -> ForcePlan | None:
        """The re-plan by the compiled kernel on the planner's own rows
        (:func:`~handctrl.planning.compiled.replan_one`: only the bounds new, the solve warm;
        another grasp loaded keeping the cuts while the points stay), or None where the kernel
        gives no verdict, is not importable or the contacts are soft (the numpy path continues
        from its rows).
        """
        modules = _compiled_module(opts)
        if modules is None:
            return None
        compiled = modules[0]
        g = _call_grasp(self._grasp if grasp is None else self._checked(grasp), wrench, opts)
        if g.torsional_friction is not None:  # soft contacts: the numpy path (module docstring)
            return None
        n = g.n
        delta = _cone_margins(opts, n)
        f_ref = opts.grasp_reference(g)
        twin = self._kernel
        if twin is None or twin.n != n:
            twin = self._kernel = _KernelRows(compiled, n, opts)
        mode = self._kernel_mode(twin, g)
        twin.write(g, delta, f_ref)
        sp = twin.space
        out = np.empty(twin.size)
        code = compiled.replan_one(
            sp.floats,
            sp.ints,
            n,
            opts.facets,
            opts.cut_capacity,
            twin.inp,
            f_ref is not None,
            opts.margin,
            opts.stability,
            opts.max_cuts,
            opts.cut_aim,
            opts.tol,
            out,
            mode,
        )
        twin.grasp, self._grasp, self._kernel_ahead = g, g, True
        return _kernel_plan(g, opts, modules, code, sp.ws, out, delta, _cone_target(delta), t0)

    def _kernel_mode(self, twin: _KernelRows, g: Grasp) -> int:
        """How the kernel's rows take ``g``: :data:`~handctrl.planning.compiled.WARM` (the same
        rows: only the bounds are new), ``KEEP_CUTS`` (the same points) or ``LOAD``; the cuts
        of the layout first, when it holds the newest (the numpy path ran last).
        """
        compiled = twin.module
        if not self._kernel_ahead:
            qp = self._qps.get("norm")
            if qp is None or not qp.layout.n_cuts or not qp.layout.fits(g):
                return compiled.LOAD
            layout = qp.layout
            if not np.array_equal(layout.points, g.points):
                return compiled.LOAD
            compiled.restore_cuts(twin.space.ws, layout.r, *layout.kept_cuts())
            return compiled.KEEP_CUTS
        held = twin.grasp
        if held is None:
            return compiled.LOAD
        if held.points is g.points and held.normals is g.normals and held.mu is g.mu:
            return compiled.WARM
        if _same_geometry(held, g):
            return compiled.WARM
        if np.array_equal(held.points, g.points):
            return compiled.KEEP_CUTS
        return compiled.LOAD

    def _solve(
        self, grasp: Grasp | None, wrench: Any, opts: PlanOptions, t0: float, cold: bool
    ) -> ForcePlan:
        kernel = opts.kernel
        qp = self._prepare(grasp, wrench, opts, cold, kernel)
        if kernel and qp.grasp.torsional_friction is not None:
            kernel = False  # soft contacts: the numpy path (module docstring)
        outcome = plan_qp(qp, opts)
        if outcome.failed:
            raise SolverError(
                self.solver,
                "gave no verdict on the force-planning QP (iteration or time limit, or "
                "numerical trouble), nor on its feasibility",
                iterations=outcome.iterations,
            )
        plan = conclude(qp.grasp, qp.layout, outcome, opts, self.solver, t0, kernel)
        if opts.strict and plan.status == "infeasible":
            raise InfeasibleGraspError(
                plan.message, problem=qp.grasp, plan=plan, binding=plan.binding
            )
        return plan


_ZERO_MARGINS: dict[int, FloatArray] = {}


def _cone_margins(opts: PlanOptions, n: int) -> FloatArray:
    """The options' cone margins (n,) (:meth:`~handctrl.PlanOptions.per_contact`); zero
    margins as one shared read-only array per n (the default, on the re-plan's hot path).
    """
    if isinstance(opts.cone_margin, float) and opts.cone_margin == 0.0:
        zeros = _ZERO_MARGINS.get(n)
        if zeros is None:
            zeros = _ZERO_MARGINS[n] = np.zeros(n)
            zeros.setflags(write=False)
        return zeros
    return opts.per_contact("cone_margin", n)


def _cone_target(delta: FloatArray) -> FloatArray | None:
    """A plan's ``cone_margin_target``: a copy of the cone margins δ (n,), None if all zero."""
    if _ZERO_MARGINS.get(delta.shape[0]) is delta:
        return None
    return delta.copy() if np.any(delta > 0) else None


def _call_grasp(g: Grasp, wrench: Any, opts: PlanOptions) -> Grasp:
    """The grasp of one call: ``g`` with the call's ``wrench`` and the options' ``f_max``."""
    changes: dict[str, FloatArray] = {}
    if wrench is not None:
        changes["wrench"] = _checked_wrench(wrench)
    if opts.f_max is not None:
        f_max = opts.per_contact("f_max", g.n)
        if np.any(f_max < g.f_min):
            raise GraspError("f_max", "f_max >= f_min at every contact", str(f_max))
        changes["f_max"] = f_max
    return g._replace_checked_arrays(**changes) if changes else g


_F64 = np.dtype(np.float64)


def _checked_wrench(wrench: Any) -> FloatArray:
    """:func:`~handctrl._validation.as_wrench` of a call's wrench, as a new read-only array; a
    float64 (6,) array of finite values within ±MAGNITUDE is taken without numpy's checks (the
    hot path of a re-plan), anything else goes through ``as_wrench`` (and its errors).
    """
    if type(wrench) is np.ndarray and wrench.dtype is _F64 and wrench.shape == (6,):
        a, b, c, d, e, f = wrench.tolist()
        total = a + b + c + d + e + f  # NaN or ±inf if any value is (or if huge ones overflow)
        if (
            total - total == 0.0
            and max(abs(a), abs(b), abs(c), abs(d), abs(e), abs(f)) <= MAGNITUDE
        ):
            out = wrench.copy()
            out.flags.writeable = False
            return out
    checked = as_wrench("wrench", wrench)
    return np.array(checked) if checked is wrench else checked


def conclude(
    g: Grasp,
    layout: PlanGeometry,
    outcome: Outcome,
    opts: PlanOptions,
    solver: str,
    t0: float,
    kernel: bool | None = None,
) -> ForcePlan:
    """The :class:`~handctrl.ForcePlan` of a kernel outcome: its report and verdict (with the
    compiled certificate, :mod:`~handctrl.planning.compiled_report`, when the options take the
    compiled kernel — ``kernel``: :attr:`~handctrl.PlanOptions.kernel`, if known; else in
    numpy — the same fields).
    """
    delta = layout.cone_margin
    cones = outcome.cones if outcome.cones is not None else layout.cones
    fields: dict[str, Any] = {
        "iterations": outcome.iterations,
        "cuts": outcome.cuts,
        "solver": solver,
        "margin_target": _margin_target(layout, opts),
        "converged": outcome.converged,
        "planar": opts.planar,
        "cone_margin_target": _cone_target(delta),
        "facets": opts.facets,
        "certified": outcome.certified,
        "margin_bound": outcome.margin_bound,
        "pyramid_facets": (cones.regular,) * layout.points.shape[0]
        if cones.regular
        else tuple(a.shape[0] for a in cones.angles),
    }
    torsions = None
    if outcome.forces is None:
        forces, torsions = least_violating_loads(g, opts.facets)
        report = stability_report(
            g.points, forces, planar=opts.planar, tol=opts.tol, wrench=_loads(g, torsions)
        )
        verdict: tuple[PlanStatus, str] = (
            "infeasible",
            _decided_note(
                "infeasible: no equilibrium inside the friction cones and force bounds",
                opts,
                outcome,
            ),
        )
    elif (opts.kernel if kernel is None else kernel) and _compiled_module(opts) is not None:
        report, measured = certified(g, outcome, opts, layout.reach, layout.wrench_scale)
        status, note = _verdict(layout, opts, report, outcome)
        return assemble_plan(
            report,
            measured,
            status=status,
            note=note,
            grasp=g,
            solve_time=time.perf_counter() - t0,
            **fields,
        )
    else:
        forces, moved = onto_cones(g, outcome.forces)
        forces, clipped = onto_normal_bounds(g, forces)
        moved = moved or clipped
        torsions = onto_torsion_limits(g, forces, outcome.torsions)
        known = stiffness_data(layout, forces, None if moved else outcome.known)
        report = _report(g, forces, opts, known, _loads(g, torsions))
        verdict = _verdict(layout, opts, report, outcome)
    if torsions is not None:
        fields["torsions"] = torsions
    return make_plan(
        g,
        layout.reach,
        layout.wrench_scale,
        forces,
        report,
        status=verdict[0],
        note=verdict[1],
        solve_time=time.perf_counter() - t0,
        **fields,
    )


_NONE3 = np.zeros((3, 3))


def _c_array(a: Any) -> FloatArray:
    """``a`` as a C-contiguous float64 array (itself when it is one already)."""
    if type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=np.float64)


def certified(
    g: Grasp, outcome: Outcome, opts: PlanOptions, reach: float, w_scale: float
) -> tuple[StabilityReport, dict[str, Any]]:
    """The report and the measured fields of an outcome's forces (not None) by the compiled
    certificate (:mod:`~handctrl.planning.compiled_report`: the forces moved onto their cones,
    the cut loop's stiffness data reused if they stay), for a grasp of reach R and wrench scale
    |w_f| + |w_m|/R; for options that take the compiled kernel (Numba imported).
    """
    certificate = _KERNEL[0][1]
    forces = _c_array(outcome.forces)
    known = outcome.known
    out = np.empty(certificate.certificate_size(g.n))
    if known is None:
        M, lam, V, sigma = _NONE3, _NONE3[0], _NONE3, 0.0
    else:
        M, lam, V, sigma = known.M, np.array(known.eigenvalues), known.eigenvectors, known.sigma
    certificate.certify(
        g.points,
        g.normals,
        g.mu,
        g.wrench,
        g.f_min,
        g.f_max,
        forces,
        _c_array(M),
        lam,
        _c_array(V),
        sigma,
        known is not None,
        opts.margin,
        opts.tol,
        reach,
        w_scale,
        out,
    )
    fields, measured = certificate.fields(out, g.n, opts.tol)
    return new_report(fields), measured


def _loads(g: Grasp, torsions: FloatArray | None) -> FloatArray:
    r"""The wrench besides the contact forces: the external one, plus the soft contacts' couples
    :math:`T\tau` (:attr:`~handctrl.Grasp.torsion_matrix`) — constant couples fixed in space,
    which the L-S-V report treats as it treats w_m (module docstring: they add nothing to the
    stiffness).
    """
    if torsions is None:
        return g.wrench
    return g.wrench + g.torsion_matrix @ torsions


def onto_torsion_limits(
    g: Grasp, forces: FloatArray, torsions: FloatArray | None
) -> FloatArray | None:
    r"""Torsions (n,) [N·m] the solver left outside :math:`|\tau_i| \le \gamma_i f_{n,i}` by its
    tolerance, clipped onto the limit of the (moved) forces (n, 3) — as :func:`onto_cones` does
    for the forces; None for hard contacts.
    """
    gamma = g.torsional_friction
    if gamma is None:
        return None
    if torsions is None:
        return np.zeros(g.n)
    top = gamma * np.maximum(np.einsum("ij,ij->i", forces, g.normals), 0.0)
    return np.clip(torsions, -top, top)


def _report(
    g: Grasp, forces: FloatArray, opts: PlanOptions, known: Known, loads: FloatArray
) -> StabilityReport:
    """The forces' L-S-V report, from the cut loop's M, eigenpairs and σ (``loads``: the
    wrench besides the forces, :func:`_loads`).
    """
    return stability_report(
        g.points,
        forces,
        planar=opts.planar,
        tol=opts.tol,
        wrench=loads,
        M=known.M,
        eig=(np.array(known.eigenvalues), np.array(known.eigenvectors).T),
        scale=known.sigma,
    )


def _same_geometry(a: Grasp, b: Grasp) -> bool:
    """Whether two grasps have the same rows (points, normals, μ, γ): only their bounds differ."""
    ga, gb = a.torsional_friction, b.torsional_friction
    if ga is not gb and (ga is None or gb is None or not np.array_equal(ga, gb)):
        return False
    return all(
        x is y or (x.shape == y.shape and np.array_equal(x, y))
        for x, y in ((a.points, b.points), (a.normals, b.normals), (a.mu, b.mu))
    )


def _target(opts: PlanOptions) -> float | None:
    """The stability target ε of the rows: the margin, 0 + t for ``"margin"``, off (None)."""
    if opts.objective == "margin":
        return 0.0
    return opts.margin if opts.stability else None


def _margin_target(layout: _Verdicted, opts: PlanOptions) -> float:
    """The λ_min a ``"stable"`` plan must reach: the margin (0 for ``"margin"``)."""
    return 0.0 if layout.margin_variable else opts.margin


_GAINS = "stabilise the grasp with finger stiffness (handctrl.gain_bounds)"
_UNDECIDED = (
    "; the outer pyramids still admit one after refining the facets, so one may exist within "
    "a hair of the cone surfaces"
)


class _Verdicted(Protocol):
    """What :func:`_verdict` reads of a layout."""

    @property
    def margin_variable(self) -> bool: ...

    @property
    def empty(self) -> bool: ...


def _verdict(
    layout: _Verdicted, opts: PlanOptions, report: StabilityReport, outcome: Outcome
) -> tuple[PlanStatus, str]:
    """The status and the note of a plan with forces (:func:`_plain_verdict`), with the solver
    that decided when the one asked gave no verdict.
    """
    status, note = _plain_verdict(layout, opts, report, outcome)
    return status, _decided_note(note, opts, outcome)


def _decided_note(note: str, opts: PlanOptions, outcome: Outcome) -> str:
    if outcome.decided_by is None:
        return note
    return f"{note} ({opts.solver} gave no verdict on this QP; {outcome.decided_by} decided)"


def _plain_verdict(
    layout: _Verdicted, opts: PlanOptions, report: StabilityReport, outcome: Outcome
) -> tuple[PlanStatus, str]:
    """The status and sentence of admissible forces, from their certificate."""
    lam = report.margin
    target = _margin_target(layout, opts)
    stable = report.stable and lam >= target - report.tol * report.scale
    if outcome.fell_back:
        doubt = "" if outcome.certified else _UNDECIDED
        return "unstable", (
            "no stable force distribution exists inside the friction cones and force bounds"
            f"{doubt}; these are the best admissible forces — {_GAINS}"
        )
    stopped = f"the cut loop stopped after {opts.max_cuts} cuts"
    if outcome.degraded:
        verdict: PlanStatus = "stable" if stable else "unstable"
        return verdict, (
            f"the max-margin QP gave no exact answer (solver {opts.solver}): these are the "
            f"least-norm admissible forces instead, {verdict} with λ_min = {lam:.4g} N·m/rad"
        )
    if layout.margin_variable:  # the most stable forces: say how far the loop got
        return _margin_verdict(stable, lam, outcome, stopped)
    if stable:
        if layout.empty:
            return "stable", (
                "no load, no grip and no reference: the forces are zero "
                "(K = 0: neutrally stable, without stiffness)"
            )
        return "stable", (
            f"stable: equilibrium inside the friction cones, λ_min(sym K) = {lam:.4g} N·m/rad "
            f"≥ {target:g}"
        )
    if not opts.stability:
        return "unstable", (
            f"stability was not enforced and these forces are unstable (λ_min = {lam:.4g} N·m/rad)"
        )
    if not outcome.converged:
        return "unstable", f"{stopped} without certifying stability (λ_min = {lam:.4g} N·m/rad)"
    return "unstable", (
        f"the solver's forces miss the stability target: λ_min = {lam:.4g} N·m/rad < {target:g}"
    )


def _margin_verdict(
    stable: bool, lam: float, outcome: Outcome, stopped: str
) -> tuple[PlanStatus, str]:
    """The sentence of ``objective="margin"``: λ_min reached and its bound in the true cones."""
    note = "" if outcome.converged else f" ({stopped})"
    bound = outcome.margin_bound
    most = "" if bound is None else f"; no distribution in the true cones exceeds {bound:.4g}"
    if stable:
        return (
            "stable",
            f"most stable admissible forces: λ_min(sym K) = {lam:.4g} N·m/rad{most}{note}",
        )
    if outcome.certified:
        return "unstable", (
            "no stable force distribution exists inside the friction cones and bounds: the "
            f"best λ_min in the true cones is at most {bound:.4g} N·m/rad (these forces: "
            f"{lam:.4g}) — {_GAINS}{note}"
        )
    return "unstable", (
        f"no stable force distribution was found: these forces reach λ_min = {lam:.4g} N·m/rad, "
        f"the true cones allow at most {bound:.4g}{_UNDECIDED} — {_GAINS}{note}"
    )


#: Planners kept by :func:`plan_forces`, per thread: (QP-shaping options, contacts, soft) →
#: planner (soft contacts have more variables and rows: their own planner).
_CACHE = threading.local()
_CACHE_SIZE = 16


def _cached_planner(grasp: Grasp, opts: PlanOptions) -> ForcePlanner | None:
    """The thread's planner for this problem size (None: none yet, the caller builds it)."""
    cache: OrderedDict[tuple[Any, ...], ForcePlanner] | None = getattr(_CACHE, "planners", None)
    if cache is None:
        cache = _CACHE.planners = OrderedDict()
    key = (opts.build, grasp.n, grasp.torsional_friction is not None)
    planner = cache.get(key)
    if planner is not None:
        cache.move_to_end(key)
    return planner


def _keep_planner(grasp: Grasp, opts: PlanOptions, planner: ForcePlanner) -> None:
    cache: OrderedDict[tuple[Any, ...], ForcePlanner] = _CACHE.planners
    cache[(opts.build, grasp.n, grasp.torsional_friction is not None)] = planner
    while len(cache) > _CACHE_SIZE:
        cache.popitem(last=False)


def plan_forces(grasp: Grasp, options: PlanOptions | None = None, **overrides: Any) -> ForcePlan:
    r"""Distribute contact forces inside the friction cones, stably if possible.

    Parameters
    ----------
    grasp
        The problem: points, inward normals, μ, external wrench, normal-force bounds.
    options
        A :class:`~handctrl.PlanOptions` (default ``PlanOptions()``).
    **overrides
        Any field of :class:`~handctrl.PlanOptions` — ``stability``, ``margin``, ``cone_margin``,
        ``f_max``, ``reference``, ``objective``, ``facets``, ``solver``, ``planar``, ``strict``, … —
        replacing the one of ``options``.

    Returns
    -------
    ForcePlan
        ``status`` "stable", "unstable" (admissible, but no stable distribution exists: the
        gains must stabilise it) or "infeasible" (with ``binding`` limits and a diagnosis).

    Notes
    -----
    The answer is that of a new :class:`ForcePlanner` for ``grasp``; the QP is reused from the
    previous call of the same size (module docstring), not rebuilt.
    """
    t0 = time.perf_counter()
    opts = PlanOptions.resolve(options, overrides)
    if not isinstance(grasp, Grasp):
        raise GraspError("grasp", "a handctrl.Grasp", type(grasp).__name__)
    if opts.kernel and grasp.torsional_friction is None:  # soft contacts: the numpy path
        plan = _plan_compiled(grasp, opts, t0)
        if plan is not None:
            return plan
    planner = _cached_planner(grasp, opts)
    if planner is None:
        planner = ForcePlanner(grasp, opts)
        _keep_planner(grasp, opts, planner)
    return planner._solve(grasp, None, opts, t0, cold=True)


class _KernelGeometry:
    """What :func:`_verdict` reads of the layout of a grasp the kernel planned."""

    __slots__ = ("empty",)
    margin_variable = False

    def __init__(self, empty: bool) -> None:
        self.empty = empty


_GEOMETRY = (_KernelGeometry(False), _KernelGeometry(True))
_KERNEL: list[Any] = []  # the compiled module, imported on the first plan that takes it


def _compiled_module(opts: PlanOptions) -> Any:
    """:mod:`~handctrl.planning.compiled` (imported once), or None when Numba is broken."""
    if _KERNEL:
        return _KERNEL[0]
    try:
        from handctrl.planning import compiled, compiled_report
    except ImportError as exc:  # Numba installed but broken: "auto" plans on the numpy path
        if opts.backend == "numba":
            raise GraspError(
                "backend",
                "Numba importable (pip install 'handctrl[fast]')",
                "not importable",
                detail=f"backend 'numba' needs Numba (pip install 'handctrl[fast]'): {exc}",
            ) from None
        return None
    compiled.preload(4, 8, 64)  # the batch entry point too (one load of the whole kernel)
    _KERNEL.append((compiled, compiled_report))
    return _KERNEL[0]


class _KernelRows:
    """A :class:`ForcePlanner`'s rows in the compiled kernel: its own
    :class:`~handctrl.planning.compiled.Space` (the QP with the kept cuts and the solver's
    state), the grasp they hold and the input array of :func:`~handctrl.planning.compiled.replan_one`.
    """

    __slots__ = ("grasp", "inp", "module", "n", "size", "space", "written")

    def __init__(self, compiled: Any, n: int, opts: PlanOptions) -> None:
        self.module = compiled
        self.n = n
        self.space = compiled.new_space(n, opts.facets, opts.cut_capacity)
        self.size = _KERNEL[0][1].certificate_size(n)
        #: The grasp the rows hold (None: none yet).
        self.grasp: Grasp | None = None
        #: the input of replan_one (compiled.write_input's layout, room for reference forces)
        self.inp = np.zeros(compiled.input_size(n, True))
        self.written: tuple[Any, ...] = ()  # the arrays inp holds, but the wrench

    def write(self, g: Grasp, delta: FloatArray, f_ref: FloatArray | None) -> None:
        """Put the call's grasp, cone margins δ (n,) and reference forces (3n,) into the input
        (only the wrench when the other arrays are those it holds).
        """
        w = self.written
        same = bool(
            w
            and w[0] is g.points
            and w[1] is g.normals
            and w[2] is g.mu
            and w[3] is g.f_min
            and w[4] is g.f_max
            and w[5] is delta
            and f_ref is None
            and w[6] is None
        )
        self.module.write_input(self.inp, g, delta, f_ref, wrench_only=same)
        if not same:
            self.written = (g.points, g.normals, g.mu, g.f_min, g.f_max, delta, f_ref)

    def cut_count(self) -> int:
        """How many cut rows the rows keep."""
        return self.module.kept_cuts(self.space.ws)[3]


def _plan_compiled(grasp: Grasp, opts: PlanOptions, t0: float) -> ForcePlan | None:
    """The plan of the compiled kernel (:mod:`~handctrl.planning.compiled`), or None where it
    gives no verdict (the numpy path decides). The certificate comes from the same compiled call
    (:mod:`~handctrl.planning.compiled_report`: the fields :func:`conclude` would compute).
    """
    modules = _compiled_module(opts)
    if modules is None:
        return None
    compiled = modules[0]
    g = _call_grasp(grasp, None, opts)
    n = g.n
    cm = opts.cone_margin
    if isinstance(cm, float):
        delta = np.full(n, cm)
        cone_target = None if cm <= 0.0 else np.full(n, cm)
    else:
        delta = opts.per_contact("cone_margin", n)
        cone_target = delta.copy() if np.any(delta > 0) else None
    code, sp, cert = compiled.run_one(g, opts, delta)
    return _kernel_plan(g, opts, modules, code, sp.ws, cert, delta, cone_target, t0)


def _kernel_plan(
    g: Grasp,
    opts: PlanOptions,
    modules: tuple[Any, Any],
    code: int,
    ws: Any,
    cert: FloatArray,
    delta: FloatArray,
    cone_target: FloatArray | None,
    t0: float,
) -> ForcePlan | None:
    """The plan of the kernel's exit ``code`` for grasp ``g`` with the cone margins δ (n,) (the
    plan's ``cone_margin_target``: ``cone_target``): its
    workspace ``ws`` (QP solves, cut rounds, converged; the relaxed forces) and the certificate
    ``cert`` (:mod:`~handctrl.planning.compiled_report`: the fields :func:`conclude` would
    compute); the refined pyramids' plan where the kernel leaves the verdict open; None where it
    gives no verdict (the numpy path decides).
    """
    compiled, certificate = modules
    n = g.n
    if code == compiled.FAILED_CODE:
        return None
    if code == compiled.UNDECIDED or code == compiled.REFINE_RELAXED:  # refine the pyramids
        iterations, cuts, _ = ws.info.tolist()
        relaxed = np.array(ws.relaxed) if code == compiled.REFINE_RELAXED else None
        outcome = refined_outcome(g, opts, iterations, cuts, relaxed)
        layout = compiled.KernelLayout(g, ws, delta, opts.facets)
        plan = conclude(g, layout, outcome, opts, "daqp", t0, True)
        if opts.strict and plan.status == "infeasible":
            raise InfeasibleGraspError(plan.message, problem=g, plan=plan, binding=plan.binding)
        return plan
    if code == compiled.NO_BALANCE or code == compiled.INFEASIBLE_CODE:
        iterations, cuts, _ = ws.info.tolist() if code != compiled.NO_BALANCE else (0, 0, 1)
        outcome = Outcome(None, None, iterations, cuts, True, False, True)
        layout = compiled.KernelLayout(g, ws, delta, opts.facets)
        plan = conclude(g, layout, outcome, opts, "numba", t0)
        if opts.strict:
            raise InfeasibleGraspError(plan.message, problem=g, plan=plan, binding=plan.binding)
        return plan
    empty = code == compiled.EMPTY
    if empty:
        iterations, cuts, converged = 0, 0, True
    else:
        iterations, cuts, done = ws.info.tolist()
        converged = done != 0
    fell_back = code == compiled.FELL_BACK
    fields, measured = certificate.fields(cert, n, opts.tol)
    report = new_report(fields)
    status, note = _verdict(_GEOMETRY[empty], opts, report, _VERDICTS[converged, fell_back])
    measured["status"], measured["note"] = status, note
    measured["iterations"], measured["cuts"] = iterations, cuts
    measured["margin_target"], measured["converged"], measured["grasp"] = (
        opts.margin,
        converged,
        g,
    )
    measured["cone_margin_target"] = cone_target
    measured["solve_time"] = time.perf_counter() - t0
    return assemble_plan(report, measured, _kernel_fields(n, opts.facets))


#: What :func:`_verdict` reads of the outcome of a plan the kernel decided with forces (the
#: verdict does not read the QP solves and cut rounds), by (converged, fell back).
_VERDICTS = {
    (converged, fell_back): Outcome(None, None, 0, 0, converged, fell_back, True)
    for converged in (False, True)
    for fell_back in (False, True)
}


@cache
def _kernel_fields(n: int, facets: int) -> dict[str, Any]:
    """The fields every kernel plan of n contacts and N = ``facets`` shares (besides the
    defaults): the solver and the pyramids (shared, never modified).
    """
    return {"solver": "numba", "facets": facets, "pyramid_facets": (facets,) * n}
