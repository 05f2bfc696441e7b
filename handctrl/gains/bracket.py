r"""The bracket of contact stability under rotations, scalar weights (paper §7, eqs. 75–77):
:math:`\psi_i(k_p)`, its fast estimate and its certified lower bound, and the interval of gains
where a concave function of the gain is non-negative.

With :math:`K_i = k_p w_i I`, :math:`a = f_i + k_{pi}\rho_i` and :math:`b = k_{pi}\rho_i`
(the derivation is in :mod:`~handctrl.gains.contact`), contact i holds under every rotation of
angle ≤ θ about O and every translation |Δx| ≤ d iff

.. math:: \psi_i(k_p) = \min_\varphi \big[|a||c|\cos(\min(\pi, \beta(\varphi)+\theta))
   - c(\varphi)\cdot b\big]/\sqrt{1+\mu^2} - k_{pi} d \ \ge\ 0,

with c(φ) the cone's dual generators (:func:`cone_generators`) and β = ∠(a, c) (in the plane:
rotations about z, the arc's closed form). :class:`Bracket` evaluates the bracket, its fast
estimate of the minimum over φ (a grid with zooms) and a certified lower bound (a Lipschitz branch
and bound over φ); :func:`concave_interval` turns them into the certified interval
{k ≥ 0 : ψ(k) ≥ 0}. The compiled twin (:mod:`~handctrl.gains.compiled_bracket`) runs the same
algorithm with the constants below.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from handctrl._validation import FloatArray
from handctrl.theory.spatial import tangents

__all__ = ["Bracket", "Evaluator", "concave_interval", "cone_generators", "turned_cosine"]

# the certified bracket (scalar weights)
_ESTIMATE = 48  # φ samples of the fast estimate
_ZOOMS = 1  # local re-gridding rounds of the estimate
_ZOOM_POINTS = 17
_LEVEL1 = 256  # cells of the certificate's first level
_SPLIT = 8  # sub-cells of each cell that may hold the minimum
_LEVELS = 5  # refinement levels
_SLACK = 1e-4  # cells within this fraction of |f| of the best sample are not refined


def cone_generators(
    mu: FloatArray, n: FloatArray, t1: FloatArray, t2: FloatArray, cos: FloatArray, sin: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    r"""The dual generators :math:`c(\varphi) = \mu n + \cos\varphi\,t_1 + \sin\varphi\,t_2` of the
    friction cone :math:`|f_t| \le \mu f_n` (eq. 46): f is in the cone iff c(φ)·f ≥ 0 for all φ.

    ``mu`` (...), ``n``, ``t1``, ``t2`` (..., 3) (a unit normal and its tangents) and ``cos``,
    ``sin`` of the angles (..., P). Returns the three components (x, y, z), each (..., P) (the
    hot path works on components); each generator has length √(1+μ²). No checks.
    """
    m = np.asarray(mu)[..., None]
    cx, cy, cz = (
        m * n[..., k, None] + cos * t1[..., k, None] + sin * t2[..., k, None] for k in range(3)
    )
    return cx, cy, cz


def turned_cosine(cos_beta: FloatArray, theta: float) -> FloatArray:
    r""":math:`\cos(\min(\pi, \beta + \theta))` from :math:`\cos\beta` (clipped to [−1, 1]) and
    θ ≥ 0: :math:`\cos\beta\cos\theta - \sin\beta\sin\theta` while β + θ < π (i.e.
    cos β > −cos θ), else −1 (the least value of a linear function on the cap or arc of angle θ
    around a vector at angle β from it).
    """
    t = min(theta, np.pi)
    x = np.clip(cos_beta, -1.0, 1.0)
    out: FloatArray = np.where(
        x > -np.cos(t), x * np.cos(t) - np.sqrt(1.0 - x * x) * np.sin(t), -1.0
    )
    return out


class Bracket:
    r"""The bracket :math:`\psi_i` of the scalar-weight reduction (module doc), per contact.

    Holds the contacts' data; a *row* is one contact at one gain (rows index the contacts).
    """

    def __init__(
        self,
        f: FloatArray,
        p: FloatArray,
        n: FloatArray,
        mu: FloatArray,
        w: FloatArray,
        d: float,
        theta: float,
        planar: bool,
    ) -> None:
        self.f, self.p, self.n, self.mu, self.w = f, p, n, mu, w
        self.t1, self.t2 = tangents(n)
        self.d, self.theta, self.planar = d, theta, planar

    def value(
        self, rows: np.ndarray, k: FloatArray, phi: FloatArray, d: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Bracket value (M, P) and Lipschitz constant (M,) [N/rad] of contact ``rows`` (M,) at
        gains ``k`` (M,) and angles ``phi`` (M, P) (or (M,)); ``d`` (M,) overrides the radius.

        Everything that depends on the row only is computed once per row; the φ dependence
        enters through c(φ) (:func:`cone_generators`) as three dot products per row.
        """
        flat = phi.ndim == 1
        phi2 = phi[:, None] if flat else phi
        dist = np.full(rows.size, self.d) if d is None else d
        kw = k * self.w[rows]
        p, n, t1, t2 = self.p[rows], self.n[rows], self.t1[rows], self.t2[rows]
        a = self.f[rows] + kw[:, None] * p
        mu = self.mu[rows]
        root = np.sqrt(1.0 + mu * mu)
        cos, sin = np.cos(phi2), np.sin(phi2)

        def dot(u: FloatArray, v: FloatArray) -> FloatArray:
            return (u * v).sum(axis=1)

        pn, pt1, pt2 = dot(p, n), dot(p, t1), dot(p, t2)
        cb = kw[:, None] * (mu * pn)[:, None] + kw[:, None] * (
            pt1[:, None] * cos + pt2[:, None] * sin
        )
        norm_a = np.sqrt(dot(a, a))
        a_n = dot(a, n)
        if self.planar:  # rotation about z: the in-plane angle of a grows by up to θ
            cx, cy, cz = cone_generators(mu, n, t1, t2, cos, sin)
            axy = np.sqrt(a[:, 0] ** 2 + a[:, 1] ** 2)[:, None]
            cxy = np.sqrt(cx * cx + cy * cy)
            cos_g = (cx * a[:, 0:1] + cy * a[:, 1:2]) / np.maximum(axy * cxy, 1e-300)
            worst = cz * a[:, 2:3] + axy * cxy * turned_cosine(cos_g, self.theta)
            ball = dist[:, None] * cxy  # translations in the plane: support of a disc
        else:
            ca = (mu * a_n)[:, None] + dot(a, t1)[:, None] * cos + dot(a, t2)[:, None] * sin
            cos_b = ca / np.maximum(norm_a * root, 1e-300)[:, None]
            worst = (norm_a * root)[:, None] * turned_cosine(cos_b, self.theta)
            ball = (dist * root)[:, None]
        value = (worst - cb - kw[:, None] * ball) / root[:, None]
        # Lipschitz constant in φ: c moves in the tangent plane of n (|dc/dφ| = 1), every v of
        # the cap/arc is within θ of a, so |v_t| <= |a| sin(min(π/2, ∠(a, n) + θ)); −c·b varies
        # by |b_t|; the planar disc term by k w d.
        angle_a = np.arctan2(np.sqrt(np.maximum(norm_a**2 - a_n**2, 0.0)), a_n)
        b_t = np.abs(kw) * np.sqrt(pt1**2 + pt2**2)
        lip = (
            norm_a * np.sin(np.minimum(np.pi / 2, angle_a + self.theta))
            + b_t
            + (kw * dist if self.planar else 0.0)
        ) / root
        if not self.planar:
            # also |d/dφ of |a| cos(β + θ)| <= |a_t| / sin β with β >= |∠(c, n) − ∠(a, n)| > 0
            gap = np.abs(np.arctan2(1.0, mu) - angle_a)
            a_t = norm_a * np.sin(angle_a)
            sharp = (a_t / np.maximum(np.sin(np.minimum(gap, np.pi / 2)), 1e-300) + b_t) / root
            lip = np.where(gap > 1e-6, np.minimum(lip, sharp), lip)
        return (value[:, 0] if flat else value), lip

    def estimate(self, idx: np.ndarray, k: FloatArray, d: FloatArray | None = None) -> FloatArray:
        """Min over φ of the bracket: a grid, then zooms around the best sample (an upper
        estimate; the certificate, not this, decides soundness).
        """
        m = idx.size
        step = 2.0 * np.pi / _ESTIMATE
        centre = np.zeros(m)
        offsets = np.arange(_ESTIMATE) * step
        best = np.full(m, np.inf)
        for _ in range(1 + _ZOOMS):
            phi = centre[:, None] + offsets[None, :]
            val, _ = self.value(idx, k, phi, d)
            j = np.argmin(val, axis=1)
            best = np.minimum(best, val[np.arange(m), j])
            centre = phi[np.arange(m), j]
            offsets = np.linspace(-step, step, _ZOOM_POINTS)
            step = 2.0 * step / (_ZOOM_POINTS - 1)
        return best

    def certified(self, idx: np.ndarray, k: FloatArray, d: FloatArray | None = None) -> FloatArray:
        """A lower bound of min over φ of the bracket (branch and bound on a Lipschitz grid).

        Cells whose bound (value − Lipschitz × half-width) is below the best sample by more than
        :data:`_SLACK` × |f|/√(1+μ²) are split into :data:`_SPLIT` and re-evaluated, for up to
        :data:`_LEVELS` levels; every other cell keeps its bound.
        """
        m = idx.size
        hw = np.pi / _LEVEL1
        rows = np.arange(m)  # one entry per cell group; cells of a group share a row
        phi = np.broadcast_to((np.arange(_LEVEL1) + 0.5) * 2.0 * hw, (m, _LEVEL1))
        scale = np.sqrt(np.einsum("ij,ij->i", self.f[idx], self.f[idx])) / np.sqrt(
            1.0 + self.mu[idx] ** 2
        )
        best = np.full(m, np.inf)
        bound = np.full(m, np.inf)
        for level in range(_LEVELS + 1):
            val, lip = self.value(idx[rows], k[rows], phi, None if d is None else d[rows])
            np.minimum.at(best, rows, val.min(axis=1))
            lb = val - (lip * hw)[:, None]  # (groups, cells)
            keep = lb < (best - _SLACK * scale)[rows][:, None]
            if level == _LEVELS:
                keep[:] = False
            np.minimum.at(bound, rows, np.where(keep, np.inf, lb).min(axis=1))
            if not np.any(keep):
                break
            g, c = np.nonzero(keep)
            sub = (np.arange(_SPLIT) + 0.5) * (2.0 * hw / _SPLIT) - hw
            rows = rows[g]
            phi = phi[g, c][:, None] + sub[None, :]
            hw = hw / _SPLIT
        return bound


Evaluator = Callable[[np.ndarray, FloatArray], FloatArray]
_SPAN = 21  # log-spaced gains of the first grid of concave_interval
_GRID = 16  # points of each refining grid
_REFINE = 40  # Illinois steps per root, at most
_ROOT_TOL = 1e-12  # a root is found where 0 <= ψ <= this × the bracket's values
_STEPS = (1.0, 1 - 1e-4, 1 - 1e-3, 1 - 3e-3, 1 - 1e-2, 1 - 3e-2, 0.9, 0.7, 0.5, 0.25, 0.1, 0.0)


def _certify(
    certified: Evaluator, rows: np.ndarray, root: FloatArray, anchor: FloatArray
) -> tuple[FloatArray, np.ndarray]:
    """Move each root toward its anchor until the certified ψ is >= 0 (False where none is)."""
    out = root.copy()
    pending = np.ones(rows.size, dtype=bool)
    for factor in _STEPS:
        if not pending.any():
            break
        sel = np.flatnonzero(pending)
        trial = anchor[sel] + factor * (root[sel] - anchor[sel])
        ok = certified(rows[sel], trial) >= 0.0
        out[sel[ok]] = trial[ok]
        pending[sel[ok]] = False
    return out, ~pending


def _refine(estimate: Evaluator, rows: np.ndarray, good: FloatArray, bad: FloatArray) -> FloatArray:
    """Shrink [good, bad] (ψ(good) >= 0 > ψ(bad), either order) by Illinois (regula falsi)
    steps, one call of the estimate for every row per step; returns the good end, within ~1e-7
    (relative) of the root of the estimate (or where 0 <= ψ <= 1e-12 × |f|).
    """
    if rows.size == 0:
        return good
    both = estimate(np.concatenate([rows, rows]), np.concatenate([good, bad]))
    fg, fb = both[: rows.size], both[rows.size :]
    tiny = _ROOT_TOL * np.maximum(np.abs(fg), np.abs(fb))
    side = np.zeros(rows.size)
    for _ in range(_REFINE):
        live = (np.abs(bad - good) > 1e-7 * np.maximum(np.abs(good), np.abs(bad))) & (fg > tiny)
        if not np.any(live):
            break
        den = np.where(fg - fb > 0, fg - fb, 1.0)
        t = good + np.clip(fg / den, 1e-3, 1 - 1e-3) * (bad - good)
        sel = np.flatnonzero(live)
        ft = np.zeros(rows.size)
        ft[sel] = estimate(rows[sel], t[sel])
        up = live & (ft >= 0)
        down = live & ~up
        fb = np.where(up & (side > 0), 0.5 * fb, fb)  # Illinois: halve the stale end
        fg = np.where(down & (side < 0), 0.5 * fg, fg)
        good, fg = np.where(up, t, good), np.where(up, ft, fg)
        bad, fb = np.where(down, t, bad), np.where(down, ft, fb)
        side = np.where(up, 1.0, np.where(down, -1.0, side))
    return good


def _peak_points(
    estimate: Evaluator, rows: np.ndarray, grid: FloatArray, vals: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """For rows without a non-negative grid point: zoom three times on the best one (a narrow
    window of ψ >= 0 may lie between grid points). Returns the best x and ψ(x) per row.
    """
    r = np.arange(rows.size)
    j = np.argmax(vals, axis=1)
    a = grid[r, np.maximum(j - 1, 0)]
    b = grid[r, np.minimum(j + 1, grid.shape[1] - 1)]
    for _ in range(3):
        pts = a[:, None] + (b - a)[:, None] * np.linspace(0.0, 1.0, _GRID)[None, :]
        v = estimate(np.repeat(rows, _GRID), pts.ravel()).reshape(rows.size, _GRID)
        jj = np.argmax(v, axis=1)
        best_x, best_v = pts[r, jj], v[r, jj]
        a = pts[r, np.maximum(jj - 1, 0)]
        b = pts[r, np.minimum(jj + 1, _GRID - 1)]
    return best_x, best_v


def concave_interval(
    estimate: Evaluator, certified: Evaluator, scale: FloatArray, at_zero: FloatArray
) -> tuple[FloatArray, FloatArray]:
    r"""The interval {x >= 0 : ψ(x) >= 0} per row, for ψ concave in x.

    ``estimate(rows, x)`` is a fast estimate of ψ and ``certified(rows, x)`` a lower bound;
    ``at_zero`` is the certified ψ(0) and ``scale`` a typical x. One call evaluates ψ on a
    log-spaced grid of x (from 1e-4 to 1e4 × scale, and 0) for every row; concavity makes the
    non-negative points a contiguous run, whose ends bracket the two roots (a row with no
    non-negative point has its peak refined first). Each bracket is shrunk by a few more grid
    calls, and the ends are then moved inward until the certified bound is non-negative, so the
    returned interval lies inside the true one. Returns (lo, hi); an empty interval is (inf, 0)
    and an unbounded one has hi = inf.
    """
    m = scale.size
    rows = np.arange(m)
    xs = np.concatenate([[0.0], np.geomspace(1e-4, 1e4, _SPAN)])
    grid = np.maximum(scale, 1e-12)[:, None] * xs[None, :]
    vals = estimate(np.repeat(rows, xs.size), grid.ravel()).reshape(m, xs.size)
    vals[:, 0] = np.minimum(vals[:, 0], at_zero)  # ψ(0): the certified value decides
    none = np.flatnonzero(~(vals >= 0.0).any(axis=1))
    if none.size:  # a row without a good point may still have a narrow window near its peak
        best_x, best_v = _peak_points(estimate, none, grid[none], vals[none])
        hit = best_v >= 0.0
        grid = np.concatenate([grid, np.zeros((m, 1))], axis=1)
        vals = np.concatenate([vals, np.full((m, 1), -np.inf)], axis=1)
        grid[none[hit], -1] = best_x[hit]
        vals[none[hit], -1] = best_v[hit]
    good = vals >= 0.0
    lo = np.full(m, np.inf)
    hi = np.zeros(m)
    has = np.flatnonzero(good.any(axis=1))
    if has.size == 0:
        return lo, hi
    order = np.argsort(grid[has], axis=1)
    g_sorted = np.take_along_axis(grid[has], order, axis=1)
    ok_sorted = np.take_along_axis(good[has], order, axis=1)
    first = ok_sorted.argmax(axis=1)
    last = ok_sorted.shape[1] - 1 - ok_sorted[:, ::-1].argmax(axis=1)
    r = np.arange(has.size)
    anchor = g_sorted[r, (first + last) // 2]  # a good point between the two roots
    # left end: 0 if ψ(0) >= 0, else refine between the first good point and the one before
    left = g_sorted[r, first]
    need = first > 0
    if need.any():
        sel = np.flatnonzero(need)
        left[sel] = _refine(estimate, has[sel], left[sel], g_sorted[sel, first[sel] - 1])
    # right end: inf if the last grid point is good, else refine toward the next point
    right = g_sorted[r, last]
    unbounded = last == ok_sorted.shape[1] - 1
    sel = np.flatnonzero(~unbounded)
    if sel.size:
        right[sel] = _refine(estimate, has[sel], right[sel], g_sorted[sel, last[sel] + 1])
    right[unbounded] = np.inf
    # certify both ends (moving them toward the anchor until the lower bound is >= 0)
    left_c, ok_l = _certify(certified, has, left, anchor)
    left_c = np.where(need, left_c, 0.0)
    ok_l = np.where(need, ok_l, at_zero[has] >= 0.0)
    right_c = right.copy()
    ok_r = np.ones(has.size, dtype=bool)
    if sel.size:
        right_c[sel], ok_r[sel] = _certify(certified, has[sel], right[sel], anchor[sel])
    ok = ok_l & ok_r & (left_c <= right_c)
    lo[has[ok]] = left_c[ok]
    hi[has[ok]] = right_c[ok]
    return lo, hi
