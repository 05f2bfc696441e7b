r"""The force-planning QP: its variables, rows and bounds for one grasp geometry, vectorised and
reloadable in place.

Both objectives solve one QP ``min ½ zᵀHz + qᵀz  s.t.  l <= A z <= u`` with the same rows; they
differ only in their variables and in the stability rows (the data of :class:`Layout`):

- ``"norm"``: z = f.ravel() / F (3n), H = I, q = −f_ref / F (the least |f − f_ref|²); the
  stability target ε is a number. F is the problem's force scale (:meth:`Layout.refresh`): the
  largest of |w_f| + |w_m|/R, f_min, |f_ref,i|, the cone margins and ε/R, so that every variable
  is of order one whatever the units (a problem whose scale is 0 has the answer f = 0:
  :attr:`Layout.empty`).
- ``"margin"``: z = [f.ravel() / F, t / (R F)] (3n + 1), the most stable forces: maximise the
  target t itself, with the proximal term :math:`\tfrac{\epsilon}{2}(|f - f_{ref}|^2/F^2 +
  t^2/(RF)^2)`, ε = :data:`PROXIMAL`, that makes the solution unique and the active-set
  iterations well conditioned (the margin found is within about ε·RF of the maximum). F is the
  largest f_max (it must be finite: else scaling the forces up raises t without bound) and R the
  grasp's reach max|ρ_i|.

Row layout of ``l <= A z <= u``, every row of unit norm:

====================  ======================================================================
rows                  meaning
====================  ======================================================================
``[0, r)``            equilibrium G f = −w, as r orthonormal rows: the 3 force rows
                      Σ f_i = −w_f and the moment rows about the geometric centre ρ_c
                      (eq. 19), :math:`J_c^{-1/2}\sum_i r_i\times f_i`, r_i = ρ_i − ρ_c, with
                      the contact tensor J_c (eq. 24); J_c's null directions (collinear or
                      coincident contacts) are dropped and the wrench must have no part there
``[r, r + m_c)``      friction pyramids (:mod:`~handctrl.planning.cones`), ``a_k · f_i <= −δ_i``
``[.., .. + n)``      normal-force bounds ``f_min <= n_i · f_i <= f_max``
one row               the trace of the LMI, paper's condition (14): 2L >= 3(ε + t) (planar:
                      L >= ε + t, exact, eq. 4); off when stability is not asked for
``capacity`` rows     stability cuts ``vᵀK(f)v = Σ c_i · f_i >= ε + t + aim``
                      (:func:`~handctrl.theory.stability.directional_stiffness_row`); empty
                      rows are off
====================  ======================================================================

(t = 0 for ``"norm"``, ε = 0 for ``"margin"``.)

Soft contacts (a grasp with ``torsional_friction`` γ): the variables gain the torsions τ (n,)
[N·m] about the inward normals, scaled as τ / (R F), after the forces (before t): z = [f / F,
τ / (R F), (t / (R F))]. The equilibrium rows then span the moment map :math:`[\Omega(r_1)
\dots \Omega(r_n)\ |\ R\, n_1 \dots R\, n_n]` of the scaled variables (the torsion columns
of :func:`~handctrl.theory.spatial.torsion_matrix`): orthonormal rows from the eigenvectors of
its Gram matrix :math:`J_c + R^2 \sum_i n_i n_i^T` (a moment about the line of collinear
contacts is now in reach when their normals have a part along it — the two-finger pinch), and
2n rows ``±τ_i − γ_i n_i·f_i <= 0`` (exact: no pyramid) follow the normal-force bounds; the
``"norm"`` objective becomes :math:`\tfrac12(|f - f_{ref}|^2 + |\tau|^2/R^2)` (H = I in z).
The cuts and the trace row have no torsion column: K (eq. 3) depends on the forces alone.

A layout is allocated once for a shape — the number of contacts, the rank of the equilibrium
rows, the friction rows — and :meth:`Layout.load` puts another grasp of that shape into the same
arrays (a few vectorised assignments), so one solver model serves every grasp of a batch.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from handctrl._validation import FloatArray
from handctrl.errors import GraspError
from handctrl.planning.cones import ConeRows, cone_rows, regular_angles
from handctrl.planning.grasp import Grasp, grasp_reach, wrench_scale
from handctrl.planning.options import Objective
from handctrl.theory.decomposition import COLLINEAR_TOL
from handctrl.theory.eigen import eigh3
from handctrl.theory.friction import pyramid_rows
from handctrl.theory.spatial import torsion_matrix
from handctrl.theory.stability import directional_stiffness_row

__all__ = ["INF", "PROXIMAL", "Layout", "PlanGeometry", "equilibrium_rank"]

#: "No bound": the bounds are kept finite so backends need no conversion on the hot path.
INF = 1e30
#: Weight ε of the proximal term of the ``"margin"`` objective (in the scaled variables).
PROXIMAL = 1e-6
#: A wrench part the contacts cannot exert must be below this, relative to |w_f| R + |w_m|.
WRENCH_TOL = 1e-9
_NO_REF = np.zeros((0, 3))


def _contact_tensor_eigen(r: FloatArray) -> tuple[tuple[float, ...], tuple[tuple[float, ...], ...]]:
    r"""Eigenvalues and eigenvectors of the contact tensor :math:`J_c = \sum_i |r_i|^2 I - r_i
    r_i^T` (eq. 24) of centred points r (n, 3), by :func:`~handctrl.theory.eigen.eigh3`.
    """
    (s00, s01, s02), (_, s11, s12), (_, _, s22) = (r.T @ r).tolist()
    tr = s00 + s11 + s22
    return eigh3(tr - s00, -s01, -s02, tr - s11, -s12, tr - s22)


def _moment_eigen(
    r: FloatArray, gamma: FloatArray | None, normals: FloatArray, reach: float
) -> tuple[tuple[float, ...], tuple[tuple[float, ...], ...]]:
    r"""Eigenvalues and eigenvectors of the Gram matrix of the moment rows: J_c of centred points
    r (n, 3) for hard contacts (:func:`_contact_tensor_eigen`); for soft ones (γ not None)
    :math:`J_c + R^2 \sum_i n_i n_i^T` (the torsion columns, scaled by the reach R).
    """
    if gamma is None:
        return _contact_tensor_eigen(r)
    S = r.T @ r
    J = np.trace(S) * np.eye(3) - S + (reach * reach) * (normals.T @ normals)
    (s00, s01, s02), (_, s11, s12), (_, _, s22) = J.tolist()
    return eigh3(s00, s01, s02, s11, s12, s22)


def _kept(lam: tuple[float, ...], reach: float) -> list[int]:
    """The directions of J_c that carry a moment row: not null (coincident contacts: J_c ≈ 0;
    collinear: λ_min(J_c) <= :data:`~handctrl.theory.decomposition.COLLINEAR_TOL` λ_max).
    """
    top = lam[2]
    if top <= (1e-12 * reach) ** 2:
        return []
    return [k for k in range(3) if lam[k] > COLLINEAR_TOL * top]


def equilibrium_rank(points: FloatArray) -> int:
    """The number r of independent equilibrium rows of contacts at ``points`` (n, 3): 6, 5 for
    collinear contacts (no moment about their line), 3 for coincident ones.
    """
    lam, _ = _contact_tensor_eigen(points - points.mean(axis=0))
    return 3 + len(_kept(lam, grasp_reach(points)))


class PlanGeometry(Protocol):
    """What a plan's certificate and verdict read of the QP a grasp was planned on: a
    :class:`Layout`, or the compiled kernel's :class:`~handctrl.planning.compiled.KernelLayout`.
    """

    points: FloatArray  #: contact points ρ_i (n, 3) [m]
    reach: float  #: R = max|ρ_i| [m]
    wrench_scale: float  #: |w_f| + |w_m|/R [N]
    cone_margin: FloatArray  #: the least distance δ_i (n,) [N] asked to the cone surfaces
    cones: ConeRows  #: the friction rows (their angle sets are reported)
    margin_variable: bool  #: the ``"margin"`` objective
    empty: bool  #: no load at all: f = 0

    def stiffness_scale(self, f: FloatArray) -> float:
        """σ = Σ|ρ_i||f_i| [N·m] of forces f (n, 3)."""
        ...


class Layout:
    """Matrices, bounds and row offsets of one grasp's QP for one objective, and its kept cuts.

    Parameters
    ----------
    grasp
        The problem (its points, normals and μ shape the rows; its wrench and bounds the bounds).
    facets
        Facets N of each inner friction pyramid (when ``cones`` is None).
    planar
        The trace row is the exact planar condition L >= ε + t, and no cut is ever added.
    capacity
        Number of cut rows (a ring: the oldest cut is overwritten when it is full).
    objective
        ``"norm"`` or ``"margin"`` (see the module docstring).
    cones
        The friction rows (:func:`~handctrl.planning.cones.cone_rows`); default the inner
        N-facet pyramids.
    """

    def __init__(
        self,
        grasp: Grasp,
        facets: int,
        planar: bool,
        capacity: int,
        objective: Objective = "norm",
        cones: ConeRows | None = None,
    ) -> None:
        n = grasp.n
        self.n = n
        self.facets = facets
        self.planar = planar
        self.objective_name: Objective = objective
        #: The stability target t is a variable (the ``"margin"`` objective): the last column.
        self.margin_variable = objective == "margin"
        #: γ (n,) [m] of soft contacts (the torsion variables τ follow the forces), or None.
        self.gamma = grasp.torsional_friction
        self.n_tau = 0 if self.gamma is None else n
        self.nx = 3 * n + self.n_tau + (1 if self.margin_variable else 0)
        if cones is None:
            cones = cone_rows(grasp.normals, grasp.mu, (regular_angles(facets),) * n, "inner")
        self.cones = cones
        center = grasp.points.mean(axis=0)
        reach = grasp_reach(grasp.points)
        eigen = _moment_eigen(grasp.points - center, self.gamma, grasp.normals, reach)  # once
        r = 3 + len(_kept(eigen[0], reach))
        self.off_pyr = r
        self.off_nrm = r + cones.rows.shape[0]
        self.off_tor = self.off_nrm + n  # the torsion rows (2 per soft contact)
        self.row_L = self.off_tor + 2 * self.n_tau
        self.off_cut = self.row_L + 1
        self.capacity = capacity
        m = self.off_cut + capacity
        self.A = np.zeros((m, self.nx))
        self._A_flat = self.A.reshape(-1)  # a view: flat indices write the blocks
        # flat indices of the friction rows' and the normal rows' entries in A
        rows = np.concatenate(
            [self.off_pyr + np.arange(cones.rows.shape[0]), self.off_nrm + np.arange(n)]
        )
        contact = np.concatenate([cones.contact, np.arange(n)])
        self._cone_contact = cones.contact
        self._block_idx = ((rows * self.nx + 3 * contact)[:, None] + np.arange(3)).ravel()
        self._cone_idx = self._block_idx[: 3 * cones.rows.shape[0]]
        self.lower = np.full(m, -INF)
        self.upper = np.full(m, INF)
        self.eq = np.zeros(m, dtype=bool)
        self.eq[:r] = True
        self.upper[self.off_tor : self.row_L] = 0.0  # ±τ_i − γ_i n_i·f_i <= 0
        self.A[:3, : 3 * n] = np.tile(np.eye(3), n) / math.sqrt(n)  # Σ f_i, orthonormal rows
        self.H = (PROXIMAL if self.margin_variable else 1.0) * np.eye(self.nx)
        self.q = np.zeros(self.nx)
        # the t column of a stability row, in the scaled variable t / (R F)
        self._L_coeff = 1.0 if planar else 1.5  # L >= ε + t planar; 2L >= 3(ε + t) (the trace)
        self.cut_norm = np.ones(capacity)
        self.cut_aim = np.zeros(capacity)
        self.n_cuts = 0
        self._next = 0
        #: The force unit F [N] of the scaled variables (see the module docstring).
        self.force_unit = 1.0
        #: The problem has no load at all (scale 0): its answer is f = 0 ("norm" only).
        self.empty = False
        self._target: float | None = None
        self.f_ref: FloatArray | None = None
        #: The least distance δ (n,) [N] asked of every force to its cone surface.
        self.cone_margin = np.zeros(n)
        self._cm_top = 0.0
        self._pyramids_zero = False  # the pyramid rows' upper bounds are all -0.0
        self.r = r
        self._fresh: tuple[Grasp, tuple[tuple[float, ...], tuple[tuple[float, ...], ...]]] | None
        self._fresh = (grasp, eigen)  # what __init__ computed of the grasp it loads
        #: :mod:`~handctrl.planning.compiled_rows`, whose ``refresh`` is :meth:`refresh`'s
        #: compiled twin, or None: numpy (set per call by the planner, for options that take
        #: the compiled kernel).
        self.refresher: Any = None
        self._moment = np.zeros(3)  # −w_m + ρ_c × w_f [N·m] (set_bounds)
        self._bounds_pending = False  # set_bounds left its derived data to refresh
        self._f_min_top: float | None = None
        self._twin: Any = None  # the compiled Rows viewing these arrays (made on first use)
        self._twin_cm: FloatArray | None = None  # the cone margins the twin holds
        self._twin_module: Any = None  # compiled_rows, once the twin is made
        self.load(grasp)
        self.set_bounds(grasp)
        self.refresh()

    # -- geometry ------------------------------------------------------------------------
    def fits(self, grasp: Grasp) -> bool:
        """Whether :meth:`load` can take ``grasp``: as many contacts, and this layout's regular
        inner pyramids (its equilibrium rank is checked by :meth:`load`).
        """
        return (
            grasp.n == self.n
            and self.cones.side == "inner"
            and self.cones.regular == self.facets
            and (grasp.torsional_friction is None) == (self.gamma is None)
        )

    def load(self, grasp: Grasp, keep_cuts: bool = False) -> bool:
        """Put the rows of ``grasp`` (points, normals, μ) into the arrays; False, changing
        nothing, when the equilibrium of its contacts has another rank than the layout's
        (collinear or coincident contacts). ``grasp`` must :meth:`fit`. The cuts are dropped
        unless ``keep_cuts`` (valid only for the same points: a cut depends on them alone).
        """
        p, nrm = grasp.points, grasp.normals
        n = self.n
        reach = grasp_reach(p)  # R [m]
        center = p.mean(axis=0)
        r = p - center
        fresh, self._fresh = self._fresh, None
        new = fresh is not None and fresh[0] is grasp  # the grasp __init__ built the rows of
        gamma = grasp.torsional_friction
        lam, vecs = fresh[1] if fresh is not None and new else _moment_eigen(r, gamma, nrm, reach)
        kept = _kept(lam, reach)
        if 3 + len(kept) != self.r:
            return False
        self.points = p
        self.point_norms = np.sqrt(np.einsum("ij,ij->i", p, p))  # |ρ_i| (n,) [m]
        self.reach = reach
        self._center = center
        self.gamma = gamma
        self._load_equilibrium(r, lam, vecs, kept, nrm)
        old = self.cones
        if new:  # __init__'s cones are this grasp's
            cones = old
        elif old.side == "inner" and old.regular:
            rows = pyramid_rows(nrm, grasp.mu, old.regular).reshape(-1, 3)
            cones = old._replace(rows=rows)
        else:
            cones = cone_rows(nrm, grasp.mu, old.angles, old.side)
        self.cones = cones
        self._A_flat[self._block_idx] = np.concatenate([cones.rows.ravel(), nrm.ravel()])
        self.mu = grasp.mu
        if gamma is not None:
            self._load_torsion_rows(nrm, gamma, reach)
        self._t_coeff = -reach if self.margin_variable else 0.0
        self._L_norm = float(np.sqrt(self.point_norms @ self.point_norms))  # |∂L/∂f|
        trace_t = self._L_coeff * self._t_coeff
        self._L_row_norm = math.sqrt(self._L_norm**2 + trace_t * trace_t)
        if self._L_row_norm > 0.0:
            self.A[self.row_L, : 3 * n] = p.ravel() / self._L_row_norm
            if self.margin_variable:
                self.A[self.row_L, -1] = trace_t / self._L_row_norm
        if not keep_cuts:
            self.clear_cuts()
        if self._twin is not None:
            self._twin_geometry()
        return True

    def _load_equilibrium(
        self,
        r: FloatArray,
        lam: tuple[float, ...],
        vecs: tuple[tuple[float, ...], ...],
        kept: list[int],
        normals: FloatArray,
    ) -> None:
        r"""The moment rows :math:`\Lambda^{-1/2} Q^T [\Omega(r_1) \dots \Omega(r_n)]` from the
        eigen-decomposition :math:`J_c = Q \Lambda Q^T` (kept directions only) of the centred
        points r (n, 3), and the dropped (null) directions; for soft contacts the torsion
        columns :math:`\Lambda^{-1/2} Q^T R\,[n_1 \dots n_n]` too, with Q, Λ of
        :math:`J_c + R^2 \sum_i n_i n_i^T` (module docstring).
        """
        n = self.n
        if kept:
            W = np.array([vecs[k] for k in kept]) / np.sqrt([lam[k] for k in kept])[:, None]
            D = np.zeros((3, 3 * n))  # [Ω(r_1) … Ω(r_n)]: D f = Σ r_i × f_i
            D[0, 1::3], D[0, 2::3] = -r[:, 2], r[:, 1]
            D[1, 0::3], D[1, 2::3] = r[:, 2], -r[:, 0]
            D[2, 0::3], D[2, 1::3] = -r[:, 1], r[:, 0]
            self.A[3 : 3 + len(kept), : 3 * n] = W @ D
            if self.n_tau:  # the torsions' moments τ_i n_i, in the scaled τ / (R F)
                T = torsion_matrix(normals)[3:] * self.reach
                self.A[3 : 3 + len(kept), 3 * n : 4 * n] = W @ T
        else:
            W = np.zeros((0, 3))
        self._moment_rows = W  # (r − 3, 3)
        self._null = np.array([vecs[k] for k in range(3) if k not in kept]).reshape(-1, 3)

    def _load_torsion_rows(self, normals: FloatArray, gamma: FloatArray, reach: float) -> None:
        r"""The rows :math:`(\pm R\, z_{\tau,i} - \gamma_i n_i\cdot z_{f,i}) / \sqrt{R^2 +
        \gamma_i^2} \le 0` of :math:`|\tau_i| \le \gamma_i f_{n,i}` in the scaled variables.
        """
        n = self.n
        norm = np.sqrt(reach * reach + gamma * gamma)  # (n,)
        rows = self.off_tor + 2 * np.arange(n)
        cols = 3 * np.arange(n)
        for sign, offset in ((1.0, 0), (-1.0, 1)):
            for c in range(3):
                self.A[rows + offset, cols + c] = -(gamma / norm) * normals[:, c]
            self.A[rows + offset, 3 * n + np.arange(n)] = sign * reach / norm

    def set_cone_rows(self, cones: ConeRows) -> None:
        """Replace the friction rows by ``cones`` of the same contacts and row count (e.g. the
        outer pyramids on the same angle sets).
        """
        self.cones = cones
        self._A_flat[self._cone_idx] = cones.rows.ravel()

    # -- variables ----------------------------------------------------------------------------
    @property
    def scale(self) -> FloatArray:
        """The variable scale D (nx,) with z = x / D (x = [f.ravel(), τ, t])."""
        F = self.force_unit
        if not self.margin_variable and not self.n_tau:
            return np.full(3 * self.n, F)
        extra = self.n_tau + (1 if self.margin_variable else 0)
        return np.concatenate([np.full(3 * self.n, F), np.full(extra, self.reach * F)])

    def stiffness_scale(self, f: FloatArray) -> float:
        r"""σ = Σ|ρ_i||f_i| [N·m] of forces f (n, 3): :func:`~handctrl.theory.stability.stiffness_scale`
        with the layout's cached |ρ_i| (the cut loop's hot path).
        """
        return float(self.point_norms @ np.sqrt(np.einsum("ij,ij->i", f, f)))

    def solution(self, z: FloatArray) -> tuple[FloatArray, float]:
        """The forces (n, 3) [N] and the target t [N·m/rad] (0 for ``"norm"``) of a solution z."""
        F = self.force_unit
        if not self.margin_variable and not self.n_tau:
            return (z * F).reshape(-1, 3), 0.0
        f = (z[: 3 * self.n] * F).reshape(-1, 3)
        return f, float(z[-1]) * self.reach * F if self.margin_variable else 0.0

    def torsions(self, z: FloatArray | None) -> FloatArray | None:
        """The torsions τ (n,) [N·m] of a solution z (soft contacts; zeros for z None), or
        None for hard contacts.
        """
        if not self.n_tau:
            return None
        if z is None:
            return np.zeros(self.n)
        n3 = 3 * self.n
        return z[n3 : n3 + self.n_tau] * (self.reach * self.force_unit)

    # -- right-hand sides -------------------------------------------------------------------
    def set_bounds(self, grasp: Grasp) -> None:
        """Keep the wrench and the normal-force bounds of ``grasp`` (applied by :meth:`refresh`)."""
        if self.margin_variable and not np.all(np.isfinite(grasp.f_max)):
            raise GraspError(
                "f_max",
                "finite values for objective='margin'",
                "inf",
                detail="objective='margin' needs a finite f_max at every contact "
                "(otherwise the margin grows without bound)",
            )
        self._wrench = grasp.wrench
        self.f_min, self.f_max = grasp.f_min, grasp.f_max
        self._f_min_top = None
        if self._twin_ready():  # the compiled refresh derives the rest (refresh)
            self._bounds_pending = True
            return
        self._bounds_now()

    def _bounds_now(self) -> None:
        """What :meth:`set_bounds` derives from the kept wrench: the moment about ρ_c, the
        wrench scale and whether the contacts can balance the wrench.
        """
        w = self._wrench
        # the moment about ρ_c that the contacts must balance: −w_m + ρ_c × w_f [N·m]
        c0, c1, c2 = self._center.tolist()
        w0, w1, w2, w3, w4, w5 = w.tolist()
        moment = self._moment  # written in place (the compiled twin views it)
        moment[0] = -w3 + (c1 * w2 - c2 * w1)
        moment[1] = -w4 + (c2 * w0 - c0 * w2)
        moment[2] = -w5 + (c0 * w1 - c1 * w0)
        residual = 0.0  # the part of w that no contact force can balance
        if self._null.shape[0]:
            residual = float(np.sqrt(((self._null @ self._moment) ** 2).sum()))
        #: |w_f| + |w_m| / R: the wrench's share of the scale of equilibrium residuals [N]
        self.wrench_scale = wrench_scale(w, self.reach)
        if self._twin is not None:
            self._twin.geo[self._twin_module.GEO_WRENCH_SCALE] = self.wrench_scale
        size = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2) * self.reach + math.sqrt(
            w3 * w3 + w4 * w4 + w5 * w5
        )
        self.wrench_ok = residual <= WRENCH_TOL * size
        self._bounds_pending = False

    def set_cone_margin(self, delta: FloatArray) -> None:
        r"""Keep every force at least δ_i [N] inside its cone: each (unit) pyramid row becomes
        :math:`a_k \cdot f \le -\delta_i`, so the ball of radius δ_i around f_i lies in the pyramid,
        hence in the true Coulomb cone (applied by :meth:`refresh`).
        """
        if delta is not self.cone_margin:
            self.cone_margin = delta
            self._cm_top = float(delta.max(initial=0.0))

    def objective(self, f_ref: FloatArray | None) -> None:
        """Keep the reference forces f_ref (3n,) of the objective (None: minimum norm)."""
        self.f_ref = f_ref

    def set_stability(self, target: float | None) -> None:
        """Switch the trace row and the cuts on (target ε [N·m/rad]) or off (``None``)."""
        self._target = target

    def problem_scale(self) -> float:
        """F of the ``"norm"`` objective (module docstring) [N]; 0 when there is no load."""
        scale = self.wrench_scale
        if self.f_min.shape[0]:
            if self._f_min_top is None:
                self._f_min_top = float(self.f_min.max())
            scale = max(scale, self._f_min_top)
        if self.f_ref is not None:
            ref = self.f_ref.reshape(-1, 3)
            scale = max(scale, math.sqrt(float(np.einsum("ij,ij->i", ref, ref).max())))
        scale = max(scale, self._cm_top)
        if self._target is not None:
            scale = max(scale, self._target / self.reach)
        return scale

    def refresh(self) -> None:
        """Write every right-hand side and q for the kept wrench, bounds, cone margin, reference
        and stability target, in the scaled variables (by :attr:`refresher` when it is set and
        the layout is one it handles: ``"norm"``, not planar, regular pyramids).
        """
        if self._twin_ready():
            self._refresh_twin()
            return
        if self._bounds_pending:
            self._bounds_now()
        if self.margin_variable:
            F = float(np.max(self.f_max))
            self.empty = False
        else:
            F = self.problem_scale()
            self.empty = F == 0.0
            if self.empty:
                F = 1.0
        self.force_unit = F
        r = self.r
        inv = 1.0 / F
        lo, up = self.lower, self.upper
        lo[:3] = self._wrench[:3] * (-inv / math.sqrt(self.n))
        if r > 3:
            lo[3:r] = (self._moment_rows @ self._moment) * inv
        up[:r] = lo[:r]
        if self._cm_top > 0.0 or not self._pyramids_zero:  # (zero margins: -0.0 whatever F)
            up[self.off_pyr : self.off_nrm] = self.cone_margin[self._cone_contact] * -inv
            self._pyramids_zero = self._cm_top == 0.0
        lo[self.off_nrm : self.off_tor] = self.f_min * inv
        up[self.off_nrm : self.off_tor] = np.minimum(self.f_max * inv, INF)
        q = self.q[: 3 * self.n]
        f_ref = self.f_ref
        if f_ref is None:
            q[:] = 0.0
        elif self.margin_variable:
            np.multiply(f_ref, -PROXIMAL * inv, out=q)
        else:
            np.multiply(f_ref, -inv, out=q)
        if self.margin_variable:
            self.q[-1] = -1.0  # maximise t
        target = self._target
        if target is None or self._L_row_norm == 0.0:
            lo[self.row_L :] = -INF
            return
        lo[self.row_L] = self._L_coeff * target * inv / self._L_row_norm
        k = self.n_cuts
        if k:
            idx = slice(self.off_cut, self.off_cut + k)
            lo[idx] = (target + self.cut_aim[:k]) * inv / self.cut_norm[:k]

    def _twin_ready(self) -> bool:
        """Whether :meth:`refresh` goes to the compiled twin: a :attr:`refresher` is set and
        the layout is one it handles (``"norm"``, not planar, regular pyramids).
        """
        return (
            self.refresher is not None
            and not self.n_tau
            and not self.margin_variable
            and not self.planar
            and self.cones.regular == self.facets
        )

    def _refresh_twin(self) -> None:
        """:meth:`refresh` by the compiled twin (``compiled_rows.refresh`` on a
        ``compiled_rows.Rows`` viewing this layout's arrays: the same rows, value for value).
        """
        cr = self.refresher
        twin = self._twin
        if twin is None:
            twin = self._make_twin()
        twin.ints[cr.INT_CUTS] = self.n_cuts
        if self._twin_cm is not self.cone_margin:
            twin.cm[:] = self.cone_margin
            self._twin_cm = self.cone_margin
        f_ref = self.f_ref
        target = self._target
        bounds = self._bounds_pending
        cr.bounds_and_refresh(
            twin,
            self._wrench,
            self._center,
            self.f_min,
            self.f_max,
            _NO_REF if f_ref is None else f_ref.reshape(-1, 3),
            f_ref is not None,
            0.0 if target is None else target,
            target is not None,
            self.facets,
            bounds,
        )
        geo = twin.geo
        if bounds:  # set_bounds' derived data, from the twin
            self.wrench_scale = float(geo[cr.GEO_WRENCH_SCALE])
            self.wrench_ok = bool(geo[cr.GEO_WRENCH_OK] != 0.0)
            self._bounds_pending = False
        self.force_unit = float(geo[cr.GEO_F])
        self.empty = bool(geo[cr.GEO_EMPTY] != 0.0)
        self._pyramids_zero = False

    def _make_twin(self) -> Any:
        """The compiled ``Rows`` of this layout (``compiled_rows.new_rows``' arrays replaced by
        views of the layout's own; the pyramid and null rows, unused by ``refresh``, empty).
        """
        n = self.n
        self._twin_module = self.refresher
        self._twin = self.refresher.Rows(
            self.A,
            self.lower,
            self.upper,
            self.q,
            np.zeros((0, 3)),
            np.zeros((0, 3)),
            self.cut_norm,
            self.cut_aim,
            np.zeros((3, 3)),
            np.zeros((3, 3)),
            self._moment,
            np.zeros(n),
            np.zeros(n),
            np.zeros(8),
            np.zeros(8, dtype=np.int64),
        )
        self._twin_cm = None
        self._twin_geometry()
        self._twin.geo[self._twin_module.GEO_WRENCH_SCALE] = self.wrench_scale
        return self._twin

    def _twin_geometry(self) -> None:
        """Give the twin the geometry of the loaded grasp (its moment rows, R, |∂L/∂f|, r)."""
        twin, cr = self._twin, self._twin_module
        k = self.r - 3
        twin.W[:k] = self._moment_rows
        twin.null[: 3 - k] = self._null
        twin.geo[cr.GEO_REACH] = self.reach
        twin.geo[cr.GEO_L_NORM] = self._L_norm
        twin.ints[cr.INT_RANK] = self.r
        twin.ints[cr.INT_KEPT] = k

    # -- stability rows ----------------------------------------------------------------------
    def add_cuts(
        self, V: FloatArray, target: float, sigma: float, cut_aim: float, primal_tol: float
    ) -> int:
        r"""Add the cuts :math:`v^T K(f) v \ge \epsilon + t + \text{aim}` for the unit directions
        v, the rows of V (k, 3); the number added.

        For ``"norm"`` a cut aims above ε by aim = max(cut_aim·σ, 100·primal_tol·|c|·F) (σ the
        force scale Σ|ρ_i||f_i|, |c| the size of the row: a unit row violated by the solver's
        tolerance misses vᵀKv by that times |c| F), so that the final certificate holds
        exactly; for ``"margin"`` aim = 0 (the stopping test compares with t). A cut is void
        (not added) when c = 0: a rotation about the contacts' common line, where vᵀKv = 0 for
        every f; nothing is added without cut rows (planar).
        """
        if self.capacity == 0:
            return 0
        n3 = 3 * self.n
        C = directional_stiffness_row(self.points, V).reshape(V.shape[0], n3)  # (k, 3n)
        sizes = np.sqrt(np.einsum("ij,ij->i", C, C))
        if not self.margin_variable and sizes.min() <= 1e-12 * max(self._L_norm, 1e-300):
            keep = sizes > 1e-12 * max(self._L_norm, 1e-300)  # void: the contacts' common line
            C, sizes = C[keep], sizes[keep]
        k = min(sizes.shape[0], self.capacity)
        if k == 0:
            return 0
        if k < sizes.shape[0]:
            C, sizes = C[:k], sizes[:k]
        F = self.force_unit
        if self.margin_variable:
            aims = np.zeros(k)
            norms = np.sqrt(sizes * sizes + self._t_coeff * self._t_coeff)
        else:
            aims = np.maximum(cut_aim * sigma, (100.0 * primal_tol * F) * sizes)
            norms = sizes
        j = self._next
        if j + k <= self.capacity:  # contiguous rows (the common case)
            idx: slice | np.ndarray = slice(j, j + k)
            rows: slice | np.ndarray = slice(self.off_cut + j, self.off_cut + j + k)
        else:
            idx = (j + np.arange(k)) % self.capacity
            rows = self.off_cut + idx
        self.A[rows, :n3] = C / norms[:, None]
        if self.margin_variable:
            self.A[rows, -1] = self._t_coeff / norms
        self.cut_norm[idx] = norms
        self.cut_aim[idx] = aims
        self.lower[rows] = (target + aims) / (F * norms)
        self._next = (j + k) % self.capacity
        self.n_cuts = min(self.n_cuts + k, self.capacity)
        return k

    def adopt_cuts(self, old: Layout) -> None:
        """Take over the cuts of a layout with the same points and objective (still valid)."""
        k = min(old.n_cuts, self.capacity)
        self.A[self.off_cut : self.off_cut + k] = old.A[old.off_cut : old.off_cut + k]
        self.cut_norm[:k] = old.cut_norm[:k]
        self.cut_aim[:k] = old.cut_aim[:k]
        self.n_cuts, self._next = k, old._next % max(self.capacity, 1)

    def kept_cuts(self) -> tuple[FloatArray, FloatArray, FloatArray, int, int]:
        """The cut ring as it is: its rows of A (capacity, nx), their norms and aims, how many
        are in use and the next slot (views; :meth:`restore_cuts` puts such a state back).
        """
        rows = self.A[self.off_cut : self.off_cut + self.capacity]
        return rows, self.cut_norm, self.cut_aim, self.n_cuts, self._next

    def restore_cuts(
        self, rows: FloatArray, norms: FloatArray, aims: FloatArray, count: int, next_slot: int
    ) -> None:
        """Put back a cut ring of :meth:`kept_cuts` (of a QP of the same points and row
        layout, e.g. the compiled kernel's twin of this one); the bounds follow at :meth:`refresh`.
        """
        self.A[self.off_cut : self.off_cut + self.capacity] = rows
        self.cut_norm[:] = norms
        self.cut_aim[:] = aims
        self.n_cuts, self._next = int(count), int(next_slot)

    def clear_cuts(self) -> None:
        """Drop every cut (rows zeroed and switched off)."""
        if self.n_cuts:
            self.A[self.off_cut : self.off_cut + self.n_cuts] = 0.0
        self.lower[self.off_cut :] = -INF
        self.n_cuts = 0
        self._next = 0
