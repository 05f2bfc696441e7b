r"""The planner's kernel: the cut loop on a warm QP, and the verdict it certifies in the TRUE cones.

One grasp is planned by :func:`plan_qp` on a :class:`WarmQP` (a :class:`~handctrl.planning.qp.Layout`
and the solver model that holds it). Every caller — :class:`~handctrl.ForcePlanner`,
:func:`~handctrl.plan_forces`, :func:`~handctrl.plan_many` and the array batches — goes through
it, so they give the same answers.

The cut loop (Kelley's cutting planes for the LMI sym K(f) ⪰ (ε + t) I, eq. 3 with eqs. 14–16):
after each solve the eigen-decomposition of sym K (in closed form,
:func:`~handctrl.theory.eigen.eigh3`) gives the least eigenpair (λ_0, v_0); if
λ_0 < ε + t − tol·σ, the cut :math:`v_0^T K(f) v_0 \ge \epsilon + t` is added and the QP is
solved again, warm. On a new grasp (no cut kept) each round adds a fan of four cuts — v_0 and the
directions at 45°, 90° and 135° toward v_1 in the plane of the two least eigenvectors: at a
double least eigenvalue, common at the optimum, single cuts zig-zag in that plane (measured:
8.7 → 7.2 solves per cold plan of random tripods, 7.7 → 5.0 on the plate pinch); a warm
``"norm"`` re-plan adds single cuts, so that the ring of kept cuts is not flooded (1.1 solves per
re-plan with a varying wrench, against 3.2 with fans).

The verdicts in the true cones (the QP's friction rows are inner pyramids,
:mod:`~handctrl.planning.cones`):

- ``"stable"``/admissible forces are found inside the inner pyramids, hence inside the true cones;
- "no admissible forces" or "no stable forces" inside the inner pyramids is **confirmed** with
  the outer pyramids (the same QP with its friction rows swapped, the cuts kept: they hold for
  every force); if the outer problem is feasible, the angle sets of both pyramids are refined
  toward the outer solution's tangents (:func:`~handctrl.planning.cones.refine`) until the
  inner problem is feasible or the outer one is not, at most :data:`REFINE_ROUNDS` times;
- for ``objective="margin"`` the best λ_min in the true cones is bracketed between the inner
  (achieved by the forces) and the outer problem's optimum (:attr:`Outcome.margin_bound`).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from handctrl._validation import FloatArray
from handctrl.planning.backends import QPBackend, Status, make_backend
from handctrl.planning.cones import ConeRows, Side, cone_rows, refine, regular_angles
from handctrl.planning.grasp import Grasp
from handctrl.planning.options import PlanOptions
from handctrl.planning.qp import PROXIMAL, Layout, PlanGeometry
from handctrl.theory.eigen import eigh3
from handctrl.theory.friction import normal_parts
from handctrl.theory.stability import invariants, moment_matrix, shifted_verdict

__all__ = [
    "REFINE_ROUNDS",
    "STATUS_CODES",
    "Known",
    "Outcome",
    "WarmQP",
    "admissible",
    "certified_stable",
    "compiled_stiffness",
    "compiled_twin",
    "cut_loop",
    "fresh_qp",
    "onto_cones",
    "onto_normal_bounds",
    "plan_qp",
    "refined_outcome",
    "stiffness_data",
]

#: The status strings by their code in array results: 0 stable, 1 unstable, 2 infeasible.
STATUS_CODES = ("stable", "unstable", "infeasible")
#: Largest number of refinements of the pyramids' angle sets per plan.
REFINE_ROUNDS = 16
_SQRT_HALF = math.sqrt(0.5)

_UNSET = object()


class Known(NamedTuple):
    """Stiffness data of the cut loop's last iterate, reused by its report."""

    z: FloatArray  #: the QP solution
    M: FloatArray  #: M = Σ ρ_i f_iᵀ (3, 3)
    eigenvalues: tuple[float, float, float]  #: of sym K, ascending
    eigenvectors: Any  #: the matching unit vectors (rows: three 3-tuples, or a (3, 3) array)
    sigma: float  #: σ = Σ|ρ_i||f_i| [N·m]
    forces: FloatArray | None = None  #: the forces (n, 3) [N] of z, when kept


class WarmQP:
    """One objective's QP held warm: its layout, its solver model, and the grasp they hold."""

    __slots__ = ("backend", "grasp", "layout", "pending", "stiffness", "target")

    def __init__(self, layout: Layout, backend: QPBackend, grasp: Grasp) -> None:
        self.layout = layout
        self.backend = backend
        self.grasp = grasp
        #: What the stability rows are set to: a target ε [N·m/rad], None (off), or unset.
        self.target: float | object | None = _UNSET
        #: The layout's arrays the backend has not seen yet (None: not set up at all).
        self.pending: tuple[str, ...] | None = None
        #: The compiled stiffness data of the cut loop's iterates (:func:`compiled_stiffness`
        #: of the call's options), or None: numpy.
        self.stiffness: Any = None

    def push(self, *changed: str) -> None:
        """Give the backend the layout's current data (set it up on first use)."""
        if self.pending is None:
            self.backend.setup(self.layout)
        else:
            names = dict.fromkeys(("q", "lower", "upper", *self.pending, *changed))
            self.backend.update(self.layout, *names)
        self.pending = ()

    def activate(self, target: float | None) -> None:
        """Set the stability rows on (target ε [N·m/rad]) or off (``None``), rhs refreshed."""
        self.layout.set_stability(target)
        self.layout.refresh()
        self.target = target


class Run(NamedTuple):
    """The outcome of one cut loop: the last QP status and iterate, with its stiffness data."""

    status: Status
    z: FloatArray | None
    known: Known | None
    iterations: int
    cuts: int
    converged: bool


class Outcome(NamedTuple):
    """What :func:`plan_qp` decided for one grasp (before any report is built)."""

    forces: FloatArray | None  #: admissible forces (n, 3) [N], None: no admissible forces
    known: Known | None  #: the last iterate's stiffness data when it gave ``forces``
    iterations: int  #: QP solves
    cuts: int  #: cut rounds
    converged: bool  #: the cut loop certified or refuted stability within ``max_cuts``
    fell_back: bool  #: the stability rows were dropped: no stable forces exist in the cones
    certified: bool  #: a negative verdict (infeasible, fell back) holds in the TRUE cones
    cones: ConeRows | None = None  #: refined pyramids the forces satisfy (None: the default)
    margin_bound: float | None = None  #: upper bound on λ_min in the true cones ("margin")
    failed: bool = False  #: the solver gave no verdict
    degraded: bool = False  #: "margin" gave no verdict: least-norm admissible forces instead
    torsions: FloatArray | None = None  #: the torsions (n,) [N·m] of soft contacts with forces
    decided_by: str | None = None  #: the solver that decided when the requested one gave none


def _infeasible(iterations: int, cuts: int, certified: bool = True) -> Outcome:
    return Outcome(None, None, iterations, cuts, True, False, certified)


def _sym_k(m: list[list[float]]) -> tuple[float, float, float, float, float, float]:
    """The entries (k00, k01, k02, k11, k12, k22) of sym K = L I − sym M (eq. 3) of M as lists."""
    L = m[0][0] + m[1][1] + m[2][2]
    return (
        L - m[0][0],
        -0.5 * (m[0][1] + m[1][0]),
        -0.5 * (m[0][2] + m[2][0]),
        L - m[1][1],
        -0.5 * (m[1][2] + m[2][1]),
        L - m[2][2],
    )


def certified_stable(
    m: list[list[float]], lam_min: float, sigma: float, target: float, tol: float, planar: bool
) -> bool:
    r"""The stability certificate of forces with moment matrix M (``M.tolist()``): the L-S-V
    conditions (14–16) of sym K + tol·σ·I (planar: L >= −tol·σ, eq. 4) and λ_min >= target −
    tol·σ — the test of :func:`~handctrl.theory.stability.stability_report` and of every row
    of an array batch.
    """
    delta = tol * sigma
    if planar:
        L = m[0][0] + m[1][1] + m[2][2]
        return L >= -delta and L >= target - delta
    ms = [[0.5 * (m[i][j] + m[j][i]) for j in range(3)] for i in range(3)]
    return bool(shifted_verdict(*invariants(ms), delta)) and lam_min >= target - delta


def _fan(v0: tuple[float, ...], v1: tuple[float, ...]) -> FloatArray:
    """v_0 and the directions at 45°, 90°, 135° toward v_1 (4, 3)."""
    a0, a1, a2 = v0
    b0, b1, b2 = v1
    h = _SQRT_HALF
    return np.array(
        (
            v0,
            ((a0 + b0) * h, (a1 + b1) * h, (a2 + b2) * h),
            v1,
            ((a0 - b0) * h, (a1 - b1) * h, (a2 - b2) * h),
        )
    )


def cut_loop(qp: WarmQP, opts: PlanOptions) -> Run:
    r"""Solve, then cut while :math:`\lambda_{min}(\operatorname{sym} K) < \epsilon + t - tol\,σ`
    (module docstring; the one loop of every objective: the layout holds what differs).
    """
    layout, backend = qp.layout, qp.backend
    status, z = backend.solve()
    iterations, cuts, converged = 1, 0, True
    target = qp.target
    if not isinstance(target, float) or opts.planar:  # rows off, or no LMI: nothing to cut
        return Run(status, z, None, iterations, cuts, converged)
    points, tol = layout.points, opts.tol
    known = None
    # a new grasp (or "margin"): fans; a warm "norm" re-plan keeps its ring for single cuts
    fan = layout.n_cuts == 0 or layout.margin_variable
    stiffness = qp.stiffness
    while status == "optimal" and z is not None:
        f, t = layout.solution(z)
        V: Any
        if stiffness is None:
            M = moment_matrix(points, f)
            w, V = eigh3(*_sym_k(M.tolist()))
            sigma = layout.stiffness_scale(f)
        else:  # the same data by compiled code (compiled_report.stiffness)
            M, V = np.empty((3, 3)), np.empty((3, 3))
            w0, w1, w2, sigma = stiffness(points, f, M, V)
            w = (w0, w1, w2)
        known = Known(z, M, w, V, sigma, f)
        if w[0] >= target + t - tol * sigma:
            break
        if cuts >= opts.max_cuts:
            converged = False
            break
        directions = _fan(V[0], V[1]) if fan else np.array((V[0],))
        if not layout.add_cuts(directions, target, sigma, opts.cut_aim, backend.primal_tol):
            status = "infeasible"  # rotation about the contact line: vᵀKv = 0 always
            break
        cuts += 1
        backend.update(layout, "A", "lower")
        status, z_new = backend.solve()
        iterations += 1
        if status == "optimal" and z_new is not None:
            z = z_new
    return Run(status, z, known, iterations, cuts, converged)


_STIFFNESS: list[Any] = []
_ROWS: list[Any] = []


def _load_once(cache: list[Any], load: Any) -> Any:
    """``load()`` once (kept in ``cache``), or None when Numba is installed but does not import
    (the numpy path).
    """
    if not cache:
        try:
            cache.append(load())
        except ImportError:
            return None
    return cache[0]


def _rows_module() -> Any:
    from handctrl.planning import compiled_rows

    return compiled_rows


def _stiffness_function() -> Any:
    from handctrl.planning.compiled_report import stiffness

    return stiffness


def compiled_twin(kernel: bool) -> Any:
    """:mod:`~handctrl.planning.compiled_rows` (the layout's compiled twin, whose ``refresh``
    :meth:`~handctrl.planning.qp.Layout.refresh` then uses) for options that take the compiled
    kernel (``kernel``) when Numba imports, else None (numpy).
    """
    return _load_once(_ROWS, _rows_module) if kernel else None


def compiled_stiffness(kernel: bool) -> Any:
    """:func:`~handctrl.planning.compiled_report.stiffness` for options that take the compiled
    kernel (``kernel``: :attr:`~handctrl.PlanOptions.kernel`) when Numba imports, else None
    (the cut loop computes the stiffness data in numpy).
    """
    return _load_once(_STIFFNESS, _stiffness_function) if kernel else None


def _stability_target(opts: PlanOptions) -> float | None:
    """The stability target ε of the rows: the margin, 0 + t for ``"margin"``, off (None)."""
    if opts.objective == "margin":
        return 0.0
    return opts.margin if opts.stability else None


def _swap_cones(qp: WarmQP, side: Side) -> None:
    """Give the layout its pyramids of ``side`` on the same angle sets (same row count)."""
    layout, g = qp.layout, qp.grasp
    layout.set_cone_rows(cone_rows(g.normals, g.mu, layout.cones.angles, side))
    qp.backend.update(layout, "A")


def _inside(layout: Layout, forces: FloatArray) -> np.ndarray:
    """Whether each force (n, 3) satisfies the layout's friction rows with its cone margin
    (within 1e-9 of the force unit) (n,).
    """
    cones = layout.cones
    values = np.einsum("ij,ij->i", cones.rows, forces[cones.contact])
    bad = values + layout.cone_margin[cones.contact] > 1e-9 * layout.force_unit
    out = np.ones(layout.n, dtype=bool)
    out[cones.contact[bad]] = False
    return out


def _solve_relaxed(qp: WarmQP) -> tuple[Status, FloatArray | None]:
    """Solve with the stability rows off."""
    qp.activate(None)
    qp.backend.update(qp.layout, "lower")
    return qp.backend.solve()


def _forces(qp: WarmQP, run: Run) -> tuple[FloatArray, Known | None]:
    """The forces of an optimal run's last iterate, and its stiffness data if they are its."""
    z = run.z if run.z is not None else np.zeros(qp.layout.nx)
    known = run.known if run.known is not None and run.known.z is z else None
    if known is not None and known.forces is not None:  # the iterate's own forces
        return known.forces, known
    return qp.layout.solution(z)[0], known


def plan_qp(qp: WarmQP, opts: PlanOptions) -> Outcome:
    """Plan the grasp held by ``qp`` (data pushed) with ``opts``: the cut loop, and the
    verdict confirmed in the true cones (module docstring).
    """
    layout = qp.layout
    if layout.empty:  # no load, no grip, no reference: f = 0 exactly
        zeros = np.zeros((layout.n, 3))
        return Outcome(zeros, None, 0, 0, True, False, True, torsions=layout.torsions(None))
    if not layout.wrench_ok:  # no force can balance this wrench (exact: not a cone question)
        return _infeasible(0, 0)
    run = cut_loop(qp, opts)
    if run.status == "failed":
        return _failed(qp, opts, run.iterations, run.cuts)
    if layout.margin_variable:
        return _margin_outcome(qp, opts, run)
    if run.status == "optimal":
        forces, known = _forces(qp, run)
        done = Outcome(forces, known, run.iterations, run.cuts, run.converged, False, True)
        return done._replace(torsions=layout.torsions(run.z)) if layout.n_tau else done
    iterations, cuts = run.iterations, run.cuts
    target = qp.target
    if isinstance(target, float):  # are the stability rows to blame? solve without them
        status, z = _solve_relaxed(qp)
        iterations += 1
        if status == "failed":
            qp.activate(target)
            return _failed(qp, opts, iterations, cuts)
        if status == "optimal" and z is not None:
            forces, tau = layout.solution(z)[0], layout.torsions(z)
            confirmed, extra = _confirm(qp, opts, target)
            qp.activate(target)
            if not confirmed:
                return refined_outcome(qp.grasp, opts, iterations + extra, cuts, forces, tau)
            return Outcome(
                forces, None, iterations + extra, cuts, run.converged, True, True, torsions=tau
            )
    confirmed, extra = _confirm(qp, opts, None)
    qp.activate(target if isinstance(target, float) else None)
    if not confirmed:
        return refined_outcome(qp.grasp, opts, iterations + extra, cuts, None)
    return _infeasible(iterations + extra, cuts)


def refined_outcome(
    grasp: Grasp,
    opts: PlanOptions,
    iterations: int,
    cuts: int,
    relaxed: FloatArray | None,
    relaxed_torsions: FloatArray | None = None,
) -> Outcome:
    """What :func:`plan_qp` decides when the default pyramids leave the verdict open (the outer
    problem feasible) after ``iterations`` QP solves and ``cuts`` cut rounds: the refined
    pyramids' outcome (:func:`_refined`) — or, when stable forces were asked for and the
    inner problem had only the admissible ``relaxed`` forces (n, 3), those, if refining finds
    no stable ones either (with their torsions ``relaxed_torsions`` (n,) of soft contacts).
    Also where the compiled kernel leaves a grasp
    (:data:`~handctrl.planning.compiled.UNDECIDED`, ``REFINE_RELAXED``).
    """
    refined = _refined(grasp, opts, iterations, cuts)
    if relaxed is not None and (refined.forces is None or refined.fell_back):  # still no stable
        # forces: the best admissible ones of the default pyramids, as without refining
        return refined._replace(
            forces=relaxed, known=None, cones=None, fell_back=True, torsions=relaxed_torsions
        )
    return refined


def _failed(qp: WarmQP, opts: PlanOptions, iterations: int, cuts: int) -> Outcome:
    """The solver gave no verdict: decide feasibility on the well-conditioned ``"norm"`` QP
    without stability rows, with daqp (a new model; its infeasibility verdicts are exact on
    this problem class); an infeasible grasp is then answered, a feasible one is planned as
    asked by daqp (``decided_by``; the plan's note names it), and ``failed`` only when daqp
    gives no verdict either (or was the solver asked).
    """
    g = qp.grasp
    plain = opts.replace(objective="norm", stability=False, solver="daqp")
    fresh = _fresh(g, plain, qp.layout.cones)
    status, z = fresh.backend.solve()
    if status == "infeasible":
        confirmed, extra = _confirm(fresh, plain, None)
        if confirmed:
            return _infeasible(iterations + 1 + extra, cuts)
        # admissible only in the outer pyramids: the refined cones decide, as in plan_qp
        refined = _refined(g, plain, iterations + 1 + extra, cuts)
        if refined.forces is None and refined.certified:
            return refined  # infeasible in the true cones
        if refined.forces is not None and qp.layout.margin_variable:
            return refined._replace(known=None, converged=False, degraded=True)
    if status == "optimal" and z is not None and qp.layout.margin_variable:
        forces, tau = fresh.layout.solution(z)[0], fresh.layout.torsions(z)
        return Outcome(
            forces, None, iterations + 1, cuts, False, False, True, degraded=True, torsions=tau
        )
    if status == "optimal" and opts.solver != "daqp" and not qp.layout.margin_variable:
        # admissible without the stability rows: the problem as asked, decided by daqp (exact
        # verdicts on this class; the plan's note says which solver decided)
        asked = opts.replace(solver="daqp")
        decided = plan_qp(_fresh(g, asked, qp.layout.cones), asked)
        if not decided.failed:
            return decided._replace(
                iterations=iterations + 1 + decided.iterations,
                cuts=cuts + decided.cuts,
                decided_by="daqp",
            )
    return Outcome(None, None, iterations + 1, cuts, False, False, False, failed=True)


def _confirm(qp: WarmQP, opts: PlanOptions, target: float | None) -> tuple[bool, int]:
    """Solve with the outer pyramids (stability rows at ``target``, the kept cuts): whether
    that is infeasible too, so the verdict holds in the true cones, and the QP solves it
    took. The inner pyramids are put back.
    """
    _swap_cones(qp, "outer")
    try:
        qp.activate(target)
        qp.backend.update(qp.layout, "lower")
        if target is None:
            status, _ = qp.backend.solve()
            solves = 1
        else:
            run = cut_loop(qp, opts)
            status, solves = run.status, run.iterations
    finally:
        _swap_cones(qp, "inner")
    return status == "infeasible", solves


def _fresh(grasp: Grasp, opts: PlanOptions, cones: ConeRows) -> WarmQP:
    """A new warm QP of ``grasp`` with the friction rows ``cones`` (data pushed)."""
    capacity = 0 if opts.planar else opts.cut_capacity
    layout = Layout(grasp, opts.facets, opts.planar, capacity, opts.objective, cones)
    layout.set_cone_margin(opts.per_contact("cone_margin", grasp.n))
    layout.objective(opts.grasp_reference(grasp))
    # the refinement's and the fall-backs' QPs stay numpy (stiffness data and refresh): where
    # the kernel leaves a grasp to them, the answer is the numpy path's, bit for bit
    qp = WarmQP(layout, make_backend(opts.solver), grasp)
    qp.activate(_stability_target(opts))
    qp.push()
    return qp


def _inner_attempt(qp: WarmQP, opts: PlanOptions) -> Outcome:
    """The cut loop and its stability fall-back on ``qp``'s own pyramids (not confirmed)."""
    run = cut_loop(qp, opts)
    layout = qp.layout
    if run.status == "optimal":
        forces, known = _forces(qp, run)
        tau = layout.torsions(run.z)
        return Outcome(
            forces, known, run.iterations, run.cuts, run.converged, False, False, torsions=tau
        )
    target = qp.target
    if isinstance(target, float):
        status, z = _solve_relaxed(qp)
        qp.activate(target)
        if status == "optimal" and z is not None:
            forces, tau = layout.solution(z)[0], layout.torsions(z)
            return Outcome(
                forces, None, run.iterations + 1, run.cuts, True, True, False, torsions=tau
            )
    return _infeasible(run.iterations, run.cuts, certified=False)


def _refined(grasp: Grasp, opts: PlanOptions, iterations: int, cuts: int) -> Outcome:
    """Refine both pyramids toward the outer solutions' tangents until the inner problem is
    feasible (stably, if asked) or the outer one is not (module docstring); at most
    :data:`REFINE_ROUNDS` rounds, then the inner verdict, not certified.
    """
    angles = (regular_angles(opts.facets),) * grasp.n
    target = _stability_target(opts)
    last = _infeasible(iterations, cuts, certified=False)
    for _ in range(REFINE_ROUNDS):
        inner = _fresh(grasp, opts, cone_rows(grasp.normals, grasp.mu, angles, "inner"))
        found = _inner_attempt(inner, opts)
        iterations += found.iterations
        cuts += found.cuts
        last = found._replace(iterations=iterations, cuts=cuts, cones=inner.layout.cones)
        if found.forces is not None and not found.fell_back:
            return last._replace(certified=True)
        outer = _fresh(grasp, opts, cone_rows(grasp.normals, grasp.mu, angles, "outer"))
        if found.fell_back and isinstance(target, float):  # is a stable distribution possible?
            run = cut_loop(outer, opts)
            iterations += run.iterations
            status, z = run.status, run.z
        else:  # are admissible forces possible?
            status, z = _solve_relaxed(outer)
            iterations += 1
        if status == "infeasible" or z is None:
            return last._replace(iterations=iterations, certified=True)
        f_out = outer.layout.solution(z)[0]
        angles, added = refine(angles, grasp.normals, f_out, _inside(inner.layout, f_out))
        if not added:
            break
    return last._replace(iterations=iterations, cuts=cuts)


def _margin_outcome(qp: WarmQP, opts: PlanOptions, run: Run) -> Outcome:
    """``"margin"``: the most stable forces in the inner pyramids, and the upper bound on λ_min
    from the outer ones (the same QP, friction rows swapped, cuts kept); refined while the
    bracket straddles 0.
    """
    if run.status != "optimal":
        confirmed, extra = _confirm(qp, opts, 0.0)
        qp.activate(0.0)
        if not confirmed:
            return _refined_margin(qp.grasp, opts, run.iterations + extra, run.cuts)
        return _infeasible(run.iterations + extra, run.cuts)
    forces, known = _forces(qp, run)
    run, forces, known = _polished(qp, opts, run, forces, known)
    bound, extra, more = _outer_margin(qp, opts)
    iterations, cuts = run.iterations + extra, run.cuts + more
    if _least_eigenvalue(qp.layout, forces, known) < 0.0 <= bound:
        refined = _refined_margin(qp.grasp, opts, iterations, cuts)
        if refined.forces is not None:
            return refined
    tau = qp.layout.torsions(run.z)
    return Outcome(
        forces,
        known,
        iterations,
        cuts,
        run.converged,
        False,
        True,
        margin_bound=bound,
        torsions=tau,
    )


def _polished(
    qp: WarmQP, opts: PlanOptions, run: Run, forces: FloatArray, known: Known | None
) -> tuple[Run, FloatArray, Known | None]:
    """Solve ``"margin"`` again with a tighter primal tolerance when its forces are far below
    the force unit F (= the largest f_max, e.g. when no stiffness can be had): the solver's
    tolerance is relative to F, a plan's check relative to its forces.
    """
    layout, backend = qp.layout, qp.backend
    top = float(np.abs(forces).max(initial=0.0))
    ratio = top / layout.force_unit
    if ratio >= 1e-1 or top == 0.0 or not hasattr(backend, "tighten"):
        return run, forces, known
    backend.tighten(max(ratio, 1e-4))
    try:
        again = cut_loop(qp, opts)
    finally:
        backend.tighten(1.0)
    if again.status != "optimal":
        return run, forces, known
    f, k = _forces(qp, again)
    merged = again._replace(
        iterations=run.iterations + again.iterations, cuts=run.cuts + again.cuts
    )
    return merged, f, k


def _least_eigenvalue(layout: Layout, forces: FloatArray, known: Known | None) -> float:
    """λ_min(sym K) of ``forces`` (from ``known`` when given)."""
    if known is not None:
        return known.eigenvalues[0]
    return eigh3(*_sym_k(moment_matrix(layout.points, forces).tolist()))[0][0]


def _margin_bound(layout: Layout, z: FloatArray) -> float:
    r"""A certified upper bound [N·m/rad] on t over the QP's polytope from its proximal
    solution z (``"margin"``): t* <= t_z + (ε/2)|z* − z_ref|², with |z*| bounded through
    f_n <= f_max and |f_t| <= μ f_n / cos(π/N) (the outer pyramid's vertices), |τ_i| <=
    γ_i f_max,i (soft contacts), and |t| <= R Σ|f_i|.
    """
    F, R = layout.force_unit, layout.reach
    mu_vertex = layout.mu / math.cos(math.pi / layout.facets)
    top = layout.f_max / F * np.sqrt(1.0 + mu_vertex * mu_vertex)  # |f_i| / F (n,)
    ref = np.zeros(layout.n)
    if layout.f_ref is not None:
        f_ref = layout.f_ref.reshape(-1, 3)
        ref = np.sqrt(np.einsum("ij,ij->i", f_ref, f_ref)) / F
    spread = float(((top + ref) ** 2).sum()) + float(top.sum()) ** 2
    if layout.gamma is not None:  # |τ_i| / (R F) <= γ_i f_max,i / (R F)
        spread += float(((layout.gamma * layout.f_max / (F * R)) ** 2).sum())
    return (float(z[-1]) + 0.5 * PROXIMAL * spread) * R * F


def _outer_margin(qp: WarmQP, opts: PlanOptions) -> tuple[float, int, int]:
    """The certified upper bound on λ_min over the outer pyramids, and the solves and cut
    rounds it took.
    """
    _swap_cones(qp, "outer")
    try:
        run = cut_loop(qp, opts)
        if run.status != "optimal" or run.z is None:  # cannot happen: outer ⊇ inner
            return math.inf, run.iterations, run.cuts
        return _margin_bound(qp.layout, run.z), run.iterations, run.cuts
    finally:
        _swap_cones(qp, "inner")


def _refined_margin(grasp: Grasp, opts: PlanOptions, iterations: int, cuts: int) -> Outcome:
    """Refine the pyramids of the ``"margin"`` objective until the sign of the best λ_min in
    the true cones is known (or the rounds run out: the bracket is reported as it is).
    """
    angles = (regular_angles(opts.facets),) * grasp.n
    best = _infeasible(iterations, cuts, certified=False)
    for _ in range(REFINE_ROUNDS):
        outer = _fresh(grasp, opts, cone_rows(grasp.normals, grasp.mu, angles, "outer"))
        run_o = cut_loop(outer, opts)
        iterations += run_o.iterations
        cuts += run_o.cuts
        if run_o.status != "optimal" or run_o.z is None:
            return _infeasible(iterations, cuts)
        bound = _margin_bound(outer.layout, run_o.z)
        f_out = outer.layout.solution(run_o.z)[0]
        inner = _fresh(grasp, opts, cone_rows(grasp.normals, grasp.mu, angles, "inner"))
        run_i = cut_loop(inner, opts)
        iterations += run_i.iterations
        cuts += run_i.cuts
        if run_i.status == "optimal":
            forces, known = _forces(inner, run_i)
            run_i, forces, known = _polished(inner, opts, run_i, forces, known)
            decided = _least_eigenvalue(inner.layout, forces, known) >= 0.0 or bound < 0.0
            best = Outcome(
                forces,
                known,
                iterations,
                cuts,
                run_i.converged,
                False,
                decided,
                inner.layout.cones,
                bound,
                torsions=inner.layout.torsions(run_i.z),
            )
            if decided:
                return best
        angles, added = refine(angles, grasp.normals, f_out, _inside(inner.layout, f_out))
        if not added:
            break
    return best._replace(iterations=iterations, cuts=cuts)


def fresh_qp(grasp: Grasp, opts: PlanOptions) -> WarmQP:
    """A new warm QP of ``grasp`` for ``opts`` with the default inner pyramids (data pushed)."""
    n = grasp.n
    return _fresh(
        grasp, opts, cone_rows(grasp.normals, grasp.mu, (regular_angles(opts.facets),) * n, "inner")
    )


def admissible(grasp: Grasp, facets: int, cone_margin: FloatArray | None = None) -> bool:
    """Whether equilibrium exists inside the TRUE cones (with the least distance ``cone_margin``
    (n,) [N] to their surfaces) and the normal-force bounds: the planner's verdict without
    stability rows, confirmed or refined (module docstring).
    """
    opts = PlanOptions(
        stability=False, facets=facets, cone_margin=0.0 if cone_margin is None else cone_margin
    )
    return plan_qp(fresh_qp(grasp, opts), opts).forces is not None


def stiffness_data(layout: PlanGeometry, forces: FloatArray, known: Known | None) -> Known:
    """The stiffness data (M, eigenpairs of sym K by :func:`~handctrl.theory.eigen.eigh3`, σ)
    of ``forces`` (n, 3): ``known`` when it is theirs, else computed the same way — so a
    single plan and an array batch certify from identical numbers.
    """
    if known is not None:
        return known
    M = moment_matrix(layout.points, forces)
    w, V = eigh3(*_sym_k(M.tolist()))
    return Known(forces.ravel(), M, w, V, layout.stiffness_scale(forces))


def onto_cones(g: Grasp, forces: FloatArray) -> tuple[FloatArray, bool]:
    r"""Forces (n, 3) the solver left outside their true cones by its tolerance, moved onto
    them (the tangential part scaled to μ f_n; a force with f_n <= 0 to zero), and whether any
    moved. Inner pyramids keep exact solutions inside; the solver's primal tolerance is relative
    to the force unit, a plan's check relative to its forces.
    """
    fn, ft = normal_parts(forces, g.normals)
    over = ft > g.mu * fn
    if not over.any():
        return forces, False
    out = np.array(forces)
    for i in np.flatnonzero(over):
        if fn[i] <= 0.0:
            out[i] = 0.0
        else:
            tangential = forces[i] - fn[i] * g.normals[i]
            out[i] = fn[i] * g.normals[i] + tangential * (g.mu[i] * fn[i] / ft[i])
    return out, True


def onto_normal_bounds(g: Grasp, forces: FloatArray) -> tuple[FloatArray, bool]:
    r"""Forces (n, 3) inside their cones that the solver left outside
    :math:`f_{min,i} \le f_i\cdot n_i \le f_{max,i}` by its tolerance, moved onto the bound, and
    whether any moved: a force over f_max is scaled by :math:`f_{max,i}/f_{n,i}` (the cone is a
    cone: it stays inside, its tangential part shrinks), one under f_min gains
    :math:`(f_{min,i} - f_{n,i})\,n_i` (more normal force: it stays inside). Call it after
    :func:`onto_cones`. The solver's tolerance is relative to its force unit (the reference grip
    where one is given), which can exceed the forces' own scale by orders of magnitude.
    """
    fn = np.einsum("ij,ij->i", forces, g.normals)  # (n,) [N]
    high, low = fn > g.f_max, fn < g.f_min
    if not (high.any() or low.any()):
        return forces, False
    out = np.array(forces)
    out[high] *= (g.f_max[high] / fn[high])[:, None]
    out[low] += (g.f_min[low] - fn[low])[:, None] * g.normals[low]
    return out, True
