r"""The compiled contact-stability bracket (Numba, extra ``fast``): the scalar-weight rotation
bounds of :mod:`~handctrl.gains.contact` in one compiled call.

:func:`certified_limits` is :func:`~handctrl.gains.contact.certified_contact_limits` — the
interval :math:`\{k \ge 0 : \psi_i(k) \ge 0\}` of every contact, found on the fast estimate of
:math:`\min_\varphi` of the bracket and certified by the Lipschitz branch and bound — with the
same grids, the same refinement steps and the same certificate, one contact at a time instead
of all contacts per numpy call (the numpy path spends most of its time in the calls, not in the
arithmetic). :func:`bracket_estimate` and :func:`bracket_certified` are the two evaluators of
:class:`~handctrl.gains.bracket.Bracket` for rows of (contact, gain, radius), used by
:func:`~handctrl.gains.contact.max_disturbance`.

Transliterations (kept in step with their homes by ``tests/gains/test_compiled_bracket.py``,
which compares the two paths array by array): :func:`_row` and :func:`_value` are
``Bracket.value`` of :mod:`~handctrl.gains.bracket` (the bracket of its module doc), and the
drivers are its ``estimate``, ``certified``, ``_refine``, ``_certify``, ``_peak_points`` and
:func:`~handctrl.gains.bracket.concave_interval`, with the constants imported from there.

Importing this module imports Numba (``import handctrl`` never does): the gain bounds import it
on first use when the compiled path is chosen (:func:`~handctrl.planning.options.use_compiled`).
The functions are compiled once per machine (``cache=True``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from handctrl._validation import FloatArray
from handctrl.gains.bracket import (
    _ESTIMATE,
    _GRID,
    _LEVEL1,
    _LEVELS,
    _REFINE,
    _ROOT_TOL,
    _SLACK,
    _SPAN,
    _SPLIT,
    _STEPS,
    _ZOOM_POINTS,
    _ZOOMS,
    Bracket,
)

__all__ = ["bracket_certified", "bracket_estimate", "certified_limits"]

_STEP_ARRAY = np.array(_STEPS)
_XS = np.concatenate([[0.0], np.geomspace(1e-4, 1e4, _SPAN)])
_ROW = 15  # constants of one row (contact, gain, radius): see _row
#: A contact packed in one row (17,): f (3), ρ (3), n (3), t1 (3), t2 (3), μ, w.
_PACK = 17


def _turns(step: float, count: int, levels: int, shrink: float, centred: bool) -> FloatArray:
    """(cos, sin) (levels, 2, count) of the offsets of each refinement level: ``count`` points
    spaced ``step`` (shrinking by ``shrink`` per level), from −step·(count−1)/2 (``centred``)
    or the cell centres of a split cell.
    """
    out = np.empty((levels, 2, count))
    for level in range(levels):
        if centred:  # linspace(−step, step, count) (the estimate's zooms)
            off = -step + np.arange(count) * (2.0 * step / (count - 1))
        else:  # sub-cell centres (s + 0.5)·(2 hw / count) − hw, hw = step (the certificate)
            off = (np.arange(count) + 0.5) * (2.0 * step / count) - step
        out[level, 0], out[level, 1] = np.cos(off), np.sin(off)
        step *= shrink
    return out


# the angles of the grids, as cosines and sines: c(φ + δ) by the addition formulas, no
# transcendental function per sample
_GRID_ANGLES = np.arange(_ESTIMATE) * (2.0 * np.pi / _ESTIMATE)
_GRID_CS = np.stack([np.cos(_GRID_ANGLES), np.sin(_GRID_ANGLES)])  # (2, E)
_ZOOM_CS = _turns(
    2.0 * np.pi / _ESTIMATE, _ZOOM_POINTS, max(_ZOOMS, 1), 2.0 / (_ZOOM_POINTS - 1), True
)
_CELL_ANGLES = (np.arange(_LEVEL1) + 0.5) * (2.0 * np.pi / _LEVEL1)
_CELL_CS = np.stack([np.cos(_CELL_ANGLES), np.sin(_CELL_ANGLES)])  # (2, L1)
_SPLIT_CS = _turns(np.pi / _LEVEL1, _SPLIT, _LEVELS, 1.0 / _SPLIT, False)


@njit(cache=True)
def _row(c: FloatArray, k: float, dist: float, theta: float, planar: bool) -> FloatArray:
    """The φ-independent constants of one row of ``Bracket.value`` (15,) for the packed contact
    ``c`` (:data:`_PACK`) at gain k: kw, a (3), |a|, a·n, a·t1, a·t2, p·n, p·t1, p·t2, √(1+μ²),
    the Lipschitz constant [N/rad], cos θ, sin θ (θ capped at π).
    """
    f, p, n, t1, t2, mu, w = c[0:3], c[3:6], c[6:9], c[9:12], c[12:15], c[15], c[16]
    out = np.empty(_ROW)
    kw = k * w
    a0, a1, a2 = f[0] + kw * p[0], f[1] + kw * p[1], f[2] + kw * p[2]
    root = math.sqrt(1.0 + mu * mu)
    pn = p[0] * n[0] + p[1] * n[1] + p[2] * n[2]
    pt1 = p[0] * t1[0] + p[1] * t1[1] + p[2] * t1[2]
    pt2 = p[0] * t2[0] + p[1] * t2[1] + p[2] * t2[2]
    norm_a = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    a_n = a0 * n[0] + a1 * n[1] + a2 * n[2]
    # the Lipschitz constant in φ (``Bracket.value``)
    angle_a = math.atan2(math.sqrt(max(norm_a * norm_a - a_n * a_n, 0.0)), a_n)
    b_t = abs(kw) * math.sqrt(pt1 * pt1 + pt2 * pt2)
    lip = norm_a * math.sin(min(math.pi / 2, angle_a + theta)) + b_t
    if planar:
        lip += kw * dist
    lip /= root
    if not planar:
        gap = abs(math.atan2(1.0, mu) - angle_a)
        a_t = norm_a * math.sin(angle_a)
        sharp = (a_t / max(math.sin(min(gap, math.pi / 2)), 1e-300) + b_t) / root
        if gap > 1e-6:
            lip = min(lip, sharp)
    out[0], out[1], out[2], out[3] = kw, a0, a1, a2
    out[4], out[5] = norm_a, a_n
    out[6] = a0 * t1[0] + a1 * t1[1] + a2 * t1[2]
    out[7] = a0 * t2[0] + a1 * t2[1] + a2 * t2[2]
    out[8], out[9], out[10], out[11], out[12] = pn, pt1, pt2, root, lip
    out[13], out[14] = math.cos(min(theta, math.pi)), math.sin(min(theta, math.pi))
    return out


@njit(cache=True)
def _turned(cos_beta: float, cos_t: float, sin_t: float) -> float:
    """cos(min(π, β + θ)) from cos β and cos θ, sin θ (``bracket.turned_cosine``)."""
    x = min(max(cos_beta, -1.0), 1.0)
    if x > -cos_t:
        return x * cos_t - math.sqrt(1.0 - x * x) * sin_t
    return -1.0


@njit(cache=True)
def _value(
    r: FloatArray, c: FloatArray, dist: float, planar: bool, cos: float, sin: float
) -> float:
    """The bracket of the row ``r`` (:func:`_row`) of contact ``c`` at the generator angle φ
    given by cos φ, sin φ (``Bracket.value``).
    """
    n, t1, t2, mu = c[6:9], c[9:12], c[12:15], c[15]
    kw, root = r[0], r[11]
    cb = kw * (mu * r[8]) + kw * (r[9] * cos + r[10] * sin)
    if planar:  # rotation about z: the in-plane angle of a grows by up to θ
        cx = mu * n[0] + cos * t1[0] + sin * t2[0]
        cy = mu * n[1] + cos * t1[1] + sin * t2[1]
        cz = mu * n[2] + cos * t1[2] + sin * t2[2]
        axy = math.sqrt(r[1] ** 2 + r[2] ** 2)
        cxy = math.sqrt(cx * cx + cy * cy)
        cos_g = (cx * r[1] + cy * r[2]) / max(axy * cxy, 1e-300)
        worst = cz * r[3] + axy * cxy * _turned(cos_g, r[13], r[14])
        ball = dist * cxy
    else:
        ca = mu * r[5] + r[6] * cos + r[7] * sin
        cos_b = ca / max(r[4] * root, 1e-300)
        worst = (r[4] * root) * _turned(cos_b, r[13], r[14])
        ball = dist * root
    return (worst - cb - kw * ball) / root


@njit(cache=True)
def _estimate(c: FloatArray, k: float, dist: float, theta: float, planar: bool) -> float:
    """Min over φ of the bracket of one row: a grid, then zooms (``Bracket.estimate``)."""
    r = _row(c, k, dist, theta, planar)
    cc, sc, best = 1.0, 0.0, math.inf  # the best sample's angle (cos, sin)
    for j in range(_ESTIMATE):  # the first grid: centre 0, offsets j·step (argmin: the first)
        v = _value(r, c, dist, planar, _GRID_CS[0, j], _GRID_CS[1, j])
        if j == 0 or v < best:
            cc, sc, best = _GRID_CS[0, j], _GRID_CS[1, j], v
    for z in range(_ZOOMS):  # zooms around the best sample
        arg_c, arg_s, arg_v = cc, sc, math.inf
        for j in range(_ZOOM_POINTS):
            co, so = _ZOOM_CS[z, 0, j], _ZOOM_CS[z, 1, j]
            cz, sz = cc * co - sc * so, sc * co + cc * so
            v = _value(r, c, dist, planar, cz, sz)
            if j == 0 or v < arg_v:
                arg_c, arg_s, arg_v = cz, sz, v
        best = min(best, arg_v)
        cc, sc = arg_c, arg_s
    return best


@njit(cache=True)
def _certified(c: FloatArray, k: float, dist: float, theta: float, planar: bool) -> float:
    """A lower bound of min over φ of the bracket of one row: branch and bound on a Lipschitz
    grid (``Bracket.certified``).
    """
    r = _row(c, k, dist, theta, planar)
    lip = r[12]
    hw = math.pi / _LEVEL1
    f, mu = c[0:3], c[15]
    scale = math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) / math.sqrt(1.0 + mu * mu)
    cs = _CELL_CS  # (2, cells): the cells' centres
    vals = np.empty(_LEVEL1)
    best = math.inf
    bound = math.inf
    for level in range(_LEVELS + 1):
        m = cs.shape[1]
        for j in range(m):
            vals[j] = _value(r, c, dist, planar, cs[0, j], cs[1, j])
            best = min(best, vals[j])
        cut = best - _SLACK * scale
        kept = 0
        for j in range(m):
            lb = vals[j] - lip * hw
            if level < _LEVELS and lb < cut:
                kept += 1
            else:
                bound = min(bound, lb)
        if kept == 0:
            break
        nxt = np.empty((2, kept * _SPLIT))
        i = 0
        for j in range(m):
            if vals[j] - lip * hw < cut:
                for q in range(_SPLIT):  # the sub-cells' centres, by the addition formulas
                    co, so = _SPLIT_CS[level, 0, q], _SPLIT_CS[level, 1, q]
                    nxt[0, i] = cs[0, j] * co - cs[1, j] * so
                    nxt[1, i] = cs[1, j] * co + cs[0, j] * so
                    i += 1
        cs = nxt
        vals = np.empty(cs.shape[1])
        hw = hw / _SPLIT
    return bound


@njit(cache=True)
def _refine(
    c: FloatArray, dist: float, theta: float, planar: bool, good: float, bad: float
) -> float:
    """Shrink [good, bad] by Illinois steps on the estimate (``bracket._refine``, one row)."""
    fg = _estimate(c, good, dist, theta, planar)
    fb = _estimate(c, bad, dist, theta, planar)
    tiny = _ROOT_TOL * max(abs(fg), abs(fb))
    side = 0.0
    for _ in range(_REFINE):
        if not (abs(bad - good) > 1e-7 * max(abs(good), abs(bad)) and fg > tiny):
            break
        den = fg - fb if fg - fb > 0 else 1.0
        t = good + min(max(fg / den, 1e-3), 1 - 1e-3) * (bad - good)
        ft = _estimate(c, t, dist, theta, planar)
        if ft >= 0:
            if side > 0:
                fb = 0.5 * fb  # Illinois: halve the stale end
            good, fg, side = t, ft, 1.0
        else:
            if side < 0:
                fg = 0.5 * fg
            bad, fb, side = t, ft, -1.0
    return good


@njit(cache=True)
def _certify(
    c: FloatArray, dist: float, theta: float, planar: bool, root: float, anchor: float
) -> tuple[float, bool]:
    """Move a root toward its anchor until the certified ψ is >= 0 (``bracket._certify``)."""
    for factor in _STEP_ARRAY:
        trial = anchor + factor * (root - anchor)
        if _certified(c, trial, dist, theta, planar) >= 0.0:
            return trial, True
    return root, False


@njit(cache=True)
def _interval(
    c: FloatArray, dist: float, theta: float, planar: bool, scale: float
) -> tuple[float, float]:
    """{k >= 0 : ψ(k) >= 0} of one contact (``bracket.concave_interval``); empty: (inf, 0)."""
    at_zero = _certified(c, 0.0, dist, theta, planar)
    size = _XS.size
    grid = np.empty(size + 1)
    vals = np.empty(size + 1)
    s = max(scale, 1e-12)
    any_good = False
    for j in range(size):
        grid[j] = s * _XS[j]
        vals[j] = _estimate(c, grid[j], dist, theta, planar)
        if j == 0:
            vals[0] = min(vals[0], at_zero)  # ψ(0): the certified value decides
        any_good = any_good or vals[j] >= 0.0
    count = size
    if not any_good:  # a narrow window of ψ >= 0 may lie near the peak (``_peak_points``)
        j = int(np.argmax(vals[:size]))
        a, b = grid[max(j - 1, 0)], grid[min(j + 1, size - 1)]
        best_x, best_v = a, -math.inf
        for _ in range(3):
            arg, arg_x, arg_v = 0, 0.0, -math.inf
            for jj in range(_GRID):
                x = a + (b - a) * (jj / (_GRID - 1))
                v = _estimate(c, x, dist, theta, planar)
                if v > arg_v or jj == 0:
                    arg, arg_x, arg_v = jj, x, v
            best_x, best_v = arg_x, arg_v
            lo_j, hi_j = max(arg - 1, 0), min(arg + 1, _GRID - 1)
            a, b = a + (b - a) * (lo_j / (_GRID - 1)), a + (b - a) * (hi_j / (_GRID - 1))
        if best_v < 0.0:
            return math.inf, 0.0
        grid[size], vals[size] = best_x, best_v
        count = size + 1
    order = np.argsort(grid[:count])
    g_sorted = grid[:count][order]
    ok_sorted = vals[:count][order] >= 0.0
    first, last = -1, -1
    for j in range(count):
        if ok_sorted[j]:
            if first < 0:
                first = j
            last = j
    anchor = g_sorted[(first + last) // 2]  # a good point between the two roots
    need = first > 0
    left = g_sorted[first]
    if need:
        left = _refine(c, dist, theta, planar, left, g_sorted[first - 1])
    unbounded = last == count - 1
    right = math.inf
    if not unbounded:
        right = _refine(c, dist, theta, planar, g_sorted[last], g_sorted[last + 1])
    ok_l = at_zero >= 0.0
    left_c = 0.0
    if need:
        left_c, ok_l = _certify(c, dist, theta, planar, left, anchor)
    right_c, ok_r = right, True
    if not unbounded:
        right_c, ok_r = _certify(c, dist, theta, planar, right, anchor)
    if ok_l and ok_r and left_c <= right_c:
        return left_c, right_c
    return math.inf, 0.0


@njit(cache=True)
def _limits(
    contacts: FloatArray, dist: float, theta: float, planar: bool, scale: float
) -> tuple[FloatArray, FloatArray]:
    count = contacts.shape[0]
    lo, hi = np.empty(count), np.empty(count)
    for i in range(count):
        lo[i], hi[i] = _interval(contacts[i], dist, theta, planar, scale)
    return lo, hi


@njit(cache=True)
def _rows(
    contacts: FloatArray,
    rows: np.ndarray,
    k: FloatArray,
    dist: FloatArray,
    theta: float,
    planar: bool,
    certify: bool,
) -> FloatArray:
    out = np.empty(rows.size)
    for j in range(rows.size):
        c = contacts[rows[j]]
        if certify:
            out[j] = _certified(c, k[j], dist[j], theta, planar)
        else:
            out[j] = _estimate(c, k[j], dist[j], theta, planar)
    return out


def _pack(bracket: Bracket) -> FloatArray:
    """The contacts of ``bracket`` packed one per row (n, 17) (:data:`_PACK`)."""
    b = bracket
    return np.ascontiguousarray(
        np.concatenate([b.f, b.p, b.n, b.t1, b.t2, b.mu[:, None], b.w[:, None]], axis=1),
        dtype=np.float64,
    )


def certified_limits(bracket: Bracket, k_scale: float) -> tuple[FloatArray, FloatArray]:
    """(lower (n,), upper (n,)) [N/m] of :func:`~handctrl.gains.contact.certified_contact_limits`
    for the contacts of ``bracket``, ``k_scale`` a typical gain [N/m]. No checks.
    """
    b = bracket
    lo, hi = _limits(_pack(b), b.d, b.theta, b.planar, k_scale)
    return lo, hi


def _evaluate(
    bracket: Bracket, rows: np.ndarray, k: FloatArray, d: FloatArray | None, certify: bool
) -> FloatArray:
    b = bracket
    dist = np.full(rows.size, b.d) if d is None else np.ascontiguousarray(d, dtype=np.float64)
    out: FloatArray = _rows(
        _pack(b), np.asarray(rows, dtype=np.int64), np.ascontiguousarray(k, dtype=np.float64),
        dist, b.theta, b.planar, certify,
    )  # fmt: skip
    return out


def bracket_estimate(
    bracket: Bracket, rows: np.ndarray, k: FloatArray, d: FloatArray | None = None
) -> FloatArray:
    """:meth:`Bracket.estimate <handctrl.gains.bracket.Bracket.estimate>`, compiled: the
    estimate of contact ``rows`` (M,) at gains ``k`` (M,) (radius ``d`` (M,) or the bracket's).
    """
    return _evaluate(bracket, rows, k, d, False)


def bracket_certified(
    bracket: Bracket, rows: np.ndarray, k: FloatArray, d: FloatArray | None = None
) -> FloatArray:
    """:meth:`Bracket.certified <handctrl.gains.bracket.Bracket.certified>`, compiled
    (:func:`bracket_estimate`'s arguments).
    """
    return _evaluate(bracket, rows, k, d, True)
