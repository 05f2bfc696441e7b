r"""Plan forces and select gains in one call: the :class:`GraspPlan` the controller and viewer use."""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from handctrl import files
from handctrl._validation import FloatArray
from handctrl.errors import InfeasibleGraspError
from handctrl.gains.pads import Pads
from handctrl.gains.selector import GainBounds, gain_bounds
from handctrl.planning.grasp import Grasp
from handctrl.planning.options import PlanOptions
from handctrl.planning.planner import plan_forces
from handctrl.planning.result import ForcePlan

__all__ = ["GraspPlan", "GraspStatus", "plan_grasp"]

GraspStatus = Literal["stable", "stabilized", "no_compatible_gain", "infeasible"]
"""The verdict of :func:`plan_grasp` (see :attr:`GraspPlan.status`)."""


@dataclass(frozen=True, eq=False)
class GraspPlan:
    r"""Forces, their stability certificate and the finger gains for one grasp.

    Attributes
    ----------
    grasp
        The problem (object frame: points from the centre of mass).
    force_plan
        The :class:`~handctrl.ForcePlan` (forces, status, L-S-V report, cone margins).
    gains
        The :class:`~handctrl.GainBounds` (None when no admissible forces exist).
    status
        ``"stable"`` (the forces alone are stable; the gain rejects disturbances),
        ``"stabilized"`` (unstable forces made stable by k_p inside the window),
        ``"no_compatible_gain"`` (the Liapunov and contact-stability bounds contradict),
        ``"infeasible"`` (no equilibrium inside the friction cones).
    message
        One human sentence.
    """

    grasp: Grasp
    force_plan: ForcePlan
    gains: GainBounds | None
    status: GraspStatus
    message: str

    @property
    def forces(self) -> FloatArray:
        """Planned forces (n, 3) [N], applied by the fingers on the object (object frame)."""
        return self.force_plan.forces

    @property
    def kp(self) -> float:
        """Selected finger stiffness [N/m] (nan when there is none)."""
        return float("nan") if self.gains is None else self.gains.kp

    @property
    def kv(self) -> float:
        """Suggested finger damping [N·s/m] (nan without mass/inertia or gains)."""
        return float("nan") if self.gains is None else self.gains.kv

    @property
    def label(self) -> str:
        """Short status text for displays: e.g. ``"stabilized by k_p = 120 N/m"``, ``"no
        compatible gain"`` (the status in words).
        """
        if self.status == "stabilized":
            return f"stabilized by k_p = {self.kp:.4g} N/m"
        return self.status.replace("_", " ")

    @property
    def ok(self) -> bool:
        """Whether the grasp can be held: status "stable" or "stabilized"."""
        return self.status in ("stable", "stabilized")

    def summary(self) -> dict[str, Any]:
        """A JSON-ready dictionary of the plan (forces, L-S-V, bounds, gains, status)."""
        fp, gb = self.force_plan, self.gains
        rep = fp.report
        out: dict[str, Any] = {
            "status": self.status,
            "message": self.message,
            "forces": fp.forces.tolist(),
            "force_status": fp.status,
            "normal_forces": fp.normal_forces.tolist(),
            "tangential_forces": fp.tangential_forces.tolist(),
            "cone_margins": fp.cone_margins.tolist(),
            "torsions": None if fp.torsions is None else fp.torsions.tolist(),
            "torsion_margins": None if fp.torsion_margins is None else fp.torsion_margins.tolist(),
            "equilibrium_residual": fp.residual_norm,
            "L": rep.L,
            "S": rep.S,
            "V": rep.V,
            "eigenvalues": rep.eigenvalues.tolist(),
            "solve_time_s": fp.solve_time,
            "iterations": fp.iterations,
            "solver": fp.solver,
        }
        if gb is not None:
            out.update(
                {
                    "kp_lower": _finite(gb.lower),
                    "kp_upper": _finite(gb.upper),
                    "feasible": gb.feasible,
                    "kp": _finite(gb.kp),
                    "kv": _finite(gb.kv),
                    "damping_ratio": _finite(gb.damping_ratio),
                    "max_disturbance": _finite(gb.max_disturbance),
                    "limiting_contact": gb.limiting_contact,
                    "paper_sufficient_upper": _finite(gb.paper_sufficient_upper),
                    "paper_necessary_upper": _finite(gb.paper_necessary_upper),
                    "policy": gb.policy,
                    "upper_method": gb.upper_method,
                    "upper_bound": gb.upper_bound,
                    "static_upper": _finite(gb.static_upper),
                    "dynamic_upper": _finite(gb.dynamic_upper),
                    "contact_model": gb.contact_model,
                    "asymmetry": gb.asymmetry,
                    "neutral": list(gb.neutral),
                }
            )
        return out

    # -- files (handctrl.files: JSON or npz, schema-versioned, object frame) --------------------
    def to_dict(self) -> dict[str, Any]:
        """The JSON document of this GraspPlan (:func:`handctrl.files.to_dict`)."""
        return files.to_dict(self)

    @classmethod
    def from_dict(cls, document: Mapping[str, Any]) -> GraspPlan:
        """A GraspPlan from its document (:func:`handctrl.files.from_dict`): re-validated and
        re-checked (its force plan's check passes, its gains are re-computed).
        """
        return files.from_dict(cls, document)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write this GraspPlan to a ``.json`` or ``.npz`` file (:func:`handctrl.files.save`)."""
        return files.save(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> GraspPlan:
        """Read a GraspPlan written by :meth:`save` (:func:`handctrl.files.load`): re-validated and
        re-checked (its force plan's check passes, its gains are re-computed).
        """
        return files.load(path, cls)


def _finite(x: float) -> float | None:
    """JSON has no inf/nan: map them to None."""
    return float(x) if np.isfinite(x) else None


def _soft_inputs(
    grasp: Grasp, fp: ForcePlan, contact_model: str, pads: Any, torsions: Any
) -> tuple[Any, Any]:
    """The pads and torsions :func:`plan_grasp` gives the gains (its Notes)."""
    gamma = grasp.torsional_friction
    if gamma is None or fp.torsions is None:
        return pads, torsions
    if contact_model == "point":
        return pads, fp.torsions if torsions is None else torsions
    if pads is None and contact_model == "soft":
        pads = Pads(radius=0.0, torsional_friction=gamma)
    elif isinstance(pads, Pads) and pads.torsional_friction is None and pads.spin_stiffness is None:
        pads = dataclasses.replace(pads, torsional_friction=gamma)
    return pads, fp.torsions if torsions is None else torsions


def plan_grasp(
    grasp: Grasp,
    options: PlanOptions | None = None,
    *,
    disturbance: float = 0.0,
    rotation: float = 0.0,
    weights: Any = None,
    contact_model: str = "point",
    pads: Any = None,
    torsions: Any = None,
    upper_bound: str = "static",
    fingertip_inertia: Any = None,
    **overrides: Any,
) -> GraspPlan:
    r"""Plan the contact forces (:func:`~handctrl.plan_forces`) and size the gains
    (:func:`~handctrl.gain_bounds`) for the given disturbance, in one call.

    Parameters
    ----------
    grasp
        The problem.
    options, overrides
        The planner's :class:`~handctrl.PlanOptions` and fields replacing some of them (e.g.
        ``margin``, ``reference``, ``f_max``, ``solver``); ``planar`` applies to the gains too,
        and ``strict`` also raises :class:`~handctrl.InfeasibleGraspError` when no compatible
        gain exists.
    disturbance, rotation, weights, contact_model, pads, torsions, upper_bound, fingertip_inertia
        As in :func:`~handctrl.gain_bounds` (one simultaneous disturbance; the contact model of
        the gain window, ``"point"`` the paper's).

    Notes
    -----
    Soft contacts (a grasp with ``torsional_friction``): the planned torsions
    (:attr:`~handctrl.ForcePlan.torsions`) are the gains' ``torsions`` unless given (the point
    model uses them in its equilibrium check only: constant couples add nothing to its
    stiffness, :mod:`handctrl.planning.planner`). ``contact_model="soft"`` without ``pads``
    takes point pads with the grasp's γ (``Pads(radius=0,
    torsional_friction=grasp.torsional_friction)``), and pads with neither a torsional friction
    nor a spin stiffness take the grasp's γ (their spin locked, as the planner assumed).
    """
    opts = PlanOptions.resolve(options, overrides)
    planar, strict = opts.planar, opts.strict
    fp = plan_forces(grasp, opts)
    if fp.status == "infeasible":
        return GraspPlan(grasp, fp, None, "infeasible", fp.message)
    pads, torsions = _soft_inputs(grasp, fp, contact_model, pads, torsions)
    gb = gain_bounds(
        grasp,
        fp.forces,
        disturbance=disturbance,
        rotation=rotation,
        weights=weights,
        planar=planar,
        contact_model=contact_model,
        pads=pads,
        torsions=torsions,
        upper_bound=upper_bound,
        fingertip_inertia=fingertip_inertia,
    )
    status: GraspStatus
    if not gb.feasible:
        status, message = "no_compatible_gain", gb.message
        if strict:
            raise InfeasibleGraspError(message, problem=grasp, plan=fp, binding=("gains",))
    elif fp.status == "stable":
        status, message = "stable", f"stable force distribution; {gb.message}"
    else:
        status, message = "stabilized", f"unstable forces stabilized by the fingers: {gb.message}"
    return GraspPlan(grasp, fp, gb, status, message)
