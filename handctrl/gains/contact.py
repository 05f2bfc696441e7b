r"""Contact stability under finger springs (paper §7, eqs. 75–80): how stiff the fingers may be.

A disturbance of the object — a translation Δx and a rotation R about O — moves contact i by
:math:`\Delta x_i = (R - I)\rho_i + \Delta x` (eq. 77), the finger spring adds
:math:`-K_i\Delta x_i` (eq. 61) to the constant planned force, and the friction cone turns with
the object, :math:`n_i \to R n_i` (eq. 76). The contact holds when (eq. 75)

.. math:: g_i = f_i - K_i\big((R - I)\rho_i + \Delta x\big) \in \mathcal{C}(R n_i, \mu_i).

Write the cone through its dual generators :math:`c(\varphi) = \mu n + e(\varphi)` (e a unit
tangent, :func:`~handctrl.gains.bracket.cone_generators`): :math:`g \in \mathcal{C}(n)` with
distance at least s from its surface ⇔ :math:`c(\varphi)\cdot g \ge s\sqrt{1+\mu^2}` for all
φ. Every bound below is an intersection over φ (and over the disturbances) of conditions affine
in the gain, so the contact-stable gains of each contact form an interval :math:`[\underline k_i, \bar k_i]`.

**Translations only, scalar weights** (:func:`translational_limits`): the exact limit
:math:`k_{pi} d \le (\mu f_n - |f_t|)/\sqrt{1+\mu^2}`, the cone distance of f_i over w_i d; the
paper's closed forms (79) (sufficient, with 1 + μ) and (80) (necessary, with 1 − μ) bracket it
(:func:`paper_bounds_79_80`).

**Rotations, scalar weights** :math:`K_i = k_p w_i I` (:func:`certified_contact_limits`, exact
reduction, certified). In the object frame (multiply by :math:`R^T`) the condition for all
disturbances is, with :math:`a = f_i + k_{pi}\rho_i`, :math:`b = k_{pi}\rho_i`:

.. math:: \psi_i(k_p) = \min_\varphi \Big[ \min_{v \in \mathrm{cap}(a,\theta)} c\cdot v - c\cdot b
   \Big]/\sqrt{1+\mu^2} - k_{pi} d \ \ge\ 0,

because the set :math:`\{R^T a\}` over rotations of angle ≤ θ about any axis through O is the
spherical cap of vectors of length |a| within angle θ of a, where the linear function c·v is least at
angle :math:`\min(\pi, \beta + \theta)` from c, β = ∠(a, c): the inner minimum is
:math:`|a||c|\cos(\min(\pi, \beta+\theta))`. (Planar: rotations about z and translations in the
plane; the cap becomes an arc with the same closed form in the plane.) For θ = 0 this is the
translational limit above.

Each bracket is concave in k_p (a minimum of affine functions), so :math:`\psi_i` is concave and
the contact-stable gains form an interval: it starts at 0 for translations, but a rotation may need
a least stiffness (at zero gain the force stays put while its cone turns away). The ends are found
on a fast estimate of the minimum over φ (a grid with local zooms; expansion, then refining grids,
:func:`~handctrl.gains.bracket.concave_interval`), then **certified**: a branch-and-bound grid
over φ, each cell's value lowered by the bracket's Lipschitz constant times its half-width, gives
a lower bound of ψ, and each end is moved inward until that bound is non-negative. The constant is
:math:`(|a|\sin\min(\tfrac\pi2, \angle(a,n)+\theta) + |b_t| + [\text{planar}]\,k_{pi}d)/\sqrt{1+\mu^2}`
per radian (c(φ) moves in the tangent plane of n at unit speed and every rotated v is within θ of
a); spatially also :math:`(|a_t|/\sin\beta_{min} + |b_t|)/\sqrt{1+\mu^2}` with
:math:`\beta_{min} = |\angle(c, n) - \angle(a, n)|`, whichever is smaller. The result is sound
(never outside the true interval) and tight to the certificate's resolution (typically < 0.3 %).

**Translations only, stiffness matrices** :math:`K_i = k_p W_i` (:func:`matrix_translational_limits`,
exact): the ball |Δx| ≤ d maps to the ellipsoid :math:`\{-k_p W_i\Delta x\}` whose support along c is
:math:`k_p d|W_i^T c|`, so :math:`\bar k_i = \min_c (c\cdot f_i)/(d|W_i^T c|)`, minimised exactly over
the generator angle (the stationary points are the roots of a quartic, :func:`cone_support_ratio`).

**Rotations, stiffness matrices** (:func:`sampled_contact_limits`, sampled, not
certified). The translation ball maps to an ellipsoid and the rotational spring force
:math:`-k_p W_i (R - I)\rho_i` is no longer rotation invariant, so the worst case over rotations is
found by sampling rotation vectors (Fibonacci directions on shells up to the largest angle) and the
generators c(φ): contact i holds when, for every sample,

.. math:: (R c)\cdot\big(f_i - k_p W_i (R - I)\rho_i\big) - k_p d\,|W_i R c| \ge 0.

Each term is affine in k_p, so the admissible gains are again an interval, intersected exactly over
the samples; it may overestimate the true limit by the sampling resolution.

:func:`contact_limits` picks the right one of these; :func:`max_disturbance` turns the question
around: the largest translation a gain k_p ≥ k_min survives.
"""

from __future__ import annotations

import numpy as np

from handctrl._validation import FloatArray
from handctrl.gains.bracket import Bracket, Evaluator, concave_interval, cone_generators
from handctrl.planning.grasp import Grasp
from handctrl.planning.options import use_compiled
from handctrl.theory.friction import cone_distance, normal_parts
from handctrl.theory.spatial import rotation_matrix, tangents

__all__ = [
    "certified_contact_limits",
    "cone_support_ratio",
    "contact_limits",
    "matrix_translational_limits",
    "max_disturbance",
    "paper_bounds_79_80",
    "sampled_contact_limits",
    "sampled_max_disturbance",
    "translational_limits",
]

# the sampled limits (stiffness matrices)
_DIRECTIONS = 96  # rotation axes (Fibonacci sphere)
_SHELLS = (0.25, 0.5, 0.75, 1.0)  # rotation angles, as fractions of the largest
_PLANAR_ANGLES = 41  # rotation angles about z in [−θ, θ]
_PHI = 72  # cone generators


def translational_limits(
    forces: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    w: FloatArray,
    disturbance: float,
    cone_margins: FloatArray | None = None,
) -> FloatArray:
    r"""Per-contact gain limits (n,) [N/m] for translations |Δx| ≤ d alone:
    :math:`\bar k_i = (\mu f_n - |f_t|)/(\sqrt{1+\mu^2}\,w_i d)`, the cone distance over w_i d.

    Exact for scalar weights w_i (n,); inf for d = 0. ``cone_margins``: the cone distances of the
    forces (:func:`~handctrl.theory.friction.cone_distance`), if already known.
    """
    if disturbance <= 0.0:
        return np.full(len(forces), np.inf)
    if cone_margins is None:
        cone_margins = cone_distance(*normal_parts(forces, normals), mu)
    with np.errstate(over="ignore"):  # a subnormal d: the limit exceeds float64, i.e. inf
        out: FloatArray = np.maximum(cone_margins, 0.0) / w / disturbance  # on the surface: 0
    return out


def _ratio(
    f0: FloatArray, f1: FloatArray, f2: FloatArray, dots: tuple[FloatArray, ...], phi: FloatArray
) -> FloatArray:
    """h(φ) = max(c·f, 0)/|Eᵀc| at angles ``phi`` (n, P) (inf where Eᵀc = 0), from the dot
    products (a·a, b·b, e·e, a·b, a·e, b·e) (n,) of Eᵀc = a + b cos φ + e sin φ.
    """
    aa, bb, ee, ab, ae, be = (x[:, None] for x in dots)
    cos, sin = np.cos(phi), np.sin(phi)
    num = f0[:, None] + f1[:, None] * cos + f2[:, None] * sin
    den2 = aa + cos * (2.0 * ab + bb * cos + 2.0 * be * sin) + sin * (2.0 * ae + ee * sin)
    with np.errstate(divide="ignore", invalid="ignore"):
        out: FloatArray = np.where(den2 > 0.0, np.maximum(num, 0.0) / np.sqrt(den2), np.inf)
    return out


def cone_support_ratio(
    forces: FloatArray, normals: FloatArray, mu: FloatArray, E: FloatArray
) -> tuple[FloatArray, FloatArray]:
    r"""The exact :math:`\min_\varphi\, c(\varphi)\cdot f_i / |E_i^T c(\varphi)|` per contact
    (n,), and the minimising generator angle φ (n,) (in the frame of
    :func:`~handctrl.theory.spatial.tangents`).

    A force :math:`f_i + E_i u` stays in its cone for every |u| <= s iff
    :math:`c\cdot f_i - s|E_i^T c| \ge 0` for all generators c (the support function of the
    ellipsoid :math:`\{E_i u\}`), so this ratio is the largest such s. With :math:`E_i = W_i`
    (a spring :math:`-k_p W_i\Delta x`) it is :math:`k_p d` at the exact translational limit;
    ``E`` (n, 3, m) (m = 2: in-plane translations).

    Exact minimisation over the generator angle: with t = tan(φ/2) the numerator is
    :math:`\nu(t)/(1+t^2)`, ν quadratic, and :math:`|E^T c|^2 = |P(t)|^2/(1+t^2)^2` with the
    vector quadratic :math:`P(t) = (a - b)t^2 + 2e\,t + (a + b)`,
    :math:`a = \mu E^T n, b = E^T t_1, e = E^T t_2`. The ratio :math:`\nu/|P|` is stationary
    where :math:`\nu'|P|^2 - \nu\,P\cdot P' = 0`, a quartic (the t⁵ terms cancel); its real roots
    (companion-matrix eigenvalues, all contacts at once), φ = π (t = ∞) and a coarse grid (for a
    constant ratio, where the quartic vanishes) are the candidates, and the least value is
    returned, lowered by 1e-12 relative: never above the exact minimum. A zero column space
    (:math:`E^T c = 0` for every c) gives inf.
    """
    t1, t2 = tangents(normals)
    frame = np.stack([normals, t1, t2], axis=2)  # (n, 3, 3): columns n, t1, t2
    fn, f1, f2 = np.einsum("ij,ijk->ki", forces, frame)
    Ec = np.swapaxes(E, 1, 2) @ frame  # (n, m, 3): Eᵀn, Eᵀt1, Eᵀt2
    a, b, e = mu[:, None] * Ec[:, :, 0], Ec[:, :, 1], Ec[:, :, 2]
    dots = (
        (a * a).sum(1), (b * b).sum(1), (e * e).sum(1), (a * b).sum(1), (a * e).sum(1),
        (b * e).sum(1),
    )  # fmt: skip
    f0 = mu * fn
    n_c = forces.shape[0]
    # the quartic in t = tan((φ − α)/2) for a few origins α of the angle (all at once); the one
    # with the largest leading coefficient (no root near t = ∞) is solved
    q = _stationary_quartic(f0, f1, f2, dots)  # (O, n, 5)
    rel = np.abs(q[..., 0]) / np.maximum(np.abs(q).max(axis=-1), 1e-300)  # (O, n)
    pick = np.argmax(rel, axis=0)
    rows = np.arange(n_c)
    best, best_rel, best_alpha = q[pick, rows], rel[pick, rows], _ORIGINS[pick]
    cands = [np.full((n_c, 1), np.pi), _COARSE[None, :] + np.zeros((n_c, 1))]
    ok = best_rel > 1e-10  # else the quartic vanishes: a constant ratio, the grid decides
    if np.any(ok):
        comp = np.zeros((n_c, 4, 4))
        comp[:, 0, :] = -best[:, 1:] / np.where(ok, best[:, 0], 1.0)[:, None]
        comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1.0
        roots = np.linalg.eigvals(comp)
        real = ok[:, None] & (np.abs(roots.imag) <= 1e-6 * (1.0 + np.abs(roots.real)))
        cands.append(np.where(real, best_alpha[:, None] + 2.0 * np.arctan(roots.real), np.pi))
    phi = np.concatenate(cands, axis=1)
    vals = _ratio(f0, f1, f2, dots, phi)
    j = np.argmin(vals, axis=1)
    out: FloatArray = vals[rows, j] * (1.0 - 1e-12)
    return out, phi[rows, j]


#: Origins of the generator angle tried by :func:`cone_support_ratio` (a quartic whose leading
#: coefficient vanishes at one of them has a stationary point there, not at the others).
_ORIGINS = np.array([0.0, 0.9, 2.1])
_COARSE = np.linspace(-np.pi, np.pi, 8, endpoint=False)


def _stationary_quartic(
    f0: FloatArray, f1: FloatArray, f2: FloatArray, dots: tuple[FloatArray, ...]
) -> FloatArray:
    r"""Coefficients (O, n, 5) (t⁴ … t⁰) of :math:`\nu'|P|^2 - \nu\,P\cdot P'`
    (:func:`cone_support_ratio`; the t⁵ terms cancel) with t = tan((φ − α)/2) for each origin α
    of :data:`_ORIGINS`, written out from the dot products of a, b, e (the rotated b, e by the
    rotation formulas, so no vector is formed).
    """
    aa, bb, ee, ab, ae, be = dots
    c, s = np.cos(_ORIGINS)[:, None], np.sin(_ORIGINS)[:, None]  # (O, 1)
    g1, g2 = c * f1 + s * f2, -s * f1 + c * f2  # the force in the turned tangent frame
    B = c * c * bb + 2.0 * c * s * be + s * s * ee  # |b'|², b' = c b + s e
    E = s * s * bb - 2.0 * c * s * be + c * c * ee  # |e'|², e' = −s b + c e
    Z = -c * s * bb + (c * c - s * s) * be + c * s * ee  # b'·e'
    X, Y = c * ab + s * ae, -s * ab + c * ae  # a·b', a·e'
    # α = a − b', β = 2e', γ = a + b'
    a_a, a_b, a_g = aa - 2.0 * X + B, 2.0 * (Y - Z), aa - B
    b_b, b_g, g_g = 4.0 * E, 2.0 * (Y + Z), aa + 2.0 * X + B
    n2, n1, n0 = f0 - g1, 2.0 * g2, f0 + g1  # ν = n2 t² + n1 t + n0
    q4, q3, q2, q1, q0 = a_a, 2.0 * a_b, b_b + 2.0 * a_g, 2.0 * b_g, g_g  # |P|²
    r3, r2, r1, r0 = 2.0 * a_a, 3.0 * a_b, b_b + 2.0 * a_g, b_g  # P·P'
    return np.stack(
        [
            2.0 * n2 * q3 + n1 * q4 - (n2 * r2 + n1 * r3),
            2.0 * n2 * q2 + n1 * q3 - (n2 * r1 + n1 * r2 + n0 * r3),
            2.0 * n2 * q1 + n1 * q2 - (n2 * r0 + n1 * r1 + n0 * r2),
            2.0 * n2 * q0 + n1 * q1 - (n1 * r0 + n0 * r1),
            n1 * q0 - n0 * r0,
        ],
        axis=-1,
    )


def matrix_translational_limits(
    forces: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    W: FloatArray,
    disturbance: float,
    planar: bool = False,
) -> FloatArray:
    r"""Exact per-contact gain limits (n,) [N/m] for translations |Δx| <= d alone and stiffness
    matrices :math:`K_i = k_p W_i` (``W`` (n, 3, 3)):
    :math:`\bar k_i = \min_c (c\cdot f_i)/(d\,|W_i^T c|)` over the cone's generators c
    (:func:`cone_support_ratio`); in the plane the translations are in the xy plane. inf for d = 0.
    """
    if disturbance <= 0.0:
        return np.full(len(forces), np.inf)
    E = W[:, :, :2] if planar else W
    ratio, _ = cone_support_ratio(forces, normals, mu, E)
    out: FloatArray = ratio / disturbance
    return out


def paper_bounds_79_80(
    forces: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    w: FloatArray,
    disturbance: float,
    parts: tuple[FloatArray, FloatArray] | None = None,
) -> tuple[float, float]:
    r"""The paper's translational upper bounds of the gain [N/m]: (sufficient (79), necessary (80)).

    Eq. 79: every contact holds for all :math:`|\Delta x| \le d` if
    :math:`k_{pi} \le (\mu f_n - |f_t|)/((1+\mu)\,d)`; eq. 80: some contact slips for some
    :math:`|\Delta x| \le d` if :math:`k_{pi} > (\mu f_n + |f_t|)/((1-\mu)\,d)`. With
    :math:`k_{pi} = k_p w_i` the bounds on k_p are the least over the contacts. They bracket the
    exact limit of :func:`translational_limits`; (80) is inf when every μ ≥ 1, and both are inf
    for d = 0. ``parts``: (f_n, |f_t|) of the forces if already known.
    """
    if disturbance <= 0.0:
        return np.inf, np.inf
    fn, ft = normal_parts(forces, normals) if parts is None else parts
    sufficient = float(np.min((mu * fn - ft) / ((1.0 + mu) * w * disturbance)))
    below = mu < 1.0
    necessary = (
        float(np.min((mu * fn + ft)[below] / ((1.0 - mu[below]) * w[below] * disturbance)))
        if below.any()
        else np.inf
    )
    return sufficient, necessary


def certified_contact_limits(
    forces: FloatArray,
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    w: FloatArray,
    disturbance: float,
    rotation: float,
    planar: bool,
    k_scale: float,
) -> tuple[FloatArray, FloatArray]:
    r"""Per-contact intervals of contact-stable gains :math:`[\underline k_i, \bar k_i]` for
    scalar weights :math:`k_{pi} = k_p w_i` and one simultaneous disturbance (translation
    |Δx| ≤ ``disturbance``, rotation ≤ ``rotation``; module doc), certified.

    Without rotation the lower end is 0; with rotation a contact may need a least stiffness, since
    at zero gain the force stays put while its cone turns away. ``k_scale`` is a typical gain
    [N/m] (where the search starts). Returns (lower (n,), upper (n,)) [N/m], certified inside the
    true intervals; an empty interval is (inf, 0).
    """
    bracket = Bracket(forces, points, normals, mu, w, disturbance, rotation, planar)
    if use_compiled():  # the same algorithm, one compiled call
        from handctrl.gains.compiled_bracket import certified_limits

        return certified_limits(bracket, k_scale)
    n_c = forces.shape[0]
    at_zero = bracket.certified(np.arange(n_c), np.zeros(n_c))
    return concave_interval(bracket.estimate, bracket.certified, np.full(n_c, k_scale), at_zero)


def _evaluators(bracket: Bracket) -> tuple[Evaluator, Evaluator]:
    """The bracket's (estimate, certified), compiled when the planning path is
    (:func:`~handctrl.planning.options.use_compiled`).
    """
    if not use_compiled():
        return bracket.estimate, bracket.certified
    from handctrl.gains.compiled_bracket import bracket_certified, bracket_estimate

    def estimate(rows: np.ndarray, k: FloatArray) -> FloatArray:
        return bracket_estimate(bracket, rows, k)

    def certified(rows: np.ndarray, k: FloatArray) -> FloatArray:
        return bracket_certified(bracket, rows, k)

    return estimate, certified


def _sampled_rotations(theta: float, planar: bool) -> FloatArray:
    """Rotation matrices (R, 3, 3) sampling angles up to θ (about z only when planar)."""
    if theta == 0.0:
        return np.eye(3)[None]
    if planar:
        angles = np.linspace(-theta, theta, _PLANAR_ANGLES)
        return rotation_matrix(angles[:, None] * np.array([0.0, 0.0, 1.0]))
    k = np.arange(_DIRECTIONS) + 0.5
    z = 1 - 2 * k / _DIRECTIONS
    r = np.sqrt(1 - z * z)
    phi = np.pi * (1 + 5**0.5) * k
    axes = np.stack([r * np.cos(phi), r * np.sin(phi), z], 1)
    vectors = np.concatenate([np.zeros((1, 3)), *(shell * theta * axes for shell in _SHELLS)])
    return rotation_matrix(vectors)


def _sampled_conditions(
    forces: FloatArray,
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    W: FloatArray,
    rotation: float,
    planar: bool,
) -> list[tuple[FloatArray, FloatArray, FloatArray]]:
    r"""Per contact, the sampled conditions ``base + k·turn − k·d·ball >= 0`` of the module doc
    (stiffness matrices): for each sample of rotation R and generator c, base = (Rc)·f_i,
    turn = −(Rc)·W_i(R − I)ρ_i and ball = |W_i R c| (in the plane: its xy part), all (S,).
    """
    R = _sampled_rotations(rotation, planar)
    t1, t2 = tangents(normals)
    phi = 2 * np.pi * np.arange(_PHI) / _PHI
    cos, sin = np.cos(phi), np.sin(phi)
    out = []
    for i in range(len(forces)):
        c = np.stack(cone_generators(mu[i], normals[i], t1[i], t2[i], cos, sin), axis=-1)  # (P, 3)
        Rc = np.einsum("rab,pb->rpa", R, c)  # (R, P, 3)
        base = np.einsum("rpa,a->rp", Rc, forces[i]).ravel()
        moved = np.einsum("ab,rbc,c->ra", W[i], R - np.eye(3), points[i])  # W (R − I) ρ
        turn = -np.einsum("rpa,ra->rp", Rc, moved).ravel()
        support = Rc @ W[i]  # the translation's support: d |W R c| (in the plane: its xy part)
        ball = np.linalg.norm(support[..., :2] if planar else support, axis=-1).ravel()
        out.append((base, turn, ball))
    return out


def sampled_contact_limits(
    forces: FloatArray,
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    W: FloatArray,
    disturbance: float,
    rotation: float,
    planar: bool,
) -> tuple[FloatArray, FloatArray]:
    r"""Per-contact intervals [lower, upper] (n,), (n,) [N/m] of contact-stable gains for
    stiffness matrices :math:`K_i = k_p W_i` (``W`` (n, 3, 3)) under a rotation, sampled (module
    doc; not certified: it may exceed the true limit by the sampling resolution).

    Each sample of rotation and cone generator gives an affine condition base + k·slope >= 0;
    their intersection over the samples is the interval (empty: (inf, 0)).
    """
    n_c = len(forces)
    lo = np.zeros(n_c)
    hi = np.full(n_c, np.inf)
    terms = _sampled_conditions(forces, points, normals, mu, W, rotation, planar)
    for i, (base, turn, ball) in enumerate(terms):
        slope = turn - disturbance * ball
        if np.any((base < 0) & (slope <= 0)):
            lo[i], hi[i] = np.inf, 0.0
            continue
        dec = slope < 0
        if np.any(dec):
            hi[i] = float(np.min(base[dec] / -slope[dec]))
        inc = (slope > 0) & (base < 0)
        if np.any(inc):
            lo[i] = float(np.max(-base[inc] / slope[inc]))
        if lo[i] > hi[i]:
            lo[i], hi[i] = np.inf, 0.0
    return lo, hi


def sampled_max_disturbance(
    forces: FloatArray,
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    W: FloatArray,
    rotation: float,
    planar: bool,
    k_min: float,
    k_scale: float,
) -> tuple[float, float]:
    r"""The largest translation radius d [m] for which some gain k >= ``k_min`` satisfies every
    sampled condition of :func:`sampled_contact_limits` (stiffness matrices under a rotation), and
    that gain [N/m]: :math:`d(k) = \min_s (\mathrm{base}_s + k\,\mathrm{turn}_s)/(k\,\mathrm{ball}_s)`
    is maximised over log k by zooming grids. Sampled like the upper bound it matches.
    """
    terms = _sampled_conditions(forces, points, normals, mu, W, rotation, planar)
    base = np.concatenate([t[0] for t in terms])
    turn = np.concatenate([t[1] for t in terms])
    ball = np.concatenate([t[2] for t in terms])

    def radius(ks: FloatArray) -> FloatArray:
        held = base[None, :] + ks[:, None] * turn[None, :]  # (K, S)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(ball > 0.0, held / (ks[:, None] * ball[None, :]), np.inf)
        r = np.where((ball <= 0.0) & (held < 0.0), -np.inf, r)
        out: FloatArray = r.min(axis=1)
        return out

    k_lo = k_min if k_min > 0.0 else 1e-6 * k_scale
    lo, hi = np.log(k_lo), np.log(max(k_lo, k_scale) * 1e4)
    best_k, best_r = k_lo, float(radius(np.array([k_lo]))[0])
    for _ in range(4):  # log-grids, each zooming on the best point
        grid = np.linspace(lo, hi, 25)
        r = radius(np.exp(grid))
        j = int(np.argmax(r))
        if r[j] > best_r:
            best_k, best_r = float(np.exp(grid[j])), float(r[j])
        lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    return max(best_r, 0.0), best_k


def contact_limits(
    grasp: Grasp,
    forces: FloatArray,
    w: FloatArray,
    disturbance: float,
    rotation: float,
    planar: bool,
    k_scale: float,
    cone_margins: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    r"""Per-contact intervals (lower (n,), upper (n,)) [N/m] of contact-stable gains of the grasp
    with the planned ``forces`` (n, 3) [N] for one simultaneous disturbance, by the method that
    fits: none without a disturbance ([0, inf)), :func:`translational_limits` for translations
    with scalar weights ``w`` (n,), :func:`certified_contact_limits` for rotations with scalar
    weights, :func:`matrix_translational_limits` (exact) for translations with stiffness matrices
    ``w`` (n, 3, 3), and :func:`sampled_contact_limits` for matrices under a rotation.
    """
    p, nrm, mu = grasp.points, grasp.normals, grasp.mu
    n_c = forces.shape[0]
    if disturbance == 0.0 and rotation == 0.0:
        return np.zeros(n_c), np.full(n_c, np.inf)
    if w.ndim == 1 and rotation == 0.0:
        return np.zeros(n_c), translational_limits(forces, nrm, mu, w, disturbance, cone_margins)
    if w.ndim == 1:
        return certified_contact_limits(
            forces, p, nrm, mu, w, disturbance, rotation, planar, k_scale
        )
    if rotation == 0.0:
        return np.zeros(n_c), matrix_translational_limits(forces, nrm, mu, w, disturbance, planar)
    return sampled_contact_limits(forces, p, nrm, mu, w, disturbance, rotation, planar)


def max_disturbance(
    forces: FloatArray,
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    w: FloatArray,
    rotation: float,
    planar: bool,
    k_min: float,
    k_scale: float,
) -> tuple[float, float]:
    r"""The largest translation radius d [m] for which some gain k >= ``k_min`` keeps every
    contact stable under the rotation, and that gain [N/m] (weights ``w`` (n,) or (n, 3, 3)).

    Without rotation a stiffer finger only shrinks the radius, so it is the closed form
    :math:`\min_i \mathrm{dist}_i / (w_i k_{min})` at k = k_min (the cone distance of
    :func:`translational_limits`; inf for k_min = 0). With rotation the translation enters each
    bracket as :math:`-k_{pi} d` (times a support function <= √(1+μ²) in the plane, which is used
    as a sound bound), so contact i tolerates :math:`d_i(k) = \psi_i(k; d=0)/(k w_i)`; min_i d_i(k)
    is quasi-concave in k and is maximised by golden-section search on log k (estimates), then
    certified at the optimum. Stiffness matrices ``w`` (n, 3, 3): without rotation the exact
    :math:`\min_i \min_c (c\cdot f_i)/(k_{min}|W_i c|)` (:func:`cone_support_ratio`), with a
    rotation :func:`sampled_max_disturbance`.
    """
    if rotation == 0.0:
        if k_min <= 0.0:
            return np.inf, 0.0
        if w.ndim == 3:
            ratio, _ = cone_support_ratio(forces, normals, mu, w[:, :, :2] if planar else w)
            return float(np.min(ratio) / k_min), k_min
        cone_margins = np.maximum(cone_distance(*normal_parts(forces, normals), mu), 0.0)
        return float(np.min(cone_margins / (w * k_min))), k_min
    if w.ndim == 3:
        return sampled_max_disturbance(
            forces, points, normals, mu, w, rotation, planar, k_min, k_scale
        )
    estimate, certified = _evaluators(
        Bracket(forces, points, normals, mu, w, 0.0, rotation, planar)
    )
    n_c = forces.shape[0]
    every = np.arange(n_c)

    def radius(ks: FloatArray, cert: bool = False) -> FloatArray:
        """Min over contacts of ψ_i(k; 0)/(k w_i) for each gain in ``ks`` (one vectorised call)."""
        rows = np.tile(every, ks.size)
        kk = np.repeat(ks, n_c)
        psi = certified(rows, kk) if cert else estimate(rows, kk)
        return (psi / (kk * w[rows])).reshape(ks.size, n_c).min(axis=1)

    if k_min <= 0.0:
        zero = certified(every, np.zeros(n_c))
        if np.all(zero >= 0.0):
            return np.inf, 0.0
        k_min = 1e-6 * k_scale
    lo, hi = np.log(k_min), np.log(max(k_min, k_scale) * 1e4)
    for _ in range(3):  # log-grids, each zooming on the best point (quasi-concave: unimodal)
        grid = np.linspace(lo, hi, 25)
        j = int(np.argmax(radius(np.exp(grid))))
        lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    k_best = float(np.exp(0.5 * (lo + hi)))
    cert = radius(np.array([k_best, k_min]), cert=True)
    j = int(np.argmax(cert))
    return max(float(cert[j]), 0.0), (k_best, k_min)[j]
