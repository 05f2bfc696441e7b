r"""Grasp placement: hand inverse kinematics that puts the fingertip pads on contacts of an object.

Given an object (any :class:`~handctrl.shapes.Shape`, centred at its centre of mass O), its pose
``transform_object_to_palm`` (:math:`p_{palm} = R p_{obj} + t`) and one contact per finger (rays
from O, or surface points), the fingertip (pad centre) target of finger i is

.. math:: x_i^* = R c_i + t - r_i R n_i

(c_i the contact point, n_i the inward normal, r_i the pad radius: the pad touches the surface
from outside). Each finger is solved on its own joints by damped least squares
(Levenberg–Marquardt with an active set on the joint limits), from the pre-grasp pose first, then
from random restarts; a solution that puts a joint or link point of the finger inside the object
is rejected. A finger whose best residual stays above ``tol`` raises
:class:`~handctrl.errors.ReachError`. Collisions between fingers, and of the palm with the object,
are not checked.

Any subset of the fingers may make the grasp (``fingers=["thumb", "index", "middle"]`` on the
Allegro): the Grasp then has one contact per listed finger, labelled by them, in that order, and
the other fingers are **idle**: they keep a pose clear of the object (the start pose if it is
clear, else the default pose, a straight finger, the joint limits or seeded random poses, the
first whose joints and frames stay one pad radius outside the object) and the controller holds
them in joint space with zero contact force (:class:`~handctrl.control.HandController`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from handctrl._validation import (
    FloatArray,
    as_bool,
    as_int,
    as_scalar,
    as_transform,
    as_unit_vectors,
    as_vectors,
    describe,
)
from handctrl.errors import GraspError, ReachError
from handctrl.hand.model import Hand
from handctrl.planning.grasp import Grasp
from handctrl.shapes import Box, Shape, Sphere
from handctrl.theory.spatial import rotate_vectors, transform_points

__all__ = [
    "Placement",
    "contact_point_hand",
    "default_placement",
    "default_shape",
    "pad_targets",
    "place_grasp",
]


@dataclass(frozen=True, eq=False)
class Placement:
    r"""A hand configuration that puts the fingertips on an object (:func:`place_grasp`).

    Attributes
    ----------
    q
        The configuration (nq,) [rad].
    points, normals
        Contacts in the object frame (n, 3): points ρ_i from O [m], inward unit normals.
    grasp
        The :class:`~handctrl.Grasp` (object frame; ``labels`` = finger names; with the object's
        weight as its wrench when placed ``with_gravity``).
    fingertip_positions
        The pad centres x_i(q) in the palm frame (n, 3) [m]: the controller's targets.
    contact_points, contact_normals
        The contacts in the palm frame (n, 3).
    residual
        |x_i(q) − x_i^*| per finger (n,) [m].
    transform_object_to_palm
        (4, 4) homogeneous matrix.
    restarts
        Per finger, how many restarts were needed (0: the pre-grasp start converged).
    fingers
        The fingers in contact, in the order of the rows above (the grasp's labels).
    idle_fingers
        The hand's other fingers: in ``q`` at a pose clear of the object, no contact.
    """

    q: FloatArray
    points: FloatArray
    normals: FloatArray
    grasp: Grasp
    fingertip_positions: FloatArray
    contact_points: FloatArray
    contact_normals: FloatArray
    residual: FloatArray
    transform_object_to_palm: FloatArray
    restarts: tuple[int, ...]
    fingers: tuple[str, ...]
    idle_fingers: tuple[str, ...] = ()

    @property
    def max_residual(self) -> float:
        """The largest fingertip error [m]."""
        return float(self.residual.max())

    def __repr__(self) -> str:
        idle = f", idle_fingers={self.idle_fingers}" if self.idle_fingers else ""
        return (
            f"Placement(fingers={self.fingers}{idle}, max_residual={self.max_residual:.3g} m, "
            f"restarts={self.restarts})"
        )


def _finger_points(hand: Hand, finger: int) -> FloatArray:
    """Joint origins of the finger, the midpoints between them and its fingertip (palm frame);
    requires forward kinematics on ``hand.data``.
    """
    model, data = hand.model, hand.data
    fid = hand.tip_frame_ids[finger]
    j, chain = int(model.frames[fid].parentJoint), []
    while j > 0:
        chain.append(np.array(data.oMi[j].translation))
        j = int(model.parents[j])
    pts = [*chain[::-1], np.array(hand.data.oMf[fid].translation)]
    mids = [0.5 * (a + b) for a, b in itertools.pairwise(pts)]
    return np.array(pts[1:] + mids)  # the first joint sits on the palm: skipped


def _solve_finger(
    hand: Hand, q: FloatArray, finger: int, target: FloatArray, *, max_iter: int
) -> FloatArray:
    """Levenberg–Marquardt on the finger's own joints, active set on the joint limits."""
    model, data = hand.model, hand.data
    cols, fid = hand.finger_joints[finger], hand.tip_frame_ids[finger]
    lo, hi = hand.lower[cols], hand.upper[cols]
    q = np.array(q)

    def tip(qq: FloatArray) -> FloatArray:
        pin.forwardKinematics(model, data, qq)
        return np.array(pin.updateFramePlacement(model, data, fid).translation)

    err = target - tip(q)
    cost, lam = float(err @ err), 1e-3
    for _ in range(max_iter):
        if cost < 1e-22:  # 1e-11 m: converged (LM is quadratic near the solution)
            break
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3, cols]
        grad = J.T @ err
        qc = q[cols]
        free = ~(((qc <= lo + 1e-12) & (grad < 0)) | ((qc >= hi - 1e-12) & (grad > 0)))
        if not free.any():
            break
        Jf = J[:, free]
        step = np.zeros(len(cols))
        step[free] = Jf.T @ np.linalg.solve(Jf @ Jf.T + lam * np.eye(3), err)
        trial = np.array(q)
        trial[cols] = np.clip(qc + step, lo, hi)
        err_t = target - tip(trial)
        cost_t = float(err_t @ err_t)
        if cost_t < cost:
            q, err, cost, lam = trial, err_t, cost_t, max(lam / 3.0, 1e-12)
        else:
            lam *= 4.0
            if lam > 1e6:
                break
    tip(q)
    return q


def _contacts(shape: Shape, directions: Any, points: Any, n: int) -> tuple[FloatArray, FloatArray]:
    if (directions is None) == (points is None):
        raise GraspError(
            "directions",
            "either directions or points (one per finger)",
            "both" if directions is not None else "neither",
        )
    if directions is not None:
        d = as_vectors("directions", directions, rows=n, per="ray per finger")
        pairs = [shape.surface_point(di) for di in d]
        return np.array([p for p, _ in pairs]), np.array([m for _, m in pairs])
    p = as_vectors("points", points, rows=n, per="contact per finger")
    off = np.abs(shape.signed_distance(p))
    if np.any(off > 1e-6):
        k = int(np.argmax(off))
        raise GraspError(
            "points", "points on the surface (within 1 µm)", f"contact {k} {off[k]:.3g} m off"
        )
    return p, as_unit_vectors("normals", shape.normal(p))


def _object_pose(hand: Hand, transform_object_to_palm: Any) -> FloatArray:
    """The object pose (4, 4) in the palm frame: the argument, else the hand's grasp hint."""
    if transform_object_to_palm is not None:
        return as_transform("transform_object_to_palm", transform_object_to_palm)
    hint = hand.grasp_hint
    if hint is None:
        raise GraspError(
            "transform_object_to_palm",
            "an object pose (the hand has no grasp hint)",
            "None",
        )
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = hint.rotation, hint.position
    return T


def _place_finger(
    hand: Hand,
    shape: Shape,
    q: FloatArray,
    finger: int,
    target: FloatArray,
    T: FloatArray,
    *,
    contact: FloatArray,
    tol: float,
    restarts: int,
    max_iter: int,
    rng: np.random.Generator,
) -> tuple[FloatArray, float, int]:
    """The best clear solution of finger ``finger`` (its joints set in a copy of ``q``), its
    fingertip error [m] and the restart that found it; a ReachError naming ``contact`` (palm
    frame) when none is within ``tol``.
    A solution is clear when every joint and link point of the finger stays outside the object
    by half a pad radius.
    """
    cols, fid = hand.finger_joints[finger], hand.tip_frame_ids[finger]
    R, t = T[:3, :3], T[:3, 3]
    best, best_res, tries = None, np.inf, 0
    for attempt in range(restarts + 1):
        start = np.array(q)
        if attempt:
            start[cols] = rng.uniform(hand.lower[cols], hand.upper[cols])
        sol = _solve_finger(hand, start, finger, target, max_iter=max_iter)
        res = float(np.linalg.norm(target - hand.data.oMf[fid].translation))
        inside = shape.signed_distance((_finger_points(hand, finger) - t) @ R)
        clear = bool(np.all(inside > hand.pad_radius[finger] * 0.5))
        if clear and res < best_res:
            best, best_res, tries = sol, res, attempt
        if clear and res < tol:
            break
    if best is None or best_res >= tol:
        raise ReachError(
            "directions",
            f"a reachable contact (error < {tol:g} m)",
            f"error {best_res:.3g} m",
            detail=f"finger {hand.fingers[finger]!r} cannot reach its contact "
            f"{np.round(contact, 4).tolist()} (palm frame): best fingertip error "
            f"{best_res:.3g} m after {restarts} restarts (tol {tol:g} m)",
        )
    out = np.array(q)
    out[cols] = best[cols]
    return out, best_res, tries


def place_grasp(
    hand: Hand,
    shape: Shape,
    transform_object_to_palm: Any = None,
    directions: Any = None,
    *,
    points: Any = None,
    mu: Any = 1.0,
    q0: Any = None,
    tol: float = 1e-4,
    restarts: int = 20,
    max_iter: int = 200,
    seed: int = 0,
    with_gravity: bool = True,
    fingers: Any = None,
    **grasp_kwargs: Any,
) -> Placement:
    r"""Solve the hand IK that puts each fingertip pad on its contact (module docstring).

    Parameters
    ----------
    hand, shape
        The hand and the object (centred at its centre of mass).
    transform_object_to_palm
        Object pose in the palm frame (pin.SE3, (4, 4) or a (3,) translation); default: the
        hand's registry hint (:attr:`Hand.grasp_hint`).
    directions, points
        One per finger, in the object frame: rays from O (``shape.surface_point``) or surface
        points. Default: the hint's directions.
    mu
        Friction coefficient(s) of the returned Grasp.
    q0
        Start configuration (default ``hand.q_pregrasp``).
    tol
        Largest accepted fingertip error [m]; a finger above it after all restarts raises
        ReachError.
    restarts
        Random restarts per finger (uniform in the joint limits, seeded by ``seed``).
    max_iter
        Levenberg–Marquardt iterations per start.
    seed
        Seed of the restarts' generator.
    with_gravity
        Give the Grasp the object's weight (``shape.mass``, ``hand.gravity`` rotated into the
        object frame) as its external wrench.
    fingers
        The fingers that make the grasp, in contact order (default: all of ``hand.fingers``);
        ``directions``/``points`` then have one row per listed finger (default: the hint's
        rows of those fingers) and the others are idle (module docstring).
    grasp_kwargs
        Passed to :class:`~handctrl.Grasp` (e.g. ``f_min``, ``f_max``).
    """
    _check_hand(hand)
    if not isinstance(shape, Shape):
        raise GraspError("shape", "a handctrl Shape (Sphere, Box, …)", describe(shape))
    full, hand = hand, (hand if fingers is None else hand.subset(fingers))
    T = _object_pose(hand, transform_object_to_palm)
    if directions is None and points is None:
        if hand.grasp_hint is None:
            raise GraspError(
                "directions", f"({hand.n}, 3) rays (the hand has no grasp hint)", "None"
            )
        directions = hand.grasp_hint.directions
    tol = as_scalar("tol", tol, minimum=0.0, strict=True)
    restarts = as_int("restarts", restarts, minimum=0)
    max_iter = as_int("max_iter", max_iter, minimum=1)
    rng = np.random.default_rng(as_int("seed", seed, minimum=0))
    with_gravity = as_bool("with_gravity", with_gravity)
    rho, nrm = _contacts(shape, directions, points, hand.n)
    R = T[:3, :3]
    c_palm, n_palm, targets = pad_targets(hand, T, rho, nrm)
    q = hand.clip(hand.q_pregrasp if q0 is None else hand.check_q(q0, "q0"))
    used = []
    for i in range(hand.n):
        q, _, tries = _place_finger(
            hand,
            shape,
            q,
            i,
            targets[i],
            T,
            contact=c_palm[i],
            tol=tol,
            restarts=restarts,
            max_iter=max_iter,
            rng=rng,
        )
        used.append(tries)
    if hand.idle_joints:
        q = _place_idle(full, hand, shape, q, T, restarts=restarts, rng=rng)
    tips = hand.fingertip_positions(q)
    residual = np.linalg.norm(tips - targets, axis=1)
    gravity = R.T @ hand.gravity if with_gravity else None  # the object's weight, object frame
    grasp = _grasp(hand, shape, rho, nrm, mu, gravity, grasp_kwargs)
    return Placement(
        q,
        rho,
        nrm,
        grasp,
        tips,
        c_palm,
        n_palm,
        residual,
        T,
        tuple(used),
        hand.fingers,
        hand.idle_fingers,
    )


def pad_targets(
    hand: Hand, transform_object_to_palm: Any, points: Any, normals: Any
) -> tuple[FloatArray, FloatArray, FloatArray]:
    r"""Contacts given in the object frame, in the palm frame, and the pad centres that touch
    them: :math:`c_i = R \rho_i + t`, :math:`n_i = R \hat n_i` and
    :math:`x_i^* = c_i - r_i n_i` (module docstring), each (n, 3), one row per finger of
    ``hand`` (``points`` [m] from the object's centre, inward unit ``normals``).
    """
    T = as_transform("transform_object_to_palm", transform_object_to_palm)
    rho = as_vectors("points", points, rows=hand.n, per="contact per finger")
    nrm = as_unit_vectors("normals", normals)
    if nrm.shape != rho.shape:
        raise GraspError("normals", f"shape {rho.shape}, one per point", f"shape {nrm.shape}")
    c_palm, n_palm = transform_points(T, rho), rotate_vectors(T, nrm)
    return c_palm, n_palm, c_palm - hand.pad_radius[:, None] * n_palm


def _idle_points(hand: Hand) -> FloatArray:
    """The palm-frame origins of the idle joints and of every frame they carry (tips
    included); requires the frame placements on ``hand.data``.
    """
    model, data = hand.model, hand.data
    idle = {int(model.joints[j].idx_v) for j in range(1, model.njoints)} & set(hand.idle_joints)
    joints = [j for j in range(1, model.njoints) if int(model.joints[j].idx_v) in idle]
    pts = [data.oMi[j].translation for j in joints]
    pts += [
        data.oMf[f].translation
        for f in range(model.nframes)
        if model.frames[f].parentJoint in joints
    ]
    return np.array(pts)


def _place_idle(
    full: Hand,
    hand: Hand,
    shape: Shape,
    q: FloatArray,
    T: FloatArray,
    *,
    restarts: int,
    rng: np.random.Generator,
) -> FloatArray:
    """``q`` with the idle joints at the first clear candidate pose (module docstring): every
    idle joint origin and frame one pad radius (the hand's largest) outside the object.
    """
    cols = np.array(hand.idle_joints)
    lo, hi = hand.lower[cols], hand.upper[cols]
    candidates = [q[cols], full.q_default[cols], np.clip(0.0, lo, hi), lo, hi]
    candidates += [rng.uniform(lo, hi) for _ in range(restarts)]
    margin = float(full.pad_radius.max(initial=0.0))
    R, t = T[:3, :3], T[:3, 3]
    best, best_clear = q, -np.inf
    for values in candidates:
        trial = np.array(q)
        trial[cols] = values
        pin.framesForwardKinematics(hand.model, hand.data, trial)
        clear = float(shape.signed_distance((_idle_points(hand) - t) @ R).min())
        if clear > margin:
            return trial
        if clear > best_clear:
            best, best_clear = trial, clear
    idle = ", ".join(hand.idle_fingers) or f"joints {list(hand.idle_joints)}"
    raise GraspError(
        "fingers",
        "idle fingers that can stay clear of the object",
        f"{best_clear:.3g} m clearance",
        detail=f"the idle finger(s) {idle} cannot be kept {margin:g} m clear of the object "
        f"(best clearance {best_clear:.3g} m over {len(candidates)} poses); "
        f"best pose {np.round(best[cols], 3).tolist()}",
    )


def _grasp(
    hand: Hand,
    shape: Shape,
    rho: FloatArray,
    nrm: FloatArray,
    mu: Any,
    gravity: FloatArray | None,
    grasp_kwargs: dict[str, Any],
) -> Grasp:
    """The placed Grasp (object frame, labelled by finger), with the object's weight under
    ``gravity`` (object frame) as its wrench, or none.
    """
    if gravity is None:
        return Grasp(
            rho,
            nrm,
            mu,
            mass=shape.mass,
            inertia=shape.inertia,
            labels=hand.fingers,
            **grasp_kwargs,
        )
    return Grasp.with_gravity(
        rho,
        nrm,
        mu,
        shape.mass,
        gravity=gravity,
        inertia=shape.inertia,
        labels=hand.fingers,
        **grasp_kwargs,
    )


def _check_hand(hand: Any) -> None:
    if not isinstance(hand, Hand):
        raise GraspError("hand", "a handctrl Hand", describe(hand))


def default_shape(hand: Hand) -> Shape:
    """The object the hand's grasp hint was tuned for (a sphere or a cube, water density)."""
    _check_hand(hand)
    hint = hand.grasp_hint
    if hint is None:
        raise GraspError(
            "hand", "a hand with a grasp hint (a registry 'grasp' entry)", repr(hand.name)
        )
    if hint.shape == "sphere":
        return Sphere(hint.size)
    if hint.shape in ("box", "cube"):
        return Box((hint.size,) * 3)
    raise GraspError("hand", "a grasp hint of shape 'sphere' or 'cube'", repr(hint.shape))


def default_placement(hand: Hand, shape: Shape | None = None, **kwargs: Any) -> Placement:
    """:func:`place_grasp` with the hand's registry hint (the Allegro around a 4 cm ball, the
    three-finger hand around a 6 cm cube); ``shape`` defaults to :func:`default_shape`.
    """
    return place_grasp(hand, default_shape(hand) if shape is None else shape, **kwargs)


def contact_point_hand(hand: Hand, placement: Placement) -> Hand:
    """A copy of ``hand`` whose fingertip frames sit at the placement's contact points (fixed to
    the distal links, pad radius 0): a controller built on it drives the material contact points
    rather than the pad centres. The pad-centre law cannot exert the moment r_pad·(n × f) a
    tangential force has about the pad centre, so the pads roll; in MuJoCo driving the contact
    points cut the drift of the Allegro holding a ball about 50× (benchmarks/bench_mujoco.py).

    ``placement`` is a :class:`Placement` (or any object with its ``q`` (nq,) and
    ``contact_points`` (k, 3), palm frame, and optionally ``fingers``: the k fingers in contact,
    default every finger of ``hand``). With fewer contacts than fingers the copy has only the
    contact fingers; the others are idle (:meth:`Hand.subset <handctrl.hand.Hand.subset>`).
    """
    _check_hand(hand)
    if not (hasattr(placement, "q") and hasattr(placement, "contact_points")):
        raise GraspError("placement", "a Placement (place_grasp)", describe(placement))
    fingers = getattr(placement, "fingers", None)
    sub = hand if fingers is None or tuple(fingers) == hand.fingers else hand.subset(fingers)
    q = hand.check_q(placement.q, "placement.q")
    points = as_vectors(
        "placement.contact_points", placement.contact_points, rows=sub.n, per="contact per finger"
    )
    return sub.with_tips_at(q, points, suffix="_contact", name=f"{hand.name}@contacts")
