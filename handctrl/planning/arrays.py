r"""Batches of grasps as arrays: :func:`plan_batch` plans B grasps given as (B, n, 3) arrays and
returns a :class:`BatchPlan` of arrays — forces (B, n, 3), status codes, λ_min, true-cone margins,
residuals — that re-verifies every row from scratch (:meth:`BatchPlan.check`).

With the compiled kernel (:mod:`~handctrl.planning.compiled`, the default when Numba is
installed: :attr:`~handctrl.PlanOptions.backend`) a worker plans all its rows in one compiled
call and only the rows the kernel leaves undecided (pyramids to refine) take the numpy path. There
each worker holds one warm planner per problem size (the one :func:`~handctrl.plan_forces` keeps)
and loads row after row into it in place, from a cold start. Either way every row is the plan
:func:`~handctrl.plan_forces` gives for that grasp with the batch's options
(:attr:`BatchPlan.options`), bit for bit (same status, same forces), without building a Python
object per row. Rows are split into chunks for the workers
(:mod:`~handctrl.planning.engines`: processes, Dask or Ray), large enough that sending the arrays
costs little beside planning them.

**Soft contacts** (a ``torsional_friction`` γ (B, n) given: |τ_i| <= γ_i f_n,i, the soft-finger
model of :class:`~handctrl.Grasp`): the rows with some γ_i > 0 are planned one by one by
:func:`~handctrl.plan_forces` itself, on its numpy path (the compiled kernel has no torsion
variables; their cost: ``benchmarks/bench_batch.py --soft``), so they are that plan exactly;
the other rows of the batch are hard grasps and take the path above. The plan then carries
the torsions (B, n) [N·m] (0 at the rows without γ, NaN without forces) and their margins
γ f_n − |τ|, and every residual includes their couples :math:`\sum_i \tau_i n_i`.

Status codes (:data:`~handctrl.planning.kernel.STATUS_CODES`): 0 ``"stable"``, 1 ``"unstable"``,
2 ``"infeasible"`` (forces NaN), 3 ``"failed"`` (the solver gave no verdict: where
:func:`~handctrl.plan_forces` raises :class:`~handctrl.SolverError`; forces NaN).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from handctrl._validation import (
    MAGNITUDE,
    UNIT_TOL,
    FloatArray,
    as_float_array,
    as_real_array,
    as_vectors,
    read_only,
)
from handctrl.errors import GraspError
from handctrl.planning.grasp import DEFAULT_F_MIN, Grasp, grasp_reach, wrench_scale
from handctrl.planning.kernel import (
    STATUS_CODES,
    Known,
    Outcome,
    certified_stable,
    onto_cones,
    onto_normal_bounds,
    plan_qp,
    refined_outcome,
    stiffness_data,
)
from handctrl.planning.options import PlanOptions
from handctrl.planning.qp import PlanGeometry
from handctrl.planning.result import ForcePlan

__all__ = [
    "FAILED",
    "BatchCheck",
    "BatchInputs",
    "BatchPlan",
    "batch_inputs",
    "plan_rows",
    "status_names",
]

#: The status code of a row the solver gave no verdict on.
FAILED = 3
_NAMES = (*STATUS_CODES, "failed")


class BatchInputs(NamedTuple):
    """A validated batch of B grasps of n contacts (every array float64, C-contiguous)."""

    points: FloatArray  #: (B, n, 3) [m]
    normals: FloatArray  #: (B, n, 3) inward unit normals
    mu: FloatArray  #: (B, n)
    wrench: FloatArray  #: (B, 6) [N, N·m]
    f_min: FloatArray  #: (B, n) [N]
    f_max: FloatArray  #: (B, n) [N] (inf: no bound)
    #: (B, n) [m] γ of soft contacts (module doc), or None: hard point contacts
    torsional_friction: FloatArray | None = None

    def size(self) -> int:
        """The number of rows B."""
        return int(self.points.shape[0])

    def rows(self, lo: int, hi: int) -> BatchInputs:
        """Rows [lo, hi) (views)."""
        return self._pick(slice(lo, hi))

    def take(self, index: np.ndarray) -> BatchInputs:
        """The rows ``index`` (copies, C-contiguous)."""
        return self._pick(index)

    def _pick(self, rows: Any) -> BatchInputs:
        gamma = self.torsional_friction
        p, nrm, mu, w, lo, hi = (a[rows] for a in self[:6])
        return BatchInputs(p, nrm, mu, w, lo, hi, None if gamma is None else gamma[rows])

    def grasp(self, b: int) -> Grasp:
        """Row b as a :class:`~handctrl.Grasp` (already validated: no checks, no copies)."""
        gamma = None if self.torsional_friction is None else self.torsional_friction[b]
        p, nrm, mu, w, lo, hi = (a[b] for a in self[:6])
        return Grasp._from_checked(p, nrm, mu, w, lo, hi, torsional_friction=gamma)

    @property
    def soft(self) -> np.ndarray:
        """(B,) whether each row has soft contacts (some γ_i > 0)."""
        if self.torsional_friction is None:
            return np.zeros(self.size(), dtype=bool)
        return np.asarray(self.torsional_friction.max(axis=1, initial=0.0) > 0.0)


def _per_contact(name: str, value: Any, B: int, n: int, *, inf: bool = False) -> FloatArray:
    """A scalar, (B,) or (B, n) array of values >= 0 broadcast to (B, n)."""
    arr = np.asarray(as_real_array(name, value), dtype=np.float64)
    if arr.ndim == 1 and arr.shape == (B,):
        arr = arr[:, None]
    if arr.ndim > 2 or (arr.ndim >= 1 and arr.shape not in ((B, 1), (B, n), (1, n), (n,))):
        raise GraspError(name, f"a scalar, ({B},) or ({B}, {n})", f"shape {arr.shape}")
    bad = ~np.isfinite(arr) & ~(inf & (arr == np.inf))
    if bad.any():
        raise GraspError(name, "finite values" + (" (or +inf)" if inf else ""), "nan/inf")
    if np.any(np.isfinite(arr) & (np.abs(arr) > MAGNITUDE)):
        raise GraspError(name, f"values within ±{MAGNITUDE:g}", f"{np.abs(arr).max():g}")
    if np.any(arr < 0.0):
        raise GraspError(name, "values >= 0", f"{arr.min():g}")
    return np.ascontiguousarray(np.broadcast_to(arr, (B, n)), dtype=np.float64)


def batch_inputs(
    points: Any,
    normals: Any,
    mu: Any,
    wrench: Any = None,
    f_min: Any = None,
    f_max: Any = None,
    torsional_friction: Any = None,
) -> BatchInputs:
    """Validate a batch: points and inward unit normals (B, n, 3); μ, f_min, f_max and the
    torsional friction γ >= 0 [m] of soft contacts (default None: hard contacts) scalars, (B,)
    or (B, n); the wrench (6,) or (B, 6) (default zero). A :class:`~handctrl.GraspError`
    names the argument (and the row) that is wrong.
    """
    p = np.ascontiguousarray(as_vectors("points", points, batch=True))
    nrm = np.ascontiguousarray(as_vectors("normals", normals, batch=True))
    if nrm.shape != p.shape:
        raise GraspError("normals", f"the shape of points {p.shape}", f"shape {nrm.shape}")
    B, n = p.shape[0], p.shape[1]
    norms = np.sqrt(np.einsum("bij,bij->bi", nrm, nrm))
    off = np.abs(norms - 1.0) > UNIT_TOL
    if off.any():
        b, i = (int(x) for x in np.argwhere(off)[0])
        raise GraspError(
            "normals",
            f"unit vectors (| |n| - 1 | <= {UNIT_TOL:g})",
            f"norm {norms[b, i]:.6g} at row {b}, contact {i}",
        )
    m = _per_contact("mu", mu, B, n)
    lo = _per_contact("f_min", DEFAULT_F_MIN if f_min is None else f_min, B, n)
    hi = _per_contact("f_max", np.inf if f_max is None else f_max, B, n, inf=True)
    if np.any(hi <= 0.0):
        raise GraspError("f_max", "values > 0", f"{hi.min():g}")
    if np.any(lo > hi):
        b = int(np.argwhere(lo > hi)[0][0])
        raise GraspError("f_max", "f_max >= f_min", f"f_max < f_min at row {b}")
    w = np.zeros(6) if wrench is None else as_float_array("wrench", wrench)
    if w.shape == (6,):
        w = np.broadcast_to(w, (B, 6))
    if w.shape != (B, 6):
        raise GraspError("wrench", f"shape (6,) or ({B}, 6)", f"shape {w.shape}")
    gamma = (
        None
        if torsional_friction is None
        else _per_contact("torsional_friction", torsional_friction, B, n)
    )
    return BatchInputs(p, nrm, m, np.ascontiguousarray(w, dtype=np.float64), lo, hi, gamma)


def status_names(codes: np.ndarray) -> np.ndarray:
    """The status strings of status codes (B,)."""
    return np.array(_NAMES, dtype=object)[codes]


def plan_rows(inputs: BatchInputs, opts: PlanOptions) -> dict[str, np.ndarray]:
    """Plan every row of ``inputs`` in this process (the workers' task): the result arrays of
    :class:`BatchPlan` (``forces``, ``status``, ``margin``, ``iterations``, ``cuts``,
    ``certified``), each row that of :func:`~handctrl.plan_forces`.
    """
    from handctrl.planning.planner import (
        ForcePlanner,
        _cached_planner,
        _compiled_module,
        _keep_planner,
    )

    if inputs.torsional_friction is not None:
        return _soft_rows(inputs, opts)
    B, n = inputs.points.shape[0], inputs.points.shape[1]
    forces = np.full((B, n, 3), np.nan)
    status = np.full(B, FAILED, dtype=np.int8)
    margin = np.full(B, np.nan)
    iterations = np.zeros(B, dtype=np.int32)
    cuts = np.zeros(B, dtype=np.int32)
    certified = np.ones(B, dtype=bool)
    target = 0.0 if opts.objective == "margin" else opts.margin
    planner: ForcePlanner | None = None
    todo: range | np.ndarray = range(B)
    resume: list[tuple[int, FloatArray | None]] = []
    kernel = opts.kernel and _compiled_module(opts) is not None
    if kernel and B:
        todo, resume = _kernel_rows(inputs, opts, forces, status, margin, iterations, cuts)

    def conclude(b: int, g: Grasp, out: Outcome, layout: PlanGeometry | None) -> None:
        """Write row b's results (``layout``: the QP that holds g, if any)."""
        iterations[b], cuts[b], certified[b] = out.iterations, out.cuts, out.certified
        if out.failed:
            return
        if out.forces is None:
            status[b] = 2
            return
        if kernel:  # the certificate plan_forces gives the row (same forces, same λ_min)
            forces[b], margin[b], status[b] = _certified_row(g, out, opts, target, layout)
            return
        assert layout is not None
        planned, moved = onto_cones(g, out.forces)
        planned, clipped = onto_normal_bounds(g, planned)
        moved = moved or clipped
        known = stiffness_data(layout, planned, None if moved else out.known)
        forces[b] = planned
        margin[b], status[b] = _row_verdict(known, out.fell_back, target, opts)

    for b, relaxed in resume:  # the rows the kernel leaves to refined pyramids
        g = inputs.grasp(b)
        conclude(b, g, refined_outcome(g, opts, int(iterations[b]), int(cuts[b]), relaxed), None)
    for b in todo:
        g = inputs.grasp(b)
        if planner is None:
            planner = _cached_planner(g, opts)
            if planner is None:
                planner = ForcePlanner(g, opts)
                _keep_planner(g, opts, planner)
        qp = planner._prepare(g, None, opts, cold=True, kernel=kernel)
        conclude(b, g, plan_qp(qp, opts), qp.layout)
    return {
        "forces": forces,
        "status": status,
        "margin": margin,
        "iterations": iterations,
        "cuts": cuts,
        "certified": certified,
    }


def _soft_rows(inputs: BatchInputs, opts: PlanOptions) -> dict[str, np.ndarray]:
    """:func:`plan_rows` of a batch with torsional friction (module doc): the hard rows on the
    batch path, each soft row by :func:`~handctrl.plan_forces` (numpy), and the torsions.
    """
    from handctrl.errors import SolverError
    from handctrl.planning.planner import plan_forces

    B, n = inputs.points.shape[0], inputs.points.shape[1]
    soft = inputs.soft
    hard = np.flatnonzero(~soft)
    part = plan_rows(inputs.take(hard)._replace(torsional_friction=None), opts)
    out = {
        "forces": np.full((B, n, 3), np.nan),
        "status": np.full(B, FAILED, dtype=np.int8),
        "margin": np.full(B, np.nan),
        "iterations": np.zeros(B, dtype=np.int32),
        "cuts": np.zeros(B, dtype=np.int32),
        "certified": np.ones(B, dtype=bool),
    }
    for key, value in part.items():
        out[key][hard] = value
    torsions = np.full((B, n), np.nan)
    torsions[hard[part["status"] <= 1]] = 0.0  # hard contacts transmit none
    codes = {name: code for code, name in enumerate(STATUS_CODES)}
    for b in np.flatnonzero(soft).tolist():
        try:
            fp = plan_forces(inputs.grasp(b), opts)
        except SolverError:
            continue  # "failed": no verdict (forces NaN)
        out["iterations"][b], out["cuts"][b] = fp.iterations, fp.cuts
        out["certified"][b], out["status"][b] = fp.certified, codes[fp.status]
        if fp.status != "infeasible":
            out["forces"][b], out["margin"][b] = fp.forces, fp.report.margin
            assert fp.torsions is not None  # a soft grasp's plan
            torsions[b] = fp.torsions
    out["torsions"] = torsions
    return out


def _certified_row(
    g: Grasp, out: Outcome, opts: PlanOptions, target: float, layout: PlanGeometry | None
) -> tuple[FloatArray, float, int]:
    """The forces, λ_min and status code of a row's admissible forces by the compiled
    certificate, as :func:`~handctrl.plan_forces` concludes them (not planar).
    """
    from handctrl.planning.planner import certified

    if layout is None:
        reach = grasp_reach(g.points)
        w_scale = wrench_scale(g.wrench, reach)
    else:
        reach, w_scale = layout.reach, layout.wrench_scale
    report, measured = certified(g, out, opts, reach, w_scale)
    lam = report.margin
    stable = report.stable and lam >= target - report.tol * report.scale
    return measured["forces"], lam, 0 if stable and not out.fell_back else 1


def _row_verdict(
    known: Known, fell_back: bool, target: float, opts: PlanOptions
) -> tuple[float, int]:
    """λ_min (planar: L) and the status code of a row's admissible forces from their stiffness
    data: the certificate of :func:`~handctrl.planning.kernel.certified_stable`.
    """
    m = known.M.tolist()
    lam = m[0][0] + m[1][1] + m[2][2] if opts.planar else known.eigenvalues[0]
    if fell_back:
        return lam, 1
    ok = certified_stable(m, known.eigenvalues[0], known.sigma, target, opts.tol, opts.planar)
    return lam, 0 if ok else 1


def _kernel_rows(
    inputs: BatchInputs,
    opts: PlanOptions,
    forces: FloatArray,
    status: np.ndarray,
    margin: FloatArray,
    iterations: np.ndarray,
    cuts: np.ndarray,
) -> tuple[np.ndarray, list[tuple[int, FloatArray | None]]]:
    """Plan the rows with the compiled kernel (:func:`~handctrl.planning.compiled.plan_arrays`),
    writing the results of the rows it decides exactly as :func:`~handctrl.plan_forces` does
    (its certificate, :mod:`~handctrl.planning.compiled_report`: the forces moved onto their
    cones, λ_min and the verdict of :func:`~handctrl.planning.kernel.certified_stable`); the
    indices of the rows the solver failed on (for the numpy path, from the start), and the rows
    whose pyramids must be refined with their relaxed forces (or None), for
    :func:`~handctrl.planning.kernel.refined_outcome`.
    """
    from handctrl.planning.compiled import (
        DECIDED,
        EMPTY,
        FAILED_CODE,
        FELL_BACK,
        INFEASIBLE_CODE,
        NO_BALANCE,
        REFINE_RELAXED,
        UNDECIDED,
        plan_arrays,
    )
    from handctrl.planning.compiled_report import S_CERT, S_MARGIN, offsets

    n = inputs.points.shape[1]
    f_max = inputs.f_max
    if opts.f_max is not None:  # the options' bounds replace the rows' (as plan_forces does)
        top = opts.per_contact("f_max", n)
        if np.any(top < inputs.f_min):
            raise GraspError("f_max", "f_max >= f_min at every contact", str(top))
        f_max = np.broadcast_to(top, inputs.f_max.shape)
    out = plan_arrays(*inputs[:5], f_max, opts)
    code = out.code
    iterations[:] = out.info[:, 0]
    cuts[:] = out.info[:, 1]
    status[(code == NO_BALANCE) | (code == INFEASIBLE_CODE)] = 2
    rows = np.flatnonzero((code == DECIDED) | (code == FELL_BACK) | (code == EMPTY))
    o_sc = int(offsets(n)[-1])
    cert = out.cert[rows]
    forces[rows] = cert[:, : 3 * n].reshape(-1, n, 3)
    margin[rows] = cert[:, o_sc + S_MARGIN]
    stable = (cert[:, o_sc + S_CERT] != 0.0) & (code[rows] != FELL_BACK)
    status[rows] = np.where(stable, 0, 1)
    resume: list[tuple[int, FloatArray | None]] = [
        (b, None if code[b] == UNDECIDED else out.cert[b, : 3 * n].reshape(n, 3).copy())
        for b in np.flatnonzero((code == UNDECIDED) | (code == REFINE_RELAXED)).tolist()
    ]
    return np.flatnonzero(code == FAILED_CODE), resume


def _measures(
    inputs: BatchInputs, forces: FloatArray, torsions: FloatArray | None = None
) -> tuple[FloatArray, FloatArray]:
    r"""The relative equilibrium residual (B,) and the true-cone margins (B, n) [N] of
    ``forces`` (B, n, 3) (and the torsions (B, n) [N·m] of soft contacts), written out in numpy
    (independent of the planner's code): residual :math:`\|[r_f, r_m/R]\| / (\sum|f_i| +
    \sum|\tau_i|/R + |w_f| + |w_m|/R)` with :math:`r_m = \sum\rho_i\times f_i + \sum\tau_i n_i
    + w_m`, margin :math:`(\mu f_n - |f_t|)/\sqrt{1+\mu^2}` inside and beside the cone, −|f|
    in its polar.
    """
    p, nrm, mu, w = inputs.points, inputs.normals, inputs.mu, inputs.wrench
    rf = forces.sum(axis=1) + w[:, :3]
    rm = np.cross(p, forces).sum(axis=1) + w[:, 3:]
    R = np.maximum(np.sqrt(np.einsum("bij,bij->bi", p, p)).max(axis=1, initial=0.0), 1e-12)
    load = np.sqrt(np.einsum("bij,bij->bi", forces, forces)).sum(axis=1)
    load += np.linalg.norm(w[:, :3], axis=1) + np.linalg.norm(w[:, 3:], axis=1) / R
    if torsions is not None:
        rm = rm + np.einsum("bi,bia->ba", torsions, nrm)
        load = load + np.abs(torsions).sum(axis=1) / R
    resid = np.sqrt((rf * rf).sum(1) + (rm * rm).sum(1) / (R * R)) / np.maximum(load, 1e-12)
    fn = np.einsum("bij,bij->bi", forces, nrm)
    ft = np.sqrt(np.maximum(np.einsum("bij,bij->bi", forces, forces) - fn * fn, 0.0))
    lateral = (mu * fn - ft) / np.sqrt(1.0 + mu * mu)
    cone = np.where(mu * ft + fn >= 0.0, lateral, -np.sqrt(fn * fn + ft * ft))
    return resid, cone


@dataclass(frozen=True)
class BatchCheck:
    """The outcome of :meth:`BatchPlan.check`: every row re-verified from scratch."""

    ok: bool
    bad: np.ndarray  #: (B,) rows that fail a check
    residual: FloatArray  #: (B,) relative equilibrium residual (NaN for infeasible rows)
    min_cone_margin: FloatArray  #: (B,) least true-cone margin [N]
    least_eigenvalue: FloatArray  #: (B,) λ_min(sym K) by LAPACK [N·m/rad]
    problems: tuple[str, ...]  #: the first few failures in words

    def __bool__(self) -> bool:
        return self.ok


@dataclass(frozen=True, eq=False)
class BatchPlan:
    """The plans of a batch, as arrays (module docstring).

    Attributes
    ----------
    inputs
        The validated :class:`BatchInputs`.
    options
        The :class:`~handctrl.PlanOptions` of every row.
    forces
        (B, n, 3) [N]; NaN for infeasible and failed rows.
    status
        (B,) int8 status codes (module docstring; :meth:`names` gives the strings).
    margin
        (B,) λ_min(sym K) of the forces [N·m/rad] (planar: L); NaN without forces.
    cone_margins
        (B, n) signed distances to the true cones [N]; NaN without forces.
    residual
        (B,) relative equilibrium residual; NaN without forces.
    iterations, cuts
        (B,) QP solves and cut rounds per row.
    certified
        (B,) whether a negative verdict holds in the true cones (see
        :attr:`~handctrl.ForcePlan.certified`).
    torsions, torsion_margins
        Soft contacts (inputs with ``torsional_friction``; module doc): the torsions (B, n)
        [N·m] about the normals (0 at rows without γ) and their margins γ_i f_n,i − |τ_i| [N·m];
        NaN without forces. None for hard batches.
    """

    inputs: BatchInputs
    options: PlanOptions
    forces: FloatArray
    status: np.ndarray
    margin: FloatArray
    cone_margins: FloatArray
    residual: FloatArray
    iterations: np.ndarray
    cuts: np.ndarray
    certified: np.ndarray
    torsions: FloatArray | None = None
    torsion_margins: FloatArray | None = None

    def __len__(self) -> int:
        return int(self.status.shape[0])

    @classmethod
    def from_arrays(
        cls, inputs: BatchInputs, options: PlanOptions, out: dict[str, np.ndarray]
    ) -> BatchPlan:
        """Assemble a plan from :func:`plan_rows` arrays (the measured fields computed here)."""
        out = dict(out)
        tau = out.pop("torsions", None)
        if inputs.torsional_friction is not None and tau is None:
            raise GraspError("torsions", "the torsions of a batch with torsional friction", "None")
        resid, cone = _measures(
            inputs, np.nan_to_num(out["forces"]), None if tau is None else np.nan_to_num(tau)
        )
        empty = out["status"] >= 2
        resid[empty] = np.nan
        cone[empty] = np.nan
        soft: dict[str, FloatArray] = {}
        if tau is not None and inputs.torsional_friction is not None:
            fn = np.einsum("bij,bij->bi", out["forces"], inputs.normals)
            room = inputs.torsional_friction * fn - np.abs(tau)
            room[empty] = np.nan
            soft = {"torsions": read_only(np.array(tau)), "torsion_margins": read_only(room)}
        fields = {k: read_only(v) if v.dtype == np.float64 else _frozen(v) for k, v in out.items()}
        return cls(
            inputs,
            options,
            cone_margins=read_only(cone),
            residual=read_only(resid),
            **fields,
            **soft,
        )

    @property
    def names(self) -> np.ndarray:
        """The status strings (B,)."""
        return status_names(self.status)

    def counts(self) -> dict[str, int]:
        """How many rows have each status."""
        found = np.bincount(self.status.astype(np.int64), minlength=len(_NAMES))
        return {name: int(k) for name, k in zip(_NAMES, found, strict=True)}

    def grasp(self, i: int) -> Grasp:
        """Row i as a validated :class:`~handctrl.Grasp`."""
        x = self.inputs
        gamma = None if x.torsional_friction is None else x.torsional_friction[i]
        return Grasp(
            x.points[i],
            x.normals[i],
            x.mu[i],
            x.wrench[i],
            x.f_min[i],
            x.f_max[i],
            torsional_friction=gamma,
        )

    def plan(self, i: int) -> ForcePlan:
        """Row i planned by :func:`~handctrl.plan_forces` (the same answer, with its report and,
        for an infeasible row, its diagnosis).
        """
        from handctrl.planning.planner import plan_forces

        return plan_forces(self.grasp(i), self.options)

    def check(self, *, residual_tol: float = 1e-8, cone_tol: float = 1e-9) -> BatchCheck:
        """Re-verify every row from scratch with independent numpy code: equilibrium (with the
        torsions' couples of soft contacts), true-cone margins, bounds and torsion limits
        |τ_i| <= γ_i f_n,i of admissible rows, λ_min(sym K) by LAPACK against the stored margin
        and, for ``"stable"`` rows, against the target (the certificate's tolerance; constant
        couples add nothing to K).
        """
        x, opts = self.inputs, self.options
        admissible = self.status <= 1
        f = np.where(admissible[:, None, None], self.forces, 0.0)
        tau = None
        if x.torsional_friction is not None:
            stored = np.zeros(f.shape[:2]) if self.torsions is None else self.torsions
            tau = np.where(admissible[:, None], stored, 0.0)
        resid, cone = _measures(x, f, tau)
        K, sigma = _sym_stiffness(x.points, f)
        lam = np.asarray(np.linalg.eigvalsh(K)[:, 0], dtype=np.float64)
        if opts.planar:
            lam = np.asarray(np.trace(K, axis1=1, axis2=2) / 2.0, dtype=np.float64)  # L (eq. 18)
        scale = np.abs(f).max(axis=(1, 2), initial=0.0)
        fn = np.einsum("bij,bij->bi", f, x.normals)
        slack = cone_tol * scale[:, None]
        target = 0.0 if opts.objective == "margin" else opts.margin
        delta = max(opts.tol, 1e-12) * 10.0 * sigma + 1e-15
        tests = {
            "equilibrium residual": admissible & (resid > residual_tol),
            "outside a true cone": admissible & (cone.min(axis=1) < -slack[:, 0]),
            "a normal force out of its bounds": admissible
            & np.any((fn < x.f_min - slack) | (fn > x.f_max + slack), axis=1),
            "stored λ_min differs": admissible & (np.abs(self.margin - lam) > delta),
            "claimed stable but λ_min below the target": (self.status == 0)
            & (lam < target - delta),
            "forces given for a row without admissible forces": ~admissible
            & ~np.all(np.isnan(self.forces), axis=(1, 2)),
        }
        if tau is not None and x.torsional_friction is not None:
            room = x.torsional_friction * fn - np.abs(tau)
            reach = np.sqrt(np.einsum("bij,bij->bi", x.points, x.points)).max(axis=1, initial=0.0)
            beyond = np.any(room < -slack * reach[:, None], axis=1)  # [N·m]: the forces' × R
            tests["a torsion beyond its limit"] = admissible & beyond
            tests["torsions missing"] = admissible & (self.torsions is None)
        bad = np.zeros(len(self), dtype=bool)
        problems: list[str] = []
        for what, rows in tests.items():
            bad |= rows
            if rows.any():
                first = np.flatnonzero(rows)[:5].tolist()
                problems.append(f"{what}: {int(rows.sum())} rows, e.g. {first}")
        resid[~admissible] = np.nan
        return BatchCheck(not bad.any(), bad, resid, cone.min(axis=1), lam, tuple(problems))


def _sym_stiffness(points: FloatArray, forces: FloatArray) -> tuple[FloatArray, FloatArray]:
    r"""The batch's sym K = L I − sym M, M = Σ ρ_i f_iᵀ (eq. 3), (B, 3, 3), and σ = Σ|ρ_i||f_i| (B,),
    written out (the check's own computation).
    """
    M = np.einsum("bia,bic->bac", points, forces)
    L = np.trace(M, axis1=1, axis2=2)
    K = L[:, None, None] * np.eye(3) - 0.5 * (M + M.transpose(0, 2, 1))
    sigma = np.einsum(
        "bi,bi->b",
        np.sqrt(np.einsum("bij,bij->bi", points, points)),
        np.sqrt(np.einsum("bij,bij->bi", forces, forces)),
    )
    return K, sigma


def _frozen(a: np.ndarray) -> np.ndarray:
    out = np.array(a)
    out.setflags(write=False)
    return out


def residual_scale(inputs: BatchInputs) -> FloatArray:
    """|w_f| + |w_m|/R per row [N] (the wrench's share of a residual's scale)."""
    R = np.sqrt(np.einsum("bij,bij->bi", inputs.points, inputs.points)).max(axis=1)
    return np.array([wrench_scale(w, max(r, 1e-12)) for w, r in zip(inputs.wrench, R, strict=True)])
