r"""The compiled planner kernel (Numba, extra ``fast``): the cut loop of
:mod:`~handctrl.planning.kernel` for a new grasp, in one compiled call.

:func:`plan_compiled` loads a grasp into the preallocated rows of
:mod:`~handctrl.planning.compiled_rows` (the twin of :class:`~handctrl.planning.qp.Layout`,
``objective="norm"``), solves them with the dual active-set solver of
:mod:`~handctrl.planning.dual_qp` (the method of daqp, the default backend, with the same primal
tolerance), and runs the same cut loop as :func:`~handctrl.planning.kernel.cut_loop`: after each
solve the closed-form eigen-solution of sym K (eq. 3) gives the least eigenpair, and while
:math:`\lambda_0 < \epsilon - tol\,\sigma` a fan of four cuts
:math:`v^T K(f) v \ge \epsilon + \text{aim}` (v_0 and 45°, 90°, 135° toward v_1) is added and the
QP re-solved, warm (the added rows keep the dual active-set state feasible).

The kernel follows :func:`~handctrl.planning.kernel.plan_qp` up to the refinement of the
pyramids: forces found in the inner pyramids (stable, or after ``max_cuts`` rounds); no load
(f = 0); a wrench the contacts cannot balance; and, when the inner problem has no stable (or no
admissible) solution, the same confirmation in the outer pyramids — the relaxed solve without
stability rows, then the cut loop (or one solve) with the outer rows and the cuts kept — giving
"no stable forces: these are the least-norm admissible ones" or "infeasible", certified in the
true cones, with the same QP solves and cut rounds. When the outer problem is feasible the
pyramids must be refined (:func:`~handctrl.planning.cones.refine`): the kernel answers
:data:`UNDECIDED` and the numpy path plans the grasp from the start. The minimiser of each QP is
unique (H = I), so the forces are those of the daqp path up to rounding and the solver's
tolerance, and the statuses are its (``tests/planning/test_compiled.py``).

:func:`replan_one` is the re-plan of a :class:`~handctrl.ForcePlanner` on rows it keeps: the
same decision after loading only the new bounds (or a grasp of the same points, keeping the
cuts), the QP warm-started from the solver's last active set
(:func:`~handctrl.planning.dual_qp.rebase`) and single cuts while some are kept, as
:func:`~handctrl.planning.kernel.cut_loop` does on the planner's warm QP.

Importing this module imports Numba (``import handctrl`` never does): the planner imports it
on the first plan with :attr:`~handctrl.PlanOptions.kernel` true (``backend="numba"``, or
``"auto"`` with Numba installed). The functions are compiled once per machine (``cache=True``)
and loaded from that cache by later processes. Numba keys that cache on each module's own
source file, and these entry points carry the compiled code of the solver
(:mod:`~handctrl.planning.dual_qp`) and of the rows (:mod:`~handctrl.planning.compiled_rows`)
they call: a change of those files alone leaves stale machine code in ``__pycache__`` (a mix of
old and new solver code gives wrong answers) until this file changes too — after such a
checkout, delete ``handctrl/planning/__pycache__/*.nb[ic]``.
"""

from __future__ import annotations

import math
import threading
from functools import cache
from typing import NamedTuple

import numpy as np
from numba import njit

from handctrl._validation import FloatArray
from handctrl.planning import compiled_rows as cr
from handctrl.planning.compiled_report import certificate_size, certify, stiffness
from handctrl.planning.compiled_rows import (
    GEO_EMPTY,
    GEO_F,
    GEO_REACH,
    GEO_WRENCH_OK,
    GEO_WRENCH_SCALE,
    INT_CUTS,
    INT_RANK,
    INT_WARM,
    Rows,
)
from handctrl.planning.cones import ConeRows, regular_angles
from handctrl.planning.dual_qp import (
    FAILED,
    INFEASIBLE,
    OPTIMAL,
    QPWork,
    rebase,
    set_spans,
    solve_qp,
)
from handctrl.planning.grasp import Grasp, load_scale
from handctrl.planning.kernel import Outcome
from handctrl.planning.options import PlanOptions, check_reference_span

__all__ = [
    "DECIDED",
    "EMPTY",
    "FAILED_CODE",
    "FELL_BACK",
    "INFEASIBLE_CODE",
    "KEEP_CUTS",
    "LOAD",
    "NO_BALANCE",
    "PRIMAL_TOL",
    "REFINE_RELAXED",
    "UNDECIDED",
    "WARM",
    "BatchOut",
    "KernelLayout",
    "Space",
    "Workspace",
    "grasp_input",
    "input_size",
    "kept_cuts",
    "new_space",
    "plan_arrays",
    "plan_compiled",
    "plan_kernel",
    "plan_one",
    "plan_rows_kernel",
    "preload",
    "replan_one",
    "restore_cuts",
    "run_one",
    "space",
    "views",
    "workspace",
    "write_input",
]

#: Exit codes of the kernel: forces found; no load (f = 0); a wrench no contact force can
#: balance (infeasible, exact); no verdict here (the numpy path decides).
#: No stable forces even in the outer pyramids: the least-norm admissible ones (``"unstable"``);
#: no admissible forces even there (``"infeasible"``).
DECIDED, EMPTY, NO_BALANCE, UNDECIDED, FELL_BACK, INFEASIBLE_CODE = 0, 1, 2, 3, 4, 5
#: The outer problem is feasible, so the pyramids must be refined
#: (:func:`~handctrl.planning.kernel.refined_outcome` continues from here, with the QP solves
#: and cut rounds so far): :data:`UNDECIDED` without stable forces asked for or without
#: admissible ones in the inner pyramids, :data:`REFINE_RELAXED` with the least-norm admissible
#: ones (``ws.relaxed``). :data:`FAILED_CODE`: the solver gave no verdict (the numpy path plans
#: the grasp from the start).
REFINE_RELAXED, FAILED_CODE = 6, 7
#: The solver's primal tolerance: daqp's (:class:`~handctrl.planning.backends.DaqpBackend`).
PRIMAL_TOL = 1e-10
#: Active-set changes of one solve: daqp's iteration limit.
MAX_ITER = 2000
_SQRT_HALF = math.sqrt(0.5)


class Workspace(NamedTuple):
    """The kernel's preallocated arrays for one problem size (n contacts, N facets, capacity)."""

    rows: Rows  #: the QP's rows (:func:`~handctrl.planning.compiled_rows.new_rows`)
    work: QPWork  #: the solver's state
    fans: FloatArray  #: (4, 3) the directions of one round of cuts
    M: FloatArray  #: (3, 3) M = Σ ρ_i f_iᵀ of the last iterate
    V: FloatArray  #: (3, 3) eigenvectors of its sym K (rows)
    lam: FloatArray  #: (3,) their eigenvalues, ascending
    forces: FloatArray  #: (n, 3) the last iterate's forces [N]
    relaxed: FloatArray  #: (n, 3) the forces without the stability rows [N]
    info: np.ndarray  #: (3,) int64: QP solves, cut rounds, converged (0/1)
    sigma: FloatArray  #: (1,) σ = Σ|ρ_i||f_i| of the last iterate [N·m]


_THREAD = threading.local()
#: Workspaces kept per thread (one per problem size), as :func:`~handctrl.plan_forces` keeps planners.
_SPACES = 16


class Space(NamedTuple):
    """A :class:`Workspace` and the two flat arrays (float64, int64) it is a set of views of:
    the compiled entry points take the two arrays (two arguments to unbox instead of some
    thirty) and rebuild the views with :func:`views`.
    """

    ws: Workspace
    floats: FloatArray
    ints: np.ndarray
    n: int
    facets: int
    capacity: int


def workspace(n: int, facets: int, capacity: int) -> Workspace:
    """The :class:`Workspace` of a problem size for this thread (made on first use, then kept:
    the kernel writes into it, so threads never share one).
    """
    return space(n, facets, capacity).ws


def space(n: int, facets: int, capacity: int) -> Space:
    """The :class:`Space` of a problem size for this thread (see :func:`workspace`)."""
    cache: dict[tuple[int, int, int], Space] | None = getattr(_THREAD, "spaces", None)
    if cache is None:
        cache = _THREAD.spaces = {}
    key = (n, facets, capacity)
    sp = cache.get(key)
    if sp is None:
        sp = cache[key] = new_space(n, facets, capacity)
        if len(cache) > _SPACES:  # the oldest size goes (sizes are few in practice)
            del cache[next(iter(cache))]
    return sp


def new_space(n: int, facets: int, capacity: int) -> Space:
    """A new :class:`Space` (not shared with any thread's)."""
    nf, ni = _sizes(n, facets, capacity)
    floats, ints = np.zeros(nf), np.zeros(ni, dtype=np.int64)
    ws = views(floats, ints, n, facets, capacity)
    ws.rows.lo[:] = -cr.INF
    ws.rows.up[:] = cr.INF
    ws.rows.cut_norm[:] = 1.0
    ws.work.c1[:] = 3 * n  # every row dense until the rows are loaded (_spans)
    return Space(ws, floats, ints, n, facets, capacity)


@njit(cache=True)
def _sizes(n: int, facets: int, capacity: int) -> tuple:
    """The lengths of the float and the int array of a :class:`Workspace` (:func:`views`)."""
    m = 6 + n * facets + n + 1 + capacity
    nx = 3 * n
    rows = m * nx + 2 * m + nx + 2 * n * facets * 3 + 2 * capacity + 9 + 9 + 3 + 2 * n + 8
    work = nx + 2 * nx * nx + (nx + 1) + 3 * nx + m
    rest = 12 + 9 + 9 + 3 + 2 * 3 * n + 1
    return rows + work + rest, 8 + nx + m + 3 + 2 * m + 3


@njit(cache=True)
def _take(buf: np.ndarray, at: int, size: int) -> tuple:
    return buf[at : at + size], at + size


@njit(cache=True)
def views(floats: FloatArray, ints: np.ndarray, n: int, facets: int, capacity: int) -> Workspace:
    """The :class:`Workspace` of n contacts, N = ``facets`` and ``capacity`` cut rows as views of
    two flat arrays of the lengths :func:`_sizes` gives (the same views on every call).
    """
    m = 6 + n * facets + n + 1 + capacity
    nx = 3 * n
    nN = n * facets
    at, it = 0, 0
    A, at = _take(floats, at, m * nx)
    lo, at = _take(floats, at, m)
    up, at = _take(floats, at, m)
    q, at = _take(floats, at, nx)
    inner, at = _take(floats, at, nN * 3)
    outer, at = _take(floats, at, nN * 3)
    cut_norm, at = _take(floats, at, capacity)
    cut_aim, at = _take(floats, at, capacity)
    W, at = _take(floats, at, 9)
    null, at = _take(floats, at, 9)
    moment, at = _take(floats, at, 3)
    pnorm, at = _take(floats, at, n)
    cm, at = _take(floats, at, n)
    geo, at = _take(floats, at, 8)
    rints, it = _take(ints, it, 8)
    rows = Rows(
        A.reshape((m, nx)),
        lo,
        up,
        q,
        inner.reshape((nN, 3)),
        outer.reshape((nN, 3)),
        cut_norm,
        cut_aim,
        W.reshape((3, 3)),
        null.reshape((3, 3)),
        moment,
        pnorm,
        cm,
        geo,
        rints,
    )
    z, at = _take(floats, at, nx)
    J, at = _take(floats, at, nx * nx)
    R, at = _take(floats, at, nx * nx)
    u, at = _take(floats, at, nx + 1)
    active, it = _take(ints, it, nx)
    side, it = _take(ints, it, m)
    d, at = _take(floats, at, nx)
    dz, at = _take(floats, at, nx)
    r, at = _take(floats, at, nx)
    Az, at = _take(floats, at, m)
    counts, it = _take(ints, it, 3)
    c0, it = _take(ints, it, m)
    c1, it = _take(ints, it, m)
    work = QPWork(
        z, J.reshape((nx, nx)), R.reshape((nx, nx)), u, active, side, d, dz, r, Az, counts, c0, c1
    )
    fans, at = _take(floats, at, 12)
    M, at = _take(floats, at, 9)
    V, at = _take(floats, at, 9)
    lam, at = _take(floats, at, 3)
    forces, at = _take(floats, at, 3 * n)
    relaxed, at = _take(floats, at, 3 * n)
    sigma, at = _take(floats, at, 1)
    info, it = _take(ints, it, 3)
    return Workspace(
        rows,
        work,
        fans.reshape((4, 3)),
        M.reshape((3, 3)),
        V.reshape((3, 3)),
        lam,
        forces.reshape((n, 3)),
        relaxed.reshape((n, 3)),
        info,
        sigma,
    )


@njit(cache=True)
def _spans(ws: Workspace, n: int, facets: int) -> None:
    """The solver's column spans of the loaded rows (``QPWork.c0``, ``c1``): each friction and
    normal row touches the three columns of its contact (inner or outer pyramid alike), every
    other row is dense.
    """
    c0, c1 = ws.work.c0, ws.work.c1
    r = ws.rows.ints[INT_RANK]
    nN = n * facets
    for i in range(c0.shape[0]):
        c0[i], c1[i] = 0, 3 * n
    for j in range(nN):
        c = 3 * (j // facets)
        c0[r + j], c1[r + j] = c, c + 3
    for i in range(n):
        c0[r + nN + i], c1[r + nN + i] = 3 * i, 3 * i + 3


@njit(cache=True)
def _iterate(ws: Workspace, p: FloatArray, F: float, n: int) -> None:
    """Forces f = z F (n, 3), then M, the eigenpairs of sym K = L I − sym M (eq. 3) and σ by
    :func:`~handctrl.planning.compiled_report.stiffness` (the certificate's, the same sums).
    """
    z, f = ws.work.z, ws.forces
    for i in range(n):
        for c in range(3):
            f[i, c] = z[3 * i + c] * F
    lam0, lam1, lam2, sigma = stiffness(p, f, ws.M, ws.V)
    ws.lam[0], ws.lam[1], ws.lam[2] = lam0, lam1, lam2
    ws.sigma[0] = sigma


@njit(cache=True)
def _fan(ws: Workspace) -> None:
    """v_0 and the directions at 45°, 90°, 135° toward v_1 (kernel.py's ``_fan``)."""
    V, D = ws.V, ws.fans
    h = _SQRT_HALF
    for c in range(3):
        a, b = V[0, c], V[1, c]
        D[0, c] = a
        D[1, c] = (a + b) * h
        D[2, c] = b
        D[3, c] = (a - b) * h


@njit(cache=True)
def _cut_loop(
    ws: Workspace,
    p: FloatArray,
    target: float,
    on: bool,
    max_cuts: int,
    cut_aim: float,
    tol: float,
    warm: bool,
) -> tuple:
    """:func:`~handctrl.planning.kernel.cut_loop` on the rows as they are: a solve — cold, or
    with ``warm`` from the solver's state of the last solve on these rows when it is theirs
    (``INT_WARM``; :func:`~handctrl.planning.dual_qp.rebase`: new bounds, the same rows) — then
    cut rounds (fans of four on a QP without cuts, else single cuts) while
    λ_min < ε − tol·σ; (status, QP solves, cut rounds, converged). A void cut (a rotation about
    the contacts' common line, where vᵀKv = 0 for every f) ends it ``INFEASIBLE``, as there.
    """
    rows, work = ws.rows, ws.work
    n = p.shape[0]
    r = rows.ints[INT_RANK]
    row0 = r + rows.inner.shape[0] + n + 1
    m = row0 + rows.ints[INT_CUTS]
    status = FAILED
    if warm and rows.ints[INT_WARM] != 0 and rebase(rows.lo, rows.up, r, rows.q, 1.0, work):
        status = solve_qp(
            rows.A, rows.lo, rows.up, m, r, rows.q, 1.0, work, False, PRIMAL_TOL, MAX_ITER
        )
    if status == FAILED:  # a cold start (or a warm one that went wrong: once more from cold)
        status = solve_qp(
            rows.A, rows.lo, rows.up, m, r, rows.q, 1.0, work, True, PRIMAL_TOL, MAX_ITER
        )
    solves, cuts = 1, 0
    if not on or status != OPTIMAL:
        if status == OPTIMAL:
            _iterate(ws, p, rows.geo[GEO_F], n)
        return status, solves, cuts, True
    fan = rows.ints[INT_CUTS] == 0
    while True:
        _iterate(ws, p, rows.geo[GEO_F], n)
        if ws.lam[0] >= target - tol * ws.sigma[0]:
            return OPTIMAL, solves, cuts, True
        if cuts >= max_cuts:
            return OPTIMAL, solves, cuts, False
        _fan(ws)
        count = 4 if fan else 1
        added, clobbered = cr.add_cuts(
            rows, p, ws.fans, count, target, ws.sigma[0], cut_aim, PRIMAL_TOL, work.side
        )
        if added == 0:
            return INFEASIBLE, solves, cuts, True
        cuts += 1
        m = row0 + rows.ints[INT_CUTS]
        status = solve_qp(
            rows.A, rows.lo, rows.up, m, r, rows.q, 1.0, work, clobbered, PRIMAL_TOL, MAX_ITER
        )
        solves += 1
        if status != OPTIMAL:
            return status, solves, cuts, True


@njit(cache=True)
def plan_kernel(
    ws: Workspace,
    p: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    wrench: FloatArray,
    f_min: FloatArray,
    f_max: FloatArray,
    f_ref: FloatArray,
    has_ref: bool,
    cone_margin: FloatArray,
    target: float,
    on: bool,
    facets: int,
    max_cuts: int,
    cut_aim: float,
    tol: float,
) -> int:
    """Plan one grasp as :func:`~handctrl.planning.kernel.plan_qp` does, up to the refinement
    of the pyramids (then :data:`UNDECIDED`); the exit code, and the forces in ``ws``.

    ``on``: stability rows at the target ε [N·m/rad] (``False``: equilibrium and cones only).
    ``ws.info`` holds the QP solves, the cut rounds and whether the cut loop converged.
    :data:`FELL_BACK`: no stable forces in the outer pyramids, ``ws.forces`` the least-norm
    admissible ones; :data:`INFEASIBLE`: no admissible forces in the outer pyramids.
    """
    rows = ws.rows
    n = p.shape[0]
    capacity = rows.cut_norm.shape[0]
    for i in range(n):
        rows.cm[i] = cone_margin[i]
    cr.load_rows(rows, p, normals, mu, wrench, facets, capacity)
    _spans(ws, n, facets)
    return _decide(
        ws,
        p,
        normals,
        mu,
        wrench,
        f_min,
        f_max,
        f_ref,
        has_ref,
        target,
        on,
        facets,
        max_cuts,
        cut_aim,
        tol,
        False,
    )


@njit(cache=True)
def _decide(
    ws: Workspace,
    p: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    wrench: FloatArray,
    f_min: FloatArray,
    f_max: FloatArray,
    f_ref: FloatArray,
    has_ref: bool,
    target: float,
    on: bool,
    facets: int,
    max_cuts: int,
    cut_aim: float,
    tol: float,
    warm: bool,
) -> int:
    """:func:`plan_kernel` on the loaded rows (their wrench and cone margins set): the
    right-hand sides, the cut loop (``warm``: from the solver's last state on these rows, when
    it is theirs) and the confirmation in the outer pyramids; the exit code.
    """
    rows, info = ws.rows, ws.info
    n = p.shape[0]
    info[0], info[1], info[2] = 0, 0, 1
    cr.refresh(rows, wrench, f_min, f_max, f_ref, has_ref, target, on, facets)
    if rows.geo[GEO_EMPTY] != 0.0:
        return EMPTY
    if rows.geo[GEO_WRENCH_OK] == 0.0:
        return NO_BALANCE
    status, solves, cuts, converged = _cut_loop(ws, p, target, on, max_cuts, cut_aim, tol, warm)
    info[0], info[1], info[2] = solves, cuts, 1 if converged else 0
    rows.ints[INT_WARM] = 1 if status == OPTIMAL else 0  # else the state is left elsewhere
    if status == OPTIMAL:
        return DECIDED
    if status != INFEASIBLE:
        return FAILED_CODE
    code = INFEASIBLE_CODE
    if on:  # are the stability rows to blame? solve without them
        cr.refresh(rows, wrench, f_min, f_max, f_ref, has_ref, target, False, facets)
        status, extra, _, _ = _cut_loop(ws, p, target, False, max_cuts, cut_aim, tol, False)
        info[0] += extra
        if status != OPTIMAL:
            if status != INFEASIBLE:
                return FAILED_CODE
        else:
            code = FELL_BACK
            for i in range(n):
                for c in range(3):
                    ws.relaxed[i, c] = ws.forces[i, c]
    # confirm in the outer pyramids (the cuts kept: they hold for every force)
    cr.set_cones(rows, True, facets)
    _spans(ws, n, facets)  # the outer rows may have nonzeros where the inner ones had none
    stable = code == FELL_BACK
    cr.refresh(rows, wrench, f_min, f_max, f_ref, has_ref, target, stable, facets)
    status, extra, _, _ = _cut_loop(ws, p, target, stable, max_cuts, cut_aim, tol, False)
    cr.set_cones(rows, False, facets)
    info[0] += extra
    if status != INFEASIBLE:  # the outer problem is feasible: refining the pyramids decides
        return REFINE_RELAXED if stable else UNDECIDED
    if stable:
        for i in range(n):
            for c in range(3):
                ws.forces[i, c] = ws.relaxed[i, c]
    return code


@njit(cache=True)
def _with_forces(code: int) -> bool:
    """Whether an exit code comes with forces (:data:`DECIDED`, :data:`FELL_BACK`, :data:`EMPTY`)."""
    return code in (DECIDED, FELL_BACK, EMPTY)


@njit(cache=True)
def _certify_row(
    ws: Workspace,
    code: int,
    p: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    wrench: FloatArray,
    f_min: FloatArray,
    f_max: FloatArray,
    target: float,
    tol: float,
    out: FloatArray,
) -> None:
    """The certificate (:func:`~handctrl.planning.compiled_report.certify`) of the forces of a
    row the kernel decided with forces (:data:`DECIDED`, :data:`FELL_BACK`, :data:`EMPTY`).
    """
    if code == EMPTY:
        ws.forces[:, :] = 0.0
    geo = ws.rows.geo
    certify(
        p,
        normals,
        mu,
        wrench,
        f_min,
        f_max,
        ws.forces,
        ws.M,
        ws.lam,
        ws.V,
        ws.sigma[0],
        code == DECIDED,
        target,
        tol,
        geo[GEO_REACH],
        geo[GEO_WRENCH_SCALE],
        out,
    )


@njit(cache=True)
def grasp_input(inp: FloatArray, n: int, has_ref: bool) -> tuple[FloatArray, ...]:
    """The views of one grasp's input array ``inp`` (:func:`plan_one`'s layout): points,
    normals (n, 3), μ (n,), the wrench (6,), f_min, f_max, the cone margins (n,) and the
    reference forces (n, 3) (the points when not ``has_ref``: unused then).
    """
    p = inp[0 : 3 * n].reshape((n, 3))
    normals = inp[3 * n : 6 * n].reshape((n, 3))
    mu = inp[6 * n : 7 * n]
    wrench = inp[7 * n : 7 * n + 6]
    f_min = inp[7 * n + 6 : 8 * n + 6]
    f_max = inp[8 * n + 6 : 9 * n + 6]
    cone_margin = inp[9 * n + 6 : 10 * n + 6]
    f_ref = inp[10 * n + 6 : 13 * n + 6].reshape((n, 3)) if has_ref else p
    return p, normals, mu, wrench, f_min, f_max, cone_margin, f_ref


@njit(cache=True)
def plan_one(
    floats: FloatArray,
    ints: np.ndarray,
    n: int,
    facets: int,
    capacity: int,
    inp: FloatArray,
    has_ref: bool,
    target: float,
    on: bool,
    max_cuts: int,
    cut_aim: float,
    tol: float,
    out: FloatArray,
) -> int:
    """:func:`plan_kernel` on one grasp and the certificate of its forces, in one call: the
    workspace as the flat arrays of a :class:`Space`, the grasp as one array ``inp`` — points,
    normals (3n each), μ (n), the wrench (6), f_min, f_max, the cone margins (n each) and, when
    ``has_ref``, the reference forces (3n) — and the certificate written to ``out`` for the
    codes :data:`DECIDED`, :data:`FELL_BACK` and :data:`EMPTY`. The exit code.
    """
    ws = views(floats, ints, n, facets, capacity)
    p, normals, mu, wrench, f_min, f_max, cone_margin, f_ref = grasp_input(inp, n, has_ref)
    code = plan_kernel(
        ws,
        p,
        normals,
        mu,
        wrench,
        f_min,
        f_max,
        f_ref,
        has_ref,
        cone_margin,
        target,
        on,
        facets,
        max_cuts,
        cut_aim,
        tol,
    )
    if _with_forces(code):
        _certify_row(ws, code, p, normals, mu, wrench, f_min, f_max, target, tol, out)
    return code


#: Modes of :func:`replan_one`: load a new grasp (no cut kept, a cold solve, as
#: :func:`plan_one`); load one with the same points keeping the cuts (a cold solve); the same
#: rows with new bounds (the wrench, f_min, f_max, cone margins, reference, target: warm).
LOAD, KEEP_CUTS, WARM = 0, 1, 2


@njit(cache=True)
def replan_one(
    floats: FloatArray,
    ints: np.ndarray,
    n: int,
    facets: int,
    capacity: int,
    inp: FloatArray,
    has_ref: bool,
    target: float,
    on: bool,
    max_cuts: int,
    cut_aim: float,
    tol: float,
    out: FloatArray,
    mode: int,
) -> int:
    """:func:`plan_one` for a :class:`~handctrl.ForcePlanner`'s re-plan, on rows it keeps: the
    grasp loaded per ``mode`` (:data:`LOAD`, :data:`KEEP_CUTS` or :data:`WARM`: only the bounds
    are new, and the QP starts from the solver's last state on these rows,
    :func:`~handctrl.planning.dual_qp.rebase`), the cut loop with the kept cuts (single cuts
    while some are kept, as :func:`~handctrl.planning.kernel.cut_loop`), the confirmation in
    the outer pyramids and the certificate, in one call. The same arguments as
    :func:`plan_one`; the exit code.
    """
    ws = views(floats, ints, n, facets, capacity)
    p, normals, mu, wrench, f_min, f_max, cone_margin, f_ref = grasp_input(inp, n, has_ref)
    rows = ws.rows
    for i in range(n):
        rows.cm[i] = cone_margin[i]
    if mode == WARM:
        cr.set_wrench(rows, p, wrench)
    else:
        if mode == KEEP_CUTS:
            cr.reload_rows(rows, p, normals, mu, wrench, facets, capacity)
        else:
            cr.load_rows(rows, p, normals, mu, wrench, facets, capacity)
        set_spans(rows.A, rows.A.shape[0], ws.work)  # measured: the exact spans pay here
    code = _decide(
        ws,
        p,
        normals,
        mu,
        wrench,
        f_min,
        f_max,
        f_ref,
        has_ref,
        target,
        on,
        facets,
        max_cuts,
        cut_aim,
        tol,
        mode == WARM,
    )
    if _with_forces(code):
        _certify_row(ws, code, p, normals, mu, wrench, f_min, f_max, target, tol, out)
    return code


@njit(cache=True)
def plan_rows_kernel(
    floats: FloatArray,
    ints: np.ndarray,
    facets: int,
    capacity: int,
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    wrench: FloatArray,
    f_min: FloatArray,
    f_max: FloatArray,
    f_ref: FloatArray,
    has_ref: bool,
    cone_margin: FloatArray,
    target: float,
    on: bool,
    max_cuts: int,
    cut_aim: float,
    tol: float,
    out: BatchOut,
) -> None:
    """:func:`plan_kernel` on every row b of (B, n, ...) arrays, the results in ``out`` (f_ref
    (B, n, 3) when ``has_ref``, else (1, 0, 3); cone_margin (n,)), with the certificate of the
    rows decided with forces.
    """
    n = points.shape[1]
    ws = views(floats, ints, n, facets, capacity)
    for b in range(points.shape[0]):
        code = plan_kernel(
            ws,
            points[b],
            normals[b],
            mu[b],
            wrench[b],
            f_min[b],
            f_max[b],
            f_ref[b if has_ref else 0],
            has_ref,
            cone_margin,
            target,
            on,
            facets,
            max_cuts,
            cut_aim,
            tol,
        )
        out.code[b] = code
        out.info[b, :] = ws.info
        if _with_forces(code):
            _certify_row(
                ws,
                code,
                points[b],
                normals[b],
                mu[b],
                wrench[b],
                f_min[b],
                f_max[b],
                target,
                tol,
                out.cert[b],
            )
        elif code == REFINE_RELAXED:  # the relaxed forces, for refined_outcome
            out.cert[b, : 3 * n] = ws.relaxed.reshape(-1)


class BatchOut(NamedTuple):
    """The kernel's results for B rows (the certificates of rows without forces are not set)."""

    code: np.ndarray  #: (B,) int64 exit codes
    info: np.ndarray  #: (B, 3) int64 QP solves, cut rounds, converged
    cert: FloatArray  #: (B, size) the certificates (:mod:`~handctrl.planning.compiled_report`)


def plan_arrays(
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    wrench: FloatArray,
    f_min: FloatArray,
    f_max: FloatArray,
    opts: PlanOptions,
) -> BatchOut:
    """The kernel on B grasps given as validated arrays ((B, n, 3), (B, n), (B, 6)), for options
    with :attr:`~handctrl.PlanOptions.kernel` true (their ``f_max`` is not applied: the caller's
    arrays hold the bounds).
    """
    points, normals, mu, wrench, f_min, f_max = (
        _canonical(a) for a in (points, normals, mu, wrench, f_min, f_max)
    )
    B, n = points.shape[0], points.shape[1]
    sp = space(n, opts.facets, opts.cut_capacity)
    delta = _canonical(opts.per_contact("cone_margin", n))
    ref = opts.reference
    if ref is None:
        f_ref, has_ref = _NO_REFS, False
    elif isinstance(ref, float) or ref.ndim == 1:
        grip = opts.per_contact("reference", n)
        f_ref, has_ref = _canonical(grip[None, :, None] * normals), True
    else:
        if B:
            opts.reference_forces(normals[0])  # (n, 3), else a GraspError naming it
        f_ref, has_ref = _canonical(np.broadcast_to(ref, (B, n, 3))), True
    if has_ref:
        check_reference_span(f_ref, f_max, load_scale(points, wrench, f_min))
    out = BatchOut(
        np.full(B, UNDECIDED, dtype=np.int64),
        np.zeros((B, 3), dtype=np.int64),
        np.zeros((B, certificate_size(n))),
    )
    if B:
        plan_rows_kernel(
            sp.floats,
            sp.ints,
            opts.facets,
            opts.cut_capacity,
            points,
            normals,
            mu,
            wrench,
            f_min,
            f_max,
            f_ref,
            has_ref,
            delta,
            opts.margin,
            opts.stability,
            opts.max_cuts,
            opts.cut_aim,
            opts.tol,
            out,
        )
    return out


def preload(n: int, facets: int, capacity: int) -> None:
    """Load (or compile) the batch entry point :func:`plan_rows_kernel` for the array types
    :func:`plan_arrays` passes, with no row to plan: the planner calls it when it loads the
    kernel, so that a first :func:`~handctrl.plan_batch` does not pay for it.
    """
    sp = space(n, facets, capacity)
    none = np.zeros((0, n, 3))
    plan_rows_kernel(
        sp.floats,
        sp.ints,
        facets,
        capacity,
        none,
        none,
        np.zeros((0, n)),
        np.zeros((0, 6)),
        np.zeros((0, n)),
        np.zeros((0, n)),
        _NO_REFS,
        False,
        np.zeros(n),
        0.0,
        True,
        1,
        0.0,
        0.0,
        BatchOut(np.zeros(0, dtype=np.int64), np.zeros((0, 3), dtype=np.int64), np.zeros((0, 1))),
    )


def input_size(n: int, has_ref: bool) -> int:
    """The length of one grasp's input array for n contacts (:func:`grasp_input`'s layout)."""
    return 13 * n + 6 if has_ref else 10 * n + 6


def write_input(
    inp: FloatArray,
    g: Grasp,
    cone_margin: FloatArray,
    f_ref: FloatArray | None,
    *,
    wrench_only: bool = False,
) -> None:
    """Write grasp ``g``, its cone margins (n,) and reference forces (3n,) into ``inp`` in
    :func:`grasp_input`'s layout; only the wrench when ``wrench_only`` (the rest as written).
    """
    n = g.n
    if not wrench_only:
        inp[: 3 * n] = g.points.reshape(-1)
        inp[3 * n : 6 * n] = g.normals.reshape(-1)
        inp[6 * n : 7 * n] = g.mu
        inp[7 * n + 6 : 8 * n + 6] = g.f_min
        inp[8 * n + 6 : 9 * n + 6] = g.f_max
        inp[9 * n + 6 : 10 * n + 6] = cone_margin
        if f_ref is not None:
            inp[10 * n + 6 :] = f_ref
    inp[7 * n : 7 * n + 6] = g.wrench


def run_one(g: Grasp, opts: PlanOptions, cone_margin: FloatArray) -> tuple[int, Space, FloatArray]:
    """:func:`plan_one` on grasp ``g`` (its f_max already the options') with the cone margins
    (n,): the exit code, the thread's :class:`Space` of the problem size (its ``ws.info``: QP
    solves, cut rounds, converged) and the certificate (a new array).
    """
    n = g.n
    sp = space(n, opts.facets, opts.cut_capacity)
    f_ref = opts.grasp_reference(g)
    inp = np.empty(input_size(n, f_ref is not None))
    write_input(inp, g, cone_margin, f_ref)
    out = np.empty(certificate_size(n))
    code = plan_one(
        sp.floats,
        sp.ints,
        n,
        opts.facets,
        opts.cut_capacity,
        inp,
        f_ref is not None,
        opts.margin,
        opts.stability,
        opts.max_cuts,
        opts.cut_aim,
        opts.tol,
        out,
    )
    return code, sp, out


def kept_cuts(ws: Workspace) -> tuple[FloatArray, FloatArray, FloatArray, int, int]:
    """The cut ring of the rows of ``ws`` (:meth:`~handctrl.planning.qp.Layout.kept_cuts`:
    its rows of A, their norms and aims, how many are in use, the next slot; views).
    """
    rows = ws.rows
    n, capacity = rows.pnorm.shape[0], rows.cut_norm.shape[0]
    row0 = int(rows.ints[INT_RANK]) + rows.inner.shape[0] + n + 1
    count, next_slot = (int(x) for x in rows.ints[INT_CUTS : cr.INT_NEXT + 1])
    return rows.A[row0 : row0 + capacity], rows.cut_norm, rows.cut_aim, count, next_slot


def restore_cuts(
    ws: Workspace,
    rank: int,
    cut_rows: FloatArray,
    norms: FloatArray,
    aims: FloatArray,
    count: int,
    next_slot: int,
) -> None:
    """Put a cut ring (:meth:`~handctrl.planning.qp.Layout.kept_cuts` of a layout of equilibrium
    rank ``rank``) into the rows of ``ws``, for :data:`KEEP_CUTS` to load the same points with
    them; the solver's state is no longer theirs.
    """
    rows = ws.rows
    n, capacity = rows.pnorm.shape[0], rows.cut_norm.shape[0]
    rows.ints[INT_RANK] = rank
    row0 = rank + rows.inner.shape[0] + n + 1
    rows.A[row0 : row0 + capacity] = cut_rows
    rows.cut_norm[:] = norms
    rows.cut_aim[:] = aims
    rows.ints[INT_CUTS], rows.ints[cr.INT_NEXT], rows.ints[INT_WARM] = count, next_slot, 0


class KernelLayout:
    """What :func:`~handctrl.planning.planner.conclude` reads of a layout, for the kernel's plan
    (the :class:`~handctrl.planning.qp.PlanGeometry` of a grasp planned by the kernel).
    """

    __slots__ = ("cone_margin", "cones", "empty", "point_norms", "points", "reach", "wrench_scale")

    margin_variable = False

    def __init__(self, g: Grasp, ws: Workspace, cone_margin: FloatArray, facets: int) -> None:
        geo = ws.rows.geo
        self.points = g.points
        self.point_norms = np.sqrt(np.einsum("ij,ij->i", g.points, g.points))
        self.reach = float(geo[GEO_REACH])
        self.wrench_scale = float(geo[GEO_WRENCH_SCALE])
        self.cone_margin = cone_margin
        self.empty = bool(geo[GEO_EMPTY] != 0.0)
        self.cones = _default_cones(g.n, facets)

    def stiffness_scale(self, f: FloatArray) -> float:
        r"""σ = Σ|ρ_i||f_i| [N·m] of forces f (n, 3)."""
        return float(self.point_norms @ np.sqrt(np.einsum("ij,ij->i", f, f)))


@cache
def _default_cones(n: int, facets: int) -> ConeRows:
    """The angle sets of the default inner pyramids (what a plan reports of its pyramids)."""
    angles = (regular_angles(facets),) * n
    return ConeRows(np.repeat(np.arange(n), facets), np.zeros((0, 3)), angles, "inner", facets)


def _canonical(a: FloatArray) -> FloatArray:
    """``a`` as a C-contiguous, writable float64 array (copied only if it is not one): the one
    type the kernel is compiled for (a read-only array is another Numba type, which would compile
    the whole kernel again).
    """
    out: FloatArray = np.require(a, dtype=np.float64, requirements=("C", "W"))
    return out


def plan_compiled(g: Grasp, opts: PlanOptions) -> tuple[Outcome, KernelLayout] | None:
    """The kernel's outcome for grasp ``g`` (its f_max already the options'), or None when the
    kernel gives no verdict (the numpy path plans it); for options with
    :attr:`~handctrl.PlanOptions.kernel` true. The forces are the certificate's (moved onto
    their cones), as :func:`~handctrl.plan_forces` reports them.
    """
    n = g.n
    delta = opts.per_contact("cone_margin", n)
    code, sp, cert = run_one(g, opts, delta)
    if code in (UNDECIDED, REFINE_RELAXED, FAILED_CODE):
        return None
    layout = KernelLayout(g, sp.ws, delta, opts.facets)
    iterations, cuts, converged = sp.ws.info.tolist()
    if code == NO_BALANCE:
        return Outcome(None, None, 0, 0, True, False, True), layout
    if code == INFEASIBLE_CODE:
        return Outcome(None, None, iterations, cuts, True, False, True), layout
    forces = cert[: 3 * n].reshape(n, 3)
    if code == EMPTY:
        return Outcome(forces, None, 0, 0, True, False, True), layout
    fell_back = code == FELL_BACK
    return Outcome(forces, None, iterations, cuts, bool(converged), fell_back, True), layout


_NO_REFS = np.zeros((1, 0, 3))
