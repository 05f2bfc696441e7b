r"""The exact cone support ratio of :func:`~handctrl.gains.contact.cone_support_ratio`, compiled
(Numba, extra ``fast``): :math:`\min_\varphi\, c(\varphi)\cdot f_i / |E_i^T c(\varphi)|` per
contact, the hot call of the rolling model's contact limits
(:func:`~handctrl.gains.rolling_bounds.rolling_contact_limits` evaluates it at every step of its
root searches, a few contacts at a time: the numpy path is all call overhead).

Each function is a line-by-line transliteration of its home, named beside it:
:func:`~handctrl.theory.spatial.tangents`, ``contact._stationary_quartic`` (the quartic in
t = tan((φ − α)/2) of the stationary points, for the origins α of ``contact._ORIGINS``),
``contact._ratio`` and :func:`~handctrl.gains.contact.cone_support_ratio` (the candidates φ = π,
the coarse grid ``contact._COARSE`` and the quartic's real roots; the least value lowered by
1e-12 relative). One step differs in method, not in result: the quartic's roots are found by the
Aberth–Ehrlich iteration on the monic quartic instead of the eigenvalues of its companion matrix
(a LAPACK call per contact costs more than the whole ratio), both to rounding; a root is real by
the same test. ``tests/gains/test_compiled_cone.py`` compares the two paths. Importing this module
imports Numba (``import handctrl`` never does); it is compiled once per machine (``cache=True``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from handctrl._validation import FloatArray
from handctrl.gains.contact import _COARSE, _ORIGINS

__all__ = ["cone_support_ratio"]


@njit(cache=True)
def _quartic_roots(c: FloatArray, out: np.ndarray) -> None:
    """The four complex roots ``out`` (4,) of c[0] t⁴ + … + c[4] (c[0] != 0): Aberth–Ehrlich
    (simultaneous Newton steps with the other roots deflated), Gauss–Seidel order, from a
    circle of the roots' geometric mean radius.
    """
    a1, a2, a3, a4 = c[1] / c[0], c[2] / c[0], c[3] / c[0], c[4] / c[0]
    r = abs(a4) ** 0.25
    if not r > 0.0 or not math.isfinite(r):
        r = max(abs(a1), abs(a2) ** 0.5, abs(a3) ** (1.0 / 3.0), 1.0)
    for k in range(4):
        ang = 0.4 + 0.5 * math.pi * k
        out[k] = r * complex(math.cos(ang), math.sin(ang))
    for _ in range(200):
        big = 0.0
        for k in range(4):
            z = out[k]
            p = (((z + a1) * z + a2) * z + a3) * z + a4
            dp = ((4.0 * z + 3.0 * a1) * z + 2.0 * a2) * z + a3
            if p == 0:
                continue
            if dp == 0:
                out[k] = z + 1e-8 * (1.0 + abs(z))
                big = 1.0
                continue
            ratio = p / dp
            s = 0j
            for j in range(4):
                if j != k:
                    s += 1.0 / (z - out[j])
            w = ratio / (1.0 - ratio * s)
            out[k] = z - w
            rel = abs(w) / (abs(out[k]) + 1e-300)
            if rel > big:
                big = rel
        if big <= 1e-15:
            break


@njit(cache=True)
def _ratio(
    f0: float, f1: float, f2: float, dots: FloatArray, phi: float
) -> float:  # contact._ratio
    aa, bb, ee, ab, ae, be = dots[0], dots[1], dots[2], dots[3], dots[4], dots[5]
    cos, sin = math.cos(phi), math.sin(phi)
    num = f0 + f1 * cos + f2 * sin
    den2 = aa + cos * (2.0 * ab + bb * cos + 2.0 * be * sin) + sin * (2.0 * ae + ee * sin)
    if den2 > 0.0:
        return max(num, 0.0) / math.sqrt(den2)
    return math.inf


@njit(cache=True)
def _quartic(
    f0: float, f1: float, f2: float, dots: FloatArray, alpha: float, q: FloatArray
) -> None:  # contact._stationary_quartic, one origin α
    aa, bb, ee, ab, ae, be = dots[0], dots[1], dots[2], dots[3], dots[4], dots[5]
    c, s = math.cos(alpha), math.sin(alpha)
    g1, g2 = c * f1 + s * f2, -s * f1 + c * f2
    B = c * c * bb + 2.0 * c * s * be + s * s * ee
    E = s * s * bb - 2.0 * c * s * be + c * c * ee
    Z = -c * s * bb + (c * c - s * s) * be + c * s * ee
    X, Y = c * ab + s * ae, -s * ab + c * ae
    a_a, a_b, a_g = aa - 2.0 * X + B, 2.0 * (Y - Z), aa - B
    b_b, b_g, g_g = 4.0 * E, 2.0 * (Y + Z), aa + 2.0 * X + B
    n2, n1, n0 = f0 - g1, 2.0 * g2, f0 + g1
    q4, q3, q2, q1, q0 = a_a, 2.0 * a_b, b_b + 2.0 * a_g, 2.0 * b_g, g_g
    r3, r2, r1, r0 = 2.0 * a_a, 3.0 * a_b, b_b + 2.0 * a_g, b_g
    q[0] = 2.0 * n2 * q3 + n1 * q4 - (n2 * r2 + n1 * r3)
    q[1] = 2.0 * n2 * q2 + n1 * q3 - (n2 * r1 + n1 * r2 + n0 * r3)
    q[2] = 2.0 * n2 * q1 + n1 * q2 - (n2 * r0 + n1 * r1 + n0 * r2)
    q[3] = 2.0 * n2 * q0 + n1 * q1 - (n1 * r0 + n0 * r1)
    q[4] = n1 * q0 - n0 * r0


@njit(cache=True)
def _support_ratio(
    forces: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    E: FloatArray,
    origins: FloatArray,
    coarse: FloatArray,
    out: FloatArray,
    angle: FloatArray,
) -> None:  # contact.cone_support_ratio, one contact per row
    m = E.shape[2]
    dots = np.empty(6)
    q = np.empty(5)
    best = np.empty(5)
    roots = np.empty(4, np.complex128)
    nf = forces.shape[0]
    for row in range(E.shape[0]):
        i = row % nf  # the contact of the row (rows: the leading axes, then the contacts)
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        sign = 1.0 if nz >= 0.0 else -1.0  # spatial.tangents
        a = -1.0 / (sign + nz)
        b = nx * ny * a
        t1 = (1.0 + sign * nx * nx * a, sign * b, -sign * nx)
        t2 = (b, sign + ny * ny * a, -ny)
        fx, fy, fz = forces[i, 0], forces[i, 1], forces[i, 2]
        fn = fx * nx + fy * ny + fz * nz
        f1 = fx * t1[0] + fy * t1[1] + fz * t1[2]
        f2 = fx * t2[0] + fy * t2[1] + fz * t2[2]
        dots[:] = 0.0
        for k in range(m):
            ek = mu[i] * (E[row, 0, k] * nx + E[row, 1, k] * ny + E[row, 2, k] * nz)
            bk = E[row, 0, k] * t1[0] + E[row, 1, k] * t1[1] + E[row, 2, k] * t1[2]
            tk = E[row, 0, k] * t2[0] + E[row, 1, k] * t2[1] + E[row, 2, k] * t2[2]
            dots[0] += ek * ek
            dots[1] += bk * bk
            dots[2] += tk * tk
            dots[3] += ek * bk
            dots[4] += ek * tk
            dots[5] += bk * tk
        f0 = mu[i] * fn
        best_rel, best_alpha = -1.0, 0.0
        for o in range(origins.size):
            _quartic(f0, f1, f2, dots, origins[o], q)
            top = 0.0
            for j in range(5):
                top = max(top, abs(q[j]))
            rel = abs(q[0]) / max(top, 1e-300)
            if rel > best_rel:  # the first of equals, as argmax
                best_rel, best_alpha = rel, origins[o]
                best[:] = q
        val, phi = _ratio(f0, f1, f2, dots, math.pi), math.pi
        for j in range(coarse.size):
            v = _ratio(f0, f1, f2, dots, coarse[j])
            if v < val:
                val, phi = v, coarse[j]
        if best_rel > 1e-10:
            _quartic_roots(best, roots)
            for j in range(4):
                z = roots[j]
                cand = math.pi
                if abs(z.imag) <= 1e-6 * (1.0 + abs(z.real)):
                    cand = best_alpha + 2.0 * math.atan(z.real)
                v = _ratio(f0, f1, f2, dots, cand)
                if v < val:
                    val, phi = v, cand
        out[row] = val * (1.0 - 1e-12)
        angle[row] = phi


def cone_support_ratio(
    forces: FloatArray, normals: FloatArray, mu: FloatArray, E: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """:func:`~handctrl.gains.contact.cone_support_ratio` compiled (module doc): the ratio and
    the minimising generator angle (..., n) for forces, normals (n, 3), μ (n,) and E
    (..., n, 3, m) (leading axes: the same contacts at other maps, e.g. other gains).
    """
    lead = E.shape[:-2]
    out, angle = np.empty(lead), np.empty(lead)
    _support_ratio(
        np.ascontiguousarray(forces, dtype=np.float64),
        np.ascontiguousarray(normals, dtype=np.float64),
        np.ascontiguousarray(mu, dtype=np.float64),
        np.ascontiguousarray(E, dtype=np.float64).reshape(-1, 3, E.shape[-1]),
        _ORIGINS,
        _COARSE,
        out.reshape(-1),
        angle.reshape(-1),
    )
    return out, angle
