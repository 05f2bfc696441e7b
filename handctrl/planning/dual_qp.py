r"""A small dense QP solver compiled with Numba: the dual active-set method of Goldfarb and Idnani
(Math. Programming 27, 1983), warm-started when rows are added.

It solves the planner's QP (:mod:`~handctrl.planning.qp`) in the form

.. math:: \min_z \tfrac12 h\,z^T z + q^T z \quad\text{s.t.}\quad a_i\cdot z = l_i\ (i < r),\qquad
   l_i \le a_i\cdot z \le u_i\ (i \ge r),

with H = h·I (both objectives of the planner: h = 1 for ``"norm"``, the proximal weight for
``"margin"``), unit rows a_i and bounds of magnitude :data:`NO_BOUND` or more meaning "none".
Each side of a two-sided row is one constraint :math:`n\cdot z \ge b` (n = ±a_i).

The method keeps a dual-feasible pair — z, the minimiser of the objective on the active set, and
its multipliers u >= 0 — and adds the most violated constraint p (violation above the primal
tolerance, as daqp's ``primal_tol``) with a step along the primal direction
:math:`d_z = J_2 J_2^T n_p` and the dual one :math:`r = R^{-1} J_1^T n_p`, dropping the active
constraint whose multiplier reaches zero first (a partial step). :math:`J = L^{-T} Q` and R come
from the QR factorisation of :math:`L^{-1} N` (N the active normals, H = L Lᵀ). Only J_1, the
columns of the active set, is kept: :math:`J J^T = H^{-1}`, so :math:`d_z = n_p / h - J_1 J_1^T
n_p` and :math:`|J_2^T n_p|^2 = h |d_z|^2`; an added constraint's column of J_1 is d_z
normalised (orthogonalised once more against J_1 when the cancellation is large: Gram-Schmidt
twice), a dropped one's is removed by Givens rotations — O(nx·n_act) per change, the size of
J_1, instead of O(nx²) for the whole of J. J is stored transposed (its columns as rows), so that
every rotation and product runs along contiguous memory, and each row's products skip the columns
outside its span (``QPWork.c0``, ``c1``: the friction and normal rows touch one contact's three
columns). A constraint with :math:`d_z = 0` and no multiplier to trade (r <= 0) proves the
problem infeasible — an exact verdict, like daqp's.

The state lives in a :class:`QPWork` of preallocated arrays, so one solve allocates nothing.
Adding rows (the planner's stability cuts) keeps the state dual-feasible: the next solve with
``cold=False`` continues from the previous active set and solution. New bounds and a new q on
the same rows (a re-plan for another wrench) keep the active set's factorisation valid:
:func:`rebase` recomputes z and u on it, drops the constraints whose multiplier turned negative
(or whose bound is gone) until the pair is dual-feasible again, and the solve continues from
there (daqp's warm start). Any other change (the friction rows) needs ``cold=True``. The
minimiser is unique (H positive definite), so the answer does not depend on the path: it is
daqp's, within the tolerance.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from handctrl._validation import FloatArray

__all__ = [
    "FAILED",
    "INFEASIBLE",
    "NO_BOUND",
    "OPTIMAL",
    "QPWork",
    "qp_work",
    "rebase",
    "set_spans",
    "solve_qp",
]

#: Exit codes of :func:`solve_qp`.
OPTIMAL, INFEASIBLE, FAILED = 0, 1, 2
#: Bounds of this magnitude or more are "no bound" (the planner's bounds are ±1e30).
NO_BOUND = 1e29
#: |J_2ᵀ n_p|² below this: the constraint depends on the active ones (rows are unit vectors).
DEPENDENT = 1e-24


class QPWork(NamedTuple):
    """The preallocated state of :func:`solve_qp` for nx variables and up to m rows."""

    z: FloatArray  #: (nx,) the solution (the current iterate)
    J: FloatArray  #: (nx, nx) (L^{-T} Q)ᵀ: its first n_act rows are J_1's columns (rest unused)
    R: FloatArray  #: (nx, nx) upper triangular R of the active normals (top-left nact × nact)
    u: FloatArray  #: (nx + 1,) multipliers of the active constraints
    active: np.ndarray  #: (nx,) int64 active constraints, 2·row + side (0: lower, 1: upper)
    side: np.ndarray  #: (m,) int64 per row: 0 inactive, 1 lower active, 2 upper, 3 equality
    d: FloatArray  #: (nx,) Jᵀ n_p
    dz: FloatArray  #: (nx,) the primal step direction
    r: FloatArray  #: (nx,) the dual step direction
    Az: FloatArray  #: (m,) the row values A z
    counts: np.ndarray  #: (3,) int64: active constraints, active equalities, iterations
    c0: np.ndarray  #: (m,) int64 per row: its first column that may be nonzero (:func:`set_spans`)
    c1: np.ndarray  #: (m,) int64 per row: one past its last (nx: dense)


@njit(cache=True)
def qp_work(nx: int, m: int) -> QPWork:
    """A :class:`QPWork` for nx variables and up to m rows."""
    return QPWork(
        np.zeros(nx),
        np.zeros((nx, nx)),
        np.zeros((nx, nx)),
        np.zeros(nx + 1),
        np.zeros(nx, dtype=np.int64),
        np.zeros(m, dtype=np.int64),
        np.zeros(nx),
        np.zeros(nx),
        np.zeros(nx),
        np.zeros(m),
        np.zeros(3, dtype=np.int64),
        np.zeros(m, dtype=np.int64),
        np.full(m, nx, dtype=np.int64),
    )


@njit(cache=True)
def set_spans(A: FloatArray, m: int, w: QPWork) -> None:
    """Record the columns of the nonzeros of the first m rows of A (each row's first and one
    past its last), so that the solver skips the zeros of sparse rows (the friction and normal
    rows touch one contact's three columns); a zero row is taken as dense (a row filled later,
    e.g. a cut). Call again when rows change other than by filling zero rows.
    """
    nx = A.shape[1]
    for i in range(m):
        first, last = nx, 0
        for j in range(nx):
            if A[i, j] != 0.0:
                if j < first:
                    first = j
                last = j + 1
        if last == 0:
            first, last = 0, nx
        w.c0[i], w.c1[i] = first, last


@njit(cache=True)
def _directions(w: QPWork, A: FloatArray, row: int, sign: float, nact: int, h: float) -> float:
    """d_1 = J_1ᵀ n, the primal direction dz = J_2 J_2ᵀ n = n/h − J_1 d_1 and the dual one
    r = R⁻¹ d_1 of n = sign·A[row]; returns |d_2|² = h |dz|².
    """
    J, d, dz, r, R = w.J, w.d, w.dz, w.r, w.R
    nx = J.shape[0]
    c0, c1 = w.c0[row], w.c1[row]
    for j in range(nact):  # d_1 = J_1ᵀ n over the row's nonzeros
        s = 0.0
        for i in range(c0, c1):
            s += J[j, i] * A[row, i]
        d[j] = sign * s
    inv = sign / h
    for i in range(nx):
        dz[i] = 0.0
    for i in range(c0, c1):
        dz[i] = A[row, i] * inv
    for j in range(nact):
        x = d[j]
        for i in range(nx):
            dz[i] -= J[j, i] * x
    zn = 0.0
    for i in range(nx):
        zn += dz[i] * dz[i]
    zn *= h
    for i in range(nact - 1, -1, -1):
        s = d[i]
        for j in range(i + 1, nact):
            s -= R[i, j] * r[j]
        r[i] = s / R[i, i]
    return zn


@njit(cache=True)
def _add(w: QPWork, nact: int, zn: float, h: float) -> None:
    """Append dz / |d_2| as row nact of J (the new column of J_1) and [d_1, |d_2|] as column
    nact of R; dz is first made orthogonal to J_1 once more (Gram-Schmidt twice) when
    |d_2|² = zn is below half of |Jᵀ n|² = 1/h (unit rows: most of n lies along J_1, so the
    rounding of n/h − J_1 d_1 matters).
    """
    J, d, dz, R = w.J, w.d, w.dz, w.R
    nx = J.shape[0]
    for j in range(nact if zn * h < 0.5 else 0):  # the part of dz the rounding left along J_1
        s = 0.0
        for i in range(nx):
            s += J[j, i] * dz[i]
        s *= h
        d[j] += s
        for i in range(nx):
            dz[i] -= J[j, i] * s
    s = 0.0
    for i in range(nx):
        s += dz[i] * dz[i]
    zeta = math.sqrt(s * h)
    for i in range(nx):
        J[nact, i] = dz[i] / zeta
    for i in range(nact):
        R[i, nact] = d[i]
    R[nact, nact] = zeta


@njit(cache=True)
def _drop(w: QPWork, k: int, nact: int) -> None:
    """Remove active constraint k (of nact): shift R's columns and restore its triangular form
    by Givens rotations (applied to J's columns too).
    """
    J, R, u, active = w.J, w.R, w.u, w.active
    nx = J.shape[0]
    for j in range(k, nact - 1):
        for i in range(nact):
            R[i, j] = R[i, j + 1]
        u[j] = u[j + 1]
        active[j] = active[j + 1]
    for j in range(k, nact - 1):
        b = R[j + 1, j]
        if b == 0.0:
            continue
        a = R[j, j]
        h = math.hypot(a, b)
        c, s = a / h, b / h
        R[j, j], R[j + 1, j] = h, 0.0
        for col in range(j + 1, nact - 1):
            x0, x1 = R[j, col], R[j + 1, col]
            R[j, col] = c * x0 + s * x1
            R[j + 1, col] = c * x1 - s * x0
        for i in range(nx):
            x0, x1 = J[j, i], J[j + 1, i]
            J[j, i] = c * x0 + s * x1
            J[j + 1, i] = c * x1 - s * x0


@njit(cache=True)
def _row_value(w: QPWork, A: FloatArray, row: int) -> float:
    """A[row] · z (over the row's nonzeros)."""
    z = w.z
    s = 0.0
    for i in range(w.c0[row], w.c1[row]):
        s += A[row, i] * z[i]
    return s


@njit(cache=True)
def _step(w: QPWork, t: float, nact: int) -> None:
    """The step z += t dz, u -= t r (the active multipliers)."""
    z, dz, u, r = w.z, w.dz, w.u, w.r
    for i in range(z.shape[0]):
        z[i] += t * dz[i]
    for j in range(nact):
        u[j] -= t * r[j]


@njit(cache=True)
def _cold(w: QPWork, A: FloatArray, lo: FloatArray, neq: int, q: FloatArray, h: float) -> int:
    """Start from the unconstrained minimiser −q/h and add the equality rows; INFEASIBLE if they
    are inconsistent, else OPTIMAL.
    """
    z, side, counts = w.z, w.side, w.counts
    nx = z.shape[0]
    for i in range(nx):
        z[i] = -q[i] / h
    side[:] = 0
    nact = 0
    for i in range(neq):
        zn = _directions(w, A, i, 1.0, nact, h)
        s = _row_value(w, A, i) - lo[i]
        if zn <= DEPENDENT:  # implied by the rows before it: consistent, or infeasible
            if abs(s) > 1e-9 * (1.0 + abs(lo[i])):
                counts[0] = counts[1] = nact
                return INFEASIBLE
            continue
        t = -s / zn
        _step(w, t, nact)
        w.u[nact] = t
        _add(w, nact, zn, h)
        w.active[nact] = 2 * i
        side[i] = 3
        nact += 1
    counts[0] = counts[1] = nact
    return OPTIMAL


@njit(cache=True)
def _on_active_set(
    w: QPWork, lo: FloatArray, up: FloatArray, q: FloatArray, nact: int, h: float
) -> None:
    r"""z, the minimiser of ½ h|z|² + qᵀz with the nact active constraints n_j·z = b_j as
    equalities, and their multipliers u: with J_1 the first nact rows of J and
    :math:`N = L Q_1 R` (H = L Lᵀ), :math:`y = R^{-T} b`, :math:`z = J_1 (y + J_1^T q) - q/h`
    (= J_1 y − J_2 J_2ᵀ q, as J Jᵀ = H⁻¹) and :math:`R u = y + J_1^T q` (stationarity
    H z + q = N u).
    """
    J, R, z, u, active = w.J, w.R, w.z, w.u, w.active
    Jq, y = w.d, w.r
    nx = z.shape[0]
    for j in range(nact):
        s = 0.0
        for i in range(nx):
            s += J[j, i] * q[i]
        Jq[j] = s
    for i in range(nact):
        c = active[i]
        row = c // 2
        s = -up[row] if c % 2 else lo[row]
        for k in range(i):
            s -= R[k, i] * y[k]
        y[i] = s / R[i, i]
    inv = 1.0 / h
    for i in range(nx):
        z[i] = -q[i] * inv
    for j in range(nact):
        x = y[j] + Jq[j]
        for i in range(nx):
            z[i] += J[j, i] * x
    for i in range(nact - 1, -1, -1):
        s = y[i] + Jq[i]
        for k in range(i + 1, nact):
            s -= R[i, k] * u[k]
        u[i] = s / R[i, i]


@njit(cache=True)
def rebase(lo: FloatArray, up: FloatArray, neq: int, q: FloatArray, h: float, w: QPWork) -> bool:
    """Make the state of the last solve on these rows a dual-feasible start for their new bounds
    (lo, up) and linear term q (module docstring; the objective's weight h is the last solve's,
    held in J): the next :func:`solve_qp` with ``cold=False`` continues from it. False when the
    state holds fewer than the ``neq`` equalities (solve cold).
    """
    counts, side, active, u = w.counts, w.side, w.active, w.u
    nact, n_eq = counts[0], counts[1]
    if n_eq != neq:
        return False
    j = n_eq
    while j < nact:  # the sides whose bound is gone leave
        c = active[j]
        row = c // 2
        if (up[row] >= NO_BOUND) if c % 2 else (lo[row] <= -NO_BOUND):
            side[row] = 0
            _drop(w, j, nact)
            nact -= 1
        else:
            j += 1
    while True:
        _on_active_set(w, lo, up, q, nact, h)
        worst, k = 0.0, -1
        for j in range(n_eq, nact):
            if u[j] < worst:
                worst, k = u[j], j
        if k < 0:
            break
        side[active[k] // 2] = 0
        _drop(w, k, nact)
        nact -= 1
    counts[0] = nact
    return True


@njit(cache=True)
def _most_violated(
    w: QPWork, A: FloatArray, lo: FloatArray, up: FloatArray, neq: int, m: int, tol: float
) -> int:
    """2·row + side of the most violated inequality side (violation > tol), or −1: the row
    values A z first (the three terms of a friction or normal row unrolled, a dense row's loop
    of fixed length: the same sums as over the span), then the choice.
    """
    z, Az, side, c0, c1 = w.z, w.Az, w.side, w.c0, w.c1
    nx = z.shape[0]
    for i in range(neq, m):
        a, b = c0[i], c1[i]
        if b - a == 3:
            Az[i] = A[i, a] * z[a] + A[i, a + 1] * z[a + 1] + A[i, a + 2] * z[a + 2]
        elif b - a == nx:
            v = 0.0
            for j in range(nx):
                v += A[i, j] * z[j]
            Az[i] = v
        else:
            v = 0.0
            for j in range(a, b):
                v += A[i, j] * z[j]
            Az[i] = v
    best, found = tol, -1
    for i in range(neq, m):
        v = Az[i]
        low, high = lo[i], up[i]
        if low - v > best and side[i] != 1 and low > -NO_BOUND:
            best, found = low - v, 2 * i
        if v - high > best and side[i] != 2 and high < NO_BOUND:
            best, found = v - high, 2 * i + 1
    return found


@njit(cache=True)
def solve_qp(
    A: FloatArray,
    lo: FloatArray,
    up: FloatArray,
    m: int,
    neq: int,
    q: FloatArray,
    h: float,
    w: QPWork,
    cold: bool,
    tol: float,
    max_iter: int,
) -> int:
    """Solve the QP of the first ``m`` rows of (A, lo, up) (the first ``neq`` equalities) and
    objective ½ h|z|² + qᵀz; the solution is ``w.z``.

    Parameters
    ----------
    A, lo, up
        Unit rows (≥ m, nx) and their bounds (module docstring).
    m, neq
        Rows in use, and how many of them (the first) are equalities.
    q, h
        The objective's linear term (nx,) and its weight H = h·I (h > 0).
    w
        The state (:func:`qp_work`); with ``cold=False`` the previous solution of the same
        rows, possibly with rows added since, is the start.
    tol
        Primal tolerance: a side is violated when it misses its bound by more.
    max_iter
        Largest number of active-set changes (then :data:`FAILED`).

    Returns
    -------
    int
        :data:`OPTIMAL`, :data:`INFEASIBLE` or :data:`FAILED`; ``w.counts[2]`` the active-set
        changes of this call.
    """
    counts, side = w.counts, w.side
    counts[2] = 0
    if cold and _cold(w, A, lo, neq, q, h) == INFEASIBLE:
        return INFEASIBLE
    nact, n_eq = counts[0], counts[1]
    iterations = 0
    while True:
        p = _most_violated(w, A, lo, up, neq, m, tol)
        if p < 0:
            counts[0], counts[2] = nact, iterations
            return OPTIMAL
        row, upper = p // 2, p % 2
        sign = -1.0 if upper else 1.0
        bound = -up[row] if upper else lo[row]
        s = sign * w.Az[row] - bound  # < 0: violated
        u_p = 0.0
        while True:
            iterations += 1
            if iterations > max_iter:
                counts[0], counts[2] = nact, iterations
                return FAILED
            zn = _directions(w, A, row, sign, nact, h)
            t1, k = np.inf, -1
            for j in range(n_eq, nact):
                if w.r[j] > 0.0:
                    ratio = w.u[j] / w.r[j]
                    if ratio < t1:
                        t1, k = ratio, j
            t2 = -s / zn if zn > DEPENDENT else np.inf
            if t1 == np.inf and t2 == np.inf:
                counts[0], counts[2] = nact, iterations
                return INFEASIBLE
            if t2 == np.inf:  # no primal step: trade the multiplier of constraint k
                for j in range(nact):
                    w.u[j] -= t1 * w.r[j]
                u_p += t1
                side[w.active[k] // 2] = 0
                _drop(w, k, nact)
                nact -= 1
                continue
            t = min(t1, t2)
            _step(w, t, nact)
            u_p += t
            if t2 <= t1:  # full step: p joins the active set
                w.u[nact] = u_p
                _add(w, nact, zn, h)
                w.active[nact] = p
                side[row] = 2 if upper else 1
                nact += 1
                break
            side[w.active[k] // 2] = 0  # partial step: constraint k leaves
            _drop(w, k, nact)
            nact -= 1
            s = sign * _row_value(w, A, row) - bound
