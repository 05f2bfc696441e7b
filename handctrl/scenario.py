r"""Build a scenario: shape, hand, contacts, Grasp, placement and GraspPlan from a config.

:func:`build_scenario` turns a :class:`~handctrl.config.ScenarioConfig` (or a file, a shipped name
such as ``"allegro_sphere"``, or a mapping) into a frozen :class:`Scenario` holding everything the
command line, the viewer and the controller need.

Frames. The palm frame is the hand model's root frame; for a bare grasp (``hand: null``) it is
simply the world frame the pose and gravity are given in. The object frame has its origin at the
centre of mass O. With the object pose :math:`p_{palm} = R\,p_{obj} + t`
(``transform_object_to_palm``), the planner works in the object frame, so the grasp's external
wrench is the weight expressed there:

.. math:: w = [\,m R^T g_{palm},\ 0\,]

(gravity acts at O: no moment). Contact points, normals and forces are turned into the palm frame
for the viewer and the controller: :math:`c = R\rho + t`, :math:`n_{palm} = R n`,
:math:`f_{palm} = R f`.

Forces. Planned by :func:`~handctrl.plan_grasp` (forces, L-S-V certificate, gain window), or —
for ``contacts.forces`` given, e.g. the paper's :math:`f_i = f_n n_i + f_t\tau_i` (eq. 52) —
analysed as they are: their certificate and gain window, status ``"infeasible"`` when they leave a
friction cone or a normal-force bound.

Every problem found while building raises one :class:`~handctrl.errors.ConfigError` naming the
file and the field (e.g. a contact the hand cannot reach: ``contacts.directions``).
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ._validation import FloatArray
from .config import (
    BoxObject,
    CylinderObject,
    DirectionContacts,
    ExplicitContacts,
    ScenarioConfig,
    SphereObject,
    SuperellipseContacts,
    SuperEllipseObject,
    load_config,
    parse_config,
)
from .damping import suggest_damping
from .errors import ConfigError, GraspError
from .forceplan import ForcePlan, PlanStatus, relative_residual
from .gains import SAFETY, gain_bounds
from .geometry import cone_margin
from .grasp import Grasp
from .grasp_plan import GraspPlan, GraspStatus, plan_grasp
from .shapes import Box, Cylinder, Shape, Sphere, SuperEllipse
from .stability import StabilityReport, analyze_stability

if TYPE_CHECKING:
    from .controller import HandController
    from .hand import Hand
    from .placement import Placement
    from .viewer import GraspViewer

__all__ = ["Scenario", "ScenarioResult", "build_scenario"]

#: Largest distance [m] of an explicit contact point from the object's surface.
SURFACE_TOL = 1e-5
#: Largest |n − n_shape| of an explicit normal against the shape's inward normal.
NORMAL_TOL = 1e-3
#: Largest relative equilibrium residual of given forces (:func:`relative_residual`).
EQUILIBRIUM_TOL = 1e-6

_STATUS_KIND = {
    "stable": "stable",
    "stabilized": "stabilized",
    "no compatible gain": "unstable",
    "infeasible": "unstable",
}
#: Config field named by an error about a Grasp/planner argument.
_FIELDS = {
    "mu": "friction",
    "f_min": "forces.f_min",
    "f_max": "forces.f_max",
    "reference": "forces.grip",
    "margin": "forces.margin",
    "solver": "forces.solver",
    "rotation": "disturbance.rotation",
    "disturbance": "disturbance.translation",
    "points": "contacts",
    "normals": "contacts",
    "forces": "contacts",
    "mass": "object",
    "direction": "contacts.directions",
    "directions": "contacts.directions",
}


@contextlib.contextmanager
def _named(cfg: ScenarioConfig, field: str | None = None) -> Iterator[None]:
    """Re-raise a GraspError (not already a ConfigError) as a ConfigError naming the field."""
    try:
        yield
    except ConfigError:
        raise
    except GraspError as exc:
        name = field or _FIELDS.get(exc.argument or "", exc.argument)
        text = str(exc)
        if exc.argument and text.startswith(f"{exc.argument}: "):
            text = text[len(exc.argument) + 2 :]  # the field replaces the argument's name
        raise cfg.error(name or "config", text) from exc


@dataclass(frozen=True, eq=False)
class Scenario:
    r"""A built scenario (:func:`build_scenario`): the problem, its placement and its plan.

    Attributes
    ----------
    config
        The validated :class:`~handctrl.config.ScenarioConfig`.
    shape
        The object (:mod:`handctrl.shapes`), centred at its centre of mass.
    hand
        The :class:`~handctrl.hand.Hand` (its gravity set to the scenario's), or None.
    placement
        The :class:`~handctrl.placement.Placement` (hand configuration q, fingertip targets), or
        None for a bare grasp.
    grasp
        The :class:`~handctrl.Grasp` in the **object frame** (wrench = the weight, eq. 1).
    transform_object_to_palm
        (4, 4): :math:`p_{palm} = R p_{obj} + t`.
    grasp_plan
        The :class:`~handctrl.GraspPlan` (forces in the object frame, gains, status).
    forces_given
        Whether the forces were given by the config (analysed) rather than planned.
    timings
        Wall times [s] of the build steps: ``hand``, ``placement``, ``plan``, ``total``.
    """

    config: ScenarioConfig
    shape: Shape
    hand: Hand | None
    placement: Placement | None
    grasp: Grasp
    transform_object_to_palm: FloatArray
    grasp_plan: GraspPlan
    forces_given: bool
    timings: Mapping[str, float]

    # -- names and verdict -----------------------------------------------------------------
    @property
    def name(self) -> str:
        """The scenario's name (else its file's stem)."""
        return self.config.title

    @property
    def source(self) -> str | None:
        """The file the scenario was read from."""
        return self.config.source

    @property
    def status(self) -> GraspStatus:
        """``"stable"``, ``"stabilized"``, ``"no compatible gain"`` or ``"infeasible"``."""
        return self.grasp_plan.status

    @property
    def label(self) -> str:
        """Short status text, e.g. ``"stabilized by k_p = 70 N/m"``."""
        return self.grasp_plan.label

    @property
    def planar(self) -> bool:
        return self.config.planar

    @property
    def duration(self) -> float:
        """Length of the demo run [s] (``controller.duration``; 0.5 s by default)."""
        return 0.5 if self.config.controller is None else self.config.controller.duration

    # -- the palm frame --------------------------------------------------------------------
    @property
    def rotation(self) -> FloatArray:
        """R (3, 3) of ``transform_object_to_palm``."""
        return self.transform_object_to_palm[:3, :3]

    @property
    def points_in_palm(self) -> FloatArray:
        """Contact points :math:`R\\rho_i + t` (n, 3) [m]."""
        T = self.transform_object_to_palm
        return self.grasp.points @ T[:3, :3].T + T[:3, 3]

    @property
    def normals_in_palm(self) -> FloatArray:
        """Inward unit normals :math:`R n_i` (n, 3)."""
        return self.grasp.normals @ self.rotation.T

    @property
    def forces_in_palm(self) -> FloatArray:
        """Planned (or given) finger forces on the object :math:`R f_i` (n, 3) [N]."""
        return self.grasp_plan.forces @ self.rotation.T

    @property
    def gravity_in_object(self) -> FloatArray:
        """Gravity in the object frame :math:`R^T g` (3,) [m/s²]."""
        return self.rotation.T @ np.asarray(self.config.gravity, dtype=np.float64)

    # -- controller ------------------------------------------------------------------------
    def controller_gains(self) -> tuple[float, float, str]:
        r"""(k_p [N/m], k_v [N·s/m], why) for the controller.

        The config's ``controller.kp``/``kv`` win; else the plan's gains. When the window is
        empty ("no compatible gain") Liapunov stability is kept: :math:`k_p` = ``SAFETY`` × the
        lower bound (the contacts may slip under the full disturbance), with the damping that
        critically damps the object's slowest mode at that gain (eq. 62).
        """
        plan, ctl = self.grasp_plan, self.config.controller
        gains = plan.gains
        if gains is None:
            raise GraspError(
                f"grasp_plan: {self.name!r} has no admissible forces ({plan.message}): "
                "there is nothing to control",
                argument="grasp_plan",
                expected="status stable/stabilized",
                received=plan.status,
            )
        kp, why = plan.kp, f"selected: {gains.policy}"
        if not np.isfinite(kp):
            floor = max(gains.lower, gains.contact_lower)
            kp = SAFETY * floor if 0 < floor < np.inf else gains.upper / SAFETY
            why = f"no compatible gain: {SAFETY:g} × the Liapunov lower bound (contacts may slip)"
        if ctl is not None and ctl.kp is not None:
            kp, why = ctl.kp, "controller.kp of the config"
        kv = plan.kv if ctl is None or ctl.kp is None else float("nan")
        if ctl is not None and ctl.kv is not None:
            kv = ctl.kv
        elif not np.isfinite(kv):
            rep = plan.force_plan.report
            sym_k = rep.eigenvectors @ np.diag(rep.eigenvalues) @ rep.eigenvectors.T
            kv = suggest_damping(self.grasp, self.grasp.points, sym_k, np.ones(self.grasp.n), kp)[0]
        return float(kp), float(kv), why

    def controller(self, **overrides: Any) -> HandController:
        """The :class:`~handctrl.controller.HandController` of a hand scenario: fingertip springs
        k_p (:meth:`controller_gains`) around the placement's fingertips and the planned forces
        in the palm frame, with the null-space posture at the placement's q. ``overrides`` are
        passed to HandController (e.g. ``mode="joint"``, ``kp=...``)."""
        from .controller import HandController

        if self.hand is None or self.placement is None:
            raise GraspError(
                f"hand: {self.name!r} is a bare grasp (hand: null); a controller needs a hand",
                argument="hand",
                expected="a hand scenario",
                received="None",
            )
        kp, kv, _ = self.controller_gains()
        ctl = self.config.controller
        kwargs: dict[str, Any] = {
            "kp": kp,
            "kv": kv,
            "q_target": self.placement.q,
            "null_kp": 0.05 if ctl is None else ctl.null_kp,
            "null_kv": 0.002 if ctl is None else ctl.null_kv,
            "mode": "cartesian" if ctl is None else ctl.mode,
        }
        kwargs.update(overrides)
        return HandController(
            self.hand, self.placement.fingertip_positions, self.forces_in_palm, **kwargs
        )

    # -- viewer and reports ----------------------------------------------------------------
    def show(self, viewer: GraspViewer | None = None, *, scale: float | None = None) -> GraspViewer:
        """Draw the scenario into ``viewer`` (a new :class:`~handctrl.viewer.GraspViewer` with
        the hand if None; a planar scenario is then seen from above its plane): the hand at q,
        the object at its pose, contacts, friction cones, forces, the stiffness axes (stabilised
        by k_p when the plan needs the fingers) and the status label. Returns the viewer
        (``.save_html(path)`` writes the page)."""
        from .viewer import GraspViewer

        if viewer is None:
            # planar problems are seen from above the object's plane, others from the side
            view = (0.0, -0.35, 1.0) if self.planar else (1.0, -1.0, 0.3)
            viewer = GraspViewer(
                self.hand, title=f"handctrl: {self.name}", view_direction=self.rotation @ view
            )
        plan = self.grasp_plan
        kp = plan.kp if plan.status == "stabilized" else None
        viewer.show_grasp(
            self.points_in_palm,
            self.normals_in_palm,
            self.grasp.mu,
            self.forces_in_palm,
            shape=self.shape,
            transform_object_to_world=self.transform_object_to_palm,
            q=None if self.placement is None else self.placement.q,
            kp=kp,
            status=f"{self.name}: {plan.label}",
            status_kind=_STATUS_KIND[plan.status],
            scale=scale,
        )
        return viewer

    def summary(self) -> dict[str, Any]:
        """A JSON-ready dictionary: the scenario, the object, the contacts (object and palm
        frames), the placement and the plan (:meth:`GraspPlan.summary`)."""
        cfg, g = self.config, self.grasp
        out: dict[str, Any] = {
            "name": self.name,
            "description": cfg.description,
            "file": self.source,
            "hand": None if self.hand is None else self.hand.name,
            "object": {
                "shape": cfg.object.shape,
                "mass": float(self.shape.mass),
                "transform_object_to_palm": self.transform_object_to_palm.tolist(),
            },
            "planar": cfg.planar,
            "forces_given": self.forces_given,
            "contacts": {
                "labels": None if g.labels is None else list(g.labels),
                "mu": g.mu.tolist(),
                "points": g.points.tolist(),
                "normals": g.normals.tolist(),
                "points_in_palm": self.points_in_palm.tolist(),
                "normals_in_palm": self.normals_in_palm.tolist(),
                "forces_in_palm": self.forces_in_palm.tolist(),
            },
            "wrench": g.wrench.tolist(),
            "disturbance": {
                "translation": cfg.disturbance.translation,
                "rotation": cfg.disturbance.rotation,
            },
            "status": self.status,
            "label": self.label,
            "plan": self.grasp_plan.summary(),
            "timings_s": dict(self.timings),
        }
        if self.placement is not None:
            out["placement"] = {
                "q": self.placement.q.tolist(),
                "max_residual": self.placement.max_residual,
                "restarts": list(self.placement.restarts),
                "fingertip_positions": self.placement.fingertip_positions.tolist(),
            }
        return out

    def __repr__(self) -> str:
        hand = "bare" if self.hand is None else self.hand.name
        return f"Scenario({self.name!r}, {hand}, n={self.grasp.n}, status={self.status!r})"


#: The brief's name for the result of :func:`build_scenario`.
ScenarioResult = Scenario


# -- building ----------------------------------------------------------------------------------
def _shape(cfg: ScenarioConfig) -> Shape:
    o = cfg.object
    if isinstance(o, SphereObject):
        return Sphere.with_mass(o.radius, o.mass) if o.mass else Sphere(o.radius, o.density)  # type: ignore[arg-type]
    if isinstance(o, BoxObject):
        size = tuple(o.size)
        return Box.with_mass(size, o.mass) if o.mass else Box(size, o.density)  # type: ignore[arg-type]
    b = o.a if o.b is None else o.b
    if isinstance(o, CylinderObject):
        if o.mass:
            return Cylinder.with_mass(o.a, b, o.m, o.height, o.mass)
        return Cylinder(o.a, b, o.m, o.height, o.density)  # type: ignore[arg-type]
    assert isinstance(o, SuperEllipseObject)  # the union is exhaustive
    if o.mass:
        return SuperEllipse.with_mass(o.a, b, o.m, o.mass, o.thickness)
    return SuperEllipse(o.a, b, o.m, o.thickness, o.density)  # type: ignore[arg-type]


def _check_explicit(shape: Shape, c: ExplicitContacts, cfg: ScenarioConfig) -> None:
    """Explicit points on the surface, normals the shape's inward normals there."""
    p = np.asarray(c.points, dtype=np.float64)
    n = np.asarray(c.normals, dtype=np.float64)
    off = np.abs(shape.signed_distance(p))
    if off.max() > SURFACE_TOL:
        i = int(np.argmax(off))
        raise cfg.error(
            f"contacts.points[{i}]",
            f"expected a point on the object's surface (within {SURFACE_TOL:g} m), this one is "
            f"{off[i]:.3g} m off",
        )
    with _named(cfg, "contacts.points"):
        want = shape.normal(p)
    for i in range(len(p)):
        ok = np.linalg.norm(n[i] - want[i]) <= NORMAL_TOL
        if not ok and isinstance(shape, Box):  # an edge or corner: any face through the point
            k = int(np.argmax(np.abs(n[i])))
            ok = (
                abs(abs(n[i, k]) - 1.0) <= NORMAL_TOL
                and abs(abs(p[i, k]) - shape.half[k]) <= SURFACE_TOL
                and np.sign(n[i, k]) == -np.sign(p[i, k])
            )
        if not ok:
            hint = " (outward? normals point into the object)" if n[i] @ want[i] < 0 else ""
            raise cfg.error(
                f"contacts.normals[{i}]",
                f"expected the inward unit normal of the surface at points[{i}], "
                f"{np.round(want[i], 6).tolist()}, got {n[i].tolist()}{hint}",
            )


def _contacts(cfg: ScenarioConfig, shape: Shape, hand: Hand | None) -> dict[str, Any]:
    """Placement inputs: ``directions`` or ``points`` (+ ``normals``, given ``forces``)."""
    c = cfg.contacts
    if c == "default":
        assert hand is not None  # checked by the config
        if hand.grasp_hint is None:
            raise cfg.error(
                "contacts",
                f"hand {hand.name!r} has no grasp hint in its registry entry; give directions",
            )
        return {"directions": np.array(hand.grasp_hint.directions), "field": "contacts"}
    if isinstance(c, DirectionContacts):
        return {
            "directions": np.asarray(c.directions, dtype=np.float64),
            "field": "contacts.directions",
        }
    if isinstance(c, ExplicitContacts):
        _check_explicit(shape, c, cfg)
        forces = None if c.forces is None else np.asarray(c.forces, dtype=np.float64)
        return {
            "points": np.asarray(c.points, dtype=np.float64),
            "normals": np.asarray(c.normals, dtype=np.float64),
            "forces": forces,
            "field": "contacts.points",
            "forces_field": "contacts.forces",
        }
    assert isinstance(c, SuperellipseContacts)
    o = cfg.object
    assert isinstance(o, (SuperEllipseObject, CylinderObject))
    section = SuperEllipse(o.a, o.a if o.b is None else o.b, o.m)
    with _named(cfg, "contacts.psi"):
        placed = section.contacts(c.psi, fn=c.fn, ft=c.ft) if c.given else section.contacts(c.psi)
    return {
        "points": np.array(placed.points),
        "normals": np.array(placed.normals),
        "forces": None if placed.forces is None else np.array(placed.forces),
        "field": "contacts.psi",
        "forces_field": "contacts.fn",
    }


def _per_contact(value: Any) -> Any:
    return np.asarray(value, dtype=np.float64) if isinstance(value, list) else value


def _given_plan(grasp: Grasp, forces: FloatArray, planar: bool, margin: float) -> ForcePlan:
    """A ForcePlan for forces that are analysed, not planned (status from their certificate)."""
    t0 = time.perf_counter()
    residual = grasp.equilibrium_residual(forces)
    report = analyze_stability(grasp.points, forces, planar=planar)
    assert isinstance(report, StabilityReport)
    margins = cone_margin(forces, grasp.normals, grasp.mu)
    fn = np.einsum("ij,ij->i", forces, grasp.normals)
    ft = np.linalg.norm(forces - fn[:, None] * grasp.normals, axis=1)
    tol = 1e-9 * max(float(np.abs(forces).max()), 1e-300)
    binding = tuple(
        name
        for name, bad in (
            ("friction", bool(np.any(margins < -tol))),
            ("f_min", bool(np.any(fn < np.asarray(grasp.f_min) - tol))),
            ("f_max", bool(np.any(fn > np.asarray(grasp.f_max) + tol))),
        )
        if bad
    )
    status: PlanStatus
    if binding:
        status, message = (
            "infeasible",
            (
                f"the given forces are not admissible: they violate {', '.join(binding)} "
                f"(least cone margin {margins.min():.4g} N)"
            ),
        )
    elif report.stable and report.margin >= margin - report.tol * report.scale:
        status, message = "stable", f"the given forces are stable: {report.message}"
    else:
        status, message = "unstable", f"the given forces are {report.message}"
    return ForcePlan(
        forces=np.array(forces),
        status=status,
        message=message,
        report=report,
        residual=residual,
        residual_norm=relative_residual(grasp, forces, residual),
        cone_margins=margins,
        normal_forces=fn,
        tangential_forces=ft,
        iterations=0,
        cuts=0,
        solve_time=time.perf_counter() - t0,
        solver="given",
        margin_target=margin,
        binding=binding,
        converged=True,
        grasp=grasp,
        planar=planar,
    )


def _analyse(grasp: Grasp, fp: ForcePlan, cfg: ScenarioConfig) -> GraspPlan:
    """The GraspPlan of given forces (the status rules of :func:`~handctrl.plan_grasp`)."""
    if fp.status == "infeasible":
        return GraspPlan(grasp, fp, None, "infeasible", fp.message)
    gb = gain_bounds(
        grasp,
        fp.forces,
        disturbance=cfg.disturbance.translation,
        rotation=cfg.disturbance.rotation,
        planar=cfg.planar,
    )
    status: GraspStatus
    if not gb.feasible:
        status, message = "no compatible gain", gb.message
    elif fp.status == "stable":
        status, message = "stable", f"stable force distribution; {gb.message}"
    else:
        status, message = "stabilized", f"unstable forces stabilized by the fingers: {gb.message}"
    return GraspPlan(grasp, fp, gb, status, message)


def _load(config: Any) -> ScenarioConfig:
    if isinstance(config, ScenarioConfig):
        return config
    if isinstance(config, Mapping):
        return parse_config(config)
    if isinstance(config, (str, os.PathLike)):
        return load_config(config)
    raise GraspError(
        f"config: expected a ScenarioConfig, a mapping, a path or a shipped name, got "
        f"{type(config).__name__}",
        argument="config",
        expected="ScenarioConfig | path | name",
        received=type(config).__name__,
    )


def build_scenario(config: Any, *, hand: Hand | None = None) -> Scenario:
    r"""Build a scenario: the shape, the hand and its placement, the Grasp and its plan.

    Parameters
    ----------
    config
        A :class:`~handctrl.config.ScenarioConfig`, a path to a YAML file, a shipped name
        (``"allegro_sphere"``, see :func:`~handctrl.config.known_configs`) or a mapping.
    hand
        Reuse an already loaded :class:`~handctrl.hand.Hand` (it must be the config's hand);
        its gravity is set to the scenario's gravity.

    Returns
    -------
    Scenario
        Frozen; see its attributes. A grasp that cannot be held is not an error: it is the plan's
        status (``"no compatible gain"``, ``"infeasible"``).

    Raises
    ------
    ConfigError
        Naming the file and the field: a schema violation, a contact off the surface, a contact
        the hand cannot reach (``ReachError`` chained), a count that does not match the hand.
    """
    t_start = time.perf_counter()
    cfg = _load(config)
    with _named(cfg, "object"):
        shape = _shape(cfg)
    t0 = time.perf_counter()
    if cfg.hand is not None:
        from .hand import Hand

        if hand is None:
            with _named(cfg, "hand"):
                hand = Hand.from_registry(cfg.hand)
        elif hand.name != cfg.hand:
            raise GraspError(
                f"hand: the scenario uses {cfg.hand!r}, got the hand {hand.name!r}",
                argument="hand",
                expected=cfg.hand,
                received=hand.name,
            )
        hand.gravity = cfg.gravity
    else:
        hand = None
    t_hand = time.perf_counter() - t0
    pose = cfg.object.pose
    if pose is not None:
        T = pose.transform()
    elif hand is not None and hand.grasp_hint is not None:
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = hand.grasp_hint.rotation, hand.grasp_hint.position
    elif hand is not None:
        raise cfg.error(
            "object.pose",
            f"required: the hand {hand.name!r} has no grasp hint",
        )
    else:
        T = np.eye(4)
    spec = _contacts(cfg, shape, hand)
    n = len(spec.get("directions", spec.get("points")))  # type: ignore[arg-type]
    if hand is not None and n != hand.n:
        raise cfg.error(
            spec["field"],
            f"expected {hand.n} contacts, one per finger of {hand.name} "
            f"({', '.join(hand.fingers)}), got {n}",
        )
    mu, fcfg = _per_contact(cfg.friction), cfg.forces
    bounds = {"f_min": _per_contact(fcfg.f_min), "f_max": _per_contact(fcfg.f_max)}
    placement = None
    t0 = time.perf_counter()
    if hand is not None:
        from .placement import place_grasp

        with _named(cfg, spec["field"]):
            placement = place_grasp(
                hand,
                shape,
                T,
                spec.get("directions"),
                points=spec.get("points"),
                mu=mu,
                with_gravity=True,
                f_min=bounds["f_min"],
                f_max=bounds["f_max"],
            )
        grasp = placement.grasp
    else:
        if "directions" in spec:
            with _named(cfg, "contacts.directions"):
                pairs = [shape.surface_point(d) for d in spec["directions"]]
            points = np.array([p for p, _ in pairs])
            normals = np.array([m for _, m in pairs])
        else:
            points, normals = spec["points"], spec["normals"]
        with _named(cfg):
            grasp = Grasp.with_gravity(
                points,
                normals,
                mu,
                shape.mass,
                gravity=T[:3, :3].T @ np.asarray(cfg.gravity),
                inertia=shape.inertia,
                **bounds,
            )
    t_place = time.perf_counter() - t0
    t0 = time.perf_counter()
    given = spec.get("forces")
    if cfg.planar:
        z = float(np.abs(grasp.points[:, 2]).max())
        if z > 1e-9:
            raise cfg.error(
                "planar",
                f"the contact points must lie in the object's xy plane, got |z| up to {z:.3g} m",
            )
    if given is not None:
        fp = _given_plan(grasp, given, cfg.planar, fcfg.margin)
        if fp.residual_norm > EQUILIBRIUM_TOL:
            raise cfg.error(
                spec["forces_field"],
                f"the given forces are not in equilibrium with the object's weight (relative "
                f"residual {fp.residual_norm:.3g}); they balance no load: set gravity: "
                f"[0, 0, 0] or let the forces be planned",
            )
        with _named(cfg):
            plan = _analyse(grasp, fp, cfg)
    else:
        with _named(cfg):
            plan = plan_grasp(
                grasp,
                disturbance=cfg.disturbance.translation,
                rotation=cfg.disturbance.rotation,
                planar=cfg.planar,
                stability=fcfg.stability,
                margin=fcfg.margin,
                reference=_per_contact(fcfg.grip),
                objective=fcfg.objective,
                solver=fcfg.solver,
                facets=fcfg.facets,
            )
    t_plan = time.perf_counter() - t0
    timings = {
        "hand": t_hand,
        "placement": t_place,
        "plan": t_plan,
        "total": time.perf_counter() - t_start,
    }
    T.setflags(write=False)
    return Scenario(cfg, shape, hand, placement, grasp, T, plan, given is not None, timings)
