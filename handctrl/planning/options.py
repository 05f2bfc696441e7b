r"""The force planner's options in one place: :class:`PlanOptions`, shared by :func:`plan_forces`,
:class:`ForcePlanner`, :func:`plan_many`, :func:`plan_grasp`, the scenarios and the command line.

Keyword arguments of those functions are a thin layer over it: ``plan_forces(grasp, margin=0.1)``
is ``plan_forces(grasp, PlanOptions(margin=0.1))``, and ``plan_forces(grasp, options, margin=0.1)``
is ``plan_forces(grasp, options.replace(margin=0.1))``. Every field is validated on construction;
the per-contact fields (``cone_margin``, ``f_max``, ``reference``) are checked against the number
of contacts when a grasp is planned (:meth:`PlanOptions.per_contact`,
:meth:`PlanOptions.reference_forces`).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import os
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from handctrl._validation import (
    FloatArray,
    as_bool,
    as_choice,
    as_float_array,
    as_int,
    as_per_contact,
    as_real_array,
    as_scalar,
    known_options,
    read_only,
)
from handctrl.errors import GraspError
from handctrl.planning.grasp import Grasp, load_scale

__all__ = [
    "BACKENDS",
    "BACKEND_ENV",
    "OBJECTIVES",
    "REFERENCE_SPAN",
    "Objective",
    "PlanOptions",
    "check_reference_span",
    "numba_available",
    "use_compiled",
]

Objective = Literal["norm", "margin"]
#: The planner's objectives: least |f − f_ref|², or the largest stability margin λ_min(sym K).
OBJECTIVES: tuple[Objective, ...] = ("norm", "margin")
#: The planner's backends: the compiled kernel (:mod:`~handctrl.planning.compiled`, extra
#: ``fast``), the numpy path (:mod:`~handctrl.planning.kernel` on the ``solver``'s model), or
#: ``"auto"``: $HANDCTRL_PLAN_BACKEND if set, else the kernel when Numba is installed.
BACKENDS = ("auto", "numba", "numpy")
#: The largest reference force per unit of its contact's f_max: the QP's answer is exact to
#: about eps·|f_ref| (its linear term), which beyond 10⁴ f_max exceeds the 1e-9 relative
#: tolerance of the plan's own check (:meth:`ForcePlan.check`). Most likely a unit slip.
REFERENCE_SPAN = 1e4
#: The environment variable read by ``backend="auto"`` (``"auto"``, ``"numba"`` or ``"numpy"``).
BACKEND_ENV = "HANDCTRL_PLAN_BACKEND"
_NUMBA: list[bool] = []


def numba_available() -> bool:
    """Whether Numba is installed (looked up once, without importing it)."""
    if not _NUMBA:
        _NUMBA.append(importlib.util.find_spec("numba") is not None)
    return _NUMBA[0]


def use_compiled(backend: str = "auto") -> bool:
    """Whether the offline planning path (new grasps' forces, the gain bounds' rotation
    brackets) runs compiled: ``"numba"`` (GraspError if Numba is missing), ``"numpy"``, or
    ``"auto"``: $HANDCTRL_PLAN_BACKEND if set (read at each call; a bad value is a GraspError
    naming it), else whether Numba is installed.
    """
    if backend == "auto":
        env = os.environ.get(BACKEND_ENV)
        if not env:
            return numba_available()
        backend = as_choice(BACKEND_ENV, env, BACKENDS)
        if backend == "auto":
            return numba_available()
        if backend == "numba":
            _needs_numba(f"${BACKEND_ENV}=numba")
    return backend == "numba"


def _needs_numba(source: str) -> None:
    if not numba_available():
        raise GraspError(
            "backend",
            "Numba for the compiled planner: pip install 'handctrl[fast]'",
            f"{source} without numba",
        )


@dataclass(frozen=True)
class PlanOptions:
    r"""How to plan the contact forces of a grasp (validated on construction).

    Attributes
    ----------
    stability
        Enforce :math:`\operatorname{sym}K(f) \succeq \text{margin}\cdot I` (eqs. 14–16) by cuts.
    margin
        Least stiffness eigenvalue λ_min(sym K) required [N·m/rad] (>= 0).
    cone_margin
        Least distance [N] of every force to the surface of its true friction cone, scalar or
        (n,) (>= 0). The contact-stability bound of :func:`~handctrl.gain_bounds` grows with it.
    f_max
        Upper bound on the normal forces [N], scalar or (n,) (overrides ``grasp.f_max``); None
        keeps the grasp's.
    reference
        ``None``: minimum-norm forces; a number or (n,): a desired grip, f_ref,i = g_i n_i [N];
        an (n, 3) array: forces to stay close to (e.g. the previous tick's plan). At most
        :data:`REFERENCE_SPAN` (10⁴) × each contact's f_max, or where f_max is infinite × the
        grasp's load scale (:func:`check_reference_span`).
    objective
        ``"norm"`` (½|f − f_ref|²) or ``"margin"`` (maximise λ_min(sym K) within the bounds;
        needs a finite f_max).
    facets
        Facets N of the inner friction pyramid per contact (>= 3).
    solver
        ``"daqp"`` (default), ``"proxqp"`` or any installed :mod:`qpsolvers` backend.
    planar
        In-plane problem (points in the xy plane): stability is L >= margin (eq. 4).
    strict
        Raise :class:`~handctrl.InfeasibleGraspError` instead of returning an infeasible plan.
    max_cuts
        Iteration cap of the cut loop per call (>= 1).
    cut_capacity
        How many stability cuts a :class:`ForcePlanner` keeps between calls (>= 1).
    cut_aim
        Cuts aim at margin + cut_aim·σ (σ = Σ|ρ_i||f_i|) so that the certificate λ_min >= margin
        holds exactly (>= 0).
    tol
        Relative tolerance of the stability verdict (as in :func:`~handctrl.analyze_stability`).
    backend
        ``"numba"``: new grasps (:func:`~handctrl.plan_forces`, :func:`~handctrl.plan_batch`,
        :func:`~handctrl.plan_many`) are planned by the compiled kernel
        (:mod:`~handctrl.planning.compiled`) where it can decide them — ``objective="norm"``,
        ``solver="daqp"``, not planar, forces found in the inner pyramids — and by the numpy
        path otherwise; ``"numpy"``: always the numpy path; ``"auto"`` (default):
        $HANDCTRL_PLAN_BACKEND if set, else ``"numba"`` when Numba is installed (as the
        controller's backend). Both give the same status and forces within the solver's
        tolerance (about 1e-12 relative). The kernel is loaded on the first plan (Numba's import
        and the compiled cache, about half a second; ``import handctrl`` never imports Numba). A
        :class:`~handctrl.ForcePlanner`'s warm re-plans go the same way: with ``"numba"`` each
        is one compiled call on the planner's own rows (the kept cuts, the QP warm-started from
        its last active set: :func:`~handctrl.planning.compiled.replan_one`), with ``"numpy"``
        the ``solver``'s model is warm-started; a planner may switch from call to call, the
        kept cuts follow.
    """

    stability: bool = True
    margin: float = 0.0
    cone_margin: float | FloatArray = 0.0
    f_max: float | FloatArray | None = None
    reference: float | FloatArray | None = None
    objective: Objective = "norm"
    facets: int = 8
    solver: str = "daqp"
    planar: bool = False
    strict: bool = False
    max_cuts: int = 60
    cut_capacity: int = 64
    cut_aim: float = 1e-5
    tol: float = 1e-9
    backend: str = "auto"

    def __post_init__(self) -> None:
        def put(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        for name in ("stability", "planar", "strict"):
            put(name, as_bool(name, getattr(self, name)))
        put("margin", as_scalar("margin", self.margin, minimum=0.0))
        put("cut_aim", as_scalar("cut_aim", self.cut_aim, minimum=0.0))
        put("tol", as_scalar("tol", self.tol, minimum=0.0))
        put("facets", as_int("facets", self.facets, minimum=3))
        put("max_cuts", as_int("max_cuts", self.max_cuts, minimum=1))
        put("cut_capacity", as_int("cut_capacity", self.cut_capacity, minimum=1))
        put("objective", as_choice("objective", self.objective, OBJECTIVES))
        put("backend", as_choice("backend", self.backend, BACKENDS))
        if self.backend == "numba":
            _needs_numba("'numba'")
        if not isinstance(self.solver, str) or not self.solver:
            raise GraspError("solver", "a solver name such as 'daqp'", repr(self.solver))
        put("cone_margin", _per_contact("cone_margin", self.cone_margin, minimum=0.0))
        if self.f_max is not None:
            put("f_max", _per_contact("f_max", self.f_max, minimum=0.0, strict=True, inf=True))
        if self.reference is not None:
            ref = as_float_array("reference", self.reference)
            if ref.ndim > 2 or (ref.ndim == 2 and ref.shape[1] != 3):
                raise GraspError(
                    "reference", "a grip (scalar or (n,)) or forces (n, 3)", f"shape {ref.shape}"
                )
            if ref.ndim <= 1 and np.any(ref < 0.0):
                raise GraspError("reference", "grips >= 0", f"{ref.min():g}")
            put("reference", float(ref) if ref.ndim == 0 else read_only(ref))

    def replace(self, **changes: Any) -> PlanOptions:
        """A copy with some fields changed (validated again); an unknown name is a GraspError
        listing the fields.
        """
        return dataclasses.replace(self, **_known(changes))

    @classmethod
    def resolve(cls, options: PlanOptions | None, overrides: dict[str, Any]) -> PlanOptions:
        """``options`` (default ``PlanOptions()``) with keyword ``overrides`` applied."""
        if options is None:
            if not overrides and cls is PlanOptions:  # the hot path: one frozen default
                if not _DEFAULT:
                    _DEFAULT.append(cls())
                return _DEFAULT[0]
            key = _cache_key(overrides) if cls is PlanOptions else None
            if key is None:
                return cls(**_known(overrides))
            opts = _RESOLVED.get(key)
            if opts is None:  # validated once per distinct set of scalar overrides
                opts = cls(**_known(overrides))
                if len(_RESOLVED) >= _RESOLVED_SIZE:
                    _RESOLVED.pop(next(iter(_RESOLVED)))
                _RESOLVED[key] = opts
            return opts
        if not isinstance(options, PlanOptions):
            raise GraspError("options", "a handctrl.PlanOptions", type(options).__name__)
        return options.replace(**overrides) if overrides else options

    @property
    def build(self) -> tuple[int, str, bool, int]:
        """The fields that shape the QP itself: (facets, solver, planar, cut_capacity).

        A :class:`~handctrl.ForcePlanner` is built for one set of them; the other fields may change
        from call to call.
        """
        return (self.facets, self.solver, self.planar, self.cut_capacity)

    @property
    def kernel(self) -> bool:
        """Whether new grasps go to the compiled kernel: ``backend`` resolved (``"auto"`` reads
        $HANDCTRL_PLAN_BACKEND at each call; a bad value is a GraspError naming it), and options
        the kernel plans (``objective="norm"``, ``solver="daqp"``, not planar).
        """
        if self.objective != "norm" or self.solver != "daqp" or self.planar:
            return False
        return use_compiled(self.backend)

    def per_contact(self, name: str, n: int) -> FloatArray:
        """The per-contact field ``name`` (``"cone_margin"`` or ``"f_max"``) as (n,) for a grasp of
        n contacts; GraspError naming the field if it has another length.
        """
        value = getattr(self, name)
        if isinstance(value, float):
            return np.full(n, value)
        if value.shape != (n,):
            raise GraspError(name, f"a scalar or shape ({n},)", f"shape {value.shape}")
        return np.array(value)

    def grasp_reference(self, grasp: Grasp) -> FloatArray | None:
        """:meth:`reference_forces` of ``grasp``: checked against its f_max and, where that is
        infinite, its load scale (:func:`~handctrl.planning.grasp.load_scale`).
        """
        if self.reference is None:
            return None
        load = load_scale(grasp.points, grasp.wrench, grasp.f_min)
        return self.reference_forces(grasp.normals, grasp.f_max, load)

    def reference_forces(
        self, normals: FloatArray, f_max: FloatArray | None = None, load: float = 0.0
    ) -> FloatArray | None:
        r"""The objective's f_ref (3n,) for contacts with inward ``normals`` (n, 3): ``None`` (no
        reference), the grips g_i along the normals, :math:`f_{ref,i} = g_i n_i` [N], or the
        (n, 3) reference forces themselves; checked against the contacts' ``f_max`` (n,) [N]
        when given, and the grasp's ``load`` scale [N] (:func:`~handctrl.planning.grasp.
        load_scale`) where f_max is infinite (:func:`check_reference_span`).
        """
        ref = self.reference
        if ref is None:
            return None
        n = normals.shape[0]
        if isinstance(ref, float) or ref.ndim == 1:
            grip = self.per_contact("reference", n)
            f_ref = grip[:, None] * normals
        elif ref.shape != (n, 3):
            raise GraspError(
                "reference", f"a grip (scalar or ({n},)) or forces ({n}, 3)", f"shape {ref.shape}"
            )
        else:
            f_ref = ref
        if f_max is not None:
            check_reference_span(f_ref, f_max, load)
        return f_ref.ravel()


def check_reference_span(f_ref: FloatArray, f_max: FloatArray, load: Any = 0.0) -> None:
    r"""Refuse reference forces f_ref (..., n, 3) [N] larger than :data:`REFERENCE_SPAN` times
    their contacts' f_max (..., n) [N], or where f_max is infinite times the grasp's ``load``
    scale (scalar or (...,) [N], :func:`~handctrl.planning.grasp.load_scale`; 0: no scale, no
    limit).

    The QP is solved in forces scaled by its largest force, |f_ref| included, and its rows
    are resolved to a fixed fraction of that scale: a reference far above the load and the
    bounds the forces must meet leaves them unresolved (equilibrium missed by more than the
    plan's own check accepts).

    Raises
    ------
    GraspError
        Naming ``reference``: a force :math:`|f_{ref,i}| > 10^4 f_{max,i}` (or 10⁴ × the load).
    """
    size = np.sqrt(np.einsum("...j,...j->...", f_ref, f_ref))
    finite = np.isfinite(f_max)
    scale = np.asarray(load, dtype=np.float64)[..., None]
    bound = np.where(finite, f_max, np.where(scale > 0.0, scale, np.inf))
    bad = size > REFERENCE_SPAN * bound
    if bad.any():
        at = np.unravel_index(int(np.flatnonzero(bad.ravel())[0]), bad.shape)
        i = int(at[-1])
        top = float(np.broadcast_to(bound, bad.shape)[at])
        what = "f_max" if bool(np.broadcast_to(finite, bad.shape)[at]) else "the load scale"
        raise GraspError(
            "reference",
            f"reference forces <= {REFERENCE_SPAN:g} × f_max (or × the load where f_max is "
            "infinite)",
            f"{float(size[at]):g} N",
            detail=f"expected reference forces of at most {REFERENCE_SPAN:g} × f_max, or where "
            f"f_max is infinite {REFERENCE_SPAN:g} × the load scale max(|w_f| + |w_m|/R, f_min) "
            "(the planner resolves its rows to a fixed fraction of its largest force: beyond "
            "that the equilibrium is missed by more than its own check accepts — a unit slip?), "
            f"got {float(size[at]):g} N at contact {i} with {what} = {top:g} N",
        )


FIELDS = tuple(f.name for f in dataclasses.fields(PlanOptions))
_DEFAULT: list[PlanOptions] = []  # PlanOptions(), built once (frozen: shared safely)
#: PlanOptions of keyword overrides of plain scalars (bool, int, float, str, None), by the
#: overrides with their types (so that True and 1 stay apart): the frozen options are shared.
_RESOLVED: dict[tuple[Any, ...], PlanOptions] = {}
_RESOLVED_SIZE = 64
_SCALARS = (bool, int, float, str, type(None))


def _cache_key(overrides: dict[str, Any]) -> tuple[Any, ...] | None:
    """The key of scalar overrides in :data:`_RESOLVED`, or None (an array or another type)."""
    items = []
    for name, value in overrides.items():
        kind = type(value)
        if kind not in _SCALARS:
            return None
        items.append((name, kind, value))
    items.sort(key=lambda item: item[0])
    return tuple(items)


def _known(changes: dict[str, Any]) -> dict[str, Any]:
    return known_options(changes, FIELDS, "a planner option")


def _per_contact(
    name: str, value: Any, *, minimum: float, strict: bool = False, inf: bool = False
) -> float | FloatArray:
    """A scalar or (n,) array of values >= minimum (> if strict; +inf allowed with ``inf``)."""
    arr = np.asarray(as_real_array(name, value), dtype=np.float64)
    if arr.ndim > 1:
        raise GraspError(name, "a scalar or (n,)", f"shape {arr.shape}")
    n = 1 if arr.ndim == 0 else arr.shape[0]
    checked = as_per_contact(name, arr, n, minimum=minimum, strict=strict, allow_inf=inf)
    return float(checked[0]) if arr.ndim == 0 else read_only(checked)
