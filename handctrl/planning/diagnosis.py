r"""Why a grasp has no admissible forces: which limit binds, and by how much — in the TRUE cones.

Computed on demand (:attr:`~handctrl.ForcePlan.diagnosis`), from the plan's stored problem. Each
limit is relaxed in turn — friction (μ → ∞), the torsion limit of soft contacts (γ → ∞), the
upper bound f_max (→ ∞), the grip f_min (→ 0) — and feasibility decided again; a limit whose
relaxation alone restores feasibility *binds*, and bisection finds how much of it is needed (the
least μ at every contact, the least γ at every soft contact, the least f_max). Every feasibility
test is the planner's own verdict for the true Coulomb cones
(:func:`~handctrl.planning.kernel.admissible`: inner pyramids, confirmed by outer ones, refined
where they disagree), so "needs μ ≥ 1.01" means it. If no relaxation helps, the wrench itself is
out of reach of these contacts. The plan also carries the least-violating forces, the solution of

.. math:: \min_f \tfrac12 \|G f + w\|^2 + \tfrac{\epsilon}{2} \|f\|^2 \ \text{ s.t. cones and bounds},

whose wrench residual says by how much equilibrium is missed (soft contacts: over (f, τ), with
:math:`G f + T\tau + w` and the torsion limits).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from handctrl._validation import FloatArray
from handctrl.planning.grasp import Grasp, grasp_reach
from handctrl.planning.kernel import admissible
from handctrl.planning.qp import Layout

__all__ = ["Diagnosis", "diagnose", "least_violating_forces", "least_violating_loads"]

_INF = 1e30
_BIG_MU = 1e6
#: The "no limit" torsional friction of the relaxation, in units of the grasp's reach.
_BIG_GAMMA = 1e6


@dataclass(frozen=True)
class Diagnosis:
    """Binding limits, a sentence, the least-violating forces (3n,) [N], and how much of a
    binding limit equilibrium needs: the least μ [-], the least largest f_max [N] and the least
    torsional friction γ [m] of soft contacts (``None`` when that limit does not bind); the
    least-violating torsions (n,) [N·m] of soft contacts (else ``None``).
    """

    binding: tuple[str, ...]
    message: str
    forces: FloatArray
    required_mu: float | None = None
    required_f_max: float | None = None
    required_torsional_friction: float | None = None
    torsions: FloatArray | None = None


def _solve(layout: Layout, H: FloatArray, q: FloatArray, rows: slice) -> tuple[int, FloatArray]:
    """Solve with daqp on the layout's ``rows`` in the unscaled forces (bounds times F)."""
    import daqp

    F = layout.force_unit
    columns = 3 * layout.n + layout.n_tau  # forces (and torsions), not t
    unit = layout.scale[:columns] / F  # 1, and R for the torsions (z = x / (F unit))
    A, eq = layout.A[rows, :columns] / unit, layout.eq[rows]
    lo = np.clip(layout.lower[rows] * F, -_INF, _INF)
    up = np.clip(layout.upper[rows] * F, -_INF, _INF)
    sense = np.where(eq, 5, 0).astype(np.int32)
    x, _, flag, _ = daqp.solve(H, q, A, up, lo, sense, primal_tol=1e-10, iter_limit=5000)
    return int(flag), np.asarray(x)


def _feasible(grasp: Grasp, facets: int, cone_margin: FloatArray | None = None) -> bool:
    """Whether equilibrium exists inside the true cones and bounds (the planner's verdict)."""
    return admissible(grasp, facets, cone_margin)


def _bisect(feasible_at: Callable[[float], bool], lo: float, hi: float, steps: int = 40) -> float:
    """Least s in [lo, hi] (log-bisection) with ``feasible_at(s)``; assumes feasible_at(hi)."""
    for _ in range(steps):
        mid = float(np.sqrt(lo * hi))
        if feasible_at(mid):
            hi = mid
        else:
            lo = mid
        if hi / lo < 1.0 + 1e-4:
            break
    return hi


def _least_violating(grasp: Grasp, facets: int) -> tuple[FloatArray, FloatArray]:
    """The solution x = [f.ravel(), τ] (τ of soft contacts only) and its residual G f + T τ + w."""
    layout = Layout(grasp, facets, planar=False, capacity=0)
    G = grasp.grasp_matrix
    if grasp.torsional_friction is not None:
        G = np.hstack([G, grasp.torsion_matrix])
    reach = grasp_reach(grasp.points)
    W = np.diag([1.0, 1.0, 1.0, 1.0 / reach, 1.0 / reach, 1.0 / reach])
    GW = W @ G
    weights = np.ones(G.shape[1])
    weights[3 * grasp.n :] = 1.0 / reach**2  # the torsions weighed as forces at the reach R
    H = GW.T @ GW + 1e-9 * np.diag(weights)
    q = GW.T @ (W @ grasp.wrench)
    flag, x = _solve(layout, H, q, slice(layout.r, layout.row_L))
    if flag < 1:  # the bounds alone are contradictory (cannot happen for a valid Grasp)
        x = np.zeros(G.shape[1])
    return x, G @ x + grasp.wrench


def least_violating_loads(grasp: Grasp, facets: int) -> tuple[FloatArray, FloatArray | None]:
    """The forces (n, 3) [N] inside the inner pyramids and bounds — and the torsions (n,)
    [N·m] within their limits for soft contacts, else None — that come closest to equilibrium
    (module docstring): what an infeasible plan shows.
    """
    x = _least_violating(grasp, facets)[0]
    n3 = 3 * grasp.n
    return x[:n3].reshape(-1, 3), None if grasp.torsional_friction is None else x[n3:]


def least_violating_forces(grasp: Grasp, facets: int) -> FloatArray:
    """The forces (n, 3) of :func:`least_violating_loads`."""
    return least_violating_loads(grasp, facets)[0]


def diagnose(
    grasp: Grasp, facets: int, cone_margin: FloatArray | None = None, certified: bool = True
) -> Diagnosis:
    """Explain an infeasible grasp (see the module docstring); ``cone_margin`` (n,) [N] is the
    least distance asked of every force to its cone surface (a limit that can bind too);
    ``certified`` False says that the planner could not confirm the infeasibility in the
    true cones (the refinement ran out of rounds at the boundary).
    """
    x, residual = _least_violating(grasp, facets)
    n3 = 3 * grasp.n
    forces, torsions = x[:n3], None if grasp.torsional_friction is None else x[n3:]
    undecided = (
        ""
        if certified
        else " (at the boundary: the outer pyramids still admit equilibrium after refinement, "
        "so equilibrium may exist within a hair of the cone surfaces)"
    )
    asked = None if cone_margin is None or not np.any(cone_margin > 0) else cone_margin
    if asked is not None and _feasible(grasp, facets):
        return Diagnosis(
            ("cone_margin",),
            "infeasible: the requested cone margin "
            f"({float(asked.max()):.3g} N) cannot be met; without it equilibrium "
            "exists inside the friction cones" + undecided,
            forces,
            torsions=torsions,
        )
    miss = (
        f"the closest admissible forces miss equilibrium by {np.linalg.norm(residual[:3]):.3g} N"
        f" and {np.linalg.norm(residual[3:]):.3g} N·m"
    )
    if not Layout(grasp, facets, planar=False, capacity=0).wrench_ok:
        return Diagnosis(
            ("wrench",),
            "infeasible: these contacts cannot exert the required wrench "
            "at all (e.g. a moment about the line through collinear contacts"
            + ("" if grasp.soft else ", which soft contacts could resist")
            + "); "
            + miss,
            forces,
            torsions=torsions,
        )
    binding, parts, required = _binding_limits(grasp, facets)
    return Diagnosis(
        binding,
        "infeasible" + undecided + ": " + "; ".join(parts) + "; " + miss,
        forces,
        required.get("friction"),
        required.get("f_max"),
        required.get("torsion"),
        torsions,
    )


def _binding_limits(
    grasp: Grasp, facets: int
) -> tuple[tuple[str, ...], list[str], dict[str, float]]:
    """The limits whose relaxation alone admits equilibrium (else those that must be relaxed
    together, else the wrench), a clause for each, and the least μ, γ and f_max needed (by the
    name of their limit: "friction", "torsion", "f_max").
    """
    mu = grasp.mu
    gamma = grasp.torsional_friction
    has_fmax = bool(np.any(np.isfinite(grasp.f_max)))
    has_fmin = bool(np.any(grasp.f_min > 0.0))
    big_gamma = _BIG_GAMMA * grasp_reach(grasp.points)
    relax = {
        "friction": grasp.replace(mu=np.full(grasp.n, _BIG_MU)),
        "torsion": None if gamma is None else grasp.replace(torsional_friction=big_gamma),
        "f_max": grasp.replace(f_max=np.inf) if has_fmax else None,
        "f_min": grasp.replace(f_min=0.0) if has_fmin else None,
    }
    binding = tuple(k for k, g in relax.items() if g is not None and _feasible(g, facets))
    parts: list[str] = []
    required: dict[str, float] = {}
    if "friction" in binding:
        lo = max(float(mu.min()), 1e-6)
        required_mu = required["friction"] = _bisect(
            lambda m: _feasible(grasp.replace(mu=np.maximum(mu, m)), facets), lo, _BIG_MU
        )
        have = (
            f"{float(mu.min()):.3g}"
            if float(mu.min()) == float(mu.max())
            else f"{float(mu.min()):.3g} to {float(mu.max()):.3g}"
        )
        parts.append(
            f"friction too low: equilibrium needs μ ≥ {required_mu:.3g} at every contact "
            f"(have {have})"
        )
    if "torsion" in binding and gamma is not None:
        g_lo = max(float(gamma.min()), 1e-9 * big_gamma)
        required_gamma = required["torsion"] = _bisect(
            lambda m: _feasible(grasp.replace(torsional_friction=np.maximum(gamma, m)), facets),
            g_lo,
            big_gamma,
        )
        have = (
            f"{float(gamma.min()):.3g} m"
            if float(gamma.min()) == float(gamma.max())
            else f"{float(gamma.min()):.3g} to {float(gamma.max()):.3g} m"
        )
        parts.append(
            "torsional friction too low: equilibrium needs γ ≥ "
            f"{required_gamma:.3g} m at every contact (have {have})"
        )
    if "f_max" in binding:
        fm = grasp.f_max
        finite = np.isfinite(fm)
        s = _bisect(
            lambda s: _feasible(grasp.replace(f_max=np.where(finite, fm * s, np.inf)), facets),
            1.0,
            1e9,
        )
        required_f_max = required["f_max"] = float(np.max(fm[finite]) * s)
        parts.append(
            f"f_max too small: equilibrium needs f_max ≥ {required_f_max:.3g} N "
            f"(have {float(np.max(fm[finite])):.3g} N)"
        )
    if "f_min" in binding:
        parts.append(
            f"f_min = {float(grasp.f_min.max()):.3g} N cannot be balanced: the contacts "
            "cannot squeeze against each other"
        )
    if binding:
        return binding, parts, required
    everything = grasp.replace(mu=np.full(grasp.n, _BIG_MU), f_max=np.inf, f_min=0.0)
    if gamma is not None:
        everything = everything.replace(torsional_friction=big_gamma)
    if _feasible(everything, facets):
        binding = (
            ("friction",)
            + (("torsion",) if gamma is not None else ())
            + (("f_max",) if has_fmax else ())
            + (("f_min",) if has_fmin else ())
        )
        parts.append(
            "no single limit is to blame: only relaxing "
            + ", ".join(binding)
            + " together admits equilibrium"
        )
    else:
        binding = ("wrench",)
        parts.append(
            "the wrench is too large or points where these contacts cannot push: "
            "no equilibrium exists even without friction and force limits"
        )
    return binding, parts, {}
