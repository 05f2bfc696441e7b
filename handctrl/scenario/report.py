"""Results as JSON-ready dictionaries: what ``handctrl … --json`` prints and ``handctrl demo``
writes beside its page.

One builder per result, each key named after the attribute it holds, so that the same number has
the same name everywhere: :func:`stability_summary` (a
:class:`~handctrl.StabilityReport`: L, S, V, conditions 14–16, the principal stiffness axes,
which part of equilibrium holds), :func:`gains_summary` (a :class:`~handctrl.GainBounds`: both
bounds, the window, the selected gains, the limiting contact, the paper's (79)/(80)),
:func:`plan_summary` (a :class:`~handctrl.GraspPlan`: status, contact labels, forces, the force
plan with its certificate and cut count, and the gains), and :func:`scenario_summary` (a built
scenario: the object and its pose, the contacts in the object and palm frames, the wrench, the
disturbance, the plan, the build timings and, for a hand, the placement).

Every value is a plain Python number, string, list, dict or None; inf, -inf and nan are the
strings ``"inf"``, ``"-inf"`` and ``"nan"`` (:func:`handctrl.files.json_ready`), so that
``json.dumps(..., allow_nan=False)`` writes standard JSON.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from handctrl.files import json_ready
from handctrl.scenario.data import ScenarioData

if TYPE_CHECKING:
    from handctrl.gains import GainBounds, GraspPlan
    from handctrl.planning import ForcePlan
    from handctrl.theory import StabilityReport

__all__ = [
    "force_plan_summary",
    "gains_summary",
    "plan_summary",
    "scenario_summary",
    "stability_summary",
]


def stability_summary(rep: StabilityReport) -> dict[str, Any]:
    """The L-S-V certificate of a force distribution (eqs. 3, 10–18) as JSON values.

    ``eigenvectors`` are the principal stiffness axes as rows (the i-th belongs to the i-th of
    the ascending ``eigenvalues`` [N·m/rad]); ``conditions`` are the left-hand sides (L, L² + S,
    LS − V) of conditions 14–16.
    """
    return json_ready(
        {
            "L": rep.L,
            "S": rep.S,
            "V": rep.V,
            "conditions": list(rep.conditions),
            "eigenvalues": rep.eigenvalues,
            "eigenvectors": rep.eigenvectors.T,
            "margin": rep.margin,
            "stable": rep.stable,
            "planar": rep.planar,
            "asymmetry": rep.asymmetry,
            "net_force": rep.net_force,
            "net_moment": rep.net_moment,
            "force_balanced": rep.force_balanced,
            "moment_balanced": rep.moment_balanced,
            "in_equilibrium": rep.in_equilibrium,
            "scale": rep.scale,
            "tol": rep.tol,
            "message": rep.message,
        }
    )


def gains_summary(gb: GainBounds) -> dict[str, Any]:
    """The finger-gain window (eqs. 65–68, §7) and the selected gains as JSON values [N/m],
    [N·s/m], [m], [rad].
    """
    return json_ready(
        {
            "lower": gb.lower,
            "contact_lower": gb.contact_lower,
            "upper": gb.upper,
            "window": list(gb.window),
            "feasible": gb.feasible,
            "kp": gb.kp,
            "kv": gb.kv,
            "damping_ratio": gb.damping_ratio,
            "max_disturbance": gb.max_disturbance,
            "limiting_contact": gb.limiting_contact,
            "lower_per_contact": gb.lower_per_contact,
            "upper_per_contact": gb.upper_per_contact,
            "upper_translation": gb.upper_translation,
            "paper_sufficient_upper": gb.paper_sufficient_upper,
            "paper_necessary_upper": gb.paper_necessary_upper,
            "stiffness_center": gb.stiffness_center,
            "natural_gain": gb.natural_gain,
            "disturbance": gb.disturbance,
            "rotation": gb.rotation,
            "planar": gb.planar,
            "contact_model": gb.contact_model,
            "upper_bound": gb.upper_bound,
            "upper_method": gb.upper_method,
            "neutral": list(gb.neutral),
            "policy": gb.policy,
            "message": gb.message,
        }
    )


def force_plan_summary(fp: ForcePlan) -> dict[str, Any]:
    """A :class:`~handctrl.ForcePlan` as JSON values: forces [N] (object frame), their parts,
    true-cone margins, the equilibrium residual, the solver's work (solves, cuts) and the
    certificate (:func:`stability_summary`); for soft contacts also the torsions [N·m], their
    margins to the limits |τ_i| <= γ_i f_n,i and the least γ an infeasible grasp needs.
    """
    soft = {}
    if fp.torsions is not None:
        soft = {
            "torsions": fp.torsions,
            "torsion_margins": fp.torsion_margins,
            "required_torsional_friction": fp.required_torsional_friction,
        }
    return json_ready(
        {
            **soft,
            "status": fp.status,
            "message": fp.message,
            "forces": fp.forces,
            "normal_forces": fp.normal_forces,
            "tangential_forces": fp.tangential_forces,
            "cone_margins": fp.cone_margins,
            "residual": fp.residual,
            "equilibrium_residual": fp.residual_norm,
            "margin_target": fp.margin_target,
            "binding": list(fp.binding),
            "required_mu": fp.required_mu,
            "required_f_max": fp.required_f_max,
            "solver": fp.solver,
            "iterations": fp.iterations,
            "cuts": fp.cuts,
            "converged": fp.converged,
            "solve_time_s": fp.solve_time,
            "planar": fp.planar,
            "stability": stability_summary(fp.report),
        }
    )


def plan_summary(plan: GraspPlan) -> dict[str, Any]:
    """A :class:`~handctrl.GraspPlan` as JSON values: its status, the contact labels, the force
    plan (:func:`force_plan_summary`) and the gains (:func:`gains_summary`, None when there are
    no admissible forces).
    """
    g = plan.grasp
    return {
        "status": plan.status,
        "label": plan.label,
        "message": plan.message,
        "contacts": list(g.labels) if g.labels is not None else [str(i) for i in range(g.n)],
        "force_plan": force_plan_summary(plan.force_plan),
        "gains": None if plan.gains is None else gains_summary(plan.gains),
    }


def scenario_summary(scenario: ScenarioData) -> dict[str, Any]:
    """A JSON-ready dictionary of ``scenario`` (module docstring)."""
    cfg, g = scenario.config, scenario.grasp
    out: dict[str, Any] = {
        "name": scenario.name,
        "description": cfg.description,
        "file": scenario.source,
        "hand": None if scenario.hand is None else scenario.hand.name,
        "object": {
            "shape": cfg.object.shape,
            "mass": float(scenario.shape.mass),
            "transform_object_to_palm": scenario.transform_object_to_palm,
        },
        "planar": cfg.planar,
        "forces_given": scenario.forces_given,
        "contacts": {
            "labels": None if g.labels is None else list(g.labels),
            "mu": g.mu,
            "points": g.points,
            "normals": g.normals,
            "points_in_palm": scenario.points_in_palm,
            "normals_in_palm": scenario.normals_in_palm,
            "forces_in_palm": scenario.forces_in_palm,
        },
        "wrench": g.wrench,
        "disturbance": {
            "translation": cfg.disturbance.translation,
            "rotation": cfg.disturbance.rotation,
        },
        "status": scenario.status,
        "label": scenario.label,
        "plan": plan_summary(scenario.grasp_plan),
        "timings_s": dict(scenario.timings),
    }
    placement = scenario.placement
    if placement is not None:
        out["placement"] = {
            "q": placement.q,
            "max_residual": placement.max_residual,
            "restarts": list(placement.restarts),
            "fingertip_positions": placement.fingertip_positions,
        }
    return json_ready(out)
