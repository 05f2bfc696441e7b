r"""A MuJoCo scene of a hand holding an object: the engine, the hand's URDF, torque motors,
contacts, gravity, and the quaternion order at the boundary.

The hand is the URDF of its registry entry (``robots/*.yaml``) loaded by MuJoCo with a
``<compiler meshdir=… balanceinertia="true" discardvisual="true" fusestatic="false"/>`` element
(without ``fusestatic="false"`` MuJoCo merges away the fingertip bodies). Its fixed base is the
MuJoCo world, so the **world frame is the palm frame** and a palm orientation is a gravity vector in
the palm frame (:data:`PALM_ORIENTATIONS`); the object is a free body at the placement's pose
``transform_object_to_palm``.

Overrides that decide whether a grasp holds at all (``shared/notes/mujoco-allegro.md``):

- the URDF's joint damping (3–10) and friction (5–12 N·m) lock the fingers: damping 0.02, no
  frictionloss, armature 1e-4;
- hand–hand contacts are off (the URDF's boxes overlap); by default only the fingertip pads touch
  the object (``collide="pads"``): the default Allegro placement puts the index and ring distal
  boxes 0.8 mm inside a 4 cm ball;
- elliptic cones, condim 4, impratio 10, 20 no-slip iterations, contact solref 0.005 s; pads have
  friction μ_i and priority over the object, so the contact of finger i uses μ_i;
- one joint motor (gain 1) per joint, ``ctrlrange`` ± the hand's torque limits.

``urdf_joint_dynamics=True`` keeps the URDF's own joint damping and friction instead (what a
robustness study asks of the overrides). ``pinned=True`` makes the object a mocap body fixed at
its placement (contacts still act, the object cannot move: the setting of the static upper
bound). ``object_mass`` gives the scene's object another mass than the planned one (inertia
scaled alike) and ``object_offset`` [m] (palm frame) places it away from the planned pose: the
model mismatches of a robustness study, which the controller does not know of.

``contact="sticky"`` replaces the friction contacts by one ``connect`` constraint per finger at the
contact point (a ball joint between pad and object): the material-point, non-slipping contacts
the paper's analysis assumes. MuJoCo is imported lazily (the optional extra ``sim``,
:func:`require_mujoco`). MuJoCo orders quaternions (w, x, y, z), handctrl (x, y, z, w)
(:mod:`handctrl.theory.spatial`): :func:`to_mujoco_quaternion` and :func:`from_mujoco_quaternion`
convert where MuJoCo is called, nowhere else.
"""

from __future__ import annotations

import importlib
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike

from handctrl._validation import FloatArray, as_choice, as_per_contact, as_scalar, as_vector3
from handctrl.errors import GraspError, MujocoUnavailableError
from handctrl.hand.registry import example_robot_data_share, hand_spec, known_hands
from handctrl.shapes import Box, Cylinder, Shape, Sphere
from handctrl.theory.spatial import matrix_to_quaternion

if TYPE_CHECKING:
    from handctrl.hand.model import Hand
    from handctrl.hand.placement import Placement

__all__ = [
    "CONTACT_MODELS",
    "PALM_ORIENTATIONS",
    "MujocoScene",
    "build_scene",
    "from_mujoco_quaternion",
    "palm_gravity",
    "require_mujoco",
    "to_mujoco_quaternion",
]

G = 9.81  # [m/s²]
#: Gravity in the palm frame (palm faces +x, fingers along +z, index at +y) per orientation name.
PALM_ORIENTATIONS: dict[str, tuple[float, float, float]] = {
    "up": (-G, 0.0, 0.0),  # palm facing up: the object rests on the palm side
    "down": (G, 0.0, 0.0),  # palm facing down: the fingers carry the object by friction
    "side": (0.0, -G, 0.0),  # palm vertical, index side up
    "side_flipped": (0.0, G, 0.0),  # palm vertical, ring side up
    "fingers_up": (0.0, 0.0, -G),  # the palm frame's z up (Hand's default gravity)
    "fingers_down": (0.0, 0.0, G),
}
#: The contact models: MuJoCo's soft Coulomb contacts, or connect constraints at the contacts.
CONTACT_MODELS = ("friction", "sticky")
#: Which hand geoms touch the object: the fingertip pads only, or every geom.
COLLIDE = ("pads", "all")

_PAD_BIT = 2  # contype of hand geoms that touch the object; the object's conaffinity
#: conaffinity of geoms that touch nothing: no geom has this contype, and a geom with
#: contype = conaffinity = 0 would be dropped as visual by ``discardvisual``
_IDLE_BIT = 4


def require_mujoco() -> Any:
    """The ``mujoco`` module, or :class:`MujocoUnavailableError` saying how to install it."""
    try:
        return importlib.import_module("mujoco")
    except ImportError as exc:
        raise MujocoUnavailableError(
            "the MuJoCo engine is not installed: pip install 'handctrl[sim]' (mujoco==4.0.1)"
        ) from exc


def palm_gravity(palm: Any) -> FloatArray:
    """Gravity in the palm frame (3,) [m/s²]: a name of :data:`PALM_ORIENTATIONS` or a 3-vector."""
    if isinstance(palm, str):
        return np.array(PALM_ORIENTATIONS[as_choice("palm", palm, PALM_ORIENTATIONS)])
    return as_vector3("palm", palm)


def _hand_urdf(hand: Hand, urdf: Any) -> Path:
    if urdf is not None:
        path = Path(urdf)
    elif hand.name in known_hands():
        path = hand_spec(hand.name).urdf
    else:
        raise GraspError(
            "urdf",
            "a URDF path",
            "None",
            detail=f"hand {hand.name!r} is not in the registry; give its URDF file",
        )
    if not path.is_file():
        raise GraspError("urdf", "an existing URDF file", str(path))
    return path


def _urdf_for_mujoco(path: Path) -> str:
    """The URDF text with ``package://`` mesh URIs reduced to file names and the compiler element
    inserted (meshdir: the folder of the first mesh, resolved through example-robot-data).
    """
    text = path.read_text(encoding="utf-8")
    meshdir = path.parent
    first = re.search(r'filename="package://([^"]+)"', text)
    if first is not None:
        meshdir = (example_robot_data_share() / first.group(1)).parent
    text = re.sub(r'filename="package://[^"]*/([^/"]+)"', r'filename="\1"', text)
    compiler = (
        f'<mujoco><compiler meshdir="{meshdir}" balanceinertia="true" '
        'discardvisual="true" fusestatic="false"/></mujoco>'
    )
    out, count = re.subn(r"(<robot\b[^>]*>)", lambda m: m.group(1) + compiler, text, count=1)
    if count != 1:
        raise GraspError("urdf", "a URDF with a <robot> element", str(path))
    return out


def to_mujoco_quaternion(quaternion: ArrayLike) -> FloatArray:
    """MuJoCo's (w, x, y, z) of quaternions (..., 4) given as handctrl's (x, y, z, w)."""
    return np.roll(np.asarray(quaternion, dtype=np.float64), 1, axis=-1)


def from_mujoco_quaternion(quaternion: ArrayLike) -> FloatArray:
    """The (x, y, z, w) order of handctrl for quaternions (..., 4) given as MuJoCo's (w, x, y, z)."""
    return np.roll(np.asarray(quaternion, dtype=np.float64), -1, axis=-1)


@dataclass(frozen=True, eq=False)
class MujocoScene:
    r"""A compiled scene and the maps between Pinocchio's and MuJoCo's joint orders (by name).

    ``qpos_index``/``qvel_index``/``actuator_index`` (nv,) give, for each joint in Pinocchio's q
    order, its MuJoCo qpos address, dof address and motor: ``q = data.qpos[qpos_index]``.
    """

    model: Any  # mujoco.MjModel
    hand: Hand
    shape: Shape
    placement: Placement
    gravity: FloatArray  # (3,) [m/s²], palm frame = world frame
    mu: FloatArray  # (n,) friction of each pad
    contact: str  # "friction" or "sticky"
    qpos_index: np.ndarray
    qvel_index: np.ndarray
    actuator_index: np.ndarray
    object_body: int
    object_qpos: int  # address of the free joint: position (3), quaternion (4); -1 pinned
    object_qvel: int  # linear (3, world), angular (3, body frame); -1 pinned
    tip_bodies: tuple[int, ...]
    pad_geoms: tuple[int, ...]
    object_geom: int
    torque_limits: FloatArray  # (nv,) [N·m]
    object_offset: FloatArray = field(default_factory=lambda: np.zeros(3))  # (3,) [m] palm frame

    @property
    def pinned(self) -> bool:
        """Whether the object is fixed at its placement (a mocap body)."""
        return self.object_qpos < 0

    @property
    def timestep(self) -> float:
        """MuJoCo's step, also the control period [s]."""
        return float(self.model.opt.timestep)

    def make_data(self) -> Any:
        """A fresh ``MjData`` at the placement (hand at q, object at its pose, at rest)."""
        mujoco = require_mujoco()
        data = mujoco.MjData(self.model)
        data.qpos[self.qpos_index] = self.placement.q
        T = self.placement.transform_object_to_palm
        quat = to_mujoco_quaternion(matrix_to_quaternion(T[:3, :3]))
        pos = T[:3, 3] + self.object_offset
        if self.pinned:
            data.mocap_pos[0], data.mocap_quat[0] = pos, quat
        else:
            data.qpos[self.object_qpos : self.object_qpos + 7] = np.concatenate([pos, quat])
        mujoco.mj_forward(self.model, data)
        return data


def build_scene(
    hand: Hand,
    shape: Shape,
    placement: Placement,
    *,
    gravity: Any,
    mu: Any = None,
    contact: str = "friction",
    collide: str = "pads",
    torque_limits: Any = None,
    timestep: float = 1e-3,
    urdf: Any = None,
    solref: float = 0.005,
    impratio: float = 10.0,
    noslip_iterations: int = 20,
    joint_damping: float = 0.02,
    armature: float = 1e-4,
    urdf_joint_dynamics: bool = False,
    pinned: bool = False,
    object_mass: float | None = None,
    object_offset: Any = None,
    torsional_friction: float = 0.005,
) -> MujocoScene:
    r"""Compile the scene of the module docstring.

    Parameters
    ----------
    hand, shape, placement
        The hand, the object (:class:`~handctrl.Sphere`, :class:`~handctrl.Box` or a circular
        :class:`~handctrl.Cylinder` (a = b, m = 2), centred at its centre of mass) and the
        :func:`~handctrl.place_grasp` result.
    gravity
        Gravity in the palm frame (3,) [m/s²] (see :func:`palm_gravity`).
    mu
        Friction of each pad (n,) or scalar; default the grasp's μ.
    contact
        ``"friction"`` (MuJoCo's soft Coulomb contacts) or ``"sticky"`` (connect constraints at
        the contact points, no collisions with the object).
    collide
        ``"pads"`` (only the fingertip spheres touch the object) or ``"all"`` (every hand geom).
    torque_limits
        Motor limits (nv,) or scalar [N·m]; default the hand's.
    timestep, solref, impratio, noslip_iterations, joint_damping, armature
        Engine settings [s], [s], –, –, [N·m·s/rad], [kg·m²].
    urdf_joint_dynamics
        Keep the URDF's joint damping and friction (``joint_damping`` and ``armature`` are then
        not applied).
    pinned, object_mass, object_offset
        The object fixed at its placement; its mass in the scene [kg] (default the shape's);
        its offset from the placement (3,) [m], palm frame (module doc).
    torsional_friction
        γ [m] of the condim-4 contacts: a pad resists spinning on the object up to
        :math:`\gamma f_n` (MuJoCo's default 0.005; 0: the pads spin freely).
    """
    mujoco = require_mujoco()
    contact = as_choice("contact", contact, CONTACT_MODELS)
    collide = as_choice("collide", collide, COLLIDE)
    _check_shape(shape)
    offset = np.zeros(3) if object_offset is None else as_vector3("object_offset", object_offset)
    mass = (
        shape.mass
        if object_mass is None
        else as_scalar("object_mass", object_mass, minimum=0.0, strict=True)
    )
    g = as_vector3("gravity", gravity)
    mus = as_per_contact("mu", placement.grasp.mu if mu is None else mu, hand.n, minimum=0.0)
    limits = as_per_contact(
        "torque_limits",
        hand.torque_limits if torque_limits is None else torque_limits,
        hand.nv,
        minimum=0.0,
        strict=True,
        allow_inf=True,
    )
    spec = mujoco.MjSpec.from_string(_urdf_for_mujoco(_hand_urdf(hand, urdf)))
    opt = spec.option
    opt.timestep = as_scalar("timestep", timestep, minimum=0.0, strict=True)
    opt.cone, opt.impratio = mujoco.mjtCone.mjCONE_ELLIPTIC, float(impratio)
    opt.noslip_iterations, opt.gravity = int(noslip_iterations), g
    if not urdf_joint_dynamics:
        for joint in spec.joints:
            joint.damping = np.array([joint_damping, 0.0, 0.0])
            joint.frictionloss, joint.armature = 0.0, armature
    _add_missing_pads(mujoco, spec, hand)
    gamma = as_scalar("torsional_friction", torsional_friction, minimum=0.0)
    _set_hand_contacts(mujoco, spec, hand, mus, contact == "friction", collide, solref, gamma)
    _add_object(
        mujoco,
        spec,
        cast("Sphere | Box | Cylinder", shape),
        placement,
        mus,
        contact == "friction",
        solref,
        bool(pinned),
        mass,
        gamma,
    )
    if contact == "sticky":
        _stick(mujoco, spec, hand, solref)
    _add_motors(mujoco, spec, hand, limits)
    try:
        model = spec.compile()
    except Exception as exc:  # mujoco raises ValueError with the compiler's message
        raise GraspError(
            "hand",
            "a MuJoCo-loadable URDF",
            str(exc)[:200],
            detail=f"MuJoCo cannot compile the scene: {exc}",
        ) from None
    scene = _index(mujoco, model, hand, shape, placement, g, mus, contact, limits, offset)
    if contact == "sticky":
        _anchor(mujoco, scene)
    return scene


def _stick(mujoco: Any, spec: Any, hand: Hand, solref: float) -> None:
    """One connect constraint per finger between its fingertip body and the object (anchored at
    the contact point by :func:`_anchor` once compiled).
    """
    for i, tip in enumerate(hand.fingertips):
        eq = spec.add_equality(
            name=f"stick_{hand.fingers[i]}",
            type=mujoco.mjtEq.mjEQ_CONNECT,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            name1=tip,
            name2="object",
        )
        eq.solref = [solref, 1.0]


def _add_motors(mujoco: Any, spec: Any, hand: Hand, limits: FloatArray) -> None:
    """One joint motor (gain 1, torque in N·m) per joint, ``ctrlrange`` ± its finite limit."""
    for k, name in enumerate(hand.joint_names):
        act = spec.add_actuator(
            name=f"{name}_motor", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT
        )
        act.gainprm[0] = 1.0
        if np.isfinite(limits[k]):
            act.ctrllimited, act.ctrlrange = True, [-limits[k], limits[k]]


def _set_hand_contacts(
    mujoco: Any,
    spec: Any,
    hand: Hand,
    mus: FloatArray,
    friction: bool,
    collide: str,
    solref: float,
    gamma: float,
) -> None:
    """Which hand geoms touch the object (none with sticky contacts), their contact settings, and
    the pads: friction μ_i and torsional friction γ, priority over the object, named
    ``pad_<finger>``.
    """
    tips = set(hand.fingertips)
    for geom in spec.geoms:
        is_pad = geom.parent.name in tips and geom.type == mujoco.mjtGeom.mjGEOM_SPHERE
        touches = friction and (is_pad or collide == "all")
        geom.contype, geom.conaffinity = (_PAD_BIT, 0) if touches else (0, _IDLE_BIT)
        geom.condim, geom.solref = 4, [solref, 1.0]
        if is_pad:
            i = hand.fingertips.index(geom.parent.name)
            geom.friction, geom.priority = [mus[i], gamma, 1e-4], 1
            geom.name = f"pad_{hand.fingers[i]}"


def _check_shape(shape: Any) -> None:
    """The objects a MuJoCo scene has a primitive for."""
    if isinstance(shape, Cylinder) and (shape.m != 2.0 or shape.a != shape.b):
        raise GraspError(
            "shape",
            "a circular Cylinder (a = b, m = 2) for MuJoCo",
            f"Cylinder(a={shape.a:g}, b={shape.b:g}, m={shape.m:g})",
        )
    if not isinstance(shape, (Sphere, Box, Cylinder)):
        raise GraspError(
            "shape", "a Sphere, a Box or a circular Cylinder (MuJoCo scenes)", type(shape).__name__
        )


def _add_object(
    mujoco: Any,
    spec: Any,
    shape: Sphere | Box | Cylinder,
    placement: Placement,
    mus: FloatArray,
    friction: bool,
    solref: float,
    pinned: bool,
    mass: float,
    gamma: float,
) -> None:
    """The object: a free body at the placement's pose (a mocap body when pinned), its mass and
    inertia about its centre (the shape's inertia scaled by mass / shape.mass).
    """
    T = placement.transform_object_to_palm
    body = spec.worldbody.add_body(name="object", pos=T[:3, 3])
    body.quat = to_mujoco_quaternion(matrix_to_quaternion(T[:3, :3]))
    if pinned:
        body.mocap = True
    else:
        body.add_freejoint(name="object_free")
    J = shape.inertia * (mass / shape.mass)
    body.explicitinertial, body.mass, body.ipos = True, mass, [0, 0, 0]
    body.iquat = to_mujoco_quaternion([0.0, 0.0, 0.0, 1.0])  # inertia in the object frame
    body.fullinertia = [J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]]
    if isinstance(shape, Sphere):
        gtype, size = mujoco.mjtGeom.mjGEOM_SPHERE, [shape.radius, 0.0, 0.0]
    elif isinstance(shape, Cylinder):  # MuJoCo's cylinder: radius, half-height, along z
        gtype, size = mujoco.mjtGeom.mjGEOM_CYLINDER, [shape.a, 0.5 * shape.height, 0.0]
    else:
        gtype, size = mujoco.mjtGeom.mjGEOM_BOX, list(shape.half)
    body.add_geom(
        name="object_geom",
        type=gtype,
        size=size,
        density=0.0,
        contype=0,
        conaffinity=_PAD_BIT if friction else _IDLE_BIT,
        condim=4,
        friction=[float(mus.max()), gamma, 1e-4],
        solref=[solref, 1.0],
    )


def _add_missing_pads(mujoco: Any, spec: Any, hand: Hand) -> None:
    """A sphere of the hand's pad radius at each fingertip body that has none (the hand's own
    contact model: the fingertip frame is the pad centre).
    """
    for i, tip in enumerate(hand.fingertips):
        body = spec.body(tip)
        if body is None:
            raise GraspError(
                "hand",
                "fingertip frames that are URDF links",
                tip,
                detail=f"the fingertip frame {tip!r} is not a body of the MuJoCo model",
            )
        if not any(g.type == mujoco.mjtGeom.mjGEOM_SPHERE for g in body.geoms):
            r = float(hand.pad_radius[i])
            if r <= 0.0:
                raise GraspError(
                    "hand",
                    "pad_radius > 0",
                    f"{r:g}",
                    detail=f"fingertip {tip!r} has no sphere and a zero pad radius",
                )
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[r, 0.0, 0.0], density=0.0)


def _index(
    mujoco: Any,
    model: Any,
    hand: Hand,
    shape: Shape,
    placement: Placement,
    g: FloatArray,
    mus: FloatArray,
    contact: str,
    limits: FloatArray,
    offset: FloatArray,
) -> MujocoScene:
    """Map Pinocchio's joints to MuJoCo's by name (never by position)."""
    obj = mujoco.mjtObj
    qpos, qvel, act = [], [], []
    for name in hand.joint_names:
        j = mujoco.mj_name2id(model, obj.mjOBJ_JOINT, name)
        one_dof = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        if j < 0 or int(model.jnt_type[j]) not in one_dof:
            raise GraspError(
                "hand",
                "the same joints in both models",
                name,
                detail=f"joint {name!r} is not a 1-DoF joint of the MuJoCo model",
            )
        qpos.append(model.jnt_qposadr[j])
        qvel.append(model.jnt_dofadr[j])
        act.append(mujoco.mj_name2id(model, obj.mjOBJ_ACTUATOR, f"{name}_motor"))
    free = mujoco.mj_name2id(model, obj.mjOBJ_JOINT, "object_free")  # -1: pinned
    tip_bodies = tuple(mujoco.mj_name2id(model, obj.mjOBJ_BODY, t) for t in hand.fingertips)
    pads = tuple(mujoco.mj_name2id(model, obj.mjOBJ_GEOM, f"pad_{f}") for f in hand.fingers)
    return MujocoScene(
        model,
        hand,
        shape,
        placement,
        g,
        mus,
        contact,
        np.array(qpos),
        np.array(qvel),
        np.array(act),
        mujoco.mj_name2id(model, obj.mjOBJ_BODY, "object"),
        int(model.jnt_qposadr[free]) if free >= 0 else -1,
        int(model.jnt_dofadr[free]) if free >= 0 else -1,
        tip_bodies,
        pads,
        mujoco.mj_name2id(model, obj.mjOBJ_GEOM, "object_geom"),
        limits,
        offset,
    )


def _anchor(mujoco: Any, scene: MujocoScene) -> None:
    """Anchor each connect constraint at the placement's contact point, in the pad's and the
    object's body frames (the compiler would anchor it from the model's reference pose).
    """
    model, data = scene.model, scene.make_data()
    b = scene.object_body
    for i, tip in enumerate(scene.tip_bodies):
        c = scene.placement.contact_points[i]
        e = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, f"stick_{scene.hand.fingers[i]}")
        model.eq_data[e, 0:3] = data.xmat[tip].reshape(3, 3).T @ (c - data.xpos[tip])
        model.eq_data[e, 3:6] = data.xmat[b].reshape(3, 3).T @ (c - data.xpos[b])
