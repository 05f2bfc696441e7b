r"""Build a scenario from its config: shape, hand, pose, contacts, placement, grasp and plan.

:func:`build_scenario` turns a :class:`~handctrl.scenario.ScenarioConfig` (or a file, a shipped
name such as ``"allegro_sphere"``, or a mapping) into a frozen
:class:`~handctrl.scenario.Scenario`, step by step, each step naming the config field it reads:

1. the shape (``object``) and the hand (``hand``; its gravity is set to ``gravity``);
2. the object pose :math:`p_{palm} = R\,p_{obj} + t` (``object.pose``, else the hand's hint);
3. the contacts as the config gives them — :class:`ContactRays` (rays from the centre of mass:
   the hand's hint or ``contacts.directions``) or :class:`ContactPoints` (explicit points checked
   against the surface within :data:`SURFACE_TOL` and :data:`NORMAL_TOL`, or the paper's
   superellipse placement of eqs. 48–52, with their given forces if any);
4. the placement (a hand: inverse kinematics, :func:`~handctrl.place_grasp`) or the surface
   points (a bare grasp), and the :class:`~handctrl.Grasp` in the object frame, whose external
   wrench is the weight expressed there (gravity acts at O: no moment):

   .. math:: w = [\,m R^T g_{palm},\ 0\,]

5. the plan: the forces planned by :func:`~handctrl.plan_grasp` with the scenario's
   :class:`~handctrl.PlanOptions` (:func:`plan_options`, from the ``forces`` section), or — for
   given forces, e.g. the paper's :math:`f_i = f_n n_i + f_t\tau_i` (eq. 52) — analysed as they
   are: their certificate and gain window, status ``"infeasible"`` when they leave a friction
   cone or a normal-force bound.

Frames: the palm frame is the hand model's root frame; for a bare grasp (``hand: null``) it is
simply the world frame the pose and gravity are given in. The object frame has its origin at the
centre of mass O.

Every problem found while building raises one :class:`~handctrl.errors.ConfigError` naming the
file and the field (e.g. a contact the hand cannot reach: ``contacts.directions``); a GraspError
raised by the library on the way is re-raised as one (:func:`_named`).
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from handctrl._validation import FloatArray
from handctrl.errors import ConfigError, GraspError
from handctrl.gains import GraspPlan, GraspStatus, Pads, gain_bounds, plan_grasp
from handctrl.planning import ForcePlan, Grasp, PlanOptions, evaluate_forces
from handctrl.scenario.data import ScenarioData
from handctrl.scenario.loader import check_per_contact, load_config, parse_config
from handctrl.scenario.result import Scenario
from handctrl.scenario.schema import (
    BoxObject,
    CylinderObject,
    DirectionContacts,
    ExplicitContacts,
    ScenarioConfig,
    SphereObject,
    SuperellipseContacts,
    SuperEllipseObject,
)
from handctrl.shapes import Box, Cylinder, Shape, Sphere, SuperEllipse

if TYPE_CHECKING:
    from handctrl.hand import Hand, Placement

__all__ = [
    "EQUILIBRIUM_TOL",
    "NORMAL_TOL",
    "SURFACE_TOL",
    "ContactPoints",
    "ContactRays",
    "build_scenario",
    "gain_options",
    "plan_options",
    "rolling_options",
    "soft_options",
]

#: Largest distance [m] of an explicit contact point from the object's surface.
SURFACE_TOL = 1e-5
#: Largest |n − n_shape| of an explicit normal against the shape's inward normal.
NORMAL_TOL = 1e-3
#: Largest relative equilibrium residual of given forces
#: (:func:`~handctrl.planning.result.relative_residual`).
EQUILIBRIUM_TOL = 1e-6

#: Config field named by an error about a Grasp/planner argument.
_FIELDS = {
    "mu": "friction",
    "torsional_friction": "torsional_friction",
    "f_min": "forces.f_min",
    "f_max": "forces.f_max",
    "reference": "forces.grip",
    "margin": "forces.margin",
    "cone_margin": "forces.cone_margin",
    "solver": "forces.solver",
    "facets": "forces.facets",
    "objective": "forces.objective",
    "rotation": "disturbance.rotation",
    "disturbance": "disturbance.translation",
    "points": "contacts",
    "normals": "contacts",
    "forces": "contacts",
    "mass": "object",
    "direction": "contacts.directions",
    "directions": "contacts.directions",
}


# -- the contacts as the config gives them -----------------------------------------------------
@dataclass(frozen=True)
class ContactRays:
    """Contacts where rays from the centre of mass O leave the surface (object frame)."""

    directions: FloatArray  #: (n, 3) rays from O, not necessarily unit
    field: str  #: the config field an error about these contacts names

    @property
    def n(self) -> int:
        """Number of contacts."""
        return int(self.directions.shape[0])


@dataclass(frozen=True)
class ContactPoints:
    """Contacts given as surface points and inward unit normals (object frame)."""

    points: FloatArray  #: (n, 3) [m] from O, on the surface
    normals: FloatArray  #: (n, 3) inward unit normals
    forces: FloatArray | None  #: (n, 3) [N] given finger forces (analysed, not planned), or None
    field: str  #: the config field an error about these contacts names
    forces_field: str  #: the config field an error about the given forces names

    @property
    def n(self) -> int:
        """Number of contacts."""
        return int(self.points.shape[0])


ContactSpec = ContactRays | ContactPoints


# -- the one entry point -----------------------------------------------------------------------
def build_scenario(
    config: ScenarioConfig | Mapping[str, Any] | str | os.PathLike[str],
    *,
    hand: Hand | None = None,
) -> Scenario:
    r"""Build a scenario: the shape, the hand and its placement, the Grasp and its plan.

    Parameters
    ----------
    config
        A :class:`~handctrl.scenario.ScenarioConfig`, a path to a YAML file, a shipped name
        (``"allegro_sphere"``, see :func:`~handctrl.scenario.known_configs`) or a mapping.
    hand
        Reuse an already loaded :class:`~handctrl.Hand` (it must be the config's hand); its
        gravity is set to the scenario's gravity.

    Returns
    -------
    Scenario
        Frozen; see its attributes. A grasp that cannot be held is not an error: it is the plan's
        status (``"no_compatible_gain"``, ``"infeasible"``).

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
    hand = _hand(cfg, hand)
    _check_fingers(cfg, hand)
    t_hand = time.perf_counter() - t0
    T = _pose(cfg, hand)
    spec = _contacts(cfg, shape, _contact_hand(cfg, hand))
    t0 = time.perf_counter()
    placement, grasp = _place(cfg, shape, hand, T, spec)
    t_place = time.perf_counter() - t0
    t0 = time.perf_counter()
    options = plan_options(cfg)
    gains = gain_options(cfg, hand, grasp)
    plan = _plan(cfg, grasp, spec, options, gains)
    given = isinstance(spec, ContactPoints) and spec.forces is not None
    pads = {"rolling": rolling_options, "soft": soft_options}.get(cfg.contact_model or "point")
    if pads is not None and hand is not None and plan.gains is not None:
        # the point plan's forces first, then the controller's fingertip stiffness at them
        first = Scenario(cfg, shape, hand, placement, grasp, T, plan, given, {}, options, gains)
        gains = pads(first)
        plan = _plan(cfg, grasp, spec, options, gains)
    t_plan = time.perf_counter() - t0
    timings = {
        "hand": t_hand,
        "placement": t_place,
        "plan": t_plan,
        "total": time.perf_counter() - t_start,
    }
    T.setflags(write=False)
    return Scenario(cfg, shape, hand, placement, grasp, T, plan, given, timings, options, gains)


def plan_options(config: ScenarioConfig) -> PlanOptions:
    """The planner's options of a scenario: its ``forces`` section and ``planar`` flag.

    The normal-force bounds ``f_min``/``f_max`` are not among them: the scenario's
    :class:`~handctrl.Grasp` carries them.
    """
    f = config.forces
    with _named(config):
        return PlanOptions(
            stability=f.stability,
            margin=f.margin,
            cone_margin=_per_contact(f.cone_margin),
            reference=_per_contact(f.grip),
            objective=f.objective,
            solver=f.solver,
            facets=f.facets,
            planar=config.planar,
        )


# -- the steps ---------------------------------------------------------------------------------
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


def _load(config: Any) -> ScenarioConfig:
    if isinstance(config, ScenarioConfig):
        return config
    if isinstance(config, Mapping):
        return parse_config(config)
    if isinstance(config, (str, os.PathLike)):
        return load_config(config)
    raise GraspError(
        "config",
        "a ScenarioConfig, a mapping, a path or a shipped name",
        type(config).__name__,
    )


def _per_contact(value: Any) -> Any:
    """A YAML list as an array (one value per contact); a number or None as it is."""
    return np.asarray(value, dtype=np.float64) if isinstance(value, list) else value


def _shape(cfg: ScenarioConfig) -> Shape:
    o = cfg.object  # exactly one of mass and density is given (the schema checks it)
    if isinstance(o, SphereObject):
        return Sphere(o.radius, o.density, mass=o.mass)
    if isinstance(o, BoxObject):
        return Box(tuple(o.size), o.density, mass=o.mass)
    b = o.a if o.b is None else o.b
    if isinstance(o, CylinderObject):
        return Cylinder(o.a, b, o.m, o.height, o.density, mass=o.mass)
    assert isinstance(o, SuperEllipseObject)  # the union is exhaustive
    return SuperEllipse(o.a, b, o.m, o.thickness, o.density, mass=o.mass)


def _hand(cfg: ScenarioConfig, hand: Hand | None) -> Hand | None:
    """The config's hand (``hand`` if given: it must be that hand), its gravity the config's."""
    if cfg.hand is None:
        return None
    if hand is None:
        from handctrl.hand import Hand

        with _named(cfg, "hand"):
            hand = Hand.from_registry(cfg.hand)
    elif hand.name != cfg.hand:
        raise GraspError("hand", f"the scenario's hand {cfg.hand!r}", repr(hand.name))
    hand.gravity = cfg.gravity
    return hand


def _check_fingers(cfg: ScenarioConfig, hand: Hand | None) -> None:
    """``fingers``: names of the hand's fingers, each once (the schema), in contact order.

    A subset grasps with those fingers; the others are idle, kept clear of the object by the
    placement and held by the controller's joint-space posture law with zero contact force.
    """
    names = cfg.fingers
    if names is None or hand is None:  # no hand: the loader refused fingers
        return
    for i, name in enumerate(names):
        if name not in hand.fingers:
            raise cfg.error(
                f"fingers[{i}]",
                f"expected a finger of {hand.name} ({', '.join(hand.fingers)}), got {name!r}",
            )


def _contact_hand(cfg: ScenarioConfig, hand: Hand | None) -> Hand | None:
    """The hand of the contacts: ``hand``, or its subset of the scenario's ``fingers``."""
    if hand is None or cfg.fingers is None or tuple(cfg.fingers) == hand.fingers:
        return hand
    return hand.subset(cfg.fingers)


def gain_options(
    cfg: ScenarioConfig, hand: Hand | None, grasp: Grasp | None = None
) -> dict[str, Any]:
    r"""The keywords of :func:`~handctrl.gain_bounds` (and :func:`~handctrl.plan_grasp`) for the
    scenario's ``contact_model`` (default ``"point"``, the paper's) before the forces are known.

    ``"rolling"`` needs a hand (its pads, and the controller's fingertip stiffness at them): a
    bare grasp refuses it with the reason. With a hand the forces are planned with the point
    keywords returned here, then :func:`rolling_options` gives the rolling model's (which depend
    on those forces through the loaded fingers' stiffness); likewise :func:`soft_options`.

    ``"soft"`` (point contacts with torsional friction) needs ``torsional_friction``. On a bare
    grasp (``grasp``: its :class:`~handctrl.Grasp`, for the contact count) the fingers are the
    paper's springs at the contact points with the rotational stiffness
    ``rotational_stiffness`` :math:`w_{r,i}` besides, per unit k_p,
    :math:`W_i = \operatorname{diag}(I_3, w_{r,i}I_3)`, on point pads with the config's γ
    (:class:`~handctrl.gains.Pads` of radius 0): these keywords are final.

    Raises
    ------
    ConfigError
        ``contact_model`` (rolling on a bare grasp), ``torsional_friction`` (soft without it),
        ``rotational_stiffness`` (soft on a bare grasp without it).
    """
    model = cfg.contact_model or "point"
    if model == "soft" and cfg.torsional_friction is None:
        raise cfg.error(
            "torsional_friction",
            "required by contact_model: soft, whose contacts hold their spin up to the "
            "torsional friction (|τ_i| <= γ_i f_n,i): give torsional_friction γ [m] (e.g. "
            "0.005), or use contact_model: point",
        )
    if model == "rolling" and hand is None:
        raise cfg.error(
            "contact_model",
            f"{model!r} models the hand's fingertip pads rolling on the object, driven by the "
            "controller's 6×6 fingertip stiffness: it needs a hand (this is a bare grasp, "
            "hand: null); use contact_model: point (the paper's), or set hand",
        )
    if model == "soft" and hand is None:
        return _bare_soft(cfg, grasp)
    return {"contact_model": "point"}


def _bare_soft(cfg: ScenarioConfig, grasp: Grasp | None) -> dict[str, Any]:
    """The soft model's keywords of a bare grasp (:func:`gain_options`)."""
    if cfg.rotational_stiffness is None:
        raise cfg.error(
            "rotational_stiffness",
            "contact_model: soft on a bare grasp needs the fingers' rotational stiffness at "
            "the contacts per unit k_p [m²] (the paper's finger is a translational spring: "
            "without a rotational one the locked spin adds no stiffness and a pinch still "
            "spins about its axis), e.g. rotational_stiffness: 1.44e-4 ((12 mm)²)",
        )
    if grasp is None:
        raise GraspError("grasp", "the scenario's Grasp (contact_model: soft, hand: null)", "None")
    n = grasp.n
    w_r = np.broadcast_to(np.asarray(cfg.rotational_stiffness, dtype=np.float64), (n,))
    W = np.zeros((n, 6, 6))
    W[:, :3, :3] = np.eye(3)
    W[:, 3:, 3:] = w_r[:, None, None] * np.eye(3)
    pads = Pads(radius=0.0, torsional_friction=_per_contact(cfg.torsional_friction))
    return {"contact_model": "soft", "weights": W, "pads": pads}


def rolling_options(scenario: ScenarioData) -> dict[str, Any]:
    r"""The keywords of :func:`~handctrl.gain_bounds` for ``contact_model: rolling`` of a hand
    scenario planned with the point model: the controller of the config (its ``controller``
    section: mode, null-space gains, ``control_point``; :func:`~handctrl.scenario.control.
    hand_controller`) at the plan, its fingertip stiffness :math:`K_i = k_pW_i + K_{0,i}` and
    the fingers' rigid directions turned into the object frame, the contact fingers' pad radii
    and the object's curvature at the contacts (:func:`~handctrl.control.fingertip_pads`).

    Raises
    ------
    ConfigError
        A joint-mode controller (``controller.mode``: the split of the fingertip stiffness needs
        the Cartesian law), or a hand stiffness the rolling model cannot take.
    """
    cfg = scenario.config
    point = "pad" if cfg.controller is None else cfg.controller.control_point
    fp = _controller_pads(scenario, "rolling", point)
    return {"contact_model": "rolling", "weights": fp.weights, "pads": fp.pads}


def soft_options(scenario: ScenarioData) -> dict[str, Any]:
    r"""The keywords of :func:`~handctrl.gain_bounds` for ``contact_model: soft`` of a hand
    scenario planned with the point model: as :func:`rolling_options`, with the controller
    driving the **contact points** (the soft model's point contacts), the pads' spin locked up
    to the config's ``torsional_friction`` (:func:`~handctrl.control.fingertip_pads`).

    Raises
    ------
    ConfigError
        ``contact_model`` where the locked spins and the fingers' rigid directions (fingers with
        fewer than six joints) together would hold the object rigidly, which the soft model does
        not take (every shipped hand: the Allegro's four-joint and the TriFinger's three-joint
        fingers); ``controller.control_point`` unless ``contact``; ``controller.mode`` unless
        ``cartesian``.
    """
    from handctrl.gains import gain_bounds

    cfg, hand = scenario.config, scenario.hand
    fp = _controller_pads(scenario, "soft", "contact")
    keywords = {"contact_model": "soft", "weights": fp.weights, "pads": fp.pads}
    plan = scenario.grasp_plan
    try:
        gain_bounds(scenario.grasp, plan.forces, torsions=plan.force_plan.torsions, **keywords)
    except GraspError as exc:
        if exc.argument != "pads.constraints":
            raise
        assert hand is not None  # _controller_pads checked it
        rigid = sorted({int(N.shape[1]) for N in fp.pads.constraints or ()})
        raise cfg.error(
            "contact_model",
            f"soft contacts lock each contact's spin, and the fingers of {hand.name} "
            f"are rigid along {'/'.join(map(str, rigid))} wrenches each (fewer than six joints): "
            "with the spins locked they would hold the object's motion rigidly, which the soft "
            "model does not take; use contact_model: rolling (the pads' spin free) or point "
            f"({_detail(exc)})",
        ) from exc
    point = "pad" if cfg.controller is None else cfg.controller.control_point
    if point != "contact":
        raise cfg.error(
            "controller.control_point" if cfg.controller is not None else "controller",
            "contact_model: soft models point contacts driven at the contact points: set "
            f"controller.control_point: contact (got {point!r})",
        )
    return keywords


def _detail(exc: GraspError) -> str:
    """A GraspError's text without its leading ``"<argument>: "``."""
    text = str(exc)
    return text[len(exc.argument) + 2 :] if text.startswith(f"{exc.argument}: ") else text


def _controller_pads(scenario: ScenarioData, model: str, point: str) -> Any:
    """The :func:`~handctrl.control.fingertip_pads` of a hand scenario's controller at
    ``point`` for ``model`` (``"rolling"`` or ``"soft"``).
    """
    from handctrl.control import fingertip_pads
    from handctrl.scenario.control import hand_controller

    cfg, hand, placement = scenario.config, scenario.hand, scenario.placement
    if hand is None or placement is None:
        raise cfg.error("contact_model", f"{model!r} needs a hand (this is a bare grasp)")
    if cfg.controller is not None and cfg.controller.mode != "cartesian":
        raise cfg.error(
            "controller.mode",
            f"contact_model: {model} sizes the gains of the Cartesian law's fingertip springs, "
            f"got mode {cfg.controller.mode!r}; use mode: cartesian or contact_model: point",
        )
    sub = _contact_hand(cfg, hand)
    assert sub is not None  # a hand scenario
    soft = model == "soft"
    with _named(cfg, "contact_model"):
        ctrl = hand_controller(scenario, control_point=point, kp=1.0)  # W, K_0: any k_p
        return fingertip_pads(
            ctrl,
            scenario.shape,
            scenario.grasp.points,
            scenario.transform_object_to_palm,
            radius=0.0 if soft else sub.pad_radius,
            control_point=point,
            torsional_friction=_per_contact(cfg.torsional_friction) if soft else None,
        )


def _pose(cfg: ScenarioConfig, hand: Hand | None) -> FloatArray:
    """transform_object_to_palm (4, 4): ``object.pose``, else the hand's grasp hint."""
    pose = cfg.object.pose
    if pose is not None:
        return pose.transform()
    T = np.eye(4)
    if hand is not None:
        if hand.grasp_hint is None:
            raise cfg.error("object.pose", f"required: the hand {hand.name!r} has no grasp hint")
        T[:3, :3], T[:3, 3] = hand.grasp_hint.rotation, hand.grasp_hint.position
    return T


def _contacts(cfg: ScenarioConfig, shape: Shape, hand: Hand | None) -> ContactSpec:
    """The contacts of the ``contacts`` section (one per contact finger of a hand)."""
    c = cfg.contacts
    spec: ContactSpec
    if c == "default":
        assert hand is not None  # checked by the loader
        if hand.grasp_hint is None:
            raise cfg.error(
                "contacts",
                f"hand {hand.name!r} has no grasp hint in its registry entry; give directions",
            )
        spec = ContactRays(np.array(hand.grasp_hint.directions), "contacts")
    elif isinstance(c, DirectionContacts):
        spec = ContactRays(np.asarray(c.directions, dtype=np.float64), "contacts.directions")
    elif isinstance(c, ExplicitContacts):
        _check_on_surface(shape, c, cfg)
        spec = ContactPoints(
            np.asarray(c.points, dtype=np.float64),
            np.asarray(c.normals, dtype=np.float64),
            None if c.forces is None else np.asarray(c.forces, dtype=np.float64),
            "contacts.points",
            "contacts.forces",
        )
    else:
        assert isinstance(c, SuperellipseContacts)  # the union is exhaustive
        spec = _superellipse_contacts(cfg, c)
    if hand is not None and spec.n != hand.n:
        raise cfg.error(
            spec.field,
            f"expected {hand.n} contacts, one per contact finger of {hand.name} "
            f"({', '.join(hand.fingers)}), got {spec.n}",
        )
    check_per_contact(cfg, spec.n)
    return spec


def _superellipse_contacts(cfg: ScenarioConfig, c: SuperellipseContacts) -> ContactPoints:
    """The paper's placement at ψ (eqs. 48–51) and, if given, the forces of eq. 52."""
    o = cfg.object
    assert isinstance(o, (SuperEllipseObject, CylinderObject))  # checked by the loader
    section = SuperEllipse(o.a, o.a if o.b is None else o.b, o.m)
    with _named(cfg, "contacts.psi"):
        placed = section.contacts(c.psi, fn=c.fn, ft=c.ft) if c.given else section.contacts(c.psi)
    return ContactPoints(
        np.array(placed.points),
        np.array(placed.normals),
        None if placed.forces is None else np.array(placed.forces),
        "contacts.psi",
        "contacts.fn",
    )


def _check_on_surface(shape: Shape, c: ExplicitContacts, cfg: ScenarioConfig) -> None:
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


def _place(
    cfg: ScenarioConfig, shape: Shape, hand: Hand | None, T: FloatArray, spec: ContactSpec
) -> tuple[Placement | None, Grasp]:
    """The hand's placement (None for a bare grasp) and the Grasp in the object frame."""
    mu, f = _per_contact(cfg.friction), cfg.forces
    f_min, f_max = _per_contact(f.f_min), _per_contact(f.f_max)
    rays = spec.directions if isinstance(spec, ContactRays) else None
    if hand is not None:
        from handctrl.hand import place_grasp

        with _named(cfg, spec.field):
            placement = place_grasp(
                hand,
                shape,
                T,
                rays,
                points=None if isinstance(spec, ContactRays) else spec.points,
                mu=mu,
                with_gravity=True,
                fingers=cfg.fingers,
                f_min=f_min,
                f_max=f_max,
            )
        grasp = placement.grasp
    else:
        placement = None
        if isinstance(spec, ContactRays):
            with _named(cfg, "contacts.directions"):
                pairs = [shape.surface_point(d) for d in spec.directions]
            points = np.array([p for p, _ in pairs])
            normals = np.array([m for _, m in pairs])
        else:
            points, normals = spec.points, spec.normals
        with _named(cfg):
            grasp = Grasp.with_gravity(
                points,
                normals,
                mu,
                shape.mass,
                gravity=T[:3, :3].T @ np.asarray(cfg.gravity),  # R^T g: the object frame
                inertia=shape.inertia,
                f_min=f_min,
                f_max=f_max,
            )
    if cfg.torsional_friction is not None:
        with _named(cfg, "torsional_friction"):
            grasp = grasp.replace(torsional_friction=_per_contact(cfg.torsional_friction))
    if cfg.planar:
        z = float(np.abs(grasp.points[:, 2]).max())
        if z > 1e-9:
            raise cfg.error(
                "planar",
                f"the contact points must lie in the object's xy plane, got |z| up to {z:.3g} m",
            )
    return placement, grasp


def _plan(
    cfg: ScenarioConfig,
    grasp: Grasp,
    spec: ContactSpec,
    options: PlanOptions,
    gains: Mapping[str, Any],
) -> GraspPlan:
    """The plan: planned forces (:func:`~handctrl.plan_grasp`) or the given ones analysed;
    ``gains`` are the contact model's keywords (:func:`gain_options`).
    """
    disturbance = cfg.disturbance
    given = spec.forces if isinstance(spec, ContactPoints) else None
    if given is None:
        with _named(cfg):
            return plan_grasp(
                grasp,
                options,
                disturbance=disturbance.translation,
                rotation=disturbance.rotation,
                **gains,
            )
    assert isinstance(spec, ContactPoints)  # only explicit points carry given forces
    fp = _given_plan(grasp, given, options.planar, options.margin)
    if fp.residual_norm > EQUILIBRIUM_TOL:
        raise cfg.error(
            spec.forces_field,
            f"the given forces are not in equilibrium with the object's weight (relative "
            f"residual {fp.residual_norm:.3g}); they balance no load: set gravity: "
            f"[0, 0, 0] or let the forces be planned",
        )
    with _named(cfg):
        return _analyse(grasp, fp, cfg, gains)


# -- given forces ------------------------------------------------------------------------------
def _given_plan(grasp: Grasp, forces: FloatArray, planar: bool, margin: float) -> ForcePlan:
    """A ForcePlan for forces that are analysed, not planned (status from their certificate)."""
    return evaluate_forces(grasp, forces, planar=planar, margin=margin)


def _analyse(
    grasp: Grasp, fp: ForcePlan, cfg: ScenarioConfig, gains: Mapping[str, Any]
) -> GraspPlan:
    """The GraspPlan of given forces (the status rules of :func:`~handctrl.plan_grasp`)."""
    if fp.status == "infeasible":
        return GraspPlan(grasp, fp, None, "infeasible", fp.message)
    gb = gain_bounds(
        grasp,
        fp.forces,
        disturbance=cfg.disturbance.translation,
        rotation=cfg.disturbance.rotation,
        planar=cfg.planar,
        **gains,
    )
    status: GraspStatus
    if not gb.feasible:
        status, message = "no_compatible_gain", gb.message
    elif fp.status == "stable":
        status, message = "stable", f"stable force distribution; {gb.message}"
    else:
        status, message = "stabilized", f"unstable forces stabilized by the fingers: {gb.message}"
    return GraspPlan(grasp, fp, gb, status, message)
