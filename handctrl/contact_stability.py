r"""Contact stability under finger springs (paper §7): how stiff may the fingers be?

A disturbance of the object — a translation Δx and a rotation R about O — moves contact i by
:math:`\Delta x_i = (R - I)\rho_i + \Delta x` (eq. 77), the finger spring adds
:math:`-k_{pi}\Delta x_i` (eq. 61) to the constant planned force, and the friction cone turns with
the object, :math:`n_i \to R n_i` (eq. 76). The contact holds when (eq. 75)

.. math:: g_i = f_i - k_{pi}\big((R - I)\rho_i + \Delta x\big) \in \mathcal{C}(R n_i, \mu_i).

Exact reduction used here (scalar stiffness, ``k_pi = k_p w_i``). Write the cone through its dual
generators :math:`c(\varphi) = \mu n + e(\varphi)` (e a unit tangent): :math:`g \in \mathcal{C}(n)`
with distance at least s from its surface ⇔ :math:`c(\varphi)\cdot g \ge s\sqrt{1+\mu^2}` for all φ.
In the object frame (multiply by :math:`R^T`) the condition for all disturbances is, with
:math:`a = f_i + k_{pi}\rho_i`, :math:`b = k_{pi}\rho_i`:

.. math:: \psi_i(k_p) = \min_\varphi \Big[ \min_{v \in \mathrm{cap}(a,\theta)} c\cdot v - c\cdot b
   \Big]/\sqrt{1+\mu^2} - k_{pi} d \ \ge\ 0,

because the set :math:`\{R^T a\}` over rotations of angle ≤ θ about any axis through O is the
spherical cap of vectors of length |a| within angle θ of a, where the linear function c·v is least at
angle :math:`\min(\pi, \beta + \theta)` from c, β = ∠(a, c): the inner minimum is
:math:`|a||c|\cos(\min(\pi, \beta+\theta))`. (Planar: rotations about z and translations in the
plane; the cap becomes an arc with the same closed form in the plane.) For θ = 0 this is the exact
translational limit :math:`k_{pi} d \le (\mu f_n - |f_t|)/\sqrt{1+\mu^2}`.

Each bracket is concave in k_p (a minimum of affine functions), so :math:`\psi_i` is concave and the
admissible gains form the interval :math:`[0, \bar k_i]`. The limit is bisected on a fast estimate of
the minimum over φ (a grid refined by golden-section search), then **certified**: a two-level grid
over φ, each cell's value lowered by the bracket's Lipschitz constant times its half-width, gives
a lower bound of ψ. The constant is
:math:`(|a|\sin\min(\tfrac\pi2, \angle(a,n)+\theta) + |b_t| + [\text{planar}]\,k_{pi}d)/\sqrt{1+\mu^2}`
per radian (c(φ) moves in the tangent plane of n at unit speed and every rotated v is within θ of
a); spatially also :math:`(|a_t|/\sin\beta_{min} + |b_t|)/\sqrt{1+\mu^2}` with
:math:`\beta_{min} = |\angle(c, n) - \angle(a, n)|`, whichever is smaller; the gain is stepped down until that bound is non-negative. The result is sound (never above the
true limit) and tight to the certificate's resolution (typically < 1 %).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ._validation import FloatArray
from .geometry import _tangents_unchecked

__all__ = ["concave_root", "contact_limits", "disturbance_limits", "translational_limits"]

_ESTIMATE = 128  # φ samples of the fast estimate
_ZOOMS = 3  # local re-gridding rounds of the estimate
_ZOOM_POINTS = 17
_LEVEL1 = 256  # cells of the certificate's first level
_LEVEL2 = 32  # sub-cells of each cell that may hold the minimum
_SLACK = 1e-4  # cells within this fraction of |f| of the best sample are not refined


def translational_limits(forces: FloatArray, normals: FloatArray, mu: FloatArray,
                         w: FloatArray, disturbance: float) -> FloatArray:
    r"""Exact per-contact gain limits for translations only: (μ f_n − |f_t|)/(√(1+μ²) w_i d)."""
    fn = np.einsum("ij,ij->i", forces, normals)
    ft = np.linalg.norm(forces - fn[:, None] * normals, axis=1)
    margin = (mu * fn - ft) / np.sqrt(1.0 + mu * mu)
    with np.errstate(divide="ignore"):
        return np.where(disturbance > 0.0, margin / (w * disturbance), np.inf)


class _Contacts:
    """Per-contact data of the bracket, gathered by row (a row is a contact at one gain)."""

    def __init__(self, f: FloatArray, p: FloatArray, n: FloatArray, mu: FloatArray,
                 w: FloatArray, d: float, theta: float, planar: bool) -> None:
        self.f, self.p, self.n, self.mu, self.w = f, p, n, mu, w
        self.t1, self.t2 = _tangents_unchecked(n)
        self.d, self.theta, self.planar = d, theta, planar

    def bracket(self, rows: np.ndarray, k: FloatArray, phi: FloatArray,
                d: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        """Bracket value and Lipschitz constant [N/rad] at pairs (contact rows[j], k[j], phi[j]);
        ``d`` per pair overrides the translation radius."""
        dist = self.d if d is None else d
        kw = (k * self.w[rows])[:, None]
        p = self.p[rows]
        a = self.f[rows] + kw * p
        b = kw * p
        mu = self.mu[rows]
        c = (mu[:, None] * self.n[rows] + np.cos(phi)[:, None] * self.t1[rows]
             + np.sin(phi)[:, None] * self.t2[rows])  # |c| = √(1+μ²)
        root = np.sqrt(1.0 + mu * mu)
        cb = np.einsum("ij,ij->i", c, b)
        if self.planar:  # rotation about z: the in-plane angle of a grows by up to θ
            axy = np.sqrt(a[:, 0] ** 2 + a[:, 1] ** 2)
            cxy = np.sqrt(c[:, 0] ** 2 + c[:, 1] ** 2)
            cos_g = (c[:, 0] * a[:, 0] + c[:, 1] * a[:, 1]) / np.maximum(axy * cxy, 1e-300)
            gamma = np.arccos(np.clip(cos_g, -1.0, 1.0))
            worst = c[:, 2] * a[:, 2] + axy * cxy * np.cos(np.minimum(np.pi, gamma + self.theta))
            ball = dist * cxy  # translations in the plane: support of a disc
        else:
            an = np.sqrt(np.einsum("ij,ij->i", a, a))
            cos_b = np.einsum("ij,ij->i", c, a) / np.maximum(an * root, 1e-300)
            beta = np.arccos(np.clip(cos_b, -1.0, 1.0))
            worst = an * root * np.cos(np.minimum(np.pi, beta + self.theta))
            ball = dist * root
        kw1 = kw[:, 0]
        value = (worst - cb - kw1 * ball) / root
        # Lipschitz constant in φ: c moves in the tangent plane of n (|dc/dφ| = 1), every v of
        # the cap/arc is within θ of a, so |v_t| <= |a| sin(min(π/2, ∠(a, n) + θ)); −c·b varies
        # by |b_t|; the planar disc term by k w d.
        n = self.n[rows]
        norm_a = np.sqrt(np.einsum("ij,ij->i", a, a))
        a_n = np.einsum("ij,ij->i", a, n)
        angle_a = np.arctan2(np.sqrt(np.maximum(norm_a**2 - a_n**2, 0.0)), a_n)
        b_n = np.einsum("ij,ij->i", b, n)
        b_t = np.sqrt(np.maximum(np.einsum("ij,ij->i", b, b) - b_n**2, 0.0))
        lip = (norm_a * np.sin(np.minimum(np.pi / 2, angle_a + self.theta)) + b_t
               + (kw1 * dist if self.planar else 0.0)) / root
        if not self.planar:
            # also |d/dφ of |a| cos(β + θ)| <= |a_t| / sin β with β >= |∠(c, n) − ∠(a, n)| > 0
            gap = np.abs(np.arctan2(1.0, mu) - angle_a)
            a_t = norm_a * np.sin(angle_a)
            sharp = (a_t / np.maximum(np.sin(np.minimum(gap, np.pi / 2)), 1e-300) + b_t) / root
            lip = np.where(gap > 1e-6, np.minimum(lip, sharp), lip)
        return value, lip

    def estimate(self, idx: np.ndarray, k: FloatArray, d: FloatArray | None = None) -> FloatArray:
        """min over φ of the bracket: a grid, then two zooms around the best sample (an upper
        estimate; the certificate, not this, decides soundness)."""
        m = idx.size
        step = 2.0 * np.pi / _ESTIMATE
        centre = np.zeros(m)
        offsets = np.arange(_ESTIMATE) * step
        best = np.full(m, np.inf)
        for _ in range(1 + _ZOOMS):
            phi = centre[:, None] + offsets[None, :]
            val, _ = self.bracket(np.repeat(idx, offsets.size), np.repeat(k, offsets.size),
                                  phi.ravel(), None if d is None else np.repeat(d, offsets.size))
            val = val.reshape(m, offsets.size)
            j = np.argmin(val, axis=1)
            best = np.minimum(best, val[np.arange(m), j])
            centre = phi[np.arange(m), j]
            offsets = np.linspace(-step, step, _ZOOM_POINTS)
            step = 2.0 * step / (_ZOOM_POINTS - 1)
        return best

    def certified(self, idx: np.ndarray, k: FloatArray, d: FloatArray | None = None) -> FloatArray:
        """A lower bound of min over φ of the bracket (two-level Lipschitz grid)."""
        m = idx.size
        hw1 = np.pi / _LEVEL1
        centres = (np.arange(_LEVEL1) + 0.5) * 2.0 * hw1
        rows = np.repeat(np.arange(m), _LEVEL1)
        val, lip = self.bracket(idx[rows], k[rows], np.tile(centres, m),
                                None if d is None else d[rows])
        best = val.reshape(m, _LEVEL1).min(axis=1)
        lb1 = val - lip * hw1
        # refine only the cells whose bound is worse than the best sample by more than `slack`
        scale = np.sqrt(np.einsum("ij,ij->i", self.f[idx], self.f[idx])) / np.sqrt(
            1.0 + self.mu[idx] ** 2)
        keep = lb1 < (best - _SLACK * scale)[rows]
        bound = np.full(m, np.inf)
        np.minimum.at(bound, rows[~keep], lb1[~keep])
        if np.any(keep):
            hw2 = hw1 / _LEVEL2
            sub = (np.arange(_LEVEL2) + 0.5) * 2.0 * hw2 - hw1
            r2 = np.repeat(rows[keep], _LEVEL2)
            phi2 = (np.tile(centres, m)[keep][:, None] + sub[None, :]).ravel()
            v2, l2 = self.bracket(idx[r2], k[r2], phi2, None if d is None else d[r2])
            np.minimum.at(bound, r2, v2 - l2 * hw2)
        return bound


Evaluator = Callable[[np.ndarray, FloatArray], FloatArray]


def concave_root(estimate: Evaluator, certified: Evaluator, hi0: FloatArray
                 ) -> tuple[FloatArray, np.ndarray]:
    r"""Largest x >= 0 per row with ψ(x) >= 0, for ψ concave in x with ψ(0) >= 0.

    ``estimate(rows, x)`` is a fast estimate of ψ, ``certified(rows, x)`` a lower bound. The root of
    the estimate is bracketed by expansion from ``hi0`` and found by the Illinois method, then
    stepped down until the certified bound is non-negative, so the answer never exceeds the true
    root. Returns (roots, unbounded) — unbounded rows never turned negative (root = inf).
    """
    m = hi0.size
    rows = np.arange(m)
    lo = np.zeros(m)
    hi = np.maximum(hi0, 1e-12)
    active = np.ones(m, dtype=bool)
    for _ in range(60):  # expand until ψ < 0 (ψ concave: the root is then bracketed)
        if not active.any():
            break
        sel = rows[active]
        neg = estimate(sel, hi[sel]) < 0.0
        lo[sel[~neg]] = hi[sel[~neg]]
        hi[sel[~neg]] *= 4.0
        active[sel[neg]] = False
    unbounded = active
    f_lo = estimate(rows, lo)
    f_hi = estimate(rows, np.where(unbounded, lo, hi))
    side = np.zeros(m)
    for _ in range(60):  # Illinois (modified regula falsi): ψ(lo) >= 0 > ψ(hi)
        denom = np.where(f_lo - f_hi > 0, f_lo - f_hi, 1.0)
        mid = np.where(unbounded, lo, hi + f_hi * (hi - lo) / denom)
        mid = np.clip(mid, lo + 1e-3 * (hi - lo), hi - 1e-3 * (hi - lo))
        fm = estimate(rows, mid)
        good = fm >= 0.0
        lo, f_lo = np.where(good, mid, lo), np.where(good, fm, f_lo)
        hi, f_hi = np.where(good, hi, mid), np.where(good, f_hi, fm)
        f_hi = np.where(good & (side > 0), 0.5 * f_hi, f_hi)
        f_lo = np.where(~good & (side < 0), 0.5 * f_lo, f_lo)
        side = np.where(good, 1.0, -1.0)
        if np.all(unbounded | (hi - lo <= 1e-9 * hi)):
            break
    x = lo.copy()
    pending = ~unbounded
    for factor in (1.0, 1 - 1e-4, 1 - 1e-3, 1 - 3e-3, 1 - 1e-2, 1 - 3e-2, 0.9, 0.7, 0.5, 0.25,
                   0.1, 0.0):
        if not pending.any():
            break
        sel = rows[pending]
        trial = lo[sel] * factor
        ok = certified(sel, trial) >= 0.0
        x[sel[ok]] = trial[ok]
        pending[sel[ok]] = False
    x[pending] = 0.0
    return np.where(unbounded, np.inf, x), unbounded


def contact_limits(forces: FloatArray, points: FloatArray, normals: FloatArray, mu: FloatArray,
                   w: FloatArray, disturbance: float, rotation: float, planar: bool,
                   k_scale: float) -> tuple[FloatArray, FloatArray]:
    r"""Per-contact gain limits :math:`\bar k_i` for one simultaneous disturbance (module doc).

    Returns the certified limits (n,) [N/m] (0 when the rotation alone breaks the contact, inf
    when no finite gain breaks it) and the certified ψ_i(0) (n,) [N], the margin at zero gain.
    """
    data = _Contacts(forces, points, normals, mu, w, disturbance, rotation, planar)
    n_c = forces.shape[0]
    at_zero = data.certified(np.arange(n_c), np.zeros(n_c))
    limits = np.zeros(n_c)
    idx = np.flatnonzero(at_zero >= 0.0)
    if idx.size:
        limits[idx], _ = concave_root(lambda r, k: data.estimate(idx[r], k),
                                      lambda r, k: data.certified(idx[r], k),
                                      np.full(idx.size, k_scale))
    return limits, at_zero


def disturbance_limits(forces: FloatArray, points: FloatArray, normals: FloatArray,
                       mu: FloatArray, w: FloatArray, rotation: float, planar: bool,
                       kp: float) -> FloatArray:
    r"""Largest translation radius per contact [m] that keeps it stable at gain ``kp`` under the
    rotation (0 where the rotation alone breaks it). ψ is concave in d as well (the translation
    enters as −k_pi d times a support function); spatially the radius is exactly ψ(d = 0)/(k_pi).
    """
    data = _Contacts(forces, points, normals, mu, w, 0.0, rotation, planar)
    n_c = forces.shape[0]
    k = np.full(n_c, kp)
    at_zero = data.certified(np.arange(n_c), k)
    out = np.zeros(n_c)
    idx = np.flatnonzero(at_zero >= 0.0)
    if not planar:
        out[idx] = at_zero[idx] / (kp * w[idx])
        return out
    if idx.size:
        out[idx], _ = concave_root(lambda r, d: data.estimate(idx[r], k[idx[r]], d),
                                   lambda r, d: data.certified(idx[r], k[idx[r]], d),
                                   at_zero[idx] / (kp * w[idx]))
    return out
